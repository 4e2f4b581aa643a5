# Robot trees for the multibody engines (Bullet, Simbody): fixed joints merged, mass properties
# combined, joints classified. Plugin-side code: depends on the SDK only.
add_library(densereward_multibody_common STATIC robot_tree.cpp)
target_include_directories(densereward_multibody_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(densereward_multibody_common PUBLIC DenseReward::sdk)
set_target_properties(densereward_multibody_common PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
densereward_project_warnings(densereward_multibody_common)
