# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.21)
project(grainflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(GRAINFLOW_BUILD_TESTS "Build the Catch2 tests" ${PROJECT_IS_TOP_LEVEL})
option(GRAINFLOW_BUILD_BENCHMARKS "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(GRAINFLOW_FUZZ "Build the libFuzzer targets in fuzz/ (clang; see scripts/fuzz.sh)" OFF)
option(GRAINFLOW_PYTHON "Build the Python module (python/, pybind11; docs/python.md)" ON)

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(CGAL REQUIRED)

# HDF5's CMake module gives variables, not a target; wrap them once. Its headers and definitions are for the build
# tree only: the installed package hands on the libraries alone (core links this PRIVATE, so a consumer's final
# link gets them; no installed header includes HDF5's).
add_library(grainflow_hdf5 INTERFACE)
foreach(dir ${HDF5_INCLUDE_DIRS})
  target_include_directories(grainflow_hdf5 SYSTEM INTERFACE $<BUILD_INTERFACE:${dir}>)
endforeach()
target_link_libraries(grainflow_hdf5 INTERFACE ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
foreach(def ${HDF5_DEFINITIONS})
  string(REGEX REPLACE "^-D" "" def "${def}")  # CMake strips -D itself only outside a generator expression
  target_compile_definitions(grainflow_hdf5 INTERFACE $<BUILD_INTERFACE:${def}>)
endforeach()

# Target micro-architecture of the module libraries (-march=<value>). x86-64-v3 = AVX2 + FMA + BMI2 (every
# machine we and CI run on); set -DGRAINFLOW_ARCH= (empty) for a portable baseline x86-64 build.
# The default follows the build machine: x86-64-v3 only where its CPU has AVX2 and FMA, so that a build on an
# older machine does not produce a binary it cannot run.
set(_grainflow_default_arch "")
if(EXISTS /proc/cpuinfo)
  file(READ /proc/cpuinfo _grainflow_cpuinfo)
  if(_grainflow_cpuinfo MATCHES " avx2" AND _grainflow_cpuinfo MATCHES " fma")
    set(_grainflow_default_arch "x86-64-v3")
  endif()
endif()
set(GRAINFLOW_ARCH "${_grainflow_default_arch}" CACHE STRING "-march for grainflow libraries (empty: compiler default, portable)")
function(grainflow_arch target)
  if(GRAINFLOW_ARCH)
    target_compile_options(${target} PRIVATE -march=${GRAINFLOW_ARCH})
  endif()
endfunction()

# No floating-point contraction (a*b+c fused into an FMA): GCC contracts by default in C++ and clang only
# within an expression, so with -march=x86-64-v3 the same source gave different bits per compiler, and the
# pinned results (the determinism hash, the goldens) would follow the compiler. Cost measured in
# docs/BENCHMARKS.md ("-ffp-contract=off").
add_compile_options(-ffp-contract=off)

# The Python module is a shared object that links the static module libraries, so their code must be
# position-independent. -fno-semantic-interposition lets GCC inline and optimise across functions of one library
# as it does without -fPIC (nothing interposes grainflow's symbols); clang does so by default.
if(GRAINFLOW_PYTHON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-semantic-interposition)
  endif()
endif()

function(grainflow_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# A module's library and public headers go into the install tree and the `grainflow::` export set that
# grainflowConfig.cmake gives to find_package(grainflow) (tests/consumer builds against it in CI).
function(grainflow_install_module target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS ${target} EXPORT grainflowTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
set_target_properties(grainflow_hdf5 PROPERTIES EXPORT_NAME hdf5)
install(TARGETS grainflow_hdf5 EXPORT grainflowTargets)

add_subdirectory(core)
add_subdirectory(tracking)
add_subdirectory(kinematics)
add_subdirectory(nscd)
add_subdirectory(render)
add_subdirectory(compare)
add_subdirectory(pipeline)
add_subdirectory(tools)
if(GRAINFLOW_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/module_graph.cmake)
grainflow_check_module_graph()

set(_grainflow_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/grainflow)
install(EXPORT grainflowTargets NAMESPACE grainflow:: DESTINATION ${_grainflow_cmake_dir})
configure_package_config_file(cmake/grainflowConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/grainflowConfig.cmake
                              INSTALL_DESTINATION ${_grainflow_cmake_dir})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/grainflowConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/grainflowConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/grainflowConfigVersion.cmake
        DESTINATION ${_grainflow_cmake_dir})
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(GRAINFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GRAINFLOW_FUZZ)
  add_subdirectory(fuzz)
endif()
