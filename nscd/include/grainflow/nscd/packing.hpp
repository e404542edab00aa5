// SPDX-License-Identifier: MIT
#pragma once
// Disordered monodisperse sphere packings for the initial bed.
//
// Method (a Jodrey–Tory style overlap removal with growing spheres, a geometric stand-in for the paper's
// Lubachevsky–Stillinger packing): N centres are drawn uniformly in the region (std::mt19937_64, `seed`); the
// radius grows in stages towards d/2, and at each stage Gauss–Seidel sweeps move every overlapping pair apart
// along its centre line by half the overlap each (walls clamp) until the largest overlap is below
// `overlap_tolerance` · d. The jammed random structure of the initial positions is kept: nothing gives the
// spheres time to order, so the packing does not crystallise below random close packing (≈ 0.64). The bed is
// then settled under gravity with the NSCD Stepper by simulate().
#include <cstddef>
#include <cstdint>
#include <vector>

#include "grainflow/core/progress.hpp"
#include "grainflow/nscd/vec.hpp"

namespace grainflow::nscd {

struct PackingParams {
  Vec3 lower{-5, 0, 0};   ///< region corner (the box walls), any length unit
  Vec3 upper{5, 10, 10};  ///< opposite corner; spheres stay inside [lower + r, upper − r]
  std::size_t count = 0;  ///< number of spheres
  double diameter = 1.0;  ///< d
  std::uint64_t seed = 1;
  int max_sweeps = 4000;            ///< cap on overlap-removal sweeps over all stages
  double overlap_tolerance = 1e-4;  ///< accept when max overlap < tolerance · d (settling never removes it)
};

/// A packing and its measured structure.
struct Packing {
  std::vector<Vec3> position;  ///< centres
  double diameter = 0;
  double packing_fraction = 0;  ///< solid fraction away from the walls (see measure_packing_fraction)
  double overall_fraction = 0;  ///< N v / (volume of the region up to the top sphere's top)
  double coordination = 0;      ///< mean number of neighbours with gap < 2 % of d
  double q6 = 0;                ///< global bond orientational order Q6 (FCC: 0.575; random: ≈ 0)
  double max_overlap = 0;       ///< largest overlap left, length units
  int sweeps = 0;               ///< overlap-removal sweeps used
};

/// Reorder `position` bottom up (along +y) in layers of thickness `cell`, each layer in rows along z, each row
/// along x: index order then follows height and neighbours lie close in memory, which is what the NSCD solver's
/// top-down sweeps need to stay cache-local. Deterministic (ties by the old index).
void sort_into_layers(std::vector<Vec3>& position, double cell);

/// Build a packing (centres in sort_into_layers order, cell d); throws InputError if the spheres cannot fit (N v above
/// 0.64 of the region) or the overlaps do not fall below the tolerance within `max_sweeps` (advice: lower the target
/// fraction). Drives a ProgressBar over sweeps and polls check_interrupted().
Packing make_packing(const PackingParams& params, const RunOptions& run = {});

/// Solid fraction of spheres of diameter `d` inside the box [lower, upper], by sampling a regular grid of
/// points of spacing d/24 (error ≈ 1e-3 in a bulk region). Use a box away from the walls (one to two diameters) to
/// measure the bulk fraction.
double measure_packing_fraction(const std::vector<Vec3>& position, double d, const Vec3& lower, const Vec3& upper);

/// Mean number of neighbours whose surface gap is below `gap_tolerance` (length units).
double coordination_number(const std::vector<Vec3>& position, double d, double gap_tolerance);

/// Global Steinhardt order Q6 = sqrt(4π/13 Σ_m |⟨Y_6m⟩|²) over all bonds shorter than `cutoff`.
double bond_order_q6(const std::vector<Vec3>& position, double d, double cutoff);

}  // namespace grainflow::nscd
