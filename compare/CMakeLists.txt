# SPDX-License-Identifier: MIT
file(GLOB GRAINFLOW_COMPARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_compare ${GRAINFLOW_COMPARE_SOURCES})
add_library(grainflow::compare ALIAS grainflow_compare)
target_include_directories(grainflow_compare PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
# core and kinematics only (docs/ARCHITECTURE.md): images come from render, through Side::streaks. OpenCV draws
# the figures' panels; the loader writes them (tracking/opencv_io, not the tracking module).
target_link_libraries(grainflow_compare PUBLIC grainflow::core grainflow::kinematics
                      PRIVATE opencv_core opencv_imgproc grainflow_opencv_io_loader Eigen3::Eigen)
grainflow_warnings(grainflow_compare)
grainflow_install_module(grainflow_compare compare)
