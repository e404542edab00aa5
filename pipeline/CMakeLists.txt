# SPDX-License-Identifier: MIT
# The orchestration above the modules (issue 13): `grainflow demo` and `grainflow reproduce` (the paper's study
# from our simulations), and the θ closed loop.
file(GLOB GRAINFLOW_PIPELINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_pipeline ${GRAINFLOW_PIPELINE_SOURCES})
add_library(grainflow::pipeline ALIAS grainflow_pipeline)
target_include_directories(grainflow_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
target_link_libraries(grainflow_pipeline PUBLIC grainflow::core grainflow::tracking grainflow::kinematics grainflow::nscd
                      grainflow::render grainflow::compare PRIVATE yaml-cpp grainflow_hdf5)
grainflow_warnings(grainflow_pipeline)
grainflow_install_module(grainflow_pipeline pipeline)
