# SPDX-License-Identifier: MIT
file(GLOB GRAINFLOW_TRACKING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(grainflow_tracking ${GRAINFLOW_TRACKING_SOURCES})
add_library(grainflow::tracking ALIAS grainflow_tracking)
target_include_directories(grainflow_tracking PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE src)
# libtiff directly for multi-page TIFFs: OpenCV 4.6 re-opens the file for every page (quadratic in pages).
find_package(TIFF REQUIRED)
# libspng for grey PNG frames: as fast as libpng (both inflate with zlib), bit-identical, and without OpenCV's
# image codecs, whose start-up (GDAL and the other formats it links) costs more than decoding 20 frames.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
target_link_libraries(grainflow_tracking PUBLIC grainflow::core PRIVATE ${OpenCV_LIBS} Eigen3::Eigen TIFF::TIFF
                      PkgConfig::SPNG)
grainflow_warnings(grainflow_tracking)
grainflow_arch(grainflow_tracking)
