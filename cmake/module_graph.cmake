# SPDX-License-Identifier: MIT
# The modules' dependency graph (docs/ARCHITECTURE.md), checked at configure time: a module that links a
# grainflow module its row does not allow stops the configure with the edge to remove. Dependencies follow the
# data flow one way, like OpenCV's modules.
set(GRAINFLOW_ALLOWED_core "")
set(GRAINFLOW_ALLOWED_tracking "core")
set(GRAINFLOW_ALLOWED_nscd "core")
set(GRAINFLOW_ALLOWED_kinematics "core")
set(GRAINFLOW_ALLOWED_render "core;tracking")     # tracking for its synthetic-image generator and image files
set(GRAINFLOW_ALLOWED_compare "core;kinematics")
set(GRAINFLOW_ALLOWED_pipeline "core;tracking;kinematics;nscd;render;compare")
# The Python module is a front end like the CLI (tools/): it binds the stages, the orchestration stays in pipeline.
set(GRAINFLOW_ALLOWED_python "core;tracking;kinematics;nscd;render;compare")
# No edge against the graph is tolerated any more: the pending list of issue 13 (kinematics → nscd and render →
# nscd, for sim.h5's reader) emptied when the reader moved to core, and with it the list itself went.

function(grainflow_check_module_graph)
  foreach(module core tracking nscd kinematics render compare pipeline python)
    if(NOT TARGET grainflow_${module})
      continue()
    endif()
    get_target_property(links grainflow_${module} LINK_LIBRARIES)
    if(NOT links)
      set(links "")
    endif()
    foreach(lib ${links})
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" lib "${lib}")
      if(NOT lib MATCHES "^grainflow(::|_)(core|tracking|nscd|kinematics|compare|pipeline|render|python)$")
        continue()
      endif()
      string(REGEX REPLACE "^grainflow(::|_)" "" dep "${lib}")
      if(dep IN_LIST GRAINFLOW_ALLOWED_${module})
        continue()
      endif()
      message(FATAL_ERROR "module graph: ${module} links ${dep}, which docs/ARCHITECTURE.md does not allow "
                          "(allowed: ${GRAINFLOW_ALLOWED_${module}}). Move the shared code down to a module both "
                          "may use, or change the graph there and in cmake/module_graph.cmake.")
    endforeach()
  endforeach()
endfunction()
