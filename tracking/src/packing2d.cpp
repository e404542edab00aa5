// SPDX-License-Identifier: MIT
// Dense disordered 2D disc packing: random centres relaxed by iterative overlap removal (a Jodrey–Tory-like
// quench without growth). Below random close packing (≈ 0.84 in 2D) this converges to a non-overlapping,
// disordered packing; it is deterministic because every step is sequential and seeded.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "grainflow/core/errors.hpp"
#include "grainflow/tracking/synthetic.hpp"

namespace grainflow::tracking {

namespace {

bool no_overlap(const std::vector<double>& xs, const std::vector<double>& ys, double d,
                const std::vector<std::size_t>& head, const std::vector<std::size_t>& next, int ncx, int ncy,
                double csx, double csy) {
  // The cell list is from the start of the sweep; moves within a sweep are far below a cell, so neighbours two
  // cells apart cannot come closer than d. Rebuild-free check over adjacent cells, one cell wider for safety.
  const std::size_t none = std::size_t(-1);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const int cx = std::clamp(int(xs[i] / csx), 0, ncx - 1), cy = std::clamp(int(ys[i] / csy), 0, ncy - 1);
    for (int jy = std::max(0, cy - 2); jy <= std::min(ncy - 1, cy + 2); ++jy)
      for (int jx = std::max(0, cx - 2); jx <= std::min(ncx - 1, cx + 2); ++jx)
        for (std::size_t j = head[std::size_t(jy) * std::size_t(ncx) + std::size_t(jx)]; j != none; j = next[j]) {
          if (j == i) continue;
          const double dx = xs[j] - xs[i], dy = ys[j] - ys[i];
          if (dx * dx + dy * dy < d * d) return false;
        }
  }
  return true;
}

}  // namespace

std::vector<Disc> dense_packing(const Packing2DParams& p) {
  if (p.width_px < 1 || p.height_px < 1)
    throw InputError("dense_packing: width_px and height_px must be >= 1 (got " + std::to_string(p.width_px) + " x " +
                     std::to_string(p.height_px) + ")");
  if (!(p.diameter_px > 0.5))
    throw InputError("dense_packing: diameter_px must be > 0.5 px (got " + std::to_string(p.diameter_px) + ")");
  if (!(p.area_fraction > 0.0) || p.area_fraction > 0.84)
    throw InputError(
        "dense_packing: area_fraction must be in (0, 0.84] (random close packing in 2D is about "
        "0.84; got " +
        std::to_string(p.area_fraction) + ")");
  const double d = p.diameter_px;
  const double r = 0.5 * d;
  const double w = p.width_px - 1.0;  // centres lie in [0, width-1] x [0, height-1]
  const double h = p.height_px - 1.0;
  const auto n = static_cast<std::size_t>(
      std::llround(p.area_fraction * double(p.width_px) * double(p.height_px) / (std::numbers::pi * r * r)));
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> ux(0.0, std::max(w, 0.0)), uy(0.0, std::max(h, 0.0));
  std::vector<double> xs(n), ys(n);
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = ux(rng);
    ys[i] = uy(rng);
  }
  // Cell list with cells >= d, rebuilt every sweep.
  const int ncx = std::max(1, int(std::floor((w + 1.0) / d)));
  const int ncy = std::max(1, int(std::floor((h + 1.0) / d)));
  const double csx = (w + 1.0) / ncx, csy = (h + 1.0) / ncy;
  std::vector<std::size_t> head, next(n);
  const double target = d * (1.0 + 2e-4);  // push slightly beyond contact so that the final check has slack
  const double check = d * (1.0 + 1e-4);   // a sweep with no pair closer than this may have converged
  const std::size_t none = std::size_t(-1);
  bool done = false;
  for (int sweep = 0; sweep < 20000 && !done; ++sweep) {
    head.assign(std::size_t(ncx) * std::size_t(ncy), none);
    for (std::size_t i = 0; i < n; ++i) {
      const int cx = std::clamp(int(xs[i] / csx), 0, ncx - 1), cy = std::clamp(int(ys[i] / csy), 0, ncy - 1);
      const std::size_t c = std::size_t(cy) * std::size_t(ncx) + std::size_t(cx);
      next[i] = head[c];
      head[c] = i;
    }
    double max_overlap = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const int cx = std::clamp(int(xs[i] / csx), 0, ncx - 1), cy = std::clamp(int(ys[i] / csy), 0, ncy - 1);
      for (int jy = std::max(0, cy - 1); jy <= std::min(ncy - 1, cy + 1); ++jy)
        for (int jx = std::max(0, cx - 1); jx <= std::min(ncx - 1, cx + 1); ++jx)
          for (std::size_t j = head[std::size_t(jy) * std::size_t(ncx) + std::size_t(jx)]; j != none; j = next[j]) {
            if (j <= i) continue;
            double dx = xs[j] - xs[i], dy = ys[j] - ys[i];
            double dist2 = dx * dx + dy * dy;
            if (dist2 >= target * target) continue;
            double dist = std::sqrt(dist2);
            if (dist < 1e-9) {  // coincident: separate along a deterministic direction
              dx = 1.0;
              dy = 0.0;
              dist = 1.0;
              dist2 = 0.0;
            }
            max_overlap = std::max(max_overlap, check - std::sqrt(dist2));
            // Gauss–Seidel: move both halfway at once; the walls clamp afterwards.
            const double s = 0.5 * (target - (dist2 > 0 ? dist : 0.0)) / dist;
            xs[i] = std::clamp(xs[i] - s * dx, 0.0, w);
            ys[i] = std::clamp(ys[i] - s * dy, 0.0, h);
            xs[j] = std::clamp(xs[j] + s * dx, 0.0, w);
            ys[j] = std::clamp(ys[j] + s * dy, 0.0, h);
          }
    }
    // Moves late in a sweep can push a pair checked earlier below d: confirm with a pass that moves nothing.
    done = max_overlap <= 0.0 && no_overlap(xs, ys, d, head, next, ncx, ncy, csx, csy);
    if (sweep % 64 == 0) check_interrupted();
  }
  if (!done)
    throw InputError("dense_packing: could not remove all overlaps at area_fraction " +
                     std::to_string(p.area_fraction) + " in a " + std::to_string(p.width_px) + " x " +
                     std::to_string(p.height_px) + " px image; lower area_fraction (<= 0.82 is safe)");
  std::vector<Disc> discs(n);
  for (std::size_t i = 0; i < n; ++i) discs[i] = Disc{xs[i], ys[i], r};
  return discs;
}

}  // namespace grainflow::tracking
