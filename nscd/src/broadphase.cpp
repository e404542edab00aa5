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
  Vec3 lo = position[0], hi = position[0];
  for (std::size_t i = 0; i < n; ++i) {
    r_max = std::max(r_max, radius[i]);
    const Vec3& p = position[i];
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
  }
  const bool periodic = period_z > 0;
  if (periodic) {
    lo.z = 0;
    hi.z = period_z;
  }
  // A cell at least as wide as the largest interaction distance: neighbours lie in the 27 surrounding cells.
  double cell = 2 * r_max + std::max(margin, 0.0);
  auto dims_for = [&](double c) {
    return std::array<std::size_t, 3>{static_cast<std::size_t>((hi.x - lo.x) / c) + 1,
                                      static_cast<std::size_t>((hi.y - lo.y) / c) + 1,
                                      static_cast<std::size_t>((hi.z - lo.z) / c) + 1};
  };
  auto dims = dims_for(cell);
  // A few far-flung spheres must not make the grid huge: cap the cell count at ~4 per sphere.
  while (static_cast<double>(dims[0]) * static_cast<double>(dims[1]) * static_cast<double>(dims[2]) >
         4.0 * static_cast<double>(n) + 64) {
    cell *= 1.25;
    dims = dims_for(cell);
  }
  // Periodic z: a whole number of cells over the period, each at least one interaction distance wide.
  if (periodic) dims[2] = std::max<std::size_t>(1, static_cast<std::size_t>(period_z / cell));
  const std::size_t nx = dims[0], ny = dims[1], nz = dims[2], cells = nx * ny * nz;
  const double inv_cell = 1.0 / cell, inv_cell_z = periodic ? static_cast<double>(nz) / period_z : inv_cell;
  auto cell_coord = [&](const Vec3& p) {
    const double fz = (p.z - lo.z) * inv_cell_z;
    return std::array<std::size_t, 3>{std::min(nx - 1, static_cast<std::size_t>((p.x - lo.x) * inv_cell)),
                                      std::min(ny - 1, static_cast<std::size_t>((p.y - lo.y) * inv_cell)),
                                      std::min(nz - 1, static_cast<std::size_t>(fz > 0 ? fz : 0.0))};
  };

  // Counting sort of the spheres by cell (stable: ascending sphere index within a cell).
  cell_of_.resize(n);
  cell_start_.assign(cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = cell_coord(position[i]);
    cell_of_[i] = static_cast<std::uint32_t>((c[2] * ny + c[1]) * nx + c[0]);
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  const int parts = parts_for(n, threads);
  parts_.resize(static_cast<std::size_t>(parts));
  parallel_ranges(n, parts, [&](std::size_t begin, std::size_t end, int part) {
    auto& local = parts_[static_cast<std::size_t>(part)];
    local.clear();
    std::vector<Candidate> mine;
    for (std::size_t i = begin; i < end; ++i) {
      const Vec3 p = position[i];
      const double ri = radius[i];
      const auto c = cell_coord(p);
      mine.clear();
      // The z cells to scan: the neighbours, wrapped when periodic (each at most once).
      std::size_t zs[3], nzs = 0;
      if (periodic) {
        for (const std::size_t z : {(c[2] + nz - 1) % nz, c[2], (c[2] + 1) % nz})
          if (std::find(zs, zs + nzs, z) == zs + nzs) zs[nzs++] = z;
      } else {
        for (std::size_t z = c[2] > 0 ? c[2] - 1 : 0; z <= std::min(nz - 1, c[2] + 1); ++z) zs[nzs++] = z;
      }
      for (std::size_t iz = 0; iz < nzs; ++iz)
        for (std::size_t y = c[1] > 0 ? c[1] - 1 : 0; y <= std::min(ny - 1, c[1] + 1); ++y)
          for (std::size_t x = c[0] > 0 ? c[0] - 1 : 0; x <= std::min(nx - 1, c[0] + 1); ++x) {
            const std::size_t id = (zs[iz] * ny + y) * nx + x;
            for (std::uint32_t s = cell_start_[id]; s < cell_start_[id + 1]; ++s) {
              const std::uint32_t j = sorted_[s];
              if (j <= i) continue;
              Vec3 d = position[j] - p;
              if (periodic) d.z -= period_z * std::round(d.z / period_z);
              const double reach = ri + radius[j] + margin;
              const double d2 = norm2(d);
              if (d2 < reach * reach)
                mine.push_back(sphere_pair(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j), d, d2, ri,
                                           radius[j]));
            }
          }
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
        out.push_back({contact_key(ContactKind::sphere_plane, static_cast<std::int32_t>(k), static_cast<std::int32_t>(i)),
                       ContactKind::sphere_plane, static_cast<std::int32_t>(k), static_cast<std::int32_t>(i),
                       plane.normal, gap, 0.0, world.radius[i]});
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
    if (p.x < lo.x - reach || p.x > hi.x + reach || p.y < lo.y - reach || p.y > hi.y + reach ||
        p.z < lo.z - reach || p.z > hi.z + reach)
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
