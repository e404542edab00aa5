// SPDX-License-Identifier: MIT
// Stagnation zone and θ, vortex centres and layer profiles (paper Sec. 3), all in the punch frame.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/flow_features.hpp"
#include "grainflow/kinematics/gradients.hpp"
#include "grainflow/kinematics/grid.hpp"
#include "frame_rows.hpp"

namespace grainflow::kinematics {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Analysis windows of `window_frames` frames starting at the first frame: indices into `frames` of each
// window's first and last available frame. A trailing window that spans less than 80 % of a full one is dropped
// when a full one exists: the punch travels less in it, so a displacement threshold would call far more
// material stationary there than in the others.
std::vector<std::pair<std::size_t, std::size_t>> windows_of(const std::vector<FrameRows>& frames, int window_frames) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  if (frames.empty()) return out;
  const long long f0 = frames.front().frame;
  std::size_t k = 0;
  while (k < frames.size()) {
    const long long w = (frames[k].frame - f0) / window_frames;
    std::size_t e = k;
    while (e + 1 < frames.size() && (frames[e + 1].frame - f0) / window_frames == w) ++e;
    if (e > k) out.emplace_back(k, e);
    k = e + 1;
  }
  const auto span = [&](const std::pair<std::size_t, std::size_t>& ab) {
    return static_cast<double>(frames[ab.second].frame - frames[ab.first].frame);
  };
  if (out.size() > 1 && span(out.back()) < 0.8 * span(out.front())) out.pop_back();
  return out;
}
}  // namespace

double PunchFrame::penetration_mm(double frame) const {
  return punch_speed_mm_s * frame_interval_s * std::max(0.0, frame - static_cast<double>(start_frame));
}

std::vector<StagnationWindow> find_stagnation_zones(const FieldsTable& t, const StagnationParams& params,
                                                    const PunchFrame& punch, double diameter) {
  const auto frames = frame_rows(t);
  std::vector<StagnationWindow> out;
  const double threshold = params.threshold_d * diameter;
  for (const auto& [a, b] : windows_of(frames, params.window_frames)) {
    const FrameRows &fa = frames[a], &fb = frames[b];
    StagnationWindow w;
    w.start_frame = fa.frame, w.end_frame = fb.frame;
    w.penetration_mm = punch.penetration_mm(0.5 * static_cast<double>(fa.frame + fb.frame));
    // Displacement relative to the punch: the punch's bottom face moves by this much in y between the frames.
    const double punch_dy = punch.bottom_velocity_per_frame * static_cast<double>(fb.frame - fa.frame);
    std::map<long long, std::size_t> end_row;
    for (std::size_t r = fb.begin; r < fb.end; ++r)
      if (t.particle[r] >= 0) end_row.emplace(t.particle[r], r);
    double best_left = INFINITY, best_right = -INFINITY, best_low = INFINITY;
    std::size_t stationary_in_region = 0;
    double deepest = 0;  // of the candidates, in D: the region ends there when the data do (view, floor)
    for (std::size_t r = fa.begin; r < fa.end; ++r) {
      if (t.particle[r] < 0 || !std::isfinite(t.x[r]) || !std::isfinite(t.y[r])) continue;
      const double X = punch.X(t.x[r]), Y = punch.Y(t.y[r], fa.frame);
      // The outline takes particles just past the corners and the face (a ball touching the face has Y ≈ −d/2D,
      // one at the corner |X| ≈ 1 + d/2D); the area counts the region exactly, so that the share is unbiased.
      if (std::abs(X) > 1.05 || Y > 0.05 || Y < -params.depth_D) continue;
      const bool in_region = std::abs(X) <= 1.0 && Y <= 0.0;
      // A candidate gone by the window's end has moved out of view: it counts, as a moving one.
      if (in_region) ++w.candidates, deepest = std::max(deepest, -Y);
      const auto it = end_row.find(t.particle[r]);
      if (it == end_row.end()) continue;
      const double dx = t.x[it->second] - t.x[r], dy = t.y[it->second] - t.y[r] - punch_dy;
      if (!(std::hypot(dx, dy) < threshold)) continue;
      ++w.stationary;
      if (in_region) ++stationary_in_region;
      if (X < best_left) best_left = X, w.left_x = t.x[r], w.left_y = t.y[r];
      if (X > best_right) best_right = X, w.right_x = t.x[r], w.right_y = t.y[r];
      if (Y < best_low) best_low = Y, w.bottom_x = t.x[r], w.bottom_y = t.y[r];
    }
    // Area: the candidates fill the region (2 × its depth, in D²) evenly, so the stationary ones cover their
    // share of it. The region is depth_D deep, or less where the data end (the view's edge, the floor). The
    // isosceles triangle on the face (base 2D) with that area has height A / D, so tan θ = A / D².
    const double region_D2 = 2.0 * std::min(params.depth_D, deepest + 0.5 * diameter / punch.half_width);
    w.area_D2 = w.candidates > 0 ? region_D2 * static_cast<double>(stationary_in_region) /
                                       static_cast<double>(w.candidates)
                                 : kNaN;
    w.theta_area_deg = w.candidates >= 3 ? std::atan(w.area_D2) * 180.0 / M_PI : kNaN;
    // Corners: the triangle of the lowest particle and the two upper corners; its base angle is the mean of the
    // angles its flanks make with the base joining the corners (the punch face): the three angles sum to 180°,
    // so it is (180° − apex)/2. Angles do not depend on the orientation of the y axis, so data coordinates serve.
    w.theta_corners_deg = kNaN;
    if (w.stationary >= 3) {
      const double lx = w.left_x - w.bottom_x, ly = w.left_y - w.bottom_y;
      const double rx = w.right_x - w.bottom_x, ry = w.right_y - w.bottom_y;
      const double cross = lx * ry - ly * rx, dot = lx * rx + ly * ry;
      if (std::hypot(lx, ly) > 0 && std::hypot(rx, ry) > 0)
        w.theta_corners_deg = 0.5 * (180.0 - std::abs(std::atan2(cross, dot)) * 180.0 / M_PI);
    }
    w.theta_deg = params.method == "corners" ? w.theta_corners_deg : w.theta_area_deg;
    w.valid = !std::isnan(w.theta_deg);
    out.push_back(w);
  }
  return out;
}

