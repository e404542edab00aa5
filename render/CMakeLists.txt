# SPDX-License-Identifier: MIT
# The camera model and the images of a run: sim.h5 → frames through tracking's generator, the analytic flow's
# sequences, the streak composites (docs/ARCHITECTURE.md).
file(GLOB GRAINFLOW_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_render ${GRAINFLOW_RENDER_SOURCES})
add_library(grainflow::render ALIAS grainflow_render)
target_include_directories(grainflow_render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
target_link_libraries(grainflow_render PUBLIC grainflow::core grainflow::tracking PRIVATE opencv_core)
grainflow_warnings(grainflow_render)
grainflow_install_module(grainflow_render render)
