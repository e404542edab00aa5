// SPDX-License-Identifier: MIT
#pragma once
// Ground-truth scoring of detections on synthetic frames (shared by the detection tests).
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "grainflow/tracking/features.hpp"
#include "grainflow/tracking/synthetic.hpp"

namespace grainflow::tracking::testing {

/// A packing of the default 16.7 px balls at area fraction 0.8 filling a width × height image.
inline Packing2DParams packing_params(int width, int height, std::uint64_t seed) {
  Packing2DParams p;
  p.width_px = width;
  p.height_px = height;
  p.seed = seed;
  return p;
}

struct Score {
  std::size_t expected = 0, found = 0;      // recall = found / expected
  std::size_t detections = 0, correct = 0;  // precision = correct / detections
  double rms_x = 0, rms_y = 0, mean_x = 0, mean_y = 0;
  std::vector<double> frac_x, frac_y;  // fractional parts of the matched detections
  std::vector<double> err_x, err_y;    // detection − truth of the matched expected discs
  double recall() const { return expected ? double(found) / double(expected) : 0.0; }
  double precision() const { return detections ? double(correct) / double(detections) : 0.0; }
};

/// Border rule: a disc is *expected* if its centre lies at least diameter_px / 2 + 1 px inside the image (its
/// mask fits whatever the rounding); a detection is *correct* if it is the nearest detection of some disc
/// (border-cut ones included) within half a ball diameter.
inline Score score(const FeatureTable& f, const std::vector<Disc>& truth, int width, int height, int diameter_px) {
  Score s;
  s.detections = f.size_rows();
  const double ball_d = truth.empty() ? diameter_px : 2.0 * truth.front().radius_px;
  const double match = 0.5 * ball_d;
  const double cell = ball_d;
  const int ncx = int(width / cell) + 2, ncy = int(height / cell) + 2;
  std::vector<std::vector<std::size_t>> grid(std::size_t(ncx) * std::size_t(ncy));
  auto cell_of = [&](double x, double y, int& cx, int& cy) {
    cx = std::clamp(int(x / cell), 0, ncx - 1);
    cy = std::clamp(int(y / cell), 0, ncy - 1);
  };
  for (std::size_t k = 0; k < f.size_rows(); ++k) {
    int cx, cy;
    cell_of(f.x[k], f.y[k], cx, cy);
    grid[std::size_t(cy) * std::size_t(ncx) + std::size_t(cx)].push_back(k);
  }
  std::vector<char> used(f.size_rows(), 0);
  const double margin = diameter_px / 2 + 1.0;
  double sx = 0, sy = 0, sxx = 0, syy = 0;
  for (const Disc& d : truth) {
    int cx, cy;
    cell_of(d.x_px, d.y_px, cx, cy);
    double best = match * match;
    std::size_t best_k = std::size_t(-1);
    for (int gy = std::max(0, cy - 1); gy <= std::min(ncy - 1, cy + 1); ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(ncx - 1, cx + 1); ++gx)
        for (std::size_t k : grid[std::size_t(gy) * std::size_t(ncx) + std::size_t(gx)]) {
          const double dx = f.x[k] - d.x_px, dy = f.y[k] - d.y_px;
          if (dx * dx + dy * dy < best) {
            best = dx * dx + dy * dy;
            best_k = k;
          }
        }
    const bool expected =
        d.x_px >= margin && d.y_px >= margin && d.x_px <= width - 1 - margin && d.y_px <= height - 1 - margin;
    if (best_k != std::size_t(-1) && !used[best_k]) {
      used[best_k] = 1;
      ++s.correct;
      if (expected) {
        ++s.found;
        const double ex = f.x[best_k] - d.x_px, ey = f.y[best_k] - d.y_px;
        s.err_x.push_back(ex);
        s.err_y.push_back(ey);
        s.frac_x.push_back(f.x[best_k] - std::floor(f.x[best_k]));
        s.frac_y.push_back(f.y[best_k] - std::floor(f.y[best_k]));
        sx += ex;
        sy += ey;
        sxx += ex * ex;
        syy += ey * ey;
      }
    }
    if (expected) ++s.expected;
  }
  if (s.found) {
    const double n = double(s.found);
    s.rms_x = std::sqrt(sxx / n);
    s.rms_y = std::sqrt(syy / n);
    s.mean_x = sx / n;
    s.mean_y = sy / n;
  }
  return s;
}

/// Pearson χ² of values in [0, 1) against the uniform distribution, with `bins` bins.
inline double chi2_uniform(const std::vector<double>& v, int bins) {
  if (v.empty() || bins < 1) return 0.0;
  std::vector<double> counts(std::size_t(bins), 0.0);
  for (double x : v) counts[std::size_t(std::clamp(int(x * bins), 0, bins - 1))] += 1.0;
  const double expect = double(v.size()) / bins;
  double chi2 = 0.0;
  for (double c : counts) chi2 += (c - expect) * (c - expect) / expect;
  return chi2;
}

// Detections farther than half a ball diameter from every true centre.
inline std::size_t phantoms(const FeatureTable& f, const std::vector<Disc>& truth) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < f.size_rows(); ++k) {
    bool near = false;
    for (const Disc& d : truth)
      if (std::hypot(d.x_px - f.x[k], d.y_px - f.y[k]) < d.radius_px) {
        near = true;
        break;
      }
    if (!near) ++n;
  }
  return n;
}

