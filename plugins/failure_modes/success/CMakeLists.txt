densereward_add_plugin(success SOURCES success_mode.cpp)
