// SPDX-License-Identifier: MIT
#pragma once
// Particle-tracking velocimetry: link the features of successive frames into trajectories (trackpy-like).
//
// Method, per frame t:
//  1. Every active track (seen within the last `memory` + 1 frames) predicts where it is now:
//     p_pred = p_last + v_pred · (t − t_last). With `predictor: neighbours`, v_pred is the component-wise median
//     of the last per-frame displacements of the tracks within `predictor_radius_px` (itself included), so a
//     dense, sheared or rotating flow links correctly at displacements of half a diameter per frame. Tracks with
//     no displacement yet (the first frame pair, newly appeared particles) take a consensus estimate: among their
//     candidate displacements, the one most of their neighbours' candidates agree with (within a third of the
//     search range), then the median of those over the neighbours.
//  2. Candidates are the features within `search_range_px` of the prediction (uniform grid hash).
//  3. Tracks and features that compete for one another form subnetworks (connected components); each is solved
//     exactly: the assignment that minimises the total squared distance to the predictions, where leaving a
//     track unlinked costs search_range_px² (Hungarian algorithm on the subnetwork).
//  4. A subnetwork of more than `max_subnet_size` tracks is split by shrinking its search range (×0.9 each
//     step, trackpy's adaptive search) down to `adaptive_stop_px`; if it is still too large that is an error.
//  5. Unlinked tracks wait up to `memory` frames; unlinked features start new tracks.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"

namespace grainflow::tracking {

/// YAML block `linking`.
/// `linking.predictor`: where a track is expected in the next frame.
enum class Predictor {
  none,       ///< at its last position
  neighbours  ///< moved by the median velocity of its neighbours' tracks (see above)
};

struct LinkParams {
  double search_range_px = 6.0;                 ///< largest distance between a prediction and its feature (px); > 0
  int memory = 3;                               ///< frames a lost particle may stay missing and keep its id (≥ 0)
  Predictor predictor = Predictor::neighbours;  ///< `linking.predictor`
  int max_subnet_size = 30;          ///< most tracks solved together exactly; larger subnetworks shrink the range
  double adaptive_stop_px = 0.0;     ///< smallest range adaptive search may reach (px); 0 = search_range_px / 4
  double predictor_radius_px = 0.0;  ///< neighbours whose motion predicts a track's (px); 0 = 3·search_range_px
};

/// Read block `linking` (defaults for absent keys); validates ranges.
LinkParams read_link_params(const ConfigDocument& doc);

/// Counters of one `Linker::link` call (for tests and benchmarks).
struct LinkStats {
  std::size_t tracks_active = 0;   ///< tracks that could be continued
  std::size_t linked = 0;          ///< tracks continued in this frame
  std::size_t new_tracks = 0;      ///< features that started a track
  std::size_t largest_subnet = 0;  ///< tracks in the largest subnetwork solved
  std::size_t shrunk_subnets = 0;  ///< subnetworks split by adaptive search
};

/// Links frames one at a time, so that a long sequence never needs all its features in memory.
class Linker {
 public:
  /// Throws InputError if `params` are out of range.
  explicit Linker(LinkParams params);
  ~Linker();
  Linker(Linker&&) noexcept;
  Linker& operator=(Linker&&) noexcept;

  /// Link the features of the next frame (positions in px; `frame_index` must increase). Returns the particle
  /// id of every feature, in input order: ids are 0, 1, 2, … in order of first appearance. Throws InputError if
  /// a subnetwork stays larger than max_subnet_size even at adaptive_stop_px.
  std::vector<long long> link(long frame_index, const std::vector<double>& x_px, const std::vector<double>& y_px);
  const LinkStats& last_stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Positions of one frame.
struct FramePositions {
  std::vector<double> x_px, y_px;
};

/// Convenience: link a whole sequence (frame indices 0, 1, 2, …); result[f][i] is the id of feature i of frame f.
std::vector<std::vector<long long>> link_sequence(const std::vector<FramePositions>& frames, const LinkParams& params);

}  // namespace grainflow::tracking
