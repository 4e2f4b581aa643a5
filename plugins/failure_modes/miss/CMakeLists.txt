densereward_add_plugin(miss SOURCES miss_mode.cpp)
