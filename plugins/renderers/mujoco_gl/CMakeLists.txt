find_package(OpenGL REQUIRED COMPONENTS EGL)
densereward_add_plugin(mujoco_gl SOURCES mujoco_renderer.cpp LINK densereward_mujoco_common OpenGL::EGL)
