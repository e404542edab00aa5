# SPDX-License-Identifier: MIT
file(GLOB GRAINFLOW_KINEMATICS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_kinematics ${GRAINFLOW_KINEMATICS_SOURCES})
add_library(grainflow::kinematics ALIAS grainflow_kinematics)
target_include_directories(grainflow_kinematics PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
target_link_libraries(grainflow_kinematics PUBLIC grainflow::core PRIVATE $<BUILD_INTERFACE:grainflow_core_h5> CGAL::CGAL Eigen3::Eigen)
grainflow_warnings(grainflow_kinematics)
grainflow_install_module(grainflow_kinematics kinematics)
