# The MuJoCo physics backend. Its sources also build a static library for the benchmark that
# compares the backend against raw mj_step on the same compiled model.
add_library(densereward_mujoco_backend_impl STATIC mujoco_backend.cpp collision_prefilter.cpp)
target_link_libraries(densereward_mujoco_backend_impl PUBLIC DenseReward::sdk densereward_mujoco_common)
target_include_directories(densereward_mujoco_backend_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(densereward_mujoco_backend_impl PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
densereward_project_warnings(densereward_mujoco_backend_impl)

densereward_add_plugin(mujoco SOURCES plugin.cpp LINK densereward_mujoco_backend_impl)
