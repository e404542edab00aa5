# SPDX-License-Identifier: MIT
find_package(Catch2 2 REQUIRED)

add_library(grainflow_test_main OBJECT test_main.cpp)
target_link_libraries(grainflow_test_main PUBLIC Catch2::Catch2 grainflow_hdf5)

# Extra arguments of every module's ctest run. The sanitizer build (scripts/sanitize-build.sh) sets
# "--durations;yes;~[slow_under_asan]": per-test times in the log, and the cases too slow under ASan left out
# (docs/sanitizers.md lists them with their measured times).
set(GRAINFLOW_TEST_ARGS "" CACHE STRING "Catch2 arguments added to every module's ctest command")

# One test binary per module: tests/<module>/*.cpp. Tagged [validation] cases are the physics checks.
foreach(module core tracking kinematics nscd compare pipeline)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE grainflow_test_main Catch2::Catch2 grainflow::core
                        grainflow::tracking grainflow::kinematics grainflow::nscd grainflow::compare grainflow::pipeline
                        Eigen3::Eigen)
  if(module STREQUAL "core")
    target_link_libraries(test_${module} PRIVATE util)  # openpty, for the progress-bar test
  endif()
  if(module STREQUAL "tracking" OR module STREQUAL "compare")
    target_link_libraries(test_${module} PRIVATE ${OpenCV_LIBS})
  endif()
  target_compile_definitions(test_${module} PRIVATE
    GRAINFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRAINFLOW_CLI="$<TARGET_FILE:grainflow>")
  add_dependencies(test_${module} grainflow)
  add_test(NAME ${module} COMMAND test_${module} --use-colour no ${GRAINFLOW_TEST_ARGS})
  set_tests_properties(${module} PROPERTIES TIMEOUT 1200)
endforeach()
