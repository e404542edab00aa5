# SPDX-License-Identifier: MIT
# libFuzzer targets (clang only): -DGRAINFLOW_FUZZ=ON. scripts/sanitize-build.sh builds them, scripts/fuzz.sh
# runs them. Each reads one kind of input file; fuzz/corpus/<target>/ holds its seeds.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "GRAINFLOW_FUZZ needs clang (libFuzzer): CXX=clang++ cmake -DGRAINFLOW_FUZZ=ON ...")
endif()
set(_fuzz_libs_config grainflow::core)
set(_fuzz_libs_tracks_csv grainflow::core)
set(_fuzz_libs_tracks_h5 grainflow::core)
set(_fuzz_libs_fields_h5 grainflow::kinematics)
set(_fuzz_libs_sim_h5 grainflow::core)
set(_fuzz_libs_locate grainflow::tracking)
foreach(target config tracks_csv tracks_h5 fields_h5 sim_h5 locate)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${target} PRIVATE grainflow::core grainflow_core_h5 ${_fuzz_libs_${target}})
endforeach()
add_custom_target(fuzz_all DEPENDS fuzz_config fuzz_tracks_csv fuzz_tracks_h5 fuzz_fields_h5 fuzz_sim_h5 fuzz_locate)
