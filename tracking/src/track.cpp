// SPDX-License-Identifier: MIT
#include "grainflow/tracking/track.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <unordered_map>

#include "frame_pipeline.hpp"
#include "grainflow/core/errors.hpp"

namespace grainflow::tracking {

namespace {

std::string format_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A [x, y, width, height] list from block `input` to a Roi.
Roi read_roi(ConfigBlock& b, const char* key, const std::vector<double>& v) {
  if (v.empty()) return {};
  if (v.size() != 4) b.fail(key, "must be [x, y, width, height] in px");
  for (double c : v)
    if (!(c >= 0) || c != std::floor(c) || c > 1e6) b.fail(key, "must hold whole numbers >= 0 (px)");
  Roi r{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
  if (r.width < 1 || r.height < 1) b.fail(key, "width and height must be >= 1 px");
  return r;
}

void append_rows(TrackTable& table, long frame, const FeatureTable& ft, const std::vector<long long>& ids) {
  for (std::size_t i = 0; i < ft.size_rows(); ++i) {
    table.frame.push_back(frame);
    table.particle.push_back(ids[i]);
    table.x.push_back(ft.x[i]);
    table.y.push_back(ft.y[i]);
    table.mass.push_back(ft.mass[i]);
    table.size.push_back(ft.size[i]);
    table.ecc.push_back(ft.ecc[i]);
    table.signal.push_back(ft.signal[i]);
    table.raw_mass.push_back(ft.raw_mass[i]);
    table.ep.push_back(ft.ep[i]);
  }
}

}  // namespace

TrackConfig read_track_config(const ConfigDocument& doc) {
  doc.allow_blocks(pipeline_config_blocks());
  TrackConfig c;
  c.camera = read_camera(doc);
  c.punch = read_punch(doc);
  c.locate = read_locate_params(doc);
  c.link = read_link_params(doc);
  c.velocity = read_velocity_params(doc);
  {
    auto b = doc.block("input");
    long first = 0, last = -1, step = 1;
    std::vector<double> roi, template_roi;
    std::string bit_depth = "auto";
    b.get_choice("bit_depth", bit_depth, {"auto", "10", "12", "14", "16"});
    c.input.bit_depth = bit_depth == "auto" ? 0 : std::stoi(bit_depth);
    b.get("first", first, 0, 1e9).get("last", last, -1, 1e9).get("step", step, 1, 1e9).get("roi", roi);
    b.get_enum("interpolation", c.interpolation, {{"linear", Interpolation::linear}, {"cubic", Interpolation::cubic}})
        .get("template_roi", template_roi);
    if (first < 0) b.fail("first", "must be >= 0 (0-based frame index)");
    if (last < -1) b.fail("last", "must be >= first, or -1 for the end of the sequence");
    if (last >= 0 && last < first) b.fail("last", "must be >= first, or -1 for the end of the sequence");
    if (step < 1) b.fail("step", "must be >= 1");
    c.input.first = first;
    c.input.last = last;
    c.input.step = step;
    c.input.roi = read_roi(b, "roi", roi);
    c.template_roi = read_roi(b, "template_roi", template_roi);
    b.finish();
  }
  c.yaml = doc.effective_yaml();
  return c;
}

std::string TrackSummary::line() const {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu frames, %.1f features/frame, %zu tracks, mean length %.1f frames", frames,
                features_per_frame, tracks, mean_track_length);
  return buf;
}

TrackSummary summarize(const TrackTable& table) {
  TrackSummary s;
  std::map<long long, std::size_t> per_frame;
  std::unordered_map<long long, std::size_t> per_track;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    ++per_frame[table.frame[i]];
    if (table.particle[i] >= 0) ++per_track[table.particle[i]];
  }
  s.frames = per_frame.size();
  s.features_per_frame = s.frames ? double(table.rows()) / double(s.frames) : 0.0;
  s.tracks = per_track.size();
  std::size_t linked_rows = 0;
  for (const auto& [id, n] : per_track) linked_rows += n;
  s.mean_track_length = s.tracks ? double(linked_rows) / double(s.tracks) : 0.0;
  return s;
}

namespace {

/// The --annotate output: an overlay per frame (up to max_frames) and the mass histogram of the frames drawn.
class Annotator {
 public:
  explicit Annotator(const AnnotateOptions* options) : options_(options && !options->dir.empty() ? options : nullptr) {
    if (!options_) return;
    std::error_code ec;
    std::filesystem::create_directories(options_->dir, ec);
    if (ec || !std::filesystem::is_directory(options_->dir))
      throw InputError(options_->dir.string() + ": cannot create the --annotate folder (" + ec.message() + ")");
  }

  void add(const Frame& frame, const FeatureTable& ft, const std::vector<long long>& ids, int diameter_px) {
    if (!options_ || (options_->max_frames != 0 && annotated_ >= options_->max_frames)) return;
    char name[40];
    std::snprintf(name, sizeof name, "frame_%06ld.png", frame.index);
    write_overlay(frame.image, ft, ids, diameter_px, options_->dir / name);
    mass_.insert(mass_.end(), ft.mass.begin(), ft.mass.end());
    rejected_.insert(rejected_.end(), ft.rejected_mass.begin(), ft.rejected_mass.end());
    threshold_.push_back(ft.mass_threshold);
    ++annotated_;
  }

  /// The histogram, with the median threshold of the frames drawn.
  void finish() {
    if (!options_ || threshold_.empty()) return;
    std::sort(threshold_.begin(), threshold_.end());
    write_mass_histogram(mass_, rejected_, threshold_[threshold_.size() / 2], options_->dir / "mass_histogram.png");
  }

