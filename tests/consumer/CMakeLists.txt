# SPDX-License-Identifier: MIT
# A downstream project that only knows the install tree: find_package(grainflow) and link grainflow::tracking.
# Built and run by scripts/test_consumer.sh (CI), as fmt tests its package.
cmake_minimum_required(VERSION 3.21)
project(grainflow_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(grainflow 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE grainflow::tracking)
