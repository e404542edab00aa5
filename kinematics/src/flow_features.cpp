// SPDX-License-Identifier: MIT
// Stagnation zone and θ, vortex centres and layer profiles (paper Sec. 3), all in the punch frame.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <unordered_map>

#include "frame_rows.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/flow_features.hpp"
#include "grainflow/kinematics/gradients.hpp"
#include "grainflow/kinematics/grid.hpp"

namespace grainflow::kinematics {
namespace {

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

long long PunchFrame::frames_per_travel(double window_mm) const {
  const double per_frame_mm = std::abs(punch_speed_mm_s) * frame_interval_s;
  if (!(per_frame_mm > 0))
    throw InputError(
        "stagnation windows are measured in punch travel (stagnation.window_mm), but the punch speed "
        "is 0: set punch.speed_mm_s (or the tracks' punch_speed_mm_s attribute) to the punch's speed");
  // Bounded so that a window longer than any run still fits the int frame counts it is compared with.
  return std::clamp(std::llround(window_mm / per_frame_mm), 1LL, 1LL << 30);
}

const char* theta_method_name(ThetaMethod m) {
  switch (m) {
    case ThetaMethod::flank:
      return "flank";
    case ThetaMethod::area:
      return "area";
    case ThetaMethod::corners:
      return "corners";
  }
  return "?";
}

namespace {

constexpr double kDeg = 180.0 / M_PI;

/// A candidate particle in the punch frame: X, depth below the face (both in D) and whether it stayed.
struct Candidate {
  double X, depth;
  bool stationary;
};

/// One flank from the corner at |X| = 1: the slope t (depth per D of distance from the corner) that
/// misclassifies the fewest of `side`'s candidates, predicted stationary iff depth < t·(1 − |X|). Returns the
/// angle atan(t) and, in `half_width_deg`, half the width of the interval of equally good slopes. Each
/// candidate changes class at its own t_i = depth / (1 − |X|), so a sweep over the sorted t_i finds the optimum.
double fit_flank(const std::vector<Candidate>& side, double t_max, double& half_width_deg) {
  half_width_deg = 0;
  std::vector<std::pair<double, bool>> events;
  std::size_t stationary = 0;
  for (const Candidate& c : side) {
    const double u = 1.0 - std::abs(c.X);
    if (c.stationary) ++stationary;
    if (u <= 1e-9) continue;  // on the corner's vertical: never inside a wedge of finite slope
    events.emplace_back(std::min(c.depth / u, t_max), c.stationary);
  }
  if (stationary == 0) return 0.0;  // nothing sticks: no zone, θ = 0
  std::sort(events.begin(), events.end());
  // errors(t) for t just above 0: every stationary particle is (wrongly) predicted moving.
  long errors = static_cast<long>(stationary), best = errors;
  double lo = 0, hi = events.empty() ? t_max : events.front().first;
  double best_lo = lo, best_hi = hi;
  for (std::size_t k = 0; k < events.size();) {
    const double t = events[k].first;
    while (k < events.size() && events[k].first == t) errors += events[k].second ? -1 : +1, ++k;
    lo = t;
    hi = k < events.size() ? events[k].first : t_max;
    if (errors < best)
      best = errors, best_lo = lo, best_hi = hi;
    else if (errors == best)
      best_hi = hi;  // equally good: the interval of optima spans them
  }
  const double a = std::atan(best_lo) * kDeg, b = std::atan(best_hi) * kDeg;
  half_width_deg = 0.5 * (b - a);
  return 0.5 * (a + b);
}

/// Robust scale of the positions' frame-to-frame noise: the second difference x(f+1) − 2x(f) + x(f−1) of a
/// smooth motion is ≈ 0, of noise σ·√6; its median absolute value is 0.6745 of its σ. NaN without data.
double position_noise(const FieldsTable& t, const std::vector<FrameRows>& frames, std::size_t first,
                      const PunchFrame& punch, double depth_D) {
  if (first + 2 >= frames.size()) return NAN;
  std::unordered_map<long long, std::size_t> r1, r2;
  for (std::size_t r = frames[first + 1].begin; r < frames[first + 1].end; ++r)
    if (t.particle[r] >= 0) r1.emplace(t.particle[r], r);
  for (std::size_t r = frames[first + 2].begin; r < frames[first + 2].end; ++r)
    if (t.particle[r] >= 0) r2.emplace(t.particle[r], r);
  std::vector<double> dd;
  for (std::size_t r = frames[first].begin; r < frames[first].end; ++r) {
    if (t.particle[r] < 0) continue;
    const double X = punch.X(t.x[r]), Y = punch.Y(t.y[r], frames[first].frame);
    if (std::abs(X) > 1.5 || Y > 0.05 || Y < -depth_D) continue;
    const auto a = r1.find(t.particle[r]), b = r2.find(t.particle[r]);
    if (a == r1.end() || b == r2.end()) continue;
    for (const std::vector<double>* c : {&t.x, &t.y}) {
      const double v = (*c)[b->second] - 2 * (*c)[a->second] + (*c)[r];
      if (std::isfinite(v)) dd.push_back(std::abs(v));
    }
  }
  if (dd.size() < 10) return NAN;
  std::nth_element(dd.begin(), dd.begin() + static_cast<std::ptrdiff_t>(dd.size() / 2), dd.end());
  return dd[dd.size() / 2] / 0.6745 / std::sqrt(6.0);
}

std::string fixed(double v, int digits) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

/// θ of one window by the three methods, from its candidates (region |X| ≤ 1, −depth ≤ Y ≤ 0).
void read_theta(StagnationWindow& w, const std::vector<Candidate>& cands, const StagnationParams& params,
                const PunchFrame& punch, double diameter, double region_depth_D) {
  const double s = 0.5 * diameter / punch.half_width;  // no centre is closer than d/2 to the face
  std::size_t stationary = 0;
  std::vector<Candidate> left, right;
  for (const Candidate& c : cands) {
    stationary += c.stationary;
    if (c.X <= 0) left.push_back(c);
    if (c.X >= 0) right.push_back(c);
  }
  const std::size_t n = cands.size();
  // Area: centres fill the region below the strip of the face evenly, so the stationary ones cover their share
  // of it; the strip itself belongs to the zone except the corner triangles the flanks cut off (s²/t in all),
  // so t = p·R + 2s − s²/t, solved for t.
  w.area_D2 = kNaN, w.theta_area_deg = kNaN;
  double area_sd = kNaN;
  if (n >= 3) {
    const double region = 2.0 * std::max(region_depth_D - s, 1e-9);
    const double p = static_cast<double>(stationary) / static_cast<double>(n);
    const double b = p * region + 2 * s;
    const double tan_theta = stationary == 0 ? 0.0 : 0.5 * (b + std::sqrt(std::max(0.0, b * b - 4 * s * s)));
    w.area_D2 = tan_theta;  // the triangle of base 2D and height t·D has area t·D²
    w.theta_area_deg = std::atan(tan_theta) * kDeg;
    const double sd_t =
        region * std::sqrt(std::max(p * (1 - p), 1.0 / static_cast<double>(n)) / static_cast<double>(n));
    area_sd = sd_t / (1 + tan_theta * tan_theta) * kDeg;
  }
  // Flanks.
  w.theta_left_deg = w.theta_right_deg = w.theta_flank_deg = kNaN;
  double flank_sd = kNaN;
  if (n >= 3 && !left.empty() && !right.empty()) {
    double hl, hr;
    w.theta_left_deg = fit_flank(left, params.depth_D, hl);
    w.theta_right_deg = fit_flank(right, params.depth_D, hr);
    w.theta_flank_deg = 0.5 * (w.theta_left_deg + w.theta_right_deg);
    flank_sd = std::hypot(0.5 * (w.theta_left_deg - w.theta_right_deg), 0.5 * std::hypot(hl, hr));
  }
  // Corners: the triangle of the lowest particle and the two upper corners; its base angle is the mean of the
  // angles its flanks make with the base joining the corners (the punch face): the three angles sum to 180°,
  // so it is (180° − apex)/2. Angles do not depend on the orientation of the y axis, so data coordinates serve.
  w.theta_corners_deg = kNaN;
  double corners_sd = kNaN;
  if (w.stationary >= 3) {
    const double lx = w.left_x - w.bottom_x, ly = w.left_y - w.bottom_y;
    const double rx = w.right_x - w.bottom_x, ry = w.right_y - w.bottom_y;
    const double cross = lx * ry - ly * rx, dot = lx * rx + ly * ry;
    if (std::hypot(lx, ly) > 0 && std::hypot(rx, ry) > 0) {
      w.theta_corners_deg = 0.5 * (180.0 - std::abs(std::atan2(cross, dot)) * kDeg);
      corners_sd = std::atan(diameter / std::max(std::abs(w.right_x - w.left_x), diameter)) * kDeg;
    }
  }
  // Apex of the outline: where the two flanks meet, in the punch frame, then back to data coordinates.
  double tl = 0, tr = 0;
  switch (params.method) {
    case ThetaMethod::flank:
      w.theta_deg = w.theta_flank_deg, w.theta_sd_deg = flank_sd;
      tl = std::tan(w.theta_left_deg / kDeg), tr = std::tan(w.theta_right_deg / kDeg);
      break;
    case ThetaMethod::area:
      w.theta_deg = w.theta_area_deg, w.theta_sd_deg = area_sd;
      tl = tr = w.area_D2;
      break;
    case ThetaMethod::corners:
      w.theta_deg = w.theta_corners_deg, w.theta_sd_deg = corners_sd;
      break;
  }
  w.valid = std::isfinite(w.theta_deg);
  if (params.method == ThetaMethod::corners) {
    w.apex_x = w.bottom_x, w.apex_y = w.bottom_y;
  } else if (w.valid) {
    const double X = tl + tr > 0 ? (tr - tl) / (tl + tr) : 0.0, depth = (1 + X) * tl;
    w.apex_x = punch.centre_x + X * punch.half_width;
    const double yb =
        punch.bottom_y + punch.bottom_velocity_per_frame * static_cast<double>(w.start_frame - punch.start_frame);
    w.apex_y = yb + (punch.y_down ? 1 : -1) * depth * punch.half_width;
  }
}

/// One window [a, b] of frame groups: its stationary particles (relative to the punch), their extremes and θ.
/// `cands` is scratch space kept across windows.
StagnationWindow stagnation_window(const FieldsTable& t, const std::vector<FrameRows>& frames, std::size_t a,
                                   std::size_t b, const StagnationParams& params, const PunchFrame& punch,
                                   double diameter, double travel_per_frame_mm, std::vector<Candidate>& cands) {
  const FrameRows &fa = frames[a], &fb = frames[b];
  StagnationWindow w;
  w.start_frame = fa.frame, w.end_frame = fb.frame;
  w.penetration_mm = punch.penetration_mm(0.5 * static_cast<double>(fa.frame + fb.frame));
  w.travel_mm = travel_per_frame_mm * static_cast<double>(fb.frame - fa.frame);
  w.threshold = params.stationary_fraction * w.travel_mm * punch.data_per_mm;
  // Displacement relative to the punch: the punch's bottom face moves by this much in y between the frames.
  const double punch_dy = punch.bottom_velocity_per_frame * static_cast<double>(fb.frame - fa.frame);
  // Each particle's last row inside the window: a track broken by a missed detection still tells where its
  // particle went, as long as it spans at least half the window.
  std::unordered_map<long long, std::size_t> end_row;
  for (std::size_t k = a; k <= b; ++k)
    for (std::size_t r = frames[k].begin; r < frames[k].end; ++r)
      if (t.particle[r] >= 0) end_row[t.particle[r]] = r;
  const long long span = fb.frame - fa.frame;
  double best_left = INFINITY, best_right = -INFINITY, best_low = INFINITY;
  double deepest = 0;  // of the candidates, in D: the region ends there when the data do (view, floor)
  cands.clear();
  for (std::size_t r = fa.begin; r < fa.end; ++r) {
    if (t.particle[r] < 0 || !std::isfinite(t.x[r]) || !std::isfinite(t.y[r])) continue;
    const double X = punch.X(t.x[r]), Y = punch.Y(t.y[r], fa.frame);
    // The outline takes particles just past the corners and the face (a ball touching the face has Y ≈ −d/2D,
    // one at the corner |X| ≈ 1 + d/2D); the fits count the region exactly.
    if (std::abs(X) > 1.05 || Y > 0.05 || Y < -params.depth_D) continue;
    const bool in_region = std::abs(X) <= 1.0 && Y <= 0.0;
    const auto it = end_row.find(t.particle[r]);
    // A candidate whose track ends before half the window (it left the view, or was lost) counts as moving;
    // one that is followed further is judged over its own span, against the punch's travel in that span.
    bool still = false;
    if (it != end_row.end()) {
      const long long own = t.frame[it->second] - fa.frame;
      if (2 * own >= span && own > 0) {
        const double share = static_cast<double>(own) / static_cast<double>(span);
        const double dx = t.x[it->second] - t.x[r], dy = t.y[it->second] - t.y[r] - punch_dy * share;
        still = std::hypot(dx, dy) < w.threshold * share;
      }
    }
    if (in_region) cands.push_back({X, -Y, still}), deepest = std::max(deepest, -Y);
    if (!still) continue;
    ++w.stationary;
    if (X < best_left) best_left = X, w.left_x = t.x[r], w.left_y = t.y[r];
    if (X > best_right) best_right = X, w.right_x = t.x[r], w.right_y = t.y[r];
    if (Y < best_low) best_low = Y, w.bottom_x = t.x[r], w.bottom_y = t.y[r];
  }
  w.candidates = cands.size();
  const double region_depth = std::min(params.depth_D, deepest + 0.5 * diameter / punch.half_width);
  read_theta(w, cands, params, punch, diameter, region_depth);
  return w;
}

/// The warnings a finished set of windows deserves: a threshold within the position noise, no particle under
/// the face, or none that stayed with the punch.
template <class Warn>
void warn_about_windows(const std::vector<StagnationWindow>& out, const FieldsTable& t,
                        const std::vector<FrameRows>& frames, std::size_t first_window_start,
                        const StagnationParams& params, const PunchFrame& punch, Warn warn) {
  // The threshold must stand clear of the positions' noise, or noise alone decides who is stationary.
  const double noise = position_noise(t, frames, first_window_start, punch, params.depth_D);
  if (std::isfinite(noise) && !out.empty() && out.front().threshold < 5 * noise) {
    const double need = params.window_mm * 5 * noise / std::max(out.front().threshold, 1e-300);
    warn("stagnation: the stationarity threshold (" + fixed(params.stationary_fraction, 2) + " x " +
         fixed(out.front().travel_mm, 3) + " mm of travel = " + fixed(out.front().threshold, 3) +
         " data units) is below 5x the position noise (" + fixed(noise, 3) +
         "): stationary particles are decided by noise; use stagnation.window_mm >= " + fixed(need, 2));
  }
  const bool any_zone = std::any_of(out.begin(), out.end(), [](const StagnationWindow& w) { return w.stationary > 0; });
  const bool any_candidates =
      std::any_of(out.begin(), out.end(), [](const StagnationWindow& w) { return w.candidates > 0; });
  if (!any_candidates)
    warn("stagnation: no tracked particle under the punch face in any of the " + std::to_string(out.size()) +
         " windows: check geometry.punch_bottom_px (the midpoint of the punch's bottom face, px) and punch.width_mm");
  else if (!any_zone)
    warn("stagnation: no particle stayed with the punch in any of the " + std::to_string(out.size()) +
         " windows (stationary: moving less than stagnation.stationary_fraction = " +
         fixed(params.stationary_fraction, 2) + " of the punch travel): θ is 0, there is no stagnation zone");
}

}  // namespace

std::vector<StagnationWindow> find_stagnation_zones(const FieldsTable& t, const StagnationParams& params,
                                                    const PunchFrame& punch, double diameter,
                                                    std::vector<std::string>* warnings) {
  const auto frames = frame_rows(t);
  const long long window_frames = punch.frames_per_travel(params.window_mm);
  const double travel_per_frame_mm = std::abs(punch.punch_speed_mm_s) * punch.frame_interval_s;
  auto warn = [&](const std::string& text) {
    if (warnings) warnings->push_back(text);
  };
  const auto spans = windows_of(frames, static_cast<int>(window_frames));
  if (spans.empty())
    throw InputError("no stagnation window can be formed: the data have " + std::to_string(frames.size()) +
                     " frame(s) and a window of stagnation.window_mm = " + fixed(params.window_mm, 3) + " mm needs " +
                     std::to_string(window_frames + 1) + "; lower stagnation.window_mm or give more frames");
  if (window_frames < 2)
    warn("stagnation.window_mm = " + fixed(params.window_mm, 3) + " mm is shorter than two frame intervals (" +
         fixed(travel_per_frame_mm, 4) + " mm of punch travel each): windows span single frames; use window_mm >= " +
         fixed(2 * travel_per_frame_mm, 4));
  std::vector<StagnationWindow> out;
  std::vector<Candidate> cands;
  for (const auto& [a, b] : spans)
    out.push_back(stagnation_window(t, frames, a, b, params, punch, diameter, travel_per_frame_mm, cands));
  warn_about_windows(out, t, frames, spans.front().first, params, punch, warn);
  return out;
}

std::vector<ThetaAverage> average_theta(const std::vector<StagnationWindow>& windows, const StagnationParams& params) {
  std::vector<ThetaAverage> out;
  const auto k = static_cast<std::size_t>(params.windows);
  for (std::size_t g = 0; g < windows.size(); g += k) {
    ThetaAverage a;
    double sum = 0, sum2 = 0, pen = 0, own_sd = 0;
    for (std::size_t i = g; i < std::min(windows.size(), g + k); ++i) {
      if (!windows[i].valid) continue;
      ++a.windows;
      sum += windows[i].theta_deg, sum2 += windows[i].theta_deg * windows[i].theta_deg;
      pen += windows[i].penetration_mm;
      own_sd = windows[i].theta_sd_deg;
    }
    if (a.windows == 0) continue;
    const double n = static_cast<double>(a.windows);
    a.theta_deg = sum / n;
    a.theta_std_deg = a.windows > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : own_sd;
    a.penetration_mm = pen / n;
    out.push_back(a);
  }
  return out;
}

namespace {

/// Mean ω of the window's frames [a, b] (at most 20, evenly spread) on `grid`, in punch coordinates (NaN where
/// no frame has a value).
std::vector<double> window_mean_vorticity(const FieldsTable& t, const std::vector<FrameRows>& frames, std::size_t a,
                                          std::size_t b, const PunchFrame& punch, const GradientParams& filter,
                                          double d_D, Grid& grid) {
  std::vector<double> X, Y, w;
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
  return mean;
}

/// Disc average of radius `rad` nodes of `mean` on an nx × ny grid, NaN nodes skipped (and left NaN).
std::vector<double> disc_average(const std::vector<double>& mean, long nx, long ny, long rad) {
  std::vector<double> smooth(mean.size(), kNaN);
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
  return smooth;
}

/// A vortex centre: the peak of |smoothed ω| within `r` of the corner (cx, 0), refined to the |ω|-weighted
/// centroid of the mean ω of the peak's sign within `rr` of it. False when no node lies within `r`.
bool vortex_near(const std::vector<double>& mean, const std::vector<double>& smooth, const Grid& grid, double cx,
                 double r, double rr, double& X0, double& Y0, double& peak) {
  const long nx = static_cast<long>(grid.nx), ny = static_cast<long>(grid.ny);
  const double h = grid.spacing;
  long best = -1;
  double best_abs = 0;
  for (long n = 0; n < nx * ny; ++n) {
    const double v = smooth[static_cast<std::size_t>(n)];
    if (std::isnan(v)) continue;
    const double px = grid.x0 + static_cast<double>(n % nx) * h, py = grid.y0 + static_cast<double>(n / nx) * h;
    if (std::hypot(px - cx, py) > r) continue;
    if (std::abs(v) > best_abs) best_abs = std::abs(v), best = n;
  }
  if (best < 0) return false;
  peak = smooth[static_cast<std::size_t>(best)];
  const double bx = grid.x0 + static_cast<double>(best % nx) * h, by = grid.y0 + static_cast<double>(best / nx) * h;
  double sw = 0, sx = 0, sy = 0;
  for (long n = 0; n < nx * ny; ++n) {
    const double m = mean[static_cast<std::size_t>(n)];
    if (std::isnan(m) || m * peak <= 0) continue;
    const double px = grid.x0 + static_cast<double>(n % nx) * h, py = grid.y0 + static_cast<double>(n / nx) * h;
    if (std::hypot(px - bx, py - by) > rr) continue;
    sw += std::abs(m), sx += std::abs(m) * px, sy += std::abs(m) * py;
  }
  X0 = sw > 0 ? sx / sw : bx, Y0 = sw > 0 ? sy / sw : by;
  return true;
}

}  // namespace

std::vector<VortexWindow> find_vortex_centres(const FieldsTable& t, const VortexParams& params,
                                              const StagnationParams& windows, const PunchFrame& punch, double diameter,
                                              double max_edge_d, double max_circumradius_d) {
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
  const auto window_frames = static_cast<int>(punch.frames_per_travel(windows.window_mm));
  const long rad = static_cast<long>(std::round(params.smoothing_d * d_D / h));
  const double rr = std::max(params.smoothing_d * d_D, 2 * h);
  for (const auto& [a, b] : windows_of(frames, window_frames)) {
    const std::vector<double> mean = window_mean_vorticity(t, frames, a, b, punch, filter, d_D, grid);
    const std::vector<double> smooth = disc_average(mean, static_cast<long>(grid.nx), static_cast<long>(grid.ny), rad);
    VortexWindow vw;
    vw.start_frame = frames[a].frame, vw.end_frame = frames[b].frame;
    vw.penetration_mm = punch.penetration_mm(0.5 * static_cast<double>(vw.start_frame + vw.end_frame));
    vw.left_valid = vortex_near(mean, smooth, grid, -1.0, r, rr, vw.left_X, vw.left_Y, vw.left_vorticity);
    vw.right_valid = vortex_near(mean, smooth, grid, 1.0, r, rr, vw.right_X, vw.right_Y, vw.right_vorticity);
    out.push_back(vw);
  }
  return out;
}

LayerProfiles layer_profiles(const FieldsTable& t, const LayerParams& params, const PunchFrame& punch,
                             double diameter) {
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
