# MJCF writing and compiling shared by the MuJoCo physics and renderer plugins (plugin-side code:
# it depends on the SDK and MuJoCo only).
find_package(mujoco REQUIRED)
add_library(densereward_mujoco_common STATIC mjcf_builder.cpp)
target_include_directories(densereward_mujoco_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(densereward_mujoco_common PUBLIC DenseReward::sdk mujoco::mujoco)
set_target_properties(densereward_mujoco_common PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
densereward_project_warnings(densereward_mujoco_common)