// Only the ball size: what a new user gives.
inline LocateParams only_diameter(int diameter_px) {
  LocateParams p;
  p.diameter_px = diameter_px;
  return p;
}

// A bed with every kind of empty region, noise-free, then the sensor (8 bit, 1.5 % noise):
//  - below row bed_bottom a black area (gaps between the lowest balls black too, the balls resting on it);
//  - a flat grey punch face (0.45, brighter than the gaps) where no ball is, surrounded by the bed;
//  - an empty disc of gap grey (an obstacle's hole) inside the bed;
//  - holes: 8 % of the remaining balls removed at random.
struct Scene {
  int width = 1200, height = 700;
  std::vector<Disc> balls;
  Image image;
};

inline Scene empty_regions_scene(double ball_d, std::uint64_t seed) {
  Scene s;
  Packing2DParams pp = testing::packing_params(s.width, s.height, seed);
  pp.diameter_px = ball_d;
  const double bed_bottom = 520;
  const double fx0 = 150, fx1 = 450, fy0 = 60, fy1 = 260;  // punch face
  const double ox = 850, oy = 260, orad = 90;              // empty disc
  std::mt19937_64 rng(seed + 17);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const Disc& d : dense_packing(pp)) {
    const double r = d.radius_px;
    if (d.y_px > bed_bottom) continue;
    if (d.x_px + r > fx0 && d.x_px - r < fx1 && d.y_px + r > fy0 && d.y_px - r < fy1) continue;
    if (std::hypot(d.x_px - ox, d.y_px - oy) < orad + r) continue;
    if (u(rng) < 0.08) continue;
    s.balls.push_back(d);
  }
  SensorParams clean;
  clean.noise_sigma = 0;
  clean.bit_depth = 0;
  const BallLook look;
  s.image = render_balls(s.balls, s.width, s.height, look, clean, seed);
  BallLook cover;  // coverage of the balls: 1 inside, anti-aliased at the rims
  cover.base_grey = 1.0;
  cover.rim_darkening = 0.0;
  cover.highlight_strength = 0.0;
  cover.background_grey = 0.0;
  const Image coverage = render_balls(s.balls, s.width, s.height, cover, clean, seed);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      float& p = s.image.at(x, y);
      if (y > bed_bottom) p = std::max(0.0f, p - (1.0f - coverage.at(x, y)) * float(look.background_grey));
      if (x >= fx0 && x < fx1 && y >= fy0 && y < fy1) p = 0.45f;
    }
  apply_sensor(s.image, SensorParams{}, seed + 1);
  return s;
}

}  // namespace grainflow::tracking::testing
