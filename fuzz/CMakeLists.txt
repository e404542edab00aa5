# SPDX-License-Identifier: MIT
# libFuzzer targets (clang only): -DGRAINFLOW_FUZZ=ON. scripts/fuzz.sh builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "GRAINFLOW_FUZZ needs clang (libFuzzer): CXX=clang++ cmake -DGRAINFLOW_FUZZ=ON ...")
endif()
foreach(target config tracks_csv tracks_h5)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE grainflow::core)
endforeach()
