find_package(OpenGL REQUIRED COMPONENTS EGL)
densereward_add_plugin(mujoco_gl SOURCES plugin.cpp LINK densereward_mujoco_common OpenGL::EGL)
target_include_directories(densereward_mujoco_gl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
