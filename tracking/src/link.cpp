// SPDX-License-Identifier: MIT
#include "grainflow/tracking/link.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "grainflow/core/errors.hpp"
#include "link_grid.hpp"

namespace grainflow::tracking {

LinkParams read_link_params(const ConfigDocument& doc) {
  LinkParams p;
  auto b = doc.block("linking");
  b.get("search_range_px", p.search_range_px, 1e-3, 1000)
      .get("memory", p.memory, 0, 10000)
      .get_enum("predictor", p.predictor, {{"none", Predictor::none}, {"neighbours", Predictor::neighbours}})
      .get("max_subnet_size", p.max_subnet_size, 1, 10000)
      .get("adaptive_stop_px", p.adaptive_stop_px, 0, 1000)
      .get("predictor_radius_px", p.predictor_radius_px, 0, 10000);
  if (!(p.search_range_px > 0))
    b.fail("search_range_px", "must be > 0 (px; about the largest displacement per frame, e.g. half a diameter)");
  if (p.memory < 0) b.fail("memory", "must be >= 0 (frames)");
  if (p.max_subnet_size < 1) b.fail("max_subnet_size", "must be >= 1 (tracks; 30 is a good value)");
  if (!(p.adaptive_stop_px >= 0) || p.adaptive_stop_px > p.search_range_px)
    b.fail("adaptive_stop_px", "must be in [0, search_range_px] (0 = search_range_px / 4)");
  if (!(p.predictor_radius_px >= 0)) b.fail("predictor_radius_px", "must be >= 0 (0 = 3 * search_range_px)");
  b.finish();
  return p;
}

namespace {

using detail::GridHash;

constexpr int kNone = -1;

// Minimum-cost assignment of every row to a distinct column (rows ≤ cols), Hungarian algorithm with potentials,
// O(rows² · cols). `cost` is row-major rows × cols. Returns the column of each row.
std::vector<int> solve_assignment(const std::vector<double>& cost, int rows, int cols) {
  GF_ASSERT(rows <= cols);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(std::size_t(rows) + 1, 0.0), v(std::size_t(cols) + 1, 0.0), minv(std::size_t(cols) + 1);
  std::vector<int> p(std::size_t(cols) + 1, 0), way(std::size_t(cols) + 1, 0);
  std::vector<char> used(std::size_t(cols) + 1);
  for (int i = 1; i <= rows; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[std::size_t(j0)] = 1;
      const int i0 = p[std::size_t(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= cols; ++j) {
        if (used[std::size_t(j)]) continue;
        const double cur =
            cost[std::size_t(i0 - 1) * std::size_t(cols) + std::size_t(j - 1)] - u[std::size_t(i0)] - v[std::size_t(j)];
        if (cur < minv[std::size_t(j)]) minv[std::size_t(j)] = cur, way[std::size_t(j)] = j0;
        if (minv[std::size_t(j)] < delta) delta = minv[std::size_t(j)], j1 = j;
      }
      for (int j = 0; j <= cols; ++j) {
        if (used[std::size_t(j)]) {
          u[std::size_t(p[std::size_t(j)])] += delta;
          v[std::size_t(j)] -= delta;
        } else {
          minv[std::size_t(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[std::size_t(j0)] != 0);
    do {
      const int j1 = way[std::size_t(j0)];
      p[std::size_t(j0)] = p[std::size_t(j1)];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of(std::size_t(rows), kNone);
  for (int j = 1; j <= cols; ++j)
    if (p[std::size_t(j)] != 0) col_of[std::size_t(p[std::size_t(j)] - 1)] = j - 1;
  return col_of;
}

struct UnionFind {
  std::vector<int> parent;
  void reset(std::size_t n) {
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0);
  }
  int find(int a) {
    while (parent[std::size_t(a)] != a) {
      parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
      a = parent[std::size_t(a)];
    }
    return a;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
  }
};

// Median of `values` (reordered); 0 for an empty range.
double median(std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(mid), values.end());
  const double hi = values[mid];
  if (values.size() % 2 == 1) return hi;
  const double lo = *std::max_element(values.begin(), values.begin() + std::ptrdiff_t(mid));
  return 0.5 * (lo + hi);
}

struct Edge {
  int track;  // index into the active tracks
  int dest;   // index into the new frame's features
  double d2;  // squared distance from the track's prediction (px²)
};

}  // namespace

struct Linker::Impl {
  LinkParams params;
  long last_frame = std::numeric_limits<long>::min();
  long long next_id = 0;
  LinkStats stats;

  // Active tracks, structure of arrays.
  std::vector<long long> id;
  std::vector<double> x, y, vx, vy;  // last position (px), last displacement per frame (px/frame)
  std::vector<long> seen;            // frame of the last position
  std::vector<char> has_vel;

  // Scratch reused between frames.
  std::vector<double> px, py;  // predictions
  GridHash dest_grid, track_grid;
  std::vector<Edge> edges;
  std::vector<int> edge_begin;
  UnionFind uf;
  std::vector<int> dest_track;  // track linked to each dest, or kNone
  std::vector<double> scratch_x, scratch_y;

  double stop_px() const {
    return params.adaptive_stop_px > 0 ? params.adaptive_stop_px : 0.25 * params.search_range_px;
  }
  double predictor_radius() const {
    return params.predictor_radius_px > 0 ? params.predictor_radius_px : 3.0 * params.search_range_px;
  }

  // Predicted displacement per frame of every active track (the `neighbours` predictor).
  void predict_velocities(const std::vector<double>& fx, const std::vector<double>& fy, std::vector<double>& pvx,
                          std::vector<double>& pvy) {
    const std::size_t n = id.size();
    pvx.assign(n, 0.0);
    pvy.assign(n, 0.0);
    track_grid.build(x.data(), y.data(), n, predictor_radius());
    const double rp = predictor_radius();
    std::vector<char> needs(n, 0);
    bool any_needs = false;
    for (std::size_t k = 0; k < n; ++k) {
      scratch_x.clear();
      scratch_y.clear();
      track_grid.for_each_within(x[k], y[k], rp, [&](int m, double) {
        if (has_vel[std::size_t(m)]) scratch_x.push_back(vx[std::size_t(m)]), scratch_y.push_back(vy[std::size_t(m)]);
      });
      if (scratch_x.empty()) {
        needs[k] = 1;
        any_needs = true;
      } else {
        pvx[k] = median(scratch_x);
        pvy[k] = median(scratch_y);
      }
    }
    if (!any_needs) return;

    // Consensus estimate for tracks without any known motion nearby (first frame pair, new clusters): candidate
    // displacements (zero prediction), scored by how many neighbours have a candidate within tol of them.
    const double r = params.search_range_px, tol2 = (r / 3.0) * (r / 3.0);
    dest_grid.build(fx.data(), fy.data(), fx.size(), r);
    std::vector<int> cand_begin(n + 1, 0);
    std::vector<double> cdx, cdy;
    std::vector<char> want(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (!needs[k]) continue;
      want[k] = 1;
      track_grid.for_each_within(x[k], y[k], rp, [&](int m, double) { want[std::size_t(m)] = 1; });
    }
    for (std::size_t k = 0; k < n; ++k) {
      cand_begin[k] = int(cdx.size());
      if (!want[k]) continue;
      dest_grid.for_each_within(x[k], y[k], r, [&](int j, double) {
        cdx.push_back(fx[std::size_t(j)] - x[k]);
        cdy.push_back(fy[std::size_t(j)] - y[k]);
      });
    }
    cand_begin[n] = int(cdx.size());
    std::vector<double> cx(n, 0.0), cy(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      if (!needs[k]) continue;
      int best_score = -1;
      double best_len = 0;
      for (int a = cand_begin[k]; a < cand_begin[k + 1]; ++a) {
        int score = 0;
        track_grid.for_each_within(x[k], y[k], rp, [&](int m, double) {
          if (std::size_t(m) == k) return;
          for (int b = cand_begin[std::size_t(m)]; b < cand_begin[std::size_t(m) + 1]; ++b) {
            const double ex = cdx[std::size_t(b)] - cdx[std::size_t(a)], ey = cdy[std::size_t(b)] - cdy[std::size_t(a)];
            if (ex * ex + ey * ey <= tol2) {
              ++score;
              break;
            }
          }
        });
        const double len = cdx[std::size_t(a)] * cdx[std::size_t(a)] + cdy[std::size_t(a)] * cdy[std::size_t(a)];
        if (score > best_score || (score == best_score && len < best_len)) {
          best_score = score;
          best_len = len;
          cx[k] = cdx[std::size_t(a)];
          cy[k] = cdy[std::size_t(a)];
        }
      }
    }
    // Smooth: the median of the neighbours' estimates (their known velocity, or their consensus).
    for (std::size_t k = 0; k < n; ++k) {
      if (!needs[k]) continue;
      scratch_x.clear();
      scratch_y.clear();
      track_grid.for_each_within(x[k], y[k], rp, [&](int m, double) {
        const auto mm = std::size_t(m);
        if (has_vel[mm])
          scratch_x.push_back(vx[mm]), scratch_y.push_back(vy[mm]);
        else if (needs[mm])
          scratch_x.push_back(cx[mm]), scratch_y.push_back(cy[mm]);
      });
      pvx[k] = median(scratch_x);
      pvy[k] = median(scratch_y);
    }
  }

  // Solve one subnetwork: `tracks` (indices of active tracks) with their edges (all with d2 ≤ r²). Writes
  // dest_track. Splits by adaptive search when too large.
  void solve_subnet(std::vector<int>& tracks, std::vector<Edge>& sub_edges, double r) {
    if (int(tracks.size()) > params.max_subnet_size) {
      const double r_new = 0.9 * r;
      if (r_new < stop_px())
        throw InputError("linking: a subnetwork of " + std::to_string(tracks.size()) +
                         " competing particles remains even with the search range shrunk to " + std::to_string(r) +
                         " px (adaptive_stop_px " + std::to_string(stop_px()) +
                         "); lower linking.search_range_px, use predictor: neighbours, or raise "
                         "linking.max_subnet_size (now " +
                         std::to_string(params.max_subnet_size) + ")");
      ++stats.shrunk_subnets;
      const double r2 = r_new * r_new;
      sub_edges.erase(std::remove_if(sub_edges.begin(), sub_edges.end(), [&](const Edge& e) { return e.d2 > r2; }),
                      sub_edges.end());
      split_and_solve(tracks, sub_edges, r_new);
      return;
    }
    stats.largest_subnet = std::max(stats.largest_subnet, tracks.size());
    if (sub_edges.empty()) return;
    if (tracks.size() == 1) {
      const Edge* best = &sub_edges[0];
      for (const Edge& e : sub_edges)
        if (e.d2 < best->d2) best = &e;
      dest_track[std::size_t(best->dest)] = best->track;
      return;
    }
    // Dense cost matrix: rows = tracks, columns = dests then one "unlinked" column per track (cost r²).
    std::vector<int> dests;
    for (const Edge& e : sub_edges) dests.push_back(e.dest);
    std::sort(dests.begin(), dests.end());
    dests.erase(std::unique(dests.begin(), dests.end()), dests.end());
    const int rows = int(tracks.size()), nd = int(dests.size()), cols = nd + rows;
    const double unlinked = r * r, forbidden = 1e6 * (r * r + 1.0);
    std::vector<double> cost(std::size_t(rows) * std::size_t(cols), forbidden);
    for (int i = 0; i < rows; ++i)
      for (int j = nd; j < cols; ++j) cost[std::size_t(i) * std::size_t(cols) + std::size_t(j)] = unlinked;
    for (const Edge& e : sub_edges) {
      const int i = int(std::lower_bound(tracks.begin(), tracks.end(), e.track) - tracks.begin());
      const int j = int(std::lower_bound(dests.begin(), dests.end(), e.dest) - dests.begin());
      cost[std::size_t(i) * std::size_t(cols) + std::size_t(j)] = e.d2;
    }
    const std::vector<int> col = solve_assignment(cost, rows, cols);
    for (int i = 0; i < rows; ++i)
      if (col[std::size_t(i)] != kNone && col[std::size_t(i)] < nd)
        dest_track[std::size_t(dests[std::size_t(col[std::size_t(i)])])] = tracks[std::size_t(i)];
  }

  // Split `tracks` + `sub_edges` into connected components and solve each. `tracks` sorted.
  void split_and_solve(const std::vector<int>& tracks, const std::vector<Edge>& sub_edges, double r) {
    // Local union-find over tracks (by position in `tracks`) and dests (by first-seen order).
    std::vector<int> dests;
    for (const Edge& e : sub_edges) dests.push_back(e.dest);
    std::sort(dests.begin(), dests.end());
    dests.erase(std::unique(dests.begin(), dests.end()), dests.end());
    UnionFind local;
    local.reset(tracks.size() + dests.size());
    auto track_pos = [&](int t) { return int(std::lower_bound(tracks.begin(), tracks.end(), t) - tracks.begin()); };
    auto dest_pos = [&](int d) {
      return int(tracks.size()) + int(std::lower_bound(dests.begin(), dests.end(), d) - dests.begin());
    };
    for (const Edge& e : sub_edges) local.unite(track_pos(e.track), dest_pos(e.dest));
    std::vector<std::vector<int>> comp_tracks(tracks.size());
    std::vector<std::vector<Edge>> comp_edges(tracks.size());
    for (std::size_t i = 0; i < tracks.size(); ++i) comp_tracks[std::size_t(local.find(int(i)))].push_back(tracks[i]);
    for (const Edge& e : sub_edges) comp_edges[std::size_t(local.find(track_pos(e.track)))].push_back(e);
    for (std::size_t c = 0; c < tracks.size(); ++c)
      if (!comp_tracks[c].empty() && !comp_edges[c].empty()) solve_subnet(comp_tracks[c], comp_edges[c], r);
  }

  /// Refuses a frame out of order or with non-finite positions, before any state changes.
  void check_frame(long frame, const std::vector<double>& fx, const std::vector<double>& fy) const {
    if (fx.size() != fy.size())
      throw InputError("linking: x and y of frame " + std::to_string(frame) + " differ in length");
    if (frame <= last_frame)
      throw InputError("linking: frame " + std::to_string(frame) + " does not follow frame " +
                       std::to_string(last_frame));
    for (std::size_t j = 0; j < fx.size(); ++j)
      if (!std::isfinite(fx[j]) || !std::isfinite(fy[j]))
        throw InputError("linking: feature " + std::to_string(j) + " of frame " + std::to_string(frame) +
                         " has a non-finite position; drop such rows before linking");
  }

  /// Where each track is expected in `frame` (px, py): its last position, moved by its neighbours' velocity
  /// with the `neighbours` predictor.
  void predict(long frame, const std::vector<double>& fx, const std::vector<double>& fy) {
    const std::size_t nt = id.size();
    px.resize(nt);
    py.resize(nt);
    if (params.predictor == Predictor::neighbours && nt > 0) {
      std::vector<double> pvx, pvy;
      predict_velocities(fx, fy, pvx, pvy);
      for (std::size_t k = 0; k < nt; ++k) {
        const double gap = double(frame - seen[k]);
        px[k] = x[k] + pvx[k] * gap;
        py[k] = y[k] + pvy[k] * gap;
      }
    } else {
      std::copy(x.begin(), x.end(), px.begin());
      std::copy(y.begin(), y.end(), py.begin());
    }
  }

  /// Every (track, dest) pair within the search range of the prediction, sorted by track, then dest index
  /// (deterministic); edge_begin[k] indexes track k's first.
  void gather_candidates(const std::vector<double>& fx, const std::vector<double>& fy, double r) {
    const std::size_t nt = id.size();
    dest_grid.build(fx.data(), fy.data(), fx.size(), r);
    edges.clear();
    edge_begin.assign(nt + 1, 0);
    for (std::size_t k = 0; k < nt; ++k) {
      edge_begin[k] = int(edges.size());
      dest_grid.for_each_within(px[k], py[k], r, [&](int j, double d2) { edges.push_back({int(k), j, d2}); });
    }
    edge_begin[nt] = int(edges.size());
  }

  /// Assigns dests to tracks (dest_track): components of tracks ∪ dests joined by edges, a lone track to its
  /// nearest dest, every larger component solved as a subnetwork.
  void assign_components(std::size_t nd, double r) {
    const std::size_t nt = id.size();
    uf.reset(nt + nd);
    for (const Edge& e : edges) uf.unite(e.track, int(nt) + e.dest);
    std::vector<int> comp_size(nt, 0);
    for (std::size_t k = 0; k < nt; ++k) ++comp_size[std::size_t(uf.find(int(k)))];
    std::vector<std::vector<int>> comp_tracks;
    std::vector<int> comp_index(nt, kNone);
    for (std::size_t k = 0; k < nt; ++k) {
      const int a = edge_begin[k], b = edge_begin[k + 1];
      if (a == b) continue;  // no candidate: the track waits (memory)
      const int root = uf.find(int(k));
      if (comp_size[std::size_t(root)] == 1) {
        // Fast path: a lone track; its nearest dest unless a dest is shared (then the component is bigger).
        int best = a;
        for (int e = a + 1; e < b; ++e)
          if (edges[std::size_t(e)].d2 < edges[std::size_t(best)].d2) best = e;
        dest_track[std::size_t(edges[std::size_t(best)].dest)] = int(k);
        stats.largest_subnet = std::max<std::size_t>(stats.largest_subnet, 1);
        continue;
      }
      if (comp_index[std::size_t(root)] == kNone) {
        comp_index[std::size_t(root)] = int(comp_tracks.size());
        comp_tracks.emplace_back();
      }
      comp_tracks[std::size_t(comp_index[std::size_t(root)])].push_back(int(k));
    }
    std::vector<Edge> sub_edges;
    for (auto& tracks : comp_tracks) {
      sub_edges.clear();
      for (int k : tracks)
        for (int e = edge_begin[std::size_t(k)]; e < edge_begin[std::size_t(k) + 1]; ++e)
          sub_edges.push_back(edges[std::size_t(e)]);
      solve_subnet(tracks, sub_edges, r);
    }
  }

  /// Moves the linked tracks to their dests, retires tracks lost for longer than `memory` frames, starts a
  /// track at every dest left; returns each dest's track id.
  std::vector<long long> update_tracks(long frame, const std::vector<double>& fx, const std::vector<double>& fy) {
    const std::size_t nd = fx.size(), nt = id.size();
    std::vector<long long> out(nd, -1);
    for (std::size_t j = 0; j < nd; ++j) {
      const int k = dest_track[j];
      if (k == kNone) continue;
      const auto kk = std::size_t(k);
      const double gap = double(frame - seen[kk]);
      vx[kk] = (fx[j] - x[kk]) / gap;
      vy[kk] = (fy[j] - y[kk]) / gap;
      has_vel[kk] = 1;
      x[kk] = fx[j];
      y[kk] = fy[j];
      seen[kk] = frame;
      out[j] = id[kk];
      ++stats.linked;
    }
    std::size_t w = 0;
    for (std::size_t k = 0; k < nt; ++k) {
      if (frame - seen[k] > params.memory) continue;
      id[w] = id[k], x[w] = x[k], y[w] = y[k], vx[w] = vx[k], vy[w] = vy[k], seen[w] = seen[k], has_vel[w] = has_vel[k];
      ++w;
    }
    for (auto* col : {&x, &y, &vx, &vy}) col->resize(w);
    id.resize(w), seen.resize(w), has_vel.resize(w);
    for (std::size_t j = 0; j < nd; ++j) {
      if (out[j] != -1) continue;
      out[j] = next_id++;
      id.push_back(out[j]);
      x.push_back(fx[j]);
      y.push_back(fy[j]);
      vx.push_back(0.0);
      vy.push_back(0.0);
      seen.push_back(frame);
      has_vel.push_back(0);
      ++stats.new_tracks;
    }
    return out;
  }

  std::vector<long long> link(long frame, const std::vector<double>& fx, const std::vector<double>& fy) {
    check_frame(frame, fx, fy);
    last_frame = frame;
    stats = LinkStats{};
    stats.tracks_active = id.size();
    dest_track.assign(fx.size(), kNone);
    const double r = params.search_range_px;
    predict(frame, fx, fy);
    gather_candidates(fx, fy, r);
    assign_components(fx.size(), r);
    return update_tracks(frame, fx, fy);
  }
};

Linker::Linker(LinkParams params) : impl_(std::make_unique<Impl>()) {
  if (!(params.search_range_px > 0)) throw InputError("linking: search_range_px must be > 0");
  if (params.memory < 0) throw InputError("linking: memory must be >= 0");
  if (params.max_subnet_size < 1) throw InputError("linking: max_subnet_size must be >= 1");
  impl_->params = std::move(params);
}
Linker::~Linker() = default;
Linker::Linker(Linker&&) noexcept = default;
Linker& Linker::operator=(Linker&&) noexcept = default;

std::vector<long long> Linker::link(long frame_index, const std::vector<double>& x_px,
                                    const std::vector<double>& y_px) {
  return impl_->link(frame_index, x_px, y_px);
}
const LinkStats& Linker::last_stats() const { return impl_->stats; }

std::vector<std::vector<long long>> link_sequence(const std::vector<FramePositions>& frames, const LinkParams& params) {
  Linker linker(params);
  std::vector<std::vector<long long>> ids;
  ids.reserve(frames.size());
  for (std::size_t f = 0; f < frames.size(); ++f) ids.push_back(linker.link(long(f), frames[f].x_px, frames[f].y_px));
  return ids;
}

}  // namespace grainflow::tracking