std::vector<ThetaAverage> average_theta(const std::vector<StagnationWindow>& windows, const StagnationParams& params) {
  std::vector<ThetaAverage> out;
  const auto k = static_cast<std::size_t>(params.windows);
  for (std::size_t g = 0; g < windows.size(); g += k) {
    ThetaAverage a;
    double sum = 0, sum2 = 0, pen = 0;
    for (std::size_t i = g; i < std::min(windows.size(), g + k); ++i) {
      if (!windows[i].valid) continue;
      ++a.windows;
      sum += windows[i].theta_deg, sum2 += windows[i].theta_deg * windows[i].theta_deg;
      pen += windows[i].penetration_mm;
    }
    if (a.windows == 0) continue;
    const double n = static_cast<double>(a.windows);
    a.theta_deg = sum / n;
    a.theta_std_deg = a.windows > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0;
    a.penetration_mm = pen / n;
    out.push_back(a);
  }
  return out;
}

std::vector<VortexWindow> find_vortex_centres(const FieldsTable& t, const VortexParams& params,
                                              const StagnationParams& windows, const PunchFrame& punch,
                                              double diameter, double max_edge_d, double max_circumradius_d) {
  const auto frames = frame_rows(t);
  const double d_D = diameter / punch.half_width;  // d in units of D
  const double r = params.search_radius_D;
  const double h = params.grid_spacing_d * d_D;
  Grid grid;
  grid.spacing = h;
  grid.x0 = -1 - r, grid.y0 = -r;
  grid.nx = static_cast<std::size_t>(std::ceil((2 + 2 * r) / h)) + 1;
  grid.ny = static_cast<std::size_t>(std::ceil(2 * r / h)) + 1;
  GradientParams filter;
  filter.max_edge_d = max_edge_d, filter.max_circumradius_d = max_circumradius_d;
  std::vector<VortexWindow> out;
  std::vector<double> X, Y, w;
  for (const auto& [a, b] : windows_of(frames, windows.window_frames)) {
    // Mean ω on the grid over (at most 20 evenly spread) frames of the window.
    std::vector<double> sum(grid.nx * grid.ny, 0.0);
    std::vector<int> count(sum.size(), 0);
    const std::size_t span = b - a + 1, stride = std::max<std::size_t>(1, span / 20);
    for (std::size_t k = a; k <= b; k += stride) {
      X.clear(), Y.clear(), w.clear();
      for (std::size_t row = frames[k].begin; row < frames[k].end; ++row) {
        if (t.flags[row] & kGradientInvalidMask) continue;
        X.push_back(punch.X(t.x[row]));
        Y.push_back(punch.Y(t.y[row], frames[k].frame));
        w.push_back(t.vorticity[row]);
      }
      interpolate_to_grid(X, Y, w, filter, d_D, grid);
      for (std::size_t n = 0; n < sum.size(); ++n)
        if (std::isfinite(grid.values[n])) sum[n] += grid.values[n], ++count[n];
    }
    std::vector<double> mean(sum.size(), kNaN);
    for (std::size_t n = 0; n < sum.size(); ++n)
      if (count[n] > 0) mean[n] = sum[n] / count[n];
    // Disc average of radius smoothing_d (NaN nodes skipped).
    const long rad = static_cast<long>(std::round(params.smoothing_d * d_D / h));
    std::vector<double> smooth(sum.size(), kNaN);
    const long nx = static_cast<long>(grid.nx), ny = static_cast<long>(grid.ny);
    for (long j = 0; j < ny; ++j)
      for (long i = 0; i < nx; ++i) {
        if (std::isnan(mean[static_cast<std::size_t>(j * nx + i)])) continue;
        double s = 0;
        int c = 0;
        for (long dj = -rad; dj <= rad; ++dj)
          for (long di = -rad; di <= rad; ++di) {
            const long ii = i + di, jj = j + dj;
            if (ii < 0 || jj < 0 || ii >= nx || jj >= ny || di * di + dj * dj > rad * rad) continue;
            const double m = mean[static_cast<std::size_t>(jj * nx + ii)];
            if (!std::isnan(m)) s += m, ++c;
          }
        smooth[static_cast<std::size_t>(j * nx + i)] = s / c;
      }
    VortexWindow vw;
    vw.start_frame = frames[a].frame, vw.end_frame = frames[b].frame;
    vw.penetration_mm = punch.penetration_mm(0.5 * static_cast<double>(vw.start_frame + vw.end_frame));
    for (int side = 0; side < 2; ++side) {
      const double cx = side == 0 ? -1.0 : 1.0;
      long best = -1;
      double best_abs = 0;
      for (long n = 0; n < nx * ny; ++n) {
        const double v = smooth[static_cast<std::size_t>(n)];
        if (std::isnan(v)) continue;
        const double px = grid.x0 + static_cast<double>(n % nx) * h, py = grid.y0 + static_cast<double>(n / nx) * h;
        if (std::hypot(px - cx, py) > r) continue;
        if (std::abs(v) > best_abs) best_abs = std::abs(v), best = n;
      }
      if (best < 0) continue;
      const double peak = smooth[static_cast<std::size_t>(best)];
      const double bx = grid.x0 + static_cast<double>(best % nx) * h, by = grid.y0 + static_cast<double>(best / nx) * h;
      // Refine: |ω|-weighted centroid of the mean ω of the peak's sign within the smoothing radius.
      double sw = 0, sx = 0, sy = 0;
      const double rr = std::max(params.smoothing_d * d_D, 2 * h);
      for (long n = 0; n < nx * ny; ++n) {
        const double m = mean[static_cast<std::size_t>(n)];
        if (std::isnan(m) || m * peak <= 0) continue;
        const double px = grid.x0 + static_cast<double>(n % nx) * h, py = grid.y0 + static_cast<double>(n / nx) * h;
        if (std::hypot(px - bx, py - by) > rr) continue;
        sw += std::abs(m), sx += std::abs(m) * px, sy += std::abs(m) * py;
      }
      const double X0 = sw > 0 ? sx / sw : bx, Y0 = sw > 0 ? sy / sw : by;
      if (side == 0) vw.left_X = X0, vw.left_Y = Y0, vw.left_vorticity = peak, vw.left_valid = true;
      else vw.right_X = X0, vw.right_Y = Y0, vw.right_vorticity = peak, vw.right_valid = true;
    }
    out.push_back(vw);
  }
  return out;
}

