# SPDX-License-Identifier: MIT
add_library(grainflow_core
  src/config.cpp
  src/errors.cpp
  src/progress.cpp
  src/parallel.cpp
  src/atomic_file.cpp
  src/tracks_io.cpp
  src/h5.cpp
  src/validation_worker.cpp
  src/text.cpp
  src/velocity.cpp
  src/memory.cpp
  src/sim_frames.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/revision.cpp
)
# The git revision for `--version`, rewritten (only when it changes) at every build.
add_custom_target(grainflow_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/revision.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/write_revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/revision.cpp
  COMMENT "git revision" VERBATIM)
add_library(grainflow::core ALIAS grainflow_core)
add_dependencies(grainflow_core grainflow_revision)
target_include_directories(grainflow_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_definitions(grainflow_core PUBLIC GRAINFLOW_VERSION="${PROJECT_VERSION}")
target_link_libraries(grainflow_core PUBLIC grainflow_hdf5 Threads::Threads PRIVATE yaml-cpp)
grainflow_warnings(grainflow_core)
grainflow_install_module(grainflow_core core)