 private:
  const AnnotateOptions* options_;
  std::size_t annotated_ = 0;
  std::vector<double> mass_, rejected_, threshold_;
};

/// What the user should know about a finished job, beyond its counts.
struct JobNotes {
  std::vector<std::string> notes, warnings;
};

/// The InputError of a job that found no feature in `frames_read` frames: the parameters to check.
InputError no_features_error(const std::filesystem::path& frames, std::size_t frames_read, const TrackConfig& config) {
  return InputError(frames.string() + ": no feature found in any of the " + std::to_string(frames_read) +
                    " frames; check tracking.diameter_px (" + std::to_string(config.locate.diameter_px) +
                    ": the ball diameter in px, rounded up to odd), tracking.invert (" +
                    (config.locate.invert ? "true" : "false") +
                    "; true for dark particles on a bright background), "
                    "tracking.minmass (" +
                    format_number(config.locate.minmass) + ") and tracking.min_snr (" +
                    format_number(config.locate.min_snr) + "), and input.roi");
}

/// Notes on how the frames were read (16-bit depth, skipped files) and warnings on saturation and on a minmass
/// that dropped most features.
JobNotes job_notes(const FrameSource& source, const std::filesystem::path& frames, const TrackConfig& config,
                   std::size_t frames_read, std::size_t frames_minmass_halved) {
  JobNotes out;
  if (source.file_bit_depth() == 16)
    out.notes.push_back("frames are 16-bit files read as " + std::to_string(source.bit_depth()) +
                        "-bit values (intensity = value / " + std::to_string((1 << source.bit_depth()) - 1) +
                        (config.input.bit_depth ? ", input.bit_depth"
                                                : "; input.bit_depth: auto, from the first frame's largest value") +
                        ")");
  if (source.saturated_frames() > 0)
    out.warnings.push_back(std::to_string(source.saturated_frames()) + " frame(s), the first " +
                           source.first_saturated_frame() + ", hold values above " +
                           std::to_string((1 << source.bit_depth()) - 1) + " (the " +
                           std::to_string(source.bit_depth()) +
                           "-bit depth chosen from the first frame), which saturate; set input.bit_depth: 16");
  if (!source.skipped_files().empty()) {
    std::string names;
    for (std::size_t k = 0; k < source.skipped_files().size() && k < 3; ++k)
      names += (k ? ", " : "") + source.skipped_files()[k];
    if (source.skipped_files().size() > 3) names += ", ...";
    out.notes.push_back("skipped " + std::to_string(source.skipped_files().size()) + " hidden or system file(s) in " +
                        frames.string() + " (" + names + ")");
  }
  if (frames_read > 0 && 2 * frames_minmass_halved > frames_read)
    out.warnings.push_back(
        "tracking.minmass = " + format_number(config.locate.minmass) +
        " dropped more than half the "
        "features in " +
        std::to_string(frames_minmass_halved) + " of " + std::to_string(frames_read) +
        " frames (features the noise-based threshold accepts); lower tracking.minmass, or leave it at "
        "0 and let tracking.min_snr decide");
  return out;
}

}  // namespace

TrackTable track_frames(const std::filesystem::path& frames, const TrackConfig& config, const RunOptions& run,
                        TrackSummary* summary, const AnnotateOptions* annotate) {
  FrameSource source(frames, config.input);
  Annotator annotator(annotate);
  const std::size_t n_frames = source.size();
  const int threads = std::max(1, resolve_threads(run));
  PunchAligner aligner(config.punch, config.camera, config.template_roi, config.interpolation);
  const bool serial_align = config.punch.align == PunchAlign::template_match;
  Linker linker(config.link);

  TrackTable table;
  table.pixel_size_mm = config.camera.pixel_size_mm;
  table.fps = config.camera.fps;
  table.punch_speed_mm_s = config.punch.speed_mm_s;
  table.config = config.yaml;

  ProgressBar bar("track", n_frames, !run.quiet);
  std::size_t frames_read = 0, frames_minmass_halved = 0;
  detail::PipelineHooks hooks;
  if (serial_align) hooks.in_order = [&](Frame& f) { aligner.align(f.image, double(f.index - config.input.first)); };
  hooks.locate = [&](Frame& f) {
    if (!serial_align && config.punch.align == PunchAlign::shift) {
      const double s = punch_shift_px(double(f.index - config.input.first), config.punch, config.camera);
      f.image = shift_image(f.image, 0.0, -s, config.interpolation);
    }
    return locate(f.image, config.locate);
  };
  // Linked serially, in frame order.
  hooks.consume = [&](Frame& frame, const FeatureTable& ft) {
    ++frames_read;
    if (ft.dropped_by_minmass > ft.size_rows()) ++frames_minmass_halved;
    const std::vector<long long> ids = linker.link(frame.index, ft.x, ft.y);
    annotator.add(frame, ft, ids, config.locate.diameter_px);
    append_rows(table, frame.index, ft, ids);
    bar.tick();
  };
  const std::size_t most_ahead = detail::run_frame_pipeline(source, threads, hooks);
  bar.finish();
  annotator.finish();
  if (table.rows() == 0) throw no_features_error(frames, frames_read, config);
  JobNotes notes = job_notes(source, frames, config, frames_read, frames_minmass_halved);
  table.u.resize(table.rows());
  table.v.resize(table.rows());
  compute_track_velocities(table, config.velocity.frame_span);
  table.sort();
  if (summary) {
    *summary = summarize(table);
    summary->most_frames_ahead = most_ahead;
    summary->notes = std::move(notes.notes);
    summary->warnings = std::move(notes.warnings);
  }
  return table;
}

}  // namespace grainflow::tracking
