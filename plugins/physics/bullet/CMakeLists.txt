# The Bullet 3 physics backend, double precision: Debian's `-float64` libraries through pkg-config
# (find_package(Bullet) finds the single-precision build only). Its sources also build a static
# library for the benchmark that compares the plugin against Bullet's own stepping loop.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET64 REQUIRED IMPORTED_TARGET bullet-float64)
add_library(densereward_bullet_backend_impl STATIC bullet_backend.cpp)
target_link_libraries(densereward_bullet_backend_impl PUBLIC DenseReward::sdk
  PRIVATE densereward_multibody_common PkgConfig::BULLET64)
target_include_directories(densereward_bullet_backend_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(densereward_bullet_backend_impl PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
densereward_project_warnings(densereward_bullet_backend_impl)

densereward_add_plugin(bullet SOURCES plugin.cpp LINK densereward_bullet_backend_impl)
