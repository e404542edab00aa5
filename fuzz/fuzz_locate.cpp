// SPDX-License-Identifier: MIT
// libFuzzer target: one frame through input and locate, as `grainflow track` reads it. The first byte picks
// the decoder: even = a folder holding frame.png (decoded by its content, as `grainflow track` does: grey PNGs
// by the one-shot inflate + unfiltering path or libspng, TIFFs by libtiff, BMP, JPEG and colour PNGs by OpenCV's
// imread), odd = a multi-page TIFF file (libtiff, page by page). The second
// picks the detector (peak or disc) and the refinement.
#include <cstdlib>

#include "fuzz_input.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/features.hpp"
#include "grainflow/tracking/frames.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Bounds the decoder's allocation (OpenCV's default is 2^30 pixels, 4 GiB as float): the fuzzer's memory
  // limit is 2 GiB, and a frame of 2048² pixels is larger than any input it can make within -max_len.
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "4194304", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace grainflow::tracking;
  if (size < 2) return 0;
  const bool tiff = data[0] & 1;
  LocateParams params;
  params.diameter_px = 5;
  params.shape = (data[1] & 1) ? Shape::disc : Shape::peak;
  params.refine = (data[1] & 2) ? Refinement::centroid : Refinement::radial_symmetry;
  const auto file = grainflow::fuzz::input_file(data + 2, size - 2, tiff ? "stack.tif" : "frame.png");
  try {
    FrameSourceOptions options;
    options.last = 0;
    FrameSource source(tiff ? file : file.parent_path(), options);
    Frame frame;
    if (source.next(frame)) (void)locate(frame.image, params);  // dispatches on params.shape
  } catch (const grainflow::InputError&) {
  }
  return 0;
}
