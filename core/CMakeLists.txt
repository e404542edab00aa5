# SPDX-License-Identifier: MIT
add_library(grainflow_core
  src/config.cpp
  src/errors.cpp
  src/progress.cpp
  src/atomic_file.cpp
  src/tracks_io.cpp
  src/h5.cpp
  src/child_call.cpp
  src/text.cpp
  src/velocity.cpp
  src/memory.cpp
)
add_library(grainflow::core ALIAS grainflow_core)
target_include_directories(grainflow_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(grainflow_core PUBLIC GRAINFLOW_VERSION="${PROJECT_VERSION}")
target_link_libraries(grainflow_core PUBLIC grainflow_hdf5 Threads::Threads PRIVATE yaml-cpp)
grainflow_warnings(grainflow_core)
