# An out-of-tree failure mode that drives the arm, built against an installed SDK only:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<DenseReward install prefix> && cmake --build build
# Select it from a pipeline YAML:
#   modes:
#     - { plugin: push, library: <path>/densereward_push.so }
cmake_minimum_required(VERSION 3.16)
project(push_mode LANGUAGES CXX)

find_package(DenseReward REQUIRED)
densereward_add_plugin(push SOURCES push_mode.cpp)
