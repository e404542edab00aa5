// SPDX-License-Identifier: MIT
#pragma once
// The tracking stage as one call: frames → punch-frame alignment → Crocker–Grier detection → linking →
// velocities → TrackTable (tracks.h5).
#include <filesystem>
#include <string>

#include "grainflow/core/config.hpp"
#include "grainflow/core/params.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/core/velocity.hpp"
#include "grainflow/tracking/align.hpp"
#include "grainflow/tracking/annotate.hpp"
#include "grainflow/tracking/features.hpp"
#include "grainflow/tracking/frames.hpp"
#include "grainflow/tracking/link.hpp"

namespace grainflow::tracking {

/// Everything `track_frames` needs, read from the YAML blocks camera, punch, tracking, linking, velocity and
/// input. Block `input` (all optional):
///   input: { first: 0, last: -1, step: 1, roi: [x, y, width, height], interpolation: linear,
///            template_roi: [x, y, width, height], bit_depth: auto }
/// first/last/step select frames (0-based indices in file order, last inclusive, −1 = to the end); roi crops
/// every frame (px, applied before alignment and detection; positions are then relative to the ROI's corner);
/// interpolation (linear | cubic) is used by punch alignment; template_roi is the punch region that
/// `punch.align: template` correlates (whole frame if absent).
struct TrackConfig {
  CameraParams camera;
  PunchParams punch;
  LocateParams locate;
  LinkParams link;
  VelocityParams velocity;
  FrameSourceOptions input;
  Roi template_roi;
  Interpolation interpolation = Interpolation::linear;
  std::string yaml;  ///< the effective configuration, stored with the output (root attribute `config`)
};

/// Read and validate every block; other top-level blocks are rejected (ConfigError naming the valid ones).
TrackConfig read_track_config(const ConfigDocument& doc);

/// Figures for the one-line summary of `grainflow track`.
struct TrackSummary {
  std::size_t frames = 0;
  double features_per_frame = 0;
  std::size_t tracks = 0;
  double mean_track_length = 0;  ///< frames per track
  /// The most frames read but not yet linked at one time (≤ 2 × threads): decoding and detection run ahead of
  /// linking by this much, and so does the memory of frames.
  std::size_t most_frames_ahead = 0;
  std::vector<std::string> notes;     ///< for the user, one line each (bit depth read, files skipped)
  std::vector<std::string> warnings;  ///< results the user should check (most features dropped by minmass)
  std::string line() const;           ///< "12 frames, 812.3 features/frame, 901 tracks, mean length 10.8 frames"
};

/// Run the tracking stage on `frames` (a folder of images, a multi-page TIFF or a video; see FrameSource).
/// Frames are decoded, aligned and detected on `run.threads` threads (the caller's one of them), while the caller
/// links them frame by frame in order; at most 2 frames per thread are decoded ahead of linking (memory bounded
/// by ~3 frames per thread, with each thread's spare buffer). The result does not depend on the thread count.
/// Then velocities are computed. Drives a progress bar (unless run.quiet) and polls
/// check_interrupted() per frame. Throws InputError for bad input (naming the file or frame), and when no
/// frame has a feature (naming the keys to check). Notes and warnings go to summary->notes / ->warnings.
/// With `annotate` (and a non-empty dir), also writes overlays frame_NNNNNN.png of the first max_frames frames
/// and mass_histogram.png over those frames into annotate->dir (see annotate.hpp).
TrackTable track_frames(const std::filesystem::path& frames, const TrackConfig& config, const RunOptions& run,
                        TrackSummary* summary = nullptr, const AnnotateOptions* annotate = nullptr);

/// The summary of a finished table.
TrackSummary summarize(const TrackTable& table);

}  // namespace grainflow::tracking
