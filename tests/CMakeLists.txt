# SPDX-License-Identifier: MIT
find_package(Catch2 2 REQUIRED)

add_library(grainflow_test_main OBJECT test_main.cpp)
# The tests craft and inspect HDF5 files through core's internal helpers (grainflow_core_h5).
target_link_libraries(grainflow_test_main PUBLIC Catch2::Catch2 grainflow_core_h5)

# Extra arguments of every module's ctest run. The sanitizer build (scripts/sanitize-build.sh) sets
# "--durations;yes;~[slow_under_asan]": per-test times in the log, and the cases too slow under ASan left out
# (docs/sanitizers.md lists them with their measured times).
set(GRAINFLOW_TEST_ARGS "" CACHE STRING "Catch2 arguments added to every module's ctest command")

# One test binary per module: tests/<module>/*.cpp. Tagged [validation] cases are the physics checks.
# Each binary links its own module and core, so that a test which reaches into another module fails to link
# (docs/ARCHITECTURE.md). What a module's tests need beyond that, and why:
set(GRAINFLOW_TEST_EXTRA_core util)                                # openpty, for the progress-bar test
set(GRAINFLOW_TEST_EXTRA_tracking ${OpenCV_LIBS})                  # the image readers are checked against
                                                                   # files OpenCV writes and decodes
set(GRAINFLOW_TEST_EXTRA_kinematics "")
set(GRAINFLOW_TEST_EXTRA_nscd "")
set(GRAINFLOW_TEST_EXTRA_render "")
set(GRAINFLOW_TEST_EXTRA_compare "")
# pipeline's tests run the chain and the cross-module checks (config ranges of every reader, crafted files
# through every reader, killed commands), and the tests whose input another module writes (a sim.h5 through
# nscd's writer for kinematics and render, render's analytic runs as compare's ground truth): pipeline links
# every module.
set(GRAINFLOW_TEST_EXTRA_pipeline "")
foreach(module core tracking kinematics nscd render compare pipeline)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    continue()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE grainflow_test_main Catch2::Catch2 grainflow::core grainflow::${module}
                        ${GRAINFLOW_TEST_EXTRA_${module}})
  target_compile_definitions(test_${module} PRIVATE
    GRAINFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRAINFLOW_CLI="$<TARGET_FILE:grainflow>")
  add_dependencies(test_${module} grainflow)
  add_test(NAME ${module} COMMAND test_${module} --use-colour no ${GRAINFLOW_TEST_ARGS})
  set_tests_properties(${module} PROPERTIES TIMEOUT 1200)
endforeach()

# The configure-time module graph check (cmake/module_graph.cmake) refuses an edge the graph forbids.
add_test(NAME module_graph COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
         -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/module_graph -P ${CMAKE_CURRENT_SOURCE_DIR}/module_graph/check.cmake)

# The Python module (python/): pytest on the Python it was built for (Debian's python3), with the package from
# build/python and the CLI it is compared against; and the example of docs/python.md.
if(GRAINFLOW_PYTHON)
  set(_python_test_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "PYTHONDONTWRITEBYTECODE=1" "MPLBACKEND=Agg"
      "GRAINFLOW_CLI=$<TARGET_FILE:grainflow>" "GRAINFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # -rs: the reason of each skip (trackpy missing) in the log; no cache in the source tree.
  add_test(NAME python COMMAND ${GRAINFLOW_PYTHON_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/python)
  add_test(NAME python_example COMMAND ${GRAINFLOW_PYTHON_EXECUTABLE} ${PROJECT_SOURCE_DIR}/docs/examples/python_example.py
           ${CMAKE_CURRENT_BINARY_DIR}/python_example_out)
  set_tests_properties(python python_example PROPERTIES ENVIRONMENT "${_python_test_env}" TIMEOUT 300)
endif()
