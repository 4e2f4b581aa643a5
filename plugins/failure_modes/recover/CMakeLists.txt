densereward_add_plugin(recover SOURCES recover_mode.cpp)
