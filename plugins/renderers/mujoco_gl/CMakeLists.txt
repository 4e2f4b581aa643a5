# The mujoco_gl renderer. Its sources also build a static library for the benchmark that compares
# the renderer against MuJoCo's renderer used directly on the same model.
find_package(OpenGL REQUIRED COMPONENTS EGL)
add_library(densereward_mujoco_gl_impl STATIC mujoco_renderer.cpp)
target_link_libraries(densereward_mujoco_gl_impl PUBLIC DenseReward::sdk densereward_mujoco_common OpenGL::EGL)
target_include_directories(densereward_mujoco_gl_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(densereward_mujoco_gl_impl PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
densereward_project_warnings(densereward_mujoco_gl_impl)

densereward_add_plugin(mujoco_gl SOURCES plugin.cpp LINK densereward_mujoco_gl_impl)
