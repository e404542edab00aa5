// SPDX-License-Identifier: MIT
// Private: contact detection (core's uniform cell grid as broad phase + sphere/sphere, sphere/plane, sphere/box narrow
// phase). O(N) per step for bounded densities.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "grainflow/core/uniform_grid.hpp"
#include "grainflow/nscd/contact_problem.hpp"
#include "grainflow/nscd/world.hpp"

namespace grainflow::nscd::detail {

/// A detected pair: normal n from a to b, signed gap (negative = overlap), lever arms along n.
struct Candidate {
  std::uint64_t key;
  ContactKind kind;
  std::int32_t a, b;
  Vec3 normal;
  double gap;
  double lever_a, lever_b;
};

/// Warm-start key of a body pair, (kind << 62 | a << 31 | b); keys sort like (kind, a, b).
inline std::uint64_t contact_key(ContactKind kind, std::int32_t a, std::int32_t b) {
  return (static_cast<std::uint64_t>(kind) << 62) | (static_cast<std::uint64_t>(a) << 31) |
         static_cast<std::uint64_t>(b);
}

/// Reusable buffers of the cell grid.
class CellGrid {
 public:
  /// All sphere pairs with gap < margin, sorted by (a, b), a < b. Same output for any `threads`.
  /// `period_z` > 0: periodic along z with that period (centres in [0, period_z)); pairs across the seam use
  /// the nearest image. It must exceed twice the interaction distance.
  void find_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius, double margin, int threads,
                  std::vector<Candidate>& out, double period_z = 0);

 private:
  UniformGrid<3> grid_;
  std::vector<std::vector<Candidate>> parts_;
};

/// Sphere–plane contacts with gap < margin, sorted by (plane, sphere).
void find_plane_contacts(const World& world, double margin, std::vector<Candidate>& out);
/// Sphere–punch contacts (closest point on the cuboid: face, edge or corner) with gap < margin, by sphere.
void find_punch_contacts(const World& world, double margin, std::vector<Candidate>& out);

}  // namespace grainflow::nscd::detail
