// SPDX-License-Identifier: MIT
#include "grainflow/nscd/packing.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <string>

#include "broadphase.hpp"
#include "grainflow/core/errors.hpp"

namespace grainflow::nscd {
namespace {

constexpr double kMaxFraction = 0.64;

double clamp_axis(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

void clamp_into(Vec3& p, const Vec3& lo, const Vec3& hi) {
  p.x = clamp_axis(p.x, lo.x, hi.x);
  p.y = clamp_axis(p.y, lo.y, hi.y);
  p.z = clamp_axis(p.z, lo.z, hi.z);
}

/// Pair search with buffers kept across the sweeps (a fresh grid per sweep costs more than the search).
struct PairFinder {
  detail::CellGrid grid;
  std::vector<double> radius;
  std::vector<detail::Candidate> pairs;

  const std::vector<detail::Candidate>& find(const std::vector<Vec3>& position, double r, double margin, int threads) {
    radius.assign(position.size(), r);
    grid.find_pairs(position, radius, margin, threads, pairs);
    return pairs;
  }
};

std::vector<detail::Candidate> pairs_within(const std::vector<Vec3>& position, double r, double margin, int threads) {
  PairFinder finder;
  return finder.find(position, r, margin, threads);
}

}  // namespace

void sort_into_layers(std::vector<Vec3>& position, double cell) {
  GF_ASSERT(cell > 0);
  const std::size_t n = position.size();
  if (n == 0) return;
  Vec3 lo = position[0];
  for (const Vec3& q : position) lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
  struct Key {
    std::int64_t layer, row;
    double x;
    std::size_t index;
  };
  std::vector<Key> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& q = position[i];
    keys[i] = {static_cast<std::int64_t>(std::floor((q.y - lo.y) / cell)),
               static_cast<std::int64_t>(std::floor((q.z - lo.z) / cell)), q.x, i};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.layer != b.layer) return a.layer < b.layer;
    if (a.row != b.row) return a.row < b.row;
    if (a.x != b.x) return a.x < b.x;
    return a.index < b.index;
  });
  std::vector<Vec3> sorted(n);
  for (std::size_t i = 0; i < n; ++i) sorted[i] = position[keys[i].index];
  position = std::move(sorted);
}

