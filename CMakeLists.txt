# DenseReward: one build for the SDK, the core, the CLI, the plugins and the tests.
cmake_minimum_required(VERSION 3.20)
project(DenseReward VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "build type" FORCE)
endif()

option(DENSEREWARD_BUILD_TESTS "build the test suite" ON)
option(DENSEREWARD_BUILD_BENCHMARKS "build the Google Benchmark programs (with the tests; not run by ctest)" ON)
option(DENSEREWARD_SANITIZE "build everything with -fsanitize=address,undefined" OFF)
# Each target's sources compiled in batches (one translation unit per 8 files): the headers every
# file of the core includes (Eigen, yaml-cpp, nlohmann/json, the SDK) are parsed once a batch, and a
# fresh build takes about two thirds of the time. Off: faster rebuilds after editing one file.
option(DENSEREWARD_UNITY_BUILD "compile each target's sources in batches of 8 (CMake unity build)" ON)
if(DENSEREWARD_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

find_program(DENSEREWARD_CCACHE ccache)
if(DENSEREWARD_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${DENSEREWARD_CCACHE}")
endif()

option(DENSEREWARD_FUZZ "clang: instrument everything for libFuzzer (with ASan+UBSan) and build the fuzz harnesses" OFF)
option(DENSEREWARD_TSAN "build everything with -fsanitize=thread" OFF)
if(DENSEREWARD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# GCC 12's maybe-uninitialized analysis misfires inside libstdc++ (<regex>, <functional>) once
# sanitizers instrument the code; the ordinary build keeps the warning.
if(DENSEREWARD_TSAN OR DENSEREWARD_SANITIZE)
  add_compile_options(-Wno-maybe-uninitialized)
endif()
if(DENSEREWARD_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(DENSEREWARD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(cmake/dependencies.cmake)
# Plugins live in <prefix>/lib/densereward/plugins, in the build tree as in an install, so the
# loader finds them next to the executable (<prefix>/bin/../lib/densereward/plugins) either way.
set(DENSEREWARD_PLUGIN_SUBDIR "lib/densereward/plugins")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(DENSEREWARD_PLUGIN_OUTPUT_DIR "${CMAKE_BINARY_DIR}/${DENSEREWARD_PLUGIN_SUBDIR}")
set(DENSEREWARD_PLUGIN_INSTALL_DIR "${DENSEREWARD_PLUGIN_SUBDIR}")
set(DENSEREWARD_WARNINGS_AS_ERRORS ON)

# Project code builds with warnings as errors; dependencies come in as SYSTEM includes.
function(densereward_project_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()

# The image reward models are optional parts: the learned scorer and trainer need libtorch
# (Debian's libtorch-dev) and ONNX's protobuf classes (libonnx-dev), the ONNX scorer the latter.
# Each is built when its libraries are found, unless switched off here.
option(DENSEREWARD_WITH_LEARNED "build the learned reward model when libtorch is installed" ON)
option(DENSEREWARD_WITH_ONNX "build the ONNX scorer when libonnx-dev is installed" ON)
set(DENSEREWARD_LEARNED OFF)
set(DENSEREWARD_ONNX OFF)
if(DENSEREWARD_WITH_LEARNED OR DENSEREWARD_WITH_ONNX)
  find_package(ONNX QUIET CONFIG)
  find_package(Protobuf QUIET)
endif()
if(DENSEREWARD_WITH_ONNX AND ONNX_FOUND)
  set(DENSEREWARD_ONNX ON)
endif()
if(DENSEREWARD_WITH_LEARNED AND ONNX_FOUND)
  find_package(Torch QUIET CONFIG)
  if(Torch_FOUND)
    set(DENSEREWARD_LEARNED ON)
  endif()
endif()
message(STATUS "DenseReward: learned reward model ${DENSEREWARD_LEARNED}, ONNX scorer ${DENSEREWARD_ONNX}")

add_subdirectory(sdk)
add_subdirectory(core)
add_subdirectory(plugins)

if(DENSEREWARD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
