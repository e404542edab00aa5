# SPDX-License-Identifier: MIT
# The one `grainflow` CLI: each subcommand lives in cmd_<name>.cpp, parses options and calls one library function.
file(GLOB GRAINFLOW_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(grainflow grainflow.cpp cli_common.cpp ${GRAINFLOW_CLI_SOURCES})
target_include_directories(grainflow PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grainflow PRIVATE grainflow::core grainflow::tracking grainflow::kinematics grainflow::nscd
                      grainflow::render grainflow::compare grainflow::pipeline
                      grainflow_core_h5)  # h5::silence_errors at start-up
target_compile_definitions(grainflow PRIVATE GRAINFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
grainflow_warnings(grainflow)
install(TARGETS grainflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The closed-loop θ study (docs/BENCHMARKS.md).
add_executable(study_theta study_theta.cpp)
target_link_libraries(study_theta PRIVATE grainflow::core grainflow::pipeline)

# Benchmarks: one binary per tools/bench_<name>.cpp, Google Benchmark.
if(GRAINFLOW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB GRAINFLOW_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
  foreach(src ${GRAINFLOW_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE benchmark::benchmark grainflow::core grainflow::tracking
                          grainflow::kinematics grainflow::nscd grainflow::render grainflow::compare grainflow::pipeline
                          ${OpenCV_LIBS} Eigen3::Eigen)
    target_compile_definitions(${name} PRIVATE GRAINFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endforeach()
  # The inflate comparison links the three inflaters it measures (docs/BENCHMARKS.md, "Decode throughput").
  find_package(PkgConfig REQUIRED)
  find_package(ZLIB REQUIRED)
  pkg_check_modules(BENCH_INFLATE REQUIRED IMPORTED_TARGET libdeflate libisal)
  target_link_libraries(bench_inflate PRIVATE ZLIB::ZLIB PkgConfig::BENCH_INFLATE)
endif()
