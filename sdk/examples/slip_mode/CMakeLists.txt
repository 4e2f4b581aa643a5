# An out-of-tree failure mode with its own reward curve, built against an installed SDK only:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<DenseReward install prefix> && cmake --build build
# Select it from a pipeline YAML; its default curve `cliff` is found by name once the library is
# loaded:
#   modes:
#     - { plugin: slip, library: <path>/densereward_slip.so }
cmake_minimum_required(VERSION 3.16)
project(slip_mode LANGUAGES CXX)

find_package(DenseReward REQUIRED)
densereward_add_plugin(slip SOURCES slip_mode.cpp)
