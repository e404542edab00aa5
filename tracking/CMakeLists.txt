# SPDX-License-Identifier: MIT
file(GLOB GRAINFLOW_TRACKING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_tracking ${GRAINFLOW_TRACKING_SOURCES})
add_library(grainflow::tracking ALIAS grainflow_tracking)
target_include_directories(grainflow_tracking PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
# libtiff directly for multi-page TIFFs: OpenCV 4.6 re-opens the file for every page (quadratic in pages).
find_package(TIFF REQUIRED)
target_link_libraries(grainflow_tracking PUBLIC grainflow::core PRIVATE ${OpenCV_LIBS} Eigen3::Eigen TIFF::TIFF)
grainflow_warnings(grainflow_tracking)
grainflow_arch(grainflow_tracking)
grainflow_install_module(grainflow_tracking tracking)
