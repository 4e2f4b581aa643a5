densereward_add_plugin(explore SOURCES explore_mode.cpp)
