# The SDK: public headers and the CMake package plugin authors use. Nothing of the core.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(densereward_sdk INTERFACE)
add_library(DenseReward::sdk ALIAS densereward_sdk)
target_include_directories(densereward_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(densereward_sdk INTERFACE cxx_std_20)
target_link_libraries(densereward_sdk INTERFACE Eigen3::Eigen)
set_target_properties(densereward_sdk PROPERTIES EXPORT_NAME sdk)

include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/DenseRewardPlugin.cmake)

install(DIRECTORY include/densereward DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS densereward_sdk EXPORT DenseRewardTargets)
set(DENSEREWARD_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/DenseReward")
install(EXPORT DenseRewardTargets NAMESPACE DenseReward:: DESTINATION ${DENSEREWARD_CMAKE_DIR})

include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/DenseRewardConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/DenseRewardConfig.cmake"
  INSTALL_DESTINATION ${DENSEREWARD_CMAKE_DIR}
  PATH_VARS DENSEREWARD_PLUGIN_INSTALL_DIR)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/DenseRewardConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES
  "${CMAKE_CURRENT_BINARY_DIR}/DenseRewardConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/DenseRewardConfigVersion.cmake"
  cmake/DenseRewardPlugin.cmake
  DESTINATION ${DENSEREWARD_CMAKE_DIR})
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/densereward/examples)
