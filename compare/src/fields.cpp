// SPDX-License-Identifier: MIT
#include "grainflow/compare/fields.hpp"

#include <cmath>
#include <limits>
#include <set>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"

namespace grainflow::compare {
namespace {}

GridField grid_fields(const TrackTable& tracks, const ViewGeometry& view, const GridSpec& grid, long long first_frame,
                      long long last_frame, double min_particles_per_frame, int parity) {
  GF_ASSERT(grid.nx > 0 && grid.ny > 0 && grid.cell_mm > 0.0);
  GridField f;
  f.x0_mm = grid.x0_mm;
  f.y0_mm = grid.y0_mm;
  f.cell_mm = grid.cell_mm;
  f.nx = grid.nx;
  f.ny = grid.ny;
  const std::size_t cells = std::size_t(f.nx) * std::size_t(f.ny);
  std::vector<double> su(cells, 0.0), sv(cells, 0.0);
  f.samples.assign(cells, 0);
  // px/frame → mm/s; image rows grow downwards, physical y upwards.
  const double scale = tracks.pixel_size_mm * tracks.fps;
  std::set<long long> frames;
  for (std::size_t r = 0; r < tracks.rows(); ++r) {
    if (tracks.frame[r] < first_frame || tracks.frame[r] > last_frame) continue;
    if (parity >= 0 && (tracks.frame[r] & 1) != parity) continue;
    if (std::isnan(tracks.u[r]) || std::isnan(tracks.v[r]) || std::isnan(tracks.x[r]) || std::isnan(tracks.y[r]))
      continue;
    frames.insert(tracks.frame[r]);
    double x_mm, y_mm;
    image_to_mm(view, tracks.pixel_size_mm, tracks.x[r], tracks.y[r], x_mm, y_mm);
    const double fi = std::floor((x_mm - f.x0_mm) / f.cell_mm), fj = std::floor((y_mm - f.y0_mm) / f.cell_mm);
    if (fi < 0 || fj < 0 || fi >= f.nx || fj >= f.ny) continue;
    const std::size_t k = f.index(int(fi), int(fj));
    su[k] += tracks.u[r] * scale;
    sv[k] += -tracks.v[r] * scale;
    ++f.samples[k];
  }
  f.u_mm_s.assign(cells, kNaN);
  f.v_mm_s.assign(cells, kNaN);
  const int min_samples = std::max(1, int(std::ceil(min_particles_per_frame * double(frames.size()) - 1e-9)));
  for (std::size_t k = 0; k < cells; ++k) {
    if (f.samples[k] >= min_samples) {
      f.u_mm_s[k] = su[k] / f.samples[k];
      f.v_mm_s[k] = sv[k] / f.samples[k];
    }
  }
  // ω and ε̇S come from the kinematics stage's Delaunay gradients (report.cpp), not from this grid.
  f.vorticity.assign(cells, kNaN);
  f.strain_rate.assign(cells, kNaN);
  return f;
}

}  // namespace grainflow::compare