namespace {

// Packed at a diameter inflated by 1 %: the sweeps then only need to bring the inflated overlaps below
// 1 % + tolerance, which leaves the true spheres apart by up to 1 % (converging to 1e-3 directly takes
// thousands of sweeps near jamming). Settling under gravity closes these gaps.
constexpr double kInflation = 0.01;

/// The solid fraction `p` asks for in its region; InputError when it cannot be packed.
double checked_fraction(const PackingParams& p) {
  const double d = p.diameter;
  const Vec3 extent = p.upper - p.lower;
  if (!(d > 0)) throw InputError("packing: the sphere diameter must be > 0");
  if (!(extent.x >= d && extent.y >= d && extent.z >= d))
    throw InputError("packing: the region (" + std::to_string(extent.x) + " × " + std::to_string(extent.y) + " × " +
                     std::to_string(extent.z) + ") is smaller than one sphere of diameter " + std::to_string(d));
  const double fraction =
      static_cast<double>(p.count) * (std::numbers::pi * d * d * d / 6.0) / (extent.x * extent.y * extent.z);
  if (fraction > kMaxFraction)
    throw InputError("packing: " + std::to_string(p.count) + " spheres fill the region to " + std::to_string(fraction) +
                     ", above random close packing (0.64); use fewer spheres or a larger box");
  return fraction;
}

/// `p.count` centres drawn uniformly (seed `p.seed`) where a sphere of radius `r` fits in the region.
std::vector<Vec3> random_centres(const PackingParams& p, double r) {
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> ux(p.lower.x + r, p.upper.x - r), uy(p.lower.y + r, p.upper.y - r),
      uz(p.lower.z + r, p.upper.z - r);
  std::vector<Vec3> position(p.count);
  for (auto& q : position) {
    // Sequenced draws: the argument order of a braced initialiser is fixed, so this is deterministic.
    const double x = ux(rng), y = uy(rng), z = uz(rng);
    q = {x, y, z};
  }
  return position;
}

/// One Gauss–Seidel pass over `pairs`: each overlapping pair of spheres of radius `rs` is pushed apart
/// symmetrically, both kept inside [lo, hi]. Returns the largest overlap met.
double separate_pairs(std::vector<Vec3>& position, const std::vector<detail::Candidate>& pairs, double rs, double d,
                      const Vec3& lo, const Vec3& hi) {
  double pass_max = 0;
  for (const auto& c : pairs) {
    Vec3& a = position[static_cast<std::size_t>(c.a)];
    Vec3& b = position[static_cast<std::size_t>(c.b)];
    Vec3 ab = b - a;
    double dist = norm(ab);
    const double overlap = 2 * rs - dist;
    if (overlap <= 0) continue;
    pass_max = std::max(pass_max, overlap);
    // Coincident centres (measure zero, but never divide by zero): separate along x.
    const Vec3 n = dist > 1e-12 * d ? ab * (1.0 / dist) : Vec3{1, 0, 0};
    a -= n * (0.5 * overlap);
    b += n * (0.5 * overlap);
    clamp_into(a, lo, hi);
    clamp_into(b, lo, hi);
  }
  return pass_max;
}

/// Grows the spheres from a random gas to radius `r` in stages, pushing overlapping pairs apart until the
/// overlaps are below each stage's tolerance; returns the number of sweeps. InputError when they jam.
int grow_apart(std::vector<Vec3>& position, const PackingParams& p, double r, double fraction, const RunOptions& run) {
  const double d = p.diameter;
  const int threads = resolve_threads(run);
  // Growth stages: the overlaps appear gradually, so the sweeps never have to untangle a dense random gas at once.
  const double stages[] = {0.75, 0.85, 0.92, 0.96, 0.985, 1.0};
  const double stage_tolerance = 0.02 * d;
  ProgressBar bar("packing", static_cast<std::size_t>(p.max_sweeps), !run.quiet);
  PairFinder finder;
  int sweeps = 0;
  double max_overlap = 0;
  for (double scale : stages) {
    const double rs = r * scale;
    const Vec3 lo = p.lower + Vec3{rs, rs, rs}, hi = p.upper - Vec3{rs, rs, rs};
    for (auto& q : position) clamp_into(q, lo, hi);
    const bool last = scale == 1.0;
    const double tolerance = last ? (kInflation + p.overlap_tolerance) * d : stage_tolerance;
    for (;;) {
      check_interrupted();
      if (sweeps >= p.max_sweeps)
        throw InputError("packing: the spheres jam at " + std::to_string(scale) + " of their diameter: overlaps " +
                         "still " + std::to_string(max_overlap / d) + " d after " + std::to_string(sweeps) +
                         " sweeps (" + std::to_string(p.count) + " spheres at a solid fraction of " +
                         std::to_string(fraction) + "); lower packing.target_fraction or raise packing.max_sweeps");
      // Pairs closer than 0.1 d; a few Gauss–Seidel passes over them, then a fresh pair list.
      const auto& pairs = finder.find(position, rs, 0.1 * d, threads);
      max_overlap = 0;
      for (int pass = 0; pass < 6; ++pass, ++sweeps) {
        const double pass_max = separate_pairs(position, pairs, rs, d, lo, hi);
        if (pass == 0) max_overlap = pass_max;
        bar.set(static_cast<std::size_t>(sweeps));
        if (pass_max < tolerance) break;
      }
      if (max_overlap < tolerance) break;
    }
  }
  bar.finish();
  return sweeps;
}

/// The packing's measures: largest overlap, overall and bulk solid fractions, coordination and q6.
void measure_packing(Packing& out, const PackingParams& p, int threads) {
  const double d = p.diameter;
  const Vec3 extent = p.upper - p.lower;
  const double v = std::numbers::pi * d * d * d / 6.0;
  out.max_overlap = 0;
  for (const auto& c : pairs_within(out.position, 0.5 * d, 0.0, threads))
    out.max_overlap = std::max(out.max_overlap, -c.gap);
  double top = p.lower.y;
  for (const auto& q : out.position) top = std::max(top, q.y + 0.5 * d);
  out.overall_fraction = static_cast<double>(p.count) * v / (extent.x * (top - p.lower.y) * extent.z);
  // Bulk fraction: two diameters from every wall and from the top (or a quarter of the extent when thinner).
  auto margin = [&](double e) { return std::min(2 * d, 0.25 * e); };
  const Vec3 in_lo{p.lower.x + margin(extent.x), p.lower.y + margin(top - p.lower.y), p.lower.z + margin(extent.z)};
  const Vec3 in_hi{p.upper.x - margin(extent.x), top - margin(top - p.lower.y), p.upper.z - margin(extent.z)};
  out.packing_fraction = measure_packing_fraction(out.position, d, in_lo, in_hi);
  out.coordination = coordination_number(out.position, d, 0.02 * d);
  out.q6 = bond_order_q6(out.position, d, 1.2 * d);
}

}  // namespace

