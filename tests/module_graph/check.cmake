# SPDX-License-Identifier: MIT
# ctest's module_graph: the graph check of cmake/module_graph.cmake passes the allowed graph and stops the
# configure, naming the edge, when a module links one it may not. Run: cmake -DSOURCE_DIR=... -DWORK_DIR=... -P.
foreach(case allowed forbidden)
  set(edge OFF)
  if(case STREQUAL forbidden)
    set(edge ON)
  endif()
  file(REMOVE_RECURSE ${WORK_DIR}/${case})
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/module_graph -B ${WORK_DIR}/${case}
                          -DGRAINFLOW_SOURCE_DIR=${SOURCE_DIR} -DFORBIDDEN_EDGE=${edge}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(case STREQUAL allowed AND NOT rc EQUAL 0)
    message(FATAL_ERROR "the allowed graph was refused:\n${out}${err}")
  endif()
  if(case STREQUAL forbidden)
    if(rc EQUAL 0)
      message(FATAL_ERROR "compare linking nscd was not refused")
    endif()
    if(NOT err MATCHES "module graph: compare links nscd")
      message(FATAL_ERROR "the refusal does not name the edge compare -> nscd:\n${err}")
    endif()
  endif()
endforeach()
message(STATUS "module graph check: the allowed graph passes, compare -> nscd is refused")
