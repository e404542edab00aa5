// SPDX-License-Identifier: MIT
// Accumulated strain after Falk & Langer (1998), Phys. Rev. E 57, 7192: per particle the affine map F that best
// carries its reference neighbourhood onto the current one, the residual D²min, the Green–Lagrange strain E and
// the von Mises shear strain η of design.md.
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/core/parallel.hpp"
#include "grainflow/core/uniform_grid.hpp"
#include "grainflow/kinematics/gradients.hpp"
#include "grainflow/kinematics/strain.hpp"

namespace grainflow::kinematics {
namespace {

StrainValue invalid(std::uint32_t flags) {
  StrainValue s;
  s.F.fill(kNaN);
  s.E.fill(kNaN);
  s.eta = kNaN;
  s.d2min = kNaN;
  s.flags = flags;
  return s;
}

template <int Dim>
std::array<double, Dim> point_at(std::span<const double> p, std::size_t i) {
  std::array<double, Dim> q;
  for (int k = 0; k < Dim; ++k) q[static_cast<std::size_t>(k)] = p[i * Dim + static_cast<std::size_t>(k)];
  return q;
}

template <int Dim>
bool finite_point(std::span<const double> p, std::size_t i) {
  for (int k = 0; k < Dim; ++k)
    if (!std::isfinite(p[i * Dim + static_cast<std::size_t>(k)])) return false;
  return true;
}

/// f(j, l⁰) for every reference neighbour j ≠ i within the cutoff, l⁰ = x⁰_j − x⁰_i.
template <int Dim, class F>
void for_each_neighbour(const UniformGrid<Dim>& grid, std::span<const double> ref, double cutoff, std::size_t i,
                        F&& f) {
  const auto xi = point_at<Dim>(ref, i);
  grid.for_each_within(xi, cutoff, [&](std::size_t j, double) {
    if (j == i) return;
    std::array<double, Dim> sep;
    for (std::size_t k = 0; k < Dim; ++k) sep[k] = ref[j * Dim + k] - xi[k];
    f(j, sep);
  });
}

template <int Dim>
void strain_range(std::span<const double> ref, std::span<const double> cur, const UniformGrid<Dim>& grid, double cutoff,
                  const StrainParams& params, double diameter, std::size_t begin, std::size_t end,
                  std::vector<StrainValue>& out) {
  using Mat = Eigen::Matrix<double, Dim, Dim>;
  using Vec = Eigen::Matrix<double, Dim, 1>;
  auto finite_at = [](std::span<const double> p, std::size_t i) { return finite_point<Dim>(p, i); };
  for (std::size_t i = begin; i < end; ++i) {
    if (!finite_at(cur, i)) {
      out[i] = invalid(kFlagBadInput | kFlagStrainNoReference);
      continue;
    }
    if (!finite_at(ref, i)) {
      out[i] = invalid(kFlagStrainNoReference);
      continue;
    }
    // X = Σ l⁰ l⁰ᵀ, Y = Σ lᵗ l⁰ᵀ over neighbours present in both frames; F = Y X⁻¹ minimises Σ |lᵗ − F l⁰|².
    Mat X = Mat::Zero(), Y = Mat::Zero();
    int count = 0;
    for_each_neighbour<Dim>(grid, ref, cutoff, i, [&](std::size_t j, const std::array<double, Dim>& sep) {
      if (!finite_at(cur, j)) return;
      Vec l0, lt;
      for (int k = 0; k < Dim; ++k) l0[k] = sep[k], lt[k] = cur[j * Dim + k] - cur[i * Dim + k];
      X += l0 * l0.transpose();
      Y += lt * l0.transpose();
      ++count;
    });
    if (count < params.min_neighbours) {
      out[i] = invalid(kFlagStrainFewNeighbours);
      continue;
    }
    Eigen::SelfAdjointEigenSolver<Mat> eig(X);
    const auto ev = eig.eigenvalues();
    if (!(ev[0] > 1e-6 * ev[Dim - 1])) {
      out[i] = invalid(kFlagStrainSingular);
      continue;
    }
    const Mat F = Y * X.inverse();
    // D²min = Σ |lᵗ − F l⁰|², evaluated as a second pass for accuracy (no cancellation).
    double d2 = 0;
    for_each_neighbour<Dim>(grid, ref, cutoff, i, [&](std::size_t j, const std::array<double, Dim>& sep) {
      if (!finite_at(cur, j)) return;
      Vec l0, lt;
      for (int k = 0; k < Dim; ++k) l0[k] = sep[k], lt[k] = cur[j * Dim + k] - cur[i * Dim + k];
      d2 += (lt - F * l0).squaredNorm();
    });
    StrainValue s;
    Eigen::Matrix3d F3 = Eigen::Matrix3d::Identity();
    F3.topLeftCorner<Dim, Dim>() = F;
    const Eigen::Matrix3d E3 = 0.5 * (F3.transpose() * F3 - Eigen::Matrix3d::Identity());
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        s.F[static_cast<std::size_t>(r * 3 + c)] = F3(r, c), s.E[static_cast<std::size_t>(r * 3 + c)] = E3(r, c);
    s.eta = von_mises_strain(s.E);
    s.d2min = d2 / (diameter * diameter);
    s.flags = 0;
    out[i] = s;
  }
}

template <int Dim>
std::vector<StrainValue> strain_dim(std::span<const double> ref, std::span<const double> cur,
                                    const StrainParams& params, double diameter, int threads) {
  const std::size_t n = ref.size() / Dim;
  std::vector<StrainValue> out(n);
  const double cutoff = params.cutoff_d * diameter;
  UniformGrid<Dim> grid;
  // Cells of the cutoff, growing by 1.5 past 4 cells per point + 64: the neighbour sums below run in the
  // grid's visit order, so this sizing is part of the results.
  grid.build(
      n, [&](std::size_t i) { return point_at<Dim>(ref, i); }, [&](std::size_t i) { return finite_point<Dim>(ref, i); },
      cutoff, GridSizing{1.5, 4, 64});
  // One part per 2048 particles up to `threads`; each particle's value is written by exactly one part, so the
  // result does not depend on the partition.
  const std::size_t workers =
      std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(1, threads)), n / 2048 + 1));
  parallel_ranges(n, static_cast<int>(std::min<std::size_t>(workers, kMaxParallelThreads)),
                  [&](std::size_t begin, std::size_t end, int) {
                    strain_range<Dim>(ref, cur, grid, cutoff, params, diameter, begin, end, out);
                  });
  return out;
}
}  // namespace

double von_mises_strain(const std::array<double, 9>& E) {
  const double exx = E[0], eyy = E[4], ezz = E[8], exy = E[1], exz = E[2], eyz = E[5];
  const double a = eyy - ezz, b = exx - ezz, c = eyy - exx;
  return std::sqrt(eyz * eyz + exz * exz + exy * exy + (a * a + b * b + c * c) / 6.0);
}

std::vector<StrainValue> compute_strain(int dim, std::span<const double> ref_positions,
                                        std::span<const double> cur_positions, const StrainParams& params,
                                        double diameter, int threads) {
  if (dim != 2 && dim != 3) throw InputError("compute_strain: dim must be 2 or 3");
  if (ref_positions.size() != cur_positions.size() || ref_positions.size() % static_cast<std::size_t>(dim) != 0)
    throw InputError("compute_strain: reference and current positions must have the same length, a multiple of dim");
  if (!(diameter > 0)) throw InputError("compute_strain: the particle diameter must be > 0");
  return dim == 2 ? strain_dim<2>(ref_positions, cur_positions, params, diameter, threads)
                  : strain_dim<3>(ref_positions, cur_positions, params, diameter, threads);
}

}  // namespace grainflow::kinematics
