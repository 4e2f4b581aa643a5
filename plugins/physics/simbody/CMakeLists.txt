# The Simbody 3.7 physics backend. Linked through Simbody's CMake targets: its pkg-config flags
# force -std=c++11. Simbody 3.7's headers do not compile as C++20 (its index types make every
# comparison ambiguous once C++20 adds reversed operator candidates), so its one source file is
# C++17; the plugin's entry point and the SDK stay on the project's standard. Its sources also build a static library for the benchmark that compares the
# plugin against Simbody's own integration loop.
find_package(Simbody REQUIRED CONFIG)
add_library(densereward_simbody_backend_impl STATIC simbody_backend.cpp)
target_link_libraries(densereward_simbody_backend_impl PUBLIC DenseReward::sdk
  PRIVATE densereward_multibody_common SimTKsimbody)
target_include_directories(densereward_simbody_backend_impl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
set_target_properties(densereward_simbody_backend_impl PROPERTIES POSITION_INDEPENDENT_CODE ON
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# The SDK asks for C++20 as a usage requirement; this one file is compiled as C++17 after it.
set_source_files_properties(simbody_backend.cpp PROPERTIES COMPILE_OPTIONS -std=c++17)
densereward_project_warnings(densereward_simbody_backend_impl)

densereward_add_plugin(simbody SOURCES plugin.cpp LINK densereward_simbody_backend_impl)
