// SPDX-License-Identifier: MIT
#include "grainflow/compare/fields.hpp"

#include <cmath>
#include <limits>

#include "grainflow/core/errors.hpp"

namespace grainflow::compare {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

GridField grid_fields(const TrackTable& tracks, const ViewGeometry& view, const GridSpec& grid, long long first_frame,
                      long long last_frame, int min_samples) {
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
  for (std::size_t r = 0; r < tracks.rows(); ++r) {
    if (tracks.frame[r] < first_frame || tracks.frame[r] > last_frame) continue;
    if (std::isnan(tracks.u[r]) || std::isnan(tracks.v[r]) || std::isnan(tracks.x[r]) || std::isnan(tracks.y[r]))
      continue;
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
  for (std::size_t k = 0; k < cells; ++k) {
    if (f.samples[k] >= std::max(1, min_samples)) {
      f.u_mm_s[k] = su[k] / f.samples[k];
      f.v_mm_s[k] = sv[k] / f.samples[k];
    }
  }
  differentiate(f);
  return f;
}

double strain_rate_invariant(double dudx, double dudy, double dvdx, double dvdy) {
  const double exx = dudx, eyy = dvdy, exy = 0.5 * (dudy + dvdx);
  return (2.0 / 3.0) * std::sqrt(0.5 * ((exx - eyy) * (exx - eyy) + exx * exx + eyy * eyy) + 3.0 * exy * exy);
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
      f.vorticity[k] = uy - vx;  // paper Sec. 2.3: ω = ∂u/∂y − ∂v/∂x
      f.strain_rate[k] = strain_rate_invariant(ux, uy, vx, vy);
    }
  }
}

StagnationZone stagnation_zone(const GridField& f, double half_width_mm, double punch_speed_mm_s,
                               double stagnant_fraction) {
  StagnationZone zone;
  zone.stagnant.assign(std::size_t(f.nx) * std::size_t(f.ny), 0);
  const double limit = stagnant_fraction * std::abs(punch_speed_mm_s);
  // The first grid row below the punch face.
  int j_top = -1;
  for (int j = f.ny - 1; j >= 0; --j) {
    if (f.y_mm(j) < 0.0) {
      j_top = j;
      break;
    }
  }
  double num = 0.0, den = 0.0;
  for (int i = 0; i < f.nx && j_top >= 0; ++i) {
    const double x = f.x_mm(i);
    if (std::abs(x) >= half_width_mm) continue;
    // Grow the zone from the punch face downwards. Cells without data are stepped over: no ball centre sits
    // within a radius of the face, and a packing hole in a resting zone stays empty in every frame. Two empty
    // cells in a row end the column.
    double depth = 0.0;
    bool any = false;
    int gap = 0;
    for (int j = j_top; j >= 0; --j) {
      const std::size_t k = f.index(i, j);
      if (std::isnan(f.u_mm_s[k])) {
        if (++gap > 2) break;
        continue;
      }
      gap = 0;
      any = true;
      if (std::hypot(f.u_mm_s[k], f.v_mm_s[k]) >= limit) break;
      zone.stagnant[k] = 1;
      depth = -(f.y_mm(j) - 0.5 * f.cell_mm);  // bottom edge of the cell
    }
    if (!any) continue;
    zone.column_x_mm.push_back(x);
    zone.depth_mm.push_back(depth);
    const double lever = half_width_mm - std::abs(x);
    num += depth * lever;
    den += lever * lever;
  }
  zone.theta_deg = den > 0.0 ? std::atan(num / den) * 180.0 / M_PI : kNaN;
  return zone;
}

VortexCentres vortex_centres(const GridField& f, const StagnationZone& zone) {
  // Swirling strength λ_ci (Zhou et al. 1999): the imaginary part of the velocity gradient's eigenvalues, > 0
  // where the material circulates. The centre on each side is the λ_ci²-weighted centroid of the swirling cells
  // outside the stagnation zone; a uniform translation (punch frame vs lab frame) does not change it.
  VortexCentres out;
  double w[2] = {0.0, 0.0}, wx[2] = {0.0, 0.0}, wy[2] = {0.0, 0.0};
  for (int j = 0; j < f.ny; ++j) {
    for (int i = 0; i < f.nx; ++i) {
      const std::size_t k = f.index(i, j);
      if (std::isnan(f.vorticity[k]) || zone.stagnant[k]) continue;
      const double tr = f.dudx[k] + f.dvdy[k], det = f.dudx[k] * f.dvdy[k] - f.dudy[k] * f.dvdx[k];
      const double disc = det - 0.25 * tr * tr;
      const double x = f.x_mm(i);
      if (!(disc > 0.0) || x == 0.0) continue;
      const int side = x < 0.0 ? 0 : 1;
      const double weight = disc;  // λ_ci²
      w[side] += weight;
      wx[side] += weight * x;
      wy[side] += weight * f.y_mm(j);
    }
  }
  for (int side = 0; side < 2; ++side) {
    if (!(w[side] > 0.0)) continue;
    VortexCentre& c = side == 0 ? out.left : out.right;
    c.found = true;
    c.x_mm = wx[side] / w[side];
    c.y_mm = wy[side] / w[side];
  }
  return out;
}

}  // namespace grainflow::compare
