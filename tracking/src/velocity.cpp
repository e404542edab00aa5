// SPDX-License-Identifier: MIT
#include "grainflow/tracking/velocity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace grainflow::tracking {

VelocityParams read_velocity_params(const ConfigDocument& doc) {
  VelocityParams p;
  auto b = doc.block("velocity");
  b.get("frame_span", p.frame_span);
  if (p.frame_span < 1) b.fail("frame_span", "must be >= 1 (frames; the paper uses 15)");
  b.finish();
  return p;
}

void compute_velocities(TrackTable& table, const VelocityParams& params) {
  table.check_consistent();
  const std::size_t n = table.rows();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  table.u.assign(n, nan);
  table.v.assign(n, nan);
  // Rows of each particle in frame order.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return table.particle[a] != table.particle[b] ? table.particle[a] < table.particle[b]
                                                  : table.frame[a] < table.frame[b];
  });
  const long long s = params.frame_span, back = s / 2, ahead = s - back;
  std::size_t i = 0;
  while (i < n) {
    std::size_t j = i;
    while (j < n && table.particle[order[j]] == table.particle[order[i]]) ++j;
    // Track rows order[i..j).
    if (table.particle[order[i]] >= 0) {
      const long long first = table.frame[order[i]], last = table.frame[order[j - 1]];
      if (last - first >= s) {
        auto frame_at = [&](std::size_t k) { return table.frame[order[k]]; };
        for (std::size_t k = i; k < j; ++k) {
          const long long f = frame_at(k);
          long long a = f - back, b = f + ahead;
          if (a < first) a = first, b = first + s;
          if (b > last) b = last, a = last - s;
          // Nearest rows inside [a, b]: first row with frame ≥ a, last row with frame ≤ b.
          std::size_t ka = k, kb = k;
          while (ka > i && frame_at(ka - 1) >= a) --ka;
          while (ka < j - 1 && frame_at(ka) < a) ++ka;
          while (kb + 1 < j && frame_at(kb + 1) <= b) ++kb;
          while (kb > i && frame_at(kb) > b) --kb;
          const long long elapsed = frame_at(kb) - frame_at(ka);
          if (elapsed <= 0) continue;
          const std::size_t ra = order[ka], rb = order[kb], r = order[k];
          table.u[r] = (table.x[rb] - table.x[ra]) / double(elapsed);
          table.v[r] = (table.y[rb] - table.y[ra]) / double(elapsed);
        }
      }
    }
    i = j;
  }
}

std::pair<double, double> to_physical_mm_s(double u_px_frame, double v_px_frame, const CameraParams& camera) {
  const double scale = camera.pixel_size_mm * camera.fps;
  return {u_px_frame * scale, -v_px_frame * scale};
}

}  // namespace grainflow::tracking
