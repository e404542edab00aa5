// SPDX-License-Identifier: MIT
// The θ study of docs/BENCHMARKS.md: the closed loop (pipeline/theta_check.hpp) over built angles, transition
// widths, window lengths and stationarity fractions; one CSV row per window, to stdout.
//   build/bin/study_theta [--truth] [--fractions 0.05,0.1] [--transitions 1,2,4,8] [--windows-mm 0.5,1,2,5]
//                         [--angles 15,21.8,35,50] [--seeds 1] [--tracking YAML] [--punch-mm 35] [--pixel-mm 0.08]
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "grainflow/core/errors.hpp"
#include "grainflow/pipeline/theta_check.hpp"

using namespace grainflow;

namespace {
std::vector<double> list(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) out.push_back(std::stod(item));
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<double> fractions = {0.05, 0.1, 0.15, 0.2}, transitions = {1, 2, 4, 8}, windows = {0.5, 1, 2, 5},
                      angles = {15, 21.8, 35, 50}, seeds = {1};
  bool camera = true;
  double punch_mm = 35.0, pixel_mm = 0.08;
  std::string tracking = "tracking: { diameter_px: 13 }\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--truth")
      camera = false;
    else if (a == "--fractions")
      fractions = list(next());
    else if (a == "--transitions")
      transitions = list(next());
    else if (a == "--windows-mm")
      windows = list(next());
    else if (a == "--angles")
      angles = list(next());
    else if (a == "--seeds")
      seeds = list(next());
    else if (a == "--tracking")
      tracking = next() + "\n";
    else if (a == "--punch-mm")
      punch_mm = std::stod(next());
    else if (a == "--pixel-mm")
      pixel_mm = std::stod(next());
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  std::printf(
      "path,angle_deg,transition_d,window_mm,fraction,seed,window,penetration_mm,stationary,candidates,"
      "theta_flank,theta_area,theta_corners,theta_sd,features_per_frame,balls_per_frame\n");
  const std::string work = "/tmp/gf_study_theta_" + std::to_string(getpid());
  for (double seed : seeds)
    for (double angle : angles)
      for (double ell : transitions)
        for (double win : windows) {
          pipeline::ThetaLoopParams p;
          p.wedge_angle_deg = angle, p.transition_d = ell, p.seed = std::uint64_t(seed), p.camera = camera;
          p.tracking_yaml = tracking;
          p.punch_width_mm = punch_mm, p.pixel_size_mm = pixel_mm;
          p.stagnation.window_mm = win, p.stagnation.stationary_fraction = fractions.front();
          p.other_fractions.assign(fractions.begin() + 1, fractions.end());
          const auto r = pipeline::run_theta_loop(p, work, RunOptions{true, 0});
          for (std::size_t q = 0; q < fractions.size(); ++q) {
            const auto& ws = q == 0 ? r.windows : r.other_windows[q - 1];
            for (std::size_t k = 0; k < ws.size(); ++k) {
              const auto& w = ws[k];
              std::printf("%s,%.1f,%g,%g,%g,%g,%zu,%.3f,%zu,%zu,%.3f,%.3f,%.3f,%.3f,%.1f,%.1f\n",
                          camera ? "camera" : "truth", angle, ell, win, fractions[q], seed, k, w.penetration_mm,
                          w.stationary, w.candidates, w.theta_flank_deg, w.theta_area_deg, w.theta_corners_deg,
                          w.theta_sd_deg, r.features_per_frame, r.balls_per_frame);
            }
          }
          std::fflush(stdout);
        }
  std::filesystem::remove_all(work);
  return 0;
}
