// SPDX-License-Identifier: MIT
// grainflow track FRAMES -c cfg.yaml -o tracks.h5 [--csv tracks.csv] [--first N] [--last N] [--step N]
//                 [--roi X,Y,W,H] [--annotate DIR [--annotate-frames N]]
#include <cstdio>

#include "cli_common.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/tracks.hpp"
#include "grainflow/tracking/track.hpp"

namespace grainflow::cli {

namespace {
struct TrackCliOptions {
  std::string frames;
  std::string csv;
  long first = -1, last = -2, step = 0;
  std::vector<int> roi;
  std::string annotate;
  std::size_t annotate_frames = 20;
};
}  // namespace

void register_track(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "track", "Track particles: frames -> alignment -> detection -> linking -> velocities -> tracks.h5");
  auto options = std::make_shared<CommonOptions>();
  auto track = std::make_shared<TrackCliOptions>();
  cmd->add_option("FRAMES", track->frames, "a folder of images (natural sort), a multi-page TIFF, or a video file")
      ->required();
  add_common_options(*cmd, *options, true, "tracks.h5 to write");
  cmd->add_option("--csv", track->csv, "also write the tracks as a trackpy-named CSV");
  cmd->add_option("--first", track->first, "first frame index (0-based; overrides input.first)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--last", track->last, "last frame index, inclusive (-1 = end; overrides input.last)")
      ->check(CLI::Range(-1L, 1L << 40));
  cmd->add_option("--step", track->step, "use every step-th frame (overrides input.step)")->check(CLI::PositiveNumber);
  cmd->add_option("--roi", track->roi, "region of interest X,Y,W,H in px (overrides input.roi)")
      ->delimiter(',')
      ->expected(4);
  cmd->add_option("--annotate", track->annotate,
                  "write overlays (a circle per feature in its track's colour) of the first frames and "
                  "mass_histogram.png (threshold marked) into this folder");
  cmd->add_option("--annotate-frames", track->annotate_frames, "how many frames --annotate draws (0 = all)")
      ->capture_default_str();
  cmd->callback([options, track] {
    const ConfigDocument doc = options->load_config();
    tracking::TrackConfig config = tracking::read_track_config(doc);
    std::string overrides;
    if (track->first >= 0)
      config.input.first = track->first, overrides += " input.first=" + std::to_string(track->first);
    if (track->last >= -1) config.input.last = track->last, overrides += " input.last=" + std::to_string(track->last);
    if (track->step > 0) config.input.step = track->step, overrides += " input.step=" + std::to_string(track->step);
    if (!track->roi.empty()) {
      for (int v : track->roi)
        if (v < 0 || v > 1000000) throw InputError("--roi: X,Y,W,H must be whole numbers in [0, 1000000] px");
      if (track->roi[2] < 1 || track->roi[3] < 1) throw InputError("--roi: width and height must be >= 1 px");
      config.input.roi = {track->roi[0], track->roi[1], track->roi[2], track->roi[3]};
      overrides += " input.roi=" + std::to_string(track->roi[0]) + "," + std::to_string(track->roi[1]) + "," +
                   std::to_string(track->roi[2]) + "," + std::to_string(track->roi[3]);
    }
    if (config.input.last >= 0 && config.input.last < config.input.first)
      throw InputError("--last " + std::to_string(config.input.last) + " is before --first " +
                       std::to_string(config.input.first));
    if (!overrides.empty()) config.yaml += "# command-line overrides:" + overrides + "\n";
    // Fail on an unwritable output before the long run, not after it.
    { AtomicOutput probe(options->output_path); }
    if (!track->csv.empty()) {
      AtomicOutput probe(track->csv);
    }

    tracking::TrackSummary summary;
    tracking::AnnotateOptions annotate{track->annotate, track->annotate_frames};
    const TrackTable table = tracking::track_frames(track->frames, config, options->run_options(), &summary, &annotate);
    for (const std::string& n : summary.notes) std::fprintf(stderr, "note: %s\n", n.c_str());
    for (const std::string& w : summary.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    write_tracks_h5(table, options->output_path);
    if (!track->csv.empty()) write_tracks_csv(table, track->csv);
    std::printf("%s -> %s\n", summary.line().c_str(), options->output_path.c_str());
  });
}

}  // namespace grainflow::cli
