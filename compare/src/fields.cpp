// SPDX-License-Identifier: MIT
#include "grainflow/compare/fields.hpp"

#include <cmath>
#include <limits>
#include <set>

#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/gradients.hpp"

namespace grainflow::compare {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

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
  const int min_samples =
      std::max(1, int(std::ceil(min_particles_per_frame * double(frames.size()) - 1e-9)));
  for (std::size_t k = 0; k < cells; ++k) {
    if (f.samples[k] >= min_samples) {
      f.u_mm_s[k] = su[k] / f.samples[k];
      f.v_mm_s[k] = sv[k] / f.samples[k];
    }
  }
  differentiate(f);
  return f;
}

void differentiate(GridField& f) {
  const std::size_t cells = std::size_t(f.nx) * std::size_t(f.ny);
  for (auto* col : {&f.dudx, &f.dudy, &f.dvdx, &f.dvdy, &f.vorticity, &f.strain_rate}) col->assign(cells, kNaN);
  auto valid = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < f.nx && j < f.ny && !std::isnan(f.u_mm_s[f.index(i, j)]);
  };
  // Derivative of `values` at (i, j) along (di, dj): central where both neighbours exist, one-sided otherwise.
  auto derivative = [&](const std::vector<double>& values, int i, int j, int di, int dj) {
    const bool plus = valid(i + di, j + dj), minus = valid(i - di, j - dj);
    if (plus && minus) return (values[f.index(i + di, j + dj)] - values[f.index(i - di, j - dj)]) / (2.0 * f.cell_mm);
    if (plus) return (values[f.index(i + di, j + dj)] - values[f.index(i, j)]) / f.cell_mm;
    if (minus) return (values[f.index(i, j)] - values[f.index(i - di, j - dj)]) / f.cell_mm;
    return kNaN;
  };
  for (int j = 0; j < f.ny; ++j) {
    for (int i = 0; i < f.nx; ++i) {
      if (!valid(i, j)) continue;
      const std::size_t k = f.index(i, j);
      const double ux = derivative(f.u_mm_s, i, j, 1, 0), uy = derivative(f.u_mm_s, i, j, 0, 1);
      const double vx = derivative(f.v_mm_s, i, j, 1, 0), vy = derivative(f.v_mm_s, i, j, 0, 1);
      if (std::isnan(ux) || std::isnan(uy) || std::isnan(vx) || std::isnan(vy)) continue;
      f.dudx[k] = ux;
      f.dudy[k] = uy;
      f.dvdx[k] = vx;
      f.dvdy[k] = vy;
      // Paper Sec. 2.3 through the kinematics stage's formula, y up (the grid's physical coordinates).
      const kinematics::Rates r = kinematics::rates_from_gradient(ux, uy, vx, vy, /*y_down=*/false);
      f.vorticity[k] = r.vorticity;
      f.strain_rate[k] = r.strain_rate_invariant;
    }
  }
}

}  // namespace grainflow::compare
