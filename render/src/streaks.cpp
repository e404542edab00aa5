// SPDX-License-Identifier: MIT
#include "grainflow/render/streaks.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/core/text.hpp"
#include "grainflow/tracking/image_io.hpp"

namespace grainflow::render {
namespace fs = std::filesystem;

StreakComposite streak_composite(const fs::path& frames_dir, int count) {
  StreakComposite out;
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(frames_dir, ec)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".png" || ext == ".tif" || ext == ".tiff") names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end(), natural_less);
  cv::Mat acc;
  for (const std::string& n : names) {
    if (out.frames >= count) break;
    check_interrupted();
    tracking::Image image = tracking::read_image(frames_dir / n);
    cv::Mat f = cv::Mat(image.height, image.width, CV_32F, image.pixels.data()).clone();
    if (acc.empty()) {
      acc = f;
    } else {
      if (f.size() != acc.size())
        throw InputError("frame '" + (frames_dir / n).string() + "' has a different size from the first frame");
      cv::max(acc, f, acc);  // bright balls: the per-pixel maximum draws their paths (the paper's streaklines)
    }
    ++out.frames;
  }
  if (acc.empty()) return out;
  cv::Mat out8;
  acc.convertTo(out8, CV_8U, 255.0);
  out.width_px = out8.cols;
  out.height_px = out8.rows;
  out.grey.assign(out8.datastart, out8.dataend);
  return out;
}

}  // namespace grainflow::render
