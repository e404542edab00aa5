// SPDX-License-Identifier: MIT
#include "broadphase.hpp"

#include <algorithm>
#include <cmath>

#include "grainflow/core/parallel.hpp"

namespace grainflow::nscd::detail {

namespace {

Candidate sphere_pair(std::int32_t a, std::int32_t b, const Vec3& d, double dist2, double ra, double rb) {
  const double dist = std::sqrt(dist2);
  // Coincident centres have no normal; any fixed direction keeps the step deterministic.
  const Vec3 n = dist > 0 ? d * (1.0 / dist) : Vec3{0, 1, 0};
  return {contact_key(ContactKind::sphere_sphere, a, b), ContactKind::sphere_sphere, a, b, n, dist - ra - rb, ra, rb};
}

}  // namespace

void CellGrid::find_pairs(const std::vector<Vec3>& position, const std::vector<double>& radius, double margin,
                          int threads, std::vector<Candidate>& out, double period_z) {
  out.clear();
  const std::size_t n = position.size();
  if (n < 2) return;
  double r_max = 0;
  for (std::size_t i = 0; i < n; ++i) r_max = std::max(r_max, radius[i]);
  const bool periodic = period_z > 0;
  // A cell at least as wide as the largest interaction distance: neighbours lie in the 27 surrounding cells.
  // Periodic z: a whole number of cells over the period (the period exceeds twice that distance). The output
  // is sorted, so the grid's sizing does not reach the results.
  grid_.build(
      n,
      [&](std::size_t i) {
        return std::array<double, 3>{position[i].x, position[i].y, position[i].z};
      },
      [](std::size_t) { return true; }, 2 * r_max + std::max(margin, 0.0), GridSizing{1.25, 4, 64},
      {0.0, 0.0, periodic ? period_z : 0.0});

  const int parts = parts_for(n, threads);
  parts_.resize(static_cast<std::size_t>(parts));
  parallel_ranges(n, parts, [&](std::size_t begin, std::size_t end, int part) {
    auto& local = parts_[static_cast<std::size_t>(part)];
    local.clear();
    std::vector<Candidate> mine;
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 p = position[i];
      const double ri = radius[i];
      mine.clear();
      grid_.for_each_near(grid_.cell_of({p.x, p.y, p.z}), [&](std::size_t j) {
        if (j <= i) return;
        Vec3 d = position[j] - p;
        if (periodic) d.z -= period_z * std::round(d.z / period_z);
        const double reach = ri + radius[j] + margin;
        const double d2 = norm2(d);
        if (d2 < reach * reach)
          mine.push_back(sphere_pair(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), d, d2, ri, radius[j]));
      });
      std::sort(mine.begin(), mine.end(), [](const Candidate& u, const Candidate& v) { return u.b < v.b; });
      local.insert(local.end(), mine.begin(), mine.end());
    }
  });
  std::size_t total = 0;
  for (const auto& part : parts_) total += part.size();
  out.reserve(total);
  for (const auto& part : parts_) out.insert(out.end(), part.begin(), part.end());
}

void find_plane_contacts(const World& world, double margin, std::vector<Candidate>& out) {
  out.clear();
  for (std::size_t k = 0; k < world.planes.size(); ++k) {
    const Plane& plane = world.planes[k];
    for (std::size_t i = 0; i < world.size(); ++i) {
      const double gap = dot(world.position[i] - plane.point, plane.normal) - world.radius[i];
      if (gap < margin)
        out.push_back(
            {contact_key(ContactKind::sphere_plane, static_cast<std::int32_t>(k), static_cast<std::int32_t>(i)),
             ContactKind::sphere_plane, static_cast<std::int32_t>(k), static_cast<std::int32_t>(i), plane.normal, gap,
             0.0, world.radius[i]});
    }
  }
}

void find_punch_contacts(const World& world, double margin, std::vector<Candidate>& out) {
  out.clear();
  if (!world.punch) return;
  const Punch& box = *world.punch;
  const Vec3 lo = box.centre - box.half_extents, hi = box.centre + box.half_extents;
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Vec3 p = world.position[i];
    const double r = world.radius[i];
    // Quick reject by the box grown by r + margin.
    const double reach = r + margin;
    if (p.x < lo.x - reach || p.x > hi.x + reach || p.y < lo.y - reach || p.y > hi.y + reach || p.z < lo.z - reach ||
        p.z > hi.z + reach)
      continue;
    // Closest point on the cuboid: a face, an edge or a corner depending on how many coordinates clamp.
    const Vec3 q{std::clamp(p.x, lo.x, hi.x), std::clamp(p.y, lo.y, hi.y), std::clamp(p.z, lo.z, hi.z)};
    const Vec3 d = p - q;
    const double dist2 = norm2(d);
    Vec3 n;
    double gap;
    if (dist2 > 0) {
      const double dist = std::sqrt(dist2);
      n = d * (1.0 / dist);
      gap = dist - r;
    } else {
      // Centre inside the punch (a deep overlap): push out through the nearest face.
      const double depth[6] = {p.x - lo.x, hi.x - p.x, p.y - lo.y, hi.y - p.y, p.z - lo.z, hi.z - p.z};
      const Vec3 normals[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
      const int f = static_cast<int>(std::min_element(depth, depth + 6) - depth);
      n = normals[f];
      gap = -depth[f] - r;
    }
    if (gap < margin)
      out.push_back({contact_key(ContactKind::sphere_punch, 0, static_cast<std::int32_t>(i)), ContactKind::sphere_punch,
                     0, static_cast<std::int32_t>(i), n, gap, 0.0, r});
  }
}

}  // namespace grainflow::nscd::detail
