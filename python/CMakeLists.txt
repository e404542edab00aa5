# SPDX-License-Identifier: MIT
# `import grainflow`: the compiled module grainflow._core (pybind11) over the stage libraries, and the Python
# package around it (grainflow/*.py) that turns its columns into pandas DataFrames. The build puts the package in
# build/python/grainflow/ (PYTHONPATH=build/python); `cmake --install` puts it in GRAINFLOW_PYTHON_INSTALL_DIR
# under the prefix, which for the default prefix /usr/local is Debian's python3's site-packages.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  # Debian's python3, which has the Debian packages (numpy, pandas, pytest); not whatever python3 is first on PATH.
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the grainflow module is built for")
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)
set(GRAINFLOW_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "the Python the module is built for (tests)")
# lib/, not CMAKE_INSTALL_LIBDIR (lib/x86_64-linux-gnu for the prefix /usr): Debian's python3 searches
# /usr/local/lib/python3.X/dist-packages and /usr/lib/python3.X/dist-packages.
set(GRAINFLOW_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE PATH "Where cmake --install puts the grainflow package (relative: under CMAKE_INSTALL_PREFIX)")

set(_package_dir ${CMAKE_BINARY_DIR}/python/grainflow)
file(GLOB GRAINFLOW_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(grainflow_python MODULE ${GRAINFLOW_PYTHON_SOURCES})
set_target_properties(grainflow_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${_package_dir})
target_include_directories(grainflow_python PRIVATE src)
target_link_libraries(grainflow_python PRIVATE grainflow::core grainflow::tracking grainflow::kinematics
                      grainflow::nscd grainflow::render)
grainflow_warnings(grainflow_python)

# The pure-Python part, copied beside the compiled module at build time (so that an edit shows after a build).
file(GLOB _py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grainflow/*.py)
set(_py_outputs "")
foreach(src ${_py_files})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${_package_dir}/${name} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${_package_dir}/${name}
                     DEPENDS ${src} VERBATIM)
  list(APPEND _py_outputs ${_package_dir}/${name})
endforeach()
add_custom_target(grainflow_python_files ALL DEPENDS ${_py_outputs})
add_dependencies(grainflow_python grainflow_python_files)

install(TARGETS grainflow_python LIBRARY DESTINATION ${GRAINFLOW_PYTHON_INSTALL_DIR}/grainflow)
install(FILES ${_py_files} DESTINATION ${GRAINFLOW_PYTHON_INSTALL_DIR}/grainflow)
# OpenCV's codecs module (video input), found beside the loading library (tracking/opencv_io/loader.cpp).
install(TARGETS grainflow_opencv_io LIBRARY DESTINATION ${GRAINFLOW_PYTHON_INSTALL_DIR}/grainflow)
