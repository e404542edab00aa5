# SPDX-License-Identifier: MIT
file(GLOB GRAINFLOW_TRACKING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_tracking ${GRAINFLOW_TRACKING_SOURCES})
add_library(grainflow::tracking ALIAS grainflow_tracking)
target_include_directories(grainflow_tracking PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src)
# OpenCV's image codecs and video back-ends: a module loaded on first use, not linked (opencv_io/opencv_io.hpp).
add_library(grainflow_opencv_io MODULE opencv_io/module.cpp)
target_link_libraries(grainflow_opencv_io PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
set_target_properties(grainflow_opencv_io PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin
                      CXX_VISIBILITY_PRESET hidden)
grainflow_warnings(grainflow_opencv_io)
add_library(grainflow_opencv_io_loader STATIC opencv_io/loader.cpp)
target_include_directories(grainflow_opencv_io_loader PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/opencv_io>)
target_link_libraries(grainflow_opencv_io_loader PUBLIC opencv_core PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(grainflow_opencv_io_loader
                           PRIVATE GRAINFLOW_OPENCV_IO_BUILT="$<TARGET_FILE:grainflow_opencv_io>")
add_dependencies(grainflow_opencv_io_loader grainflow_opencv_io)
grainflow_warnings(grainflow_opencv_io_loader)
# Installed beside the program (the loader looks there first); the static loader goes with the static tracking
# library that needs it.
install(TARGETS grainflow_opencv_io LIBRARY DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS grainflow_opencv_io_loader EXPORT grainflowTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# libtiff directly for multi-page TIFFs: OpenCV 4.6 re-opens the file for every page (quadratic in pages).
find_package(TIFF REQUIRED)
# libspng for grey PNG frames: as fast as libpng (both inflate with zlib), bit-identical, and without OpenCV's
# image codecs, whose start-up (GDAL and the other formats it links) costs more than decoding 20 frames.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
# ISA-L inflates the common grey PNG's IDAT stream 2x faster than zlib (docs/BENCHMARKS.md, "Decode throughput").
# Linked by name, as -lisal: the exported static library then needs nothing more from a consumer's
# find_package(grainflow) than the library in the linker's path.
find_library(GRAINFLOW_ISAL_LIBRARY isal REQUIRED)
find_path(GRAINFLOW_ISAL_INCLUDE isa-l/igzip_lib.h REQUIRED)
target_include_directories(grainflow_tracking SYSTEM PRIVATE ${GRAINFLOW_ISAL_INCLUDE})
target_link_libraries(grainflow_tracking PUBLIC grainflow::core PRIVATE opencv_core opencv_imgproc
                      grainflow_opencv_io_loader Eigen3::Eigen TIFF::TIFF PkgConfig::SPNG isal)
grainflow_warnings(grainflow_tracking)
grainflow_arch(grainflow_tracking)
grainflow_install_module(grainflow_tracking tracking)
