# SPDX-License-Identifier: MIT
# nscd never links OpenCV or CGAL (design.md).
file(GLOB GRAINFLOW_NSCD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_nscd ${GRAINFLOW_NSCD_SOURCES})
add_library(grainflow::nscd ALIAS grainflow_nscd)
target_include_directories(grainflow_nscd PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
target_link_libraries(grainflow_nscd PUBLIC grainflow::core PRIVATE $<BUILD_INTERFACE:grainflow_core_h5> Eigen3::Eigen)
grainflow_warnings(grainflow_nscd)
grainflow_install_module(grainflow_nscd nscd)
