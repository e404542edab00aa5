// SPDX-License-Identifier: MIT
// Velocity gradients of scattered particles (paper Sec. 2.3).
//
// Delaunay method: each velocity component u is lifted to a heightfield (x, y, u) over the triangulation of the
// particle positions; the vertex normal is the sum of the un-normalised normals (e1 × e2) of the incident material
// triangles, i.e. the AREA-weighted sum, and ∂u/∂x = −n_x/n_z, ∂u/∂y = −n_y/n_z. With this weighting the vertex
// gradient is the projected-area-weighted mean of the triangles' (exact, piecewise-linear) gradients: it is linear
// in u and does not depend on the velocity's unit. Unit-normal or angle weights make the result depend on how u is
// scaled against x (a steep field weights its triangles differently from a flat one), so they are not used.
//
// A vertex on the material's boundary (an edge of its fan has no material triangle on the other side) sees only a
// one-sided fan, which makes the heightfield estimate first-order (error ∝ d·|∇²u|) while the interior's
// symmetric fans are second-order. There both methods fit a quadratic by least squares to the vertex's two rings
// of material neighbours (exact for quadratic fields) and flag the row kFlagBoundary.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/kinematics/gradients.hpp"
#include "mesh.hpp"

namespace grainflow::kinematics {
namespace {

struct Gradient2 {
  double ux, uy, vx, vy;
};

// Quadratic least-squares fit through vertex i over its 1- and 2-ring: Δu = g·Δx + ½Δxᵀ H Δx. Coordinates are
// scaled by d for conditioning. Returns false if the neighbours do not determine the five coefficients.
bool quadratic_fit(int i, const detail::Adjacency& adj, std::span<const double> x, std::span<const double> y,
                   std::span<const double> u, std::span<const double> v, double diameter, std::vector<int>& ring,
                   std::vector<int>& mark, Gradient2& out) {
  ring.clear();
  mark[static_cast<std::size_t>(i)] = i;
  for (int j : adj.of(i))
    if (mark[static_cast<std::size_t>(j)] != i) mark[static_cast<std::size_t>(j)] = i, ring.push_back(j);
  const std::size_t first_ring = ring.size();
  for (std::size_t k = 0; k < first_ring; ++k)
    for (int j : adj.of(ring[k]))
      if (mark[static_cast<std::size_t>(j)] != i) mark[static_cast<std::size_t>(j)] = i, ring.push_back(j);
  if (ring.size() < 6) return false;
  const auto m = static_cast<Eigen::Index>(ring.size());
  Eigen::MatrixXd A(m, 5);
  Eigen::MatrixXd b(m, 2);
  const auto si = static_cast<std::size_t>(i);
  for (Eigen::Index r = 0; r < m; ++r) {
    const auto j = static_cast<std::size_t>(ring[static_cast<std::size_t>(r)]);
    const double dx = (x[j] - x[si]) / diameter, dy = (y[j] - y[si]) / diameter;
    A.row(r) << dx, dy, 0.5 * dx * dx, dx * dy, 0.5 * dy * dy;
    b(r, 0) = u[j] - u[si];
    b(r, 1) = v[j] - v[si];
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(1e-8);
  if (qr.rank() < 5) return false;
  const Eigen::MatrixXd c = qr.solve(b);
  out = {c(0, 0) / diameter, c(1, 0) / diameter, c(0, 1) / diameter, c(1, 1) / diameter};
  return true;
}

// Linear least squares over the 1-ring: minimise Σ_j |Δu_j − g·Δx_j|² (2×2 normal equations).
bool linear_fit(int i, const detail::Adjacency& adj, std::span<const double> x, std::span<const double> y,
                std::span<const double> u, std::span<const double> v, Gradient2& out) {
  const auto si = static_cast<std::size_t>(i);
  double sxx = 0, sxy = 0, syy = 0, sux = 0, suy = 0, svx = 0, svy = 0;
  for (int jj : adj.of(i)) {
    const auto j = static_cast<std::size_t>(jj);
    const double dx = x[j] - x[si], dy = y[j] - y[si], du = u[j] - u[si], dv = v[j] - v[si];
    sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
    sux += du * dx, suy += du * dy, svx += dv * dx, svy += dv * dy;
  }
  const double det = sxx * syy - sxy * sxy;
  const double scale = sxx + syy;
  if (!(scale > 0) || !(det > 1e-10 * scale * scale)) return false;  // neighbours (nearly) collinear
  out = {(sux * syy - suy * sxy) / det, (suy * sxx - sux * sxy) / det, (svx * syy - svy * sxy) / det,
         (svy * sxx - svx * sxy) / det};
  return true;
}
/// Area-weighted heightfield normals of u and v at each vertex, summed over its material triangles, and the
/// vertices on the material boundary (an edge with no material triangle beyond).
struct VertexNormals {
  std::vector<double> nz, nux, nuy, nvx, nvy;
  std::vector<std::uint8_t> boundary;
  std::size_t triangles_kept = 0;
};

VertexNormals vertex_normals(const detail::Mesh& mesh, const std::vector<std::uint8_t>& kept, std::span<const double> x,
                             std::span<const double> y, std::span<const double> u, std::span<const double> v) {
  const std::size_t n = x.size();
  VertexNormals out;
  out.nz.assign(n, 0.0), out.nux.assign(n, 0.0), out.nuy.assign(n, 0.0), out.nvx.assign(n, 0.0), out.nvy.assign(n, 0.0);
  out.boundary.assign(n, 0);
  for (std::size_t t = 0; t < mesh.tri.size(); ++t) {
    if (!kept[t]) continue;
    ++out.triangles_kept;
    const auto [a, b, c] = mesh.tri[t];
    const double e1x = x[b] - x[a], e1y = y[b] - y[a], e2x = x[c] - x[a], e2y = y[c] - y[a];
    const double du1 = u[b] - u[a], du2 = u[c] - u[a], dv1 = v[b] - v[a], dv2 = v[c] - v[a];
    // (e1x, e1y, du1) × (e2x, e2y, du2); n_z = 2 × area is shared by both components.
    const double tz = e1x * e2y - e1y * e2x;
    const double tux = e1y * du2 - du1 * e2y, tuy = du1 * e2x - e1x * du2;
    const double tvx = e1y * dv2 - dv1 * e2y, tvy = dv1 * e2x - e1x * dv2;
    for (int k = 0; k < 3; ++k) {
      const auto p = static_cast<std::size_t>(mesh.tri[t][static_cast<std::size_t>(k)]);
      out.nz[p] += tz, out.nux[p] += tux, out.nuy[p] += tuy, out.nvx[p] += tvx, out.nvy[p] += tvy;
      const int across = mesh.nbr[t][static_cast<std::size_t>(k)];
      if (across < 0 || !kept[static_cast<std::size_t>(across)]) {
        // Edge opposite vertex k joins the other two vertices.
        out.boundary[static_cast<std::size_t>(mesh.tri[t][static_cast<std::size_t>((k + 1) % 3)])] = 1;
        out.boundary[static_cast<std::size_t>(mesh.tri[t][static_cast<std::size_t>((k + 2) % 3)])] = 1;
      }
    }
  }
  return out;
}

/// Which points have finite x, y, u, v (the others flagged kFlagBadInput in `flags`); their count in `usable`.
std::vector<std::uint8_t> usable_points(std::span<const double> x, std::span<const double> y, std::span<const double> u,
                                        std::span<const double> v, std::vector<std::uint32_t>& flags,
                                        std::size_t& usable) {
  const std::size_t n = x.size();
  std::vector<std::uint8_t> use(n, 0);
  usable = 0;
  for (std::size_t i = 0; i < n; ++i) {
    use[i] = std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(u[i]) && std::isfinite(v[i]);
    if (!use[i]) flags[i] |= kFlagBadInput;
    usable += use[i];
  }
  return use;
}

}  // namespace

FrameGradients compute_gradients(std::span<const double> x, std::span<const double> y, std::span<const double> u,
                                 std::span<const double> v, const GradientParams& params, double diameter) {
  const std::size_t n = x.size();
  if (y.size() != n || u.size() != n || v.size() != n)
    throw InputError("compute_gradients: x, y, u, v must have equal lengths");
  if (!(diameter > 0)) throw InputError("compute_gradients: the particle diameter must be > 0");
  const bool least_squares = params.method == GradientMethod::least_squares;

  FrameGradients out;
  out.dudx.assign(n, kNaN);
  out.dudy.assign(n, kNaN);
  out.dvdx.assign(n, kNaN);
  out.dvdy.assign(n, kNaN);
  out.flags.assign(n, 0);
  std::size_t usable = 0;
  std::vector<std::uint8_t> use = usable_points(x, y, u, v, out.flags, usable);
  auto flag_all_usable = [&](std::uint32_t bit) {
    for (std::size_t i = 0; i < n; ++i)
      if (use[i]) out.flags[i] |= bit;
  };
  if (usable < 3) {
    flag_all_usable(kFlagDegenerateFrame);
    return out;
  }
  const detail::Mesh mesh = detail::triangulate(x, y, use);
  for (std::size_t i = 0; i < n; ++i)
    if (mesh.duplicate_of[i] >= 0) out.flags[i] |= kFlagDuplicate, use[i] = 0;
  if (mesh.dimension < 2) {
    flag_all_usable(kFlagDegenerateFrame);
    return out;
  }
  const auto kept =
      detail::material_triangles(mesh, x, y, params.max_edge_d * diameter, params.max_circumradius_d * diameter);
  out.triangles = mesh.tri.size();
  const VertexNormals nv = vertex_normals(mesh, kept, x, y, u, v);
  out.triangles_kept = nv.triangles_kept;

  const detail::Adjacency adj = detail::adjacency(mesh, kept, n);
  std::vector<int> ring, mark(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (!use[i]) continue;
    if (!(nv.nz[i] > 0)) {
      out.flags[i] |= kFlagNoSupport;
      continue;
    }
    Gradient2 g{-nv.nux[i] / nv.nz[i], -nv.nuy[i] / nv.nz[i], -nv.nvx[i] / nv.nz[i], -nv.nvy[i] / nv.nz[i]};
    const int ii = static_cast<int>(i);
    if (nv.boundary[i]) {
      out.flags[i] |= kFlagBoundary;
      Gradient2 q;
      if (quadratic_fit(ii, adj, x, y, u, v, diameter, ring, mark, q)) g = q;
      // else: too few neighbours for the quadratic: keep the one-sided heightfield estimate (still flagged).
    } else if (least_squares) {
      if (!linear_fit(ii, adj, x, y, u, v, g)) {
        out.flags[i] |= kFlagSingularFit;
        continue;
      }
    }
    out.dudx[i] = g.ux, out.dudy[i] = g.uy, out.dvdx[i] = g.vx, out.dvdy[i] = g.vy;
  }
  return out;
}

Rates rates_from_gradient(double dudx, double dudy, double dvdx, double dvdy, bool y_down) {
  // Paper Sec. 2.3, written for image coordinates (y down). With y up, y → −y flips the sign of ∂/∂y and of v,
  // so ∂u/∂y and ∂v/∂x change sign while ∂u/∂x and ∂v/∂y do not.
  const double s = y_down ? 1.0 : -1.0;
  Rates r;
  r.vorticity = s * (dudy - dvdx);
  r.exx = dudx;
  r.eyy = dvdy;
  r.exy = s * 0.5 * (dudy + dvdx);
  const double dxy = r.exx - r.eyy;
  r.strain_rate_invariant =
      (2.0 / 3.0) * std::sqrt(0.5 * (dxy * dxy + r.exx * r.exx + r.eyy * r.eyy) + 3.0 * r.exy * r.exy);
  return r;
}

}  // namespace grainflow::kinematics