LayerProfiles layer_profiles(const FieldsTable& t, const LayerParams& params, const PunchFrame& punch, double diameter) {
  const auto bins = static_cast<std::size_t>(std::ceil(2 * params.half_range_D / params.bin_D));
  const auto layers = static_cast<std::size_t>(params.count);
  std::vector<double> sw(bins * layers, 0.0), ss(bins * layers, 0.0);
  std::vector<long long> cnt(bins * layers, 0);
  const double width_D = params.width_d * diameter / punch.half_width;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    if (t.flags[r] & kGradientInvalidMask) continue;
    const double X = punch.X(t.x[r]), Y = punch.Y(t.y[r], t.frame[r]);
    if (!(Y < 0) || X < -params.half_range_D || X >= params.half_range_D) continue;
    const auto layer = static_cast<std::size_t>(-Y / width_D);
    if (layer >= layers) continue;
    const auto bin = std::min(bins - 1, static_cast<std::size_t>((X + params.half_range_D) / params.bin_D));
    sw[layer * bins + bin] += t.vorticity[r];
    ss[layer * bins + bin] += t.strain_rate_invariant[r];
    ++cnt[layer * bins + bin];
  }
  LayerProfiles p;
  for (std::size_t l = 0; l < layers; ++l)
    for (std::size_t b = 0; b < bins; ++b) {
      const std::size_t k = l * bins + b;
      p.layer.push_back(static_cast<int>(l));
      p.x_over_D.push_back(-params.half_range_D + (static_cast<double>(b) + 0.5) * params.bin_D);
      p.count.push_back(cnt[k]);
      p.vorticity_mean.push_back(cnt[k] ? sw[k] / static_cast<double>(cnt[k]) : kNaN);
      p.strain_rate_mean.push_back(cnt[k] ? ss[k] / static_cast<double>(cnt[k]) : kNaN);
    }
  return p;
}

}  // namespace grainflow::kinematics
