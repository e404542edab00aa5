# SPDX-License-Identifier: MIT
add_library(grainflow_core
  src/config.cpp
  src/errors.cpp
  src/progress.cpp
  src/parallel.cpp
  src/atomic_file.cpp
  src/tracks_io.cpp
  src/h5.cpp
  src/h5_deflate.cpp
  src/h5md.cpp
  src/sim_reader.cpp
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
target_include_directories(grainflow_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
# ISA-L deflates the chunks of compressed datasets (core/src/h5_deflate.hpp: 14x libhdf5's zlib at level 1);
# tracking inflates PNG frames with it. Linked by name, as -lisal, like tracking (see there).
find_library(GRAINFLOW_ISAL_LIBRARY isal REQUIRED)
find_path(GRAINFLOW_ISAL_INCLUDE isa-l/igzip_lib.h REQUIRED)
target_include_directories(grainflow_core SYSTEM PRIVATE ${GRAINFLOW_ISAL_INCLUDE})
# HDF5 is private: no public header names an HDF5 type, so a consumer of the installed tree never needs HDF5's
# headers (a static library still hands the HDF5 libraries on to the final link).
target_link_libraries(grainflow_core PUBLIC Threads::Threads PRIVATE grainflow_hdf5 yaml-cpp isal)
grainflow_warnings(grainflow_core)
grainflow_install_module(grainflow_core core)

# The HDF5 helpers (internal/grainflow/core/internal/: h5.hpp, h5md.hpp, sim_layout.hpp) for the modules that read
# or write HDF5 themselves (kinematics' fields.h5, nscd's sim.h5 writer) and their tests. Build tree only: link it
# as $<BUILD_INTERFACE:grainflow_core_h5>, PRIVATE, so that it never reaches the export set or a public header.
add_library(grainflow_core_h5 INTERFACE)
target_include_directories(grainflow_core_h5 INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_link_libraries(grainflow_core_h5 INTERFACE grainflow_core grainflow_hdf5)
