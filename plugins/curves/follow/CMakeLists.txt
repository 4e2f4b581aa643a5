densereward_add_plugin(follow SOURCES follow_curve.cpp)
