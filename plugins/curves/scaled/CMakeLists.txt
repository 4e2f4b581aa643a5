densereward_add_plugin(scaled SOURCES scaled_curve.cpp)
