// SPDX-License-Identifier: MIT
#include "grainflow/core/velocity.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "grainflow/core/numeric.hpp"

namespace grainflow {

void compute_track_velocities(TrackTable& table, int frame_span) {
  if (frame_span < 1) throw std::invalid_argument("compute_track_velocities: frame_span must be >= 1");
  table.check_consistent();
  const std::size_t n = table.rows();
  const double nan = kNaN;
  table.u.assign(n, nan);
  table.v.assign(n, nan);
  std::vector<std::size_t> order(n);  // rows of each particle in frame order
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return table.particle[a] != table.particle[b] ? table.particle[a] < table.particle[b]
                                                  : table.frame[a] < table.frame[b];
  });
  const long long s = frame_span, back = s / 2;
  auto frame_at = [&](std::size_t k) { return table.frame[order[k]]; };
  for (std::size_t i = 0, j = 0; i < n; i = j) {
    j = i;
    while (j < n && table.particle[order[j]] == table.particle[order[i]]) ++j;
    if (table.particle[order[i]] < 0) continue;
    const long long first = frame_at(i), last = frame_at(j - 1);
    if (last - first < s) continue;
    for (std::size_t k = i; k < j; ++k) {
      const long long f = frame_at(k);
      long long a = std::max(f - back, first), b = a + s;
      if (b > last) b = last, a = last - s;
      // Nearest rows inside [a, b] (binary search in the track's frame-ordered rows).
      auto lo = std::lower_bound(order.begin() + static_cast<long>(i), order.begin() + static_cast<long>(j), a,
                                 [&](std::size_t r, long long v) { return table.frame[r] < v; });
      auto hi = std::upper_bound(order.begin() + static_cast<long>(i), order.begin() + static_cast<long>(j), b,
                                 [&](long long v, std::size_t r) { return v < table.frame[r]; });
      if (hi == lo) continue;
      const std::size_t ra = *lo, rb = *(hi - 1);
      const long long elapsed = table.frame[rb] - table.frame[ra];
      if (elapsed <= 0) continue;
      table.u[order[k]] = (table.x[rb] - table.x[ra]) / static_cast<double>(elapsed);
      table.v[order[k]] = (table.y[rb] - table.y[ra]) / static_cast<double>(elapsed);
    }
  }
}

VelocityParams read_velocity_params(const ConfigDocument& doc) {
  VelocityParams p;
  auto b = doc.block("velocity");
  b.get("frame_span", p.frame_span, 1, 1e6);
  if (p.frame_span < 1) b.fail("frame_span", "must be >= 1 (frames; the paper uses 15)");
  b.finish();
  return p;
}

std::pair<double, double> to_physical_mm_s(double u_px_frame, double v_px_frame, const CameraParams& camera) {
  const double scale = camera.pixel_size_mm * camera.fps;
  return {u_px_frame * scale, -v_px_frame * scale};
}

}  // namespace grainflow
