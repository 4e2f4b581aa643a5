densereward_add_plugin(fall SOURCES fall_mode.cpp)
