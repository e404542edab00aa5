// SPDX-License-Identifier: MIT
#pragma once
// Accumulated strain of Falk & Langer (1998): the best affine map F of each particle's reference neighbourhood,
// the Green–Lagrange strain E, the von Mises shear strain η and the non-affine residual D²min.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"

namespace grainflow::kinematics {

/// `strain.reference`: the configuration the strain is measured from.
enum class StrainReference {
  first,  ///< the first frame
  lag     ///< the frame lag_frames earlier
};

/// YAML block `strain`.
struct StrainParams {
  double cutoff_d = 1.5;  ///< neighbours: centres within cutoff_d · d in the reference frame
  StrainReference reference = StrainReference::first;  ///< `strain.reference`
  int lag_frames = 15;                                 ///< with reference = lag (≥ 1)
  int min_neighbours = 3;  ///< fewer neighbours (present in both frames) → flagged (2D ≥ 2, 3D ≥ 3)
};
StrainParams read_strain_params(const ConfigDocument& doc);

/// Strain of one particle. F maps reference to current separations, column form lᵗ = F l⁰, minimising
/// Σ_j |lᵗ_j − F l⁰_j|²; E = (FᵀF − I)/2 (design.md's (F Fᵀ − I)/2 is the same tensor with F in the row
/// form lᵗ = l⁰ F it writes).
struct StrainValue {
  std::array<double, 9> F;  ///< row-major, 2D uses the top-left 2×2 block (F_zz = 1)
  std::array<double, 9> E;  ///< row-major Green–Lagrange strain (2D: zero third row and column)
  double eta;               ///< von Mises shear strain (design.md)
  double d2min;             ///< min Σ_j |lᵗ_j − F l⁰_j|² / d² (dimensionless)
  std::uint32_t flags;      ///< kFlagStrain* bits; values NaN when set
};

/// η from a row-major 3×3 E: sqrt(E_yz² + E_xz² + E_xy² + [(E_yy−E_zz)² + (E_xx−E_zz)² + (E_yy−E_xx)²]/6).
double von_mises_strain(const std::array<double, 9>& E);

/// Accumulated strain of every particle of the current frame.
/// @param dim  2 or 3
/// @param ref_positions, cur_positions  dim values per particle (interleaved), same particle order in both
///        (the caller matches particles by id); non-finite entries mark a particle missing in that frame
/// @param diameter  d in the positions' unit (> 0)
/// Uses a uniform-grid neighbour search (cell = cutoff); O(N) per frame.
std::vector<StrainValue> compute_strain(int dim, std::span<const double> ref_positions,
                                        std::span<const double> cur_positions, const StrainParams& params,
                                        double diameter, int threads = 1);

}  // namespace grainflow::kinematics
