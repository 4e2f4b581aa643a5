# An out-of-tree DenseReward plugin: a reward curve that eases progress with a smoothstep.
# Build it against an installed SDK only:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<DenseReward install prefix>
#   cmake --build build
# and select it from a pipeline YAML:
#   modes:
#     - plugin: success
#       curve: { plugin: smoothstep, library: <path>/densereward_smoothstep.so, sharpness: 1 }
cmake_minimum_required(VERSION 3.16)
project(smoothstep_curve LANGUAGES CXX)

find_package(DenseReward REQUIRED)
densereward_add_plugin(smoothstep SOURCES smoothstep_curve.cpp)
