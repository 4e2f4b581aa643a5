densereward_add_plugin(smooth SOURCES smooth_mode.cpp)