Packing make_packing(const PackingParams& p, const RunOptions& run) {
  const double fraction = checked_fraction(p);
  const double r = 0.5 * p.diameter * (1 + kInflation);
  Packing out;
  out.diameter = p.diameter;
  out.position = random_centres(p, r);
  out.sweeps = grow_apart(out.position, p, r, fraction, run);
  sort_into_layers(out.position, p.diameter);
  measure_packing(out, p, resolve_threads(run));
  return out;
}

double measure_packing_fraction(const std::vector<Vec3>& position, double d, const Vec3& lo, const Vec3& hi) {
  const Vec3 e = hi - lo;
  GF_ASSERT(e.x > 0 && e.y > 0 && e.z > 0);
  // Grid spacing d/24, coarser for huge regions (at most ~2·10⁷ samples).
  const double h = std::max(d / 24.0, std::cbrt(e.x * e.y * e.z / 2e7));
  const auto nx = static_cast<long>(std::ceil(e.x / h)), ny = static_cast<long>(std::ceil(e.y / h)),
             nz = static_cast<long>(std::ceil(e.z / h));
  // Sample at cell centres; mark the samples inside each sphere once (spheres may touch, never share volume).
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(nx * ny * nz), 0);
  const double r = 0.5 * d, r2 = r * r;
  const double sx = e.x / nx, sy = e.y / ny, sz = e.z / nz;
  for (const auto& c : position) {
    const long i0 = std::max(0L, static_cast<long>(std::floor((c.x - r - lo.x) / sx)));
    const long i1 = std::min(nx - 1, static_cast<long>(std::floor((c.x + r - lo.x) / sx)));
    const long j0 = std::max(0L, static_cast<long>(std::floor((c.y - r - lo.y) / sy)));
    const long j1 = std::min(ny - 1, static_cast<long>(std::floor((c.y + r - lo.y) / sy)));
    const long k0 = std::max(0L, static_cast<long>(std::floor((c.z - r - lo.z) / sz)));
    const long k1 = std::min(nz - 1, static_cast<long>(std::floor((c.z + r - lo.z) / sz)));
    for (long i = i0; i <= i1; ++i)
      for (long j = j0; j <= j1; ++j)
        for (long k = k0; k <= k1; ++k) {
          const double dx = lo.x + (i + 0.5) * sx - c.x, dy = lo.y + (j + 0.5) * sy - c.y,
                       dz = lo.z + (k + 0.5) * sz - c.z;
          if (dx * dx + dy * dy + dz * dz < r2) inside[static_cast<std::size_t>((i * ny + j) * nz + k)] = 1;
        }
  }
  std::size_t count = 0;
  for (auto b : inside) count += b;
  return static_cast<double>(count) / static_cast<double>(inside.size());
}

double coordination_number(const std::vector<Vec3>& position, double d, double gap_tolerance) {
  if (position.empty()) return 0;
  const auto pairs = pairs_within(position, 0.5 * d, gap_tolerance, 1);
  return 2.0 * static_cast<double>(pairs.size()) / static_cast<double>(position.size());
}

double bond_order_q6(const std::vector<Vec3>& position, double d, double cutoff) {
  const auto pairs = pairs_within(position, 0.5 * d, cutoff - d, 1);
  if (pairs.empty()) return 0;
  // Σ_m |Q_6m|² = |Q_60|² + 2 Σ_{m>0} |Q_6m|², as Y_6,−m = (−1)^m conj(Y_6m); a bond and its reverse give the
  // same Y_6m (l even), so each pair counts once.
  std::complex<double> q[7] = {};
  for (const auto& c : pairs) {
    const Vec3 b = position[static_cast<std::size_t>(c.b)] - position[static_cast<std::size_t>(c.a)];
    const double len = norm(b);
    const double theta = std::acos(std::clamp(b.z / len, -1.0, 1.0));
    const double phi = std::atan2(b.y, b.x);
    for (int m = 0; m <= 6; ++m)
      q[m] += std::sph_legendre(6u, static_cast<unsigned>(m), theta) * std::polar(1.0, m * phi);
  }
  const double nb = static_cast<double>(pairs.size());
  double sum = std::norm(q[0] / nb);
  for (int m = 1; m <= 6; ++m) sum += 2.0 * std::norm(q[m] / nb);
  return std::sqrt(4.0 * std::numbers::pi / 13.0 * sum);
}

}  // namespace grainflow::nscd
