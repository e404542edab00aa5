// SPDX-License-Identifier: MIT
// The kinematics pipeline: per frame gradients and rates, accumulated strain against the reference frame, then
// the flow features; for simulations the mid-plane slab goes through the same 2D pipeline and the 3D analyses
// are added.
#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numeric>
#include <unordered_map>

#include "frame_rows.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/parallel.hpp"
#include "grainflow/core/sim_file.hpp"
#include "grainflow/core/velocity.hpp"
#include "grainflow/kinematics/kinematics.hpp"

namespace grainflow::kinematics {
namespace {

std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Run fn(k) for k in [0, count) on `threads` workers; the calling thread draws the progress bar and polls for
// interrupts (an interrupt stops the workers and is rethrown here). Work items write disjoint outputs, so the
// result does not depend on the thread count.
void parallel_frames(std::size_t count, int threads, ProgressBar& bar, const std::function<void(std::size_t)>& fn) {
  ParallelHooks hooks;
  hooks.progress = [&bar](std::size_t done) { bar.set(done); };
  hooks.stop_on_interrupt = true;
  parallel_for(count, threads, fn, hooks);
}

// Gradients, rates (scaled to 1/s by rate_scale) and accumulated strain of every row of `t` (sorted by frame).
void fill_kinematics(FieldsTable& t, double diameter, double rate_scale, bool y_down, const KinematicsParams& params,
                     const RunOptions& run) {
  const auto frames = frame_rows(t);
  const int threads = resolve_threads(run);
  {
    ProgressBar bar("gradients", frames.size(), !run.quiet);
    parallel_frames(frames.size(), threads, bar, [&](std::size_t k) {
      const auto& f = frames[k];
      const std::size_t n = f.end - f.begin;
      auto sub = [&](const std::vector<double>& c) { return std::span<const double>(c.data() + f.begin, n); };
      const auto g = compute_gradients(sub(t.x), sub(t.y), sub(t.u), sub(t.v), params.gradients, diameter);
      for (std::size_t i = 0; i < n; ++i) {
        const std::size_t r = f.begin + i;
        t.flags[r] |= g.flags[i];
        if (g.flags[i] & kGradientInvalidMask) continue;
        t.dudx[r] = g.dudx[i] * rate_scale, t.dudy[r] = g.dudy[i] * rate_scale;
        t.dvdx[r] = g.dvdx[i] * rate_scale, t.dvdy[r] = g.dvdy[i] * rate_scale;
        const Rates rt = rates_from_gradient(t.dudx[r], t.dudy[r], t.dvdx[r], t.dvdy[r], y_down);
        t.vorticity[r] = rt.vorticity, t.exx[r] = rt.exx, t.eyy[r] = rt.eyy, t.exy[r] = rt.exy;
        t.strain_rate_invariant[r] = rt.strain_rate_invariant;
      }
    });
    bar.finish();
  }
  // Accumulated strain: reference = the first frame, or the frame lag_frames earlier (flagged if absent).
  std::unordered_map<long long, std::size_t> frame_index;
  for (std::size_t k = 0; k < frames.size(); ++k) frame_index.emplace(frames[k].frame, k);
  ProgressBar bar("strain", frames.size(), !run.quiet);
  parallel_frames(frames.size(), threads, bar, [&](std::size_t k) {
    const auto& f = frames[k];
    const std::size_t n = f.end - f.begin;
    const bool lag = params.strain.reference == StrainReference::lag;
    const auto ref_it = lag ? frame_index.find(f.frame - params.strain.lag_frames) : frame_index.find(frames[0].frame);
    std::vector<double> ref(2 * n, NAN), cur(2 * n);
    if (ref_it != frame_index.end()) {
      const auto& rf = frames[ref_it->second];
      std::unordered_map<long long, std::size_t> row_of;
      for (std::size_t r = rf.begin; r < rf.end; ++r)
        if (t.particle[r] >= 0) row_of.emplace(t.particle[r], r);
      for (std::size_t i = 0; i < n; ++i) {
        const auto it = t.particle[f.begin + i] >= 0 ? row_of.find(t.particle[f.begin + i]) : row_of.end();
        if (it != row_of.end()) ref[2 * i] = t.x[it->second], ref[2 * i + 1] = t.y[it->second];
      }
    }
    for (std::size_t i = 0; i < n; ++i) cur[2 * i] = t.x[f.begin + i], cur[2 * i + 1] = t.y[f.begin + i];
    const auto s = compute_strain(2, ref, cur, params.strain, diameter, 1);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t r = f.begin + i;
      t.flags[r] |= s[i].flags;
      t.eta[r] = s[i].eta, t.d2min[r] = s[i].d2min;
    }
  });
  bar.finish();
}

void add_features(Fields& out, const PunchFrame& punch, const KinematicsParams& params) {
  const double d = out.meta.diameter;
  out.stagnation = find_stagnation_zones(out.particles, params.stagnation, punch, d, &out.warnings);
  out.theta = average_theta(out.stagnation, params.stagnation);
  out.vortices = find_vortex_centres(out.particles, params.vortices, params.stagnation, punch, d,
                                     params.gradients.max_edge_d, params.gradients.max_circumradius_d);
  out.layers = layer_profiles(out.particles, params.layers, punch, d);
}

Frame3d view(const SimFrame& f) { return {f.position_mm, f.velocity_mm_s}; }
}  // namespace

PunchFrame camera_punch_frame(const KinematicsParams& params, const TrackTable& tracks) {
  if (params.geometry.punch_bottom_px.size() != 2)
    throw InputError(
        "geometry.punch_bottom_px is not set: give [x, y], the pixel of the midpoint of the punch's bottom face");
  PunchFrame punch;
  punch.centre_x = params.geometry.punch_bottom_px[0];
  punch.bottom_y = params.geometry.punch_bottom_px[1];
  punch.start_frame = params.geometry.start_frame;
  punch.half_width = params.punch.width_mm / 2 / tracks.pixel_size_mm;
  punch.y_down = true;
  punch.frame_interval_s = 1.0 / tracks.fps;
  punch.data_per_mm = 1.0 / tracks.pixel_size_mm;
  punch.punch_speed_mm_s = tracks.punch_speed_mm_s > 0 ? tracks.punch_speed_mm_s : params.punch.speed_mm_s;
  // In the lab frame the punch moves down the image (y grows) at its speed.
  punch.bottom_velocity_per_frame =
      params.geometry.frame == ReferenceFrame::lab ? punch.punch_speed_mm_s / tracks.pixel_size_mm / tracks.fps : 0.0;
  return punch;
}

Fields compute_fields(const TrackTable& tracks_in, const KinematicsParams& params, const RunOptions& run) {
  tracks_in.check_consistent();
  if (tracks_in.rows() == 0) throw InputError("the tracks contain no rows: nothing to analyse");
  if (!(tracks_in.pixel_size_mm > 0) || !(tracks_in.fps > 0))
    throw InputError("the tracks' pixel_size_mm and fps must be > 0 (set camera: {pixel_size_mm, fps})");
  TrackTable tracks = tracks_in;
  std::vector<std::string> warnings;
  auto finite_u = [&] {
    return std::any_of(tracks.u.begin(), tracks.u.end(), [](double u) { return std::isfinite(u); });
  };
  if (!finite_u()) {
    compute_track_velocities(tracks, params.velocity.frame_span);
    // The stagnation zone needs positions only, so this is not fatal; the rates are.
    if (!finite_u())
      warnings.push_back("no track is long enough for a velocity over velocity.frame_span = " +
                         std::to_string(params.velocity.frame_span) +
                         " frames, so no gradient, vorticity or strain rate is computed (tracks must span 2x it); "
                         "lower velocity.frame_span");
  }
  tracks.sort();

  Fields out;
  out.meta.position_unit = "px";
  out.meta.velocity_unit = "px/frame";
  out.meta.y_down = true;
  out.meta.diameter = params.gradients.diameter_px;
  out.meta.pixel_size_mm = tracks.pixel_size_mm;
  out.meta.fps = tracks.fps;
  out.meta.punch_speed_mm_s = tracks.punch_speed_mm_s;
  out.meta.punch_width_mm = params.punch.width_mm;
  out.meta.config = params.effective_yaml;
  out.warnings = std::move(warnings);
  FieldsTable& t = out.particles;
  for (std::size_t i = 0; i < tracks.rows(); ++i)
    t.push_back(tracks.frame[i], tracks.particle[i], tracks.x[i], tracks.y[i], tracks.u[i], tracks.v[i]);
  fill_kinematics(t, params.gradients.diameter_px, tracks.fps, true, params, run);

  if (params.geometry.punch_bottom_px.size() == 2) {
    const PunchFrame punch = camera_punch_frame(params, tracks);
    add_features(out, punch, params);
  } else {
    out.warnings.push_back(
        "geometry.punch_bottom_px is not set: the stagnation zone, θ, the vortex centres and the layer profiles "
        "are not computed; set it to [x, y], the pixel of the midpoint of the punch's bottom face");
  }
  return out;
}

Fields compute_fields_sim(const std::filesystem::path& sim_h5, const KinematicsParams& params, const RunOptions& run) {
  const SimReader reader(sim_h5);
  return compute_fields_frames(reader, sim_h5.string(), params, run);
}

std::unique_ptr<SimFrames> open_simulation(const std::filesystem::path& path, const KinematicsParams& params) {
  const SimFileKind kind = detect_sim_file(path);
  if (kind == SimFileKind::grainflow_sim) return std::make_unique<SimReader>(path);
  if (kind == SimFileKind::none)
    throw InputError("'" + path.string() +
                     "' is not a simulation (sim.h5, H5MD with /particles, or a LAMMPS/LIGGGHTS "
                     "dump starting with ITEM: TIMESTEP)");
  if (!params.foreign_given)
    throw InputError("'" + path.string() +
                     "' is another code's simulation: give a `foreign` block in -c (length_unit, "
                     "timestep, punch, ...; docs/kinematics.md \"Foreign simulations\")");
  return open_foreign_sim(path, params.foreign);
}

Fields compute_fields_frames(const SimFrames& reader, const std::string& source, const KinematicsParams& params,
                             const RunOptions& run) {
  const std::filesystem::path sim_h5 = source;
  const auto& info = reader.info();
  const std::size_t nf = reader.frame_count();
  if (nf == 0) throw InputError("'" + sim_h5.string() + "' has no frames");
  if (info.radius_mm.empty()) throw InputError("'" + sim_h5.string() + "' has no particles");
  const double d = 2 * std::accumulate(info.radius_mm.begin(), info.radius_mm.end(), 0.0) /
                   static_cast<double>(info.radius_mm.size());
  Fields out;
  out.meta.source = sim_h5.string();
  out.meta.position_unit = "mm";
  out.meta.velocity_unit = "mm/s";
  out.meta.y_down = false;
  out.meta.diameter = d;
  out.meta.punch_speed_mm_s = info.punch_speed_mm_s;
  out.meta.punch_width_mm = info.punch_width_mm > 0 ? info.punch_width_mm : params.punch.width_mm;
  out.meta.pixel_size_mm = 1.0;
  out.meta.config = params.effective_yaml;
  out.has_3d = true;
  const double z_mid = 0.5 * info.box_thickness_mm, slab = params.slab3d.slab_width_d * d;

  SimFrame first, last;
  FieldsTable& t = out.particles;
  for (std::size_t k = 0; k < nf; ++k) {
    check_interrupted();
    SimFrame f = reader.frame(k);
    if (f.position_mm.size() != 3 * info.particle_count || f.velocity_mm_s.size() != 3 * info.particle_count)
      throw InputError("'" + sim_h5.string() + "' frame " + std::to_string(k) + " has the wrong particle count");
    for (std::size_t i : slab_particles(view(f), z_mid, slab))
      t.push_back(static_cast<long long>(k), static_cast<long long>(i), f.position_mm[3 * i], f.position_mm[3 * i + 1],
                  f.velocity_mm_s[3 * i], f.velocity_mm_s[3 * i + 1]);
    if (k == 0) first = f;
    if (k + 1 == nf) last = std::move(f);
  }
  const double dt = nf > 1 ? (last.time_s - first.time_s) / static_cast<double>(nf - 1) : 1.0;
  out.meta.fps = dt > 0 ? 1.0 / dt : 1.0;
  fill_kinematics(t, d, 1.0, false, params, run);  // mm/s over mm: already 1/s

  PunchFrame punch;
  punch.centre_x = 0;
  punch.bottom_y = first.punch_bottom_y_mm;
  punch.half_width = out.meta.punch_width_mm / 2;
  punch.y_down = false;
  punch.frame_interval_s = dt > 0 ? dt : 1.0;
  punch.punch_speed_mm_s = info.punch_speed_mm_s;
  punch.bottom_velocity_per_frame =
      nf > 1 ? (last.punch_bottom_y_mm - first.punch_bottom_y_mm) / static_cast<double>(nf - 1) : 0.0;
  // Indentation starts where the bottom face passes y = 0 (the initial free surface).
  punch.start_frame = punch.bottom_velocity_per_frame < 0
                          ? std::llround(-first.punch_bottom_y_mm / punch.bottom_velocity_per_frame)
                          : 0;
  add_features(out, punch, params);

  const Frame3d f0 = view(first), f1 = view(last);
  out.vz = vz_profile(f1, info.box_thickness_mm, params.slab3d.z_bin_d * d, info.punch_speed_mm_s);
  out.surface_layer = free_surface_layer(f0, f1, params.slab3d.surface_layer_d * d);
  const auto slab0 = slab_particles(f0, z_mid, slab);
  out.column = punch_column(f0, f1, slab0, params.slab3d.column_half_width_d * d);
  const double px = params.slab3d.plane_point_mm.size() == 2 ? params.slab3d.plane_point_mm[0] : punch.half_width;
  const double py = params.slab3d.plane_point_mm.size() == 2 ? params.slab3d.plane_point_mm[1] : 0.0;
  out.plane =
      tilted_plane(f1, px, py, params.slab3d.plane_angle_deg * M_PI / 180.0, 0.5 * params.slab3d.plane_width_d * d);
  // 3D accumulated strain of every particle, last frame against the first.
  StrainParams strain3d = params.strain;
  strain3d.min_neighbours = std::max(strain3d.min_neighbours, 3);
  const auto s3 = compute_strain(3, first.position_mm, last.position_mm, strain3d, d, resolve_threads(run));
  for (std::size_t i = 0; i < s3.size(); ++i) {
    out.strain3d.particle.push_back(static_cast<long long>(i));
    out.strain3d.eta.push_back(s3[i].eta);
    out.strain3d.d2min.push_back(s3[i].d2min);
    out.strain3d.flags.push_back(s3[i].flags);
  }
  return out;
}

std::string summary_line(const Fields& f) {
  const FieldsTable& t = f.particles;
  std::size_t valid = 0;
  for (const std::uint32_t flag : t.flags) valid += (flag & kGradientInvalidMask) == 0;
  const std::size_t frames = frame_rows(t).size();
  std::size_t zones = 0;
  double lo = INFINITY, hi = -INFINITY;
  for (const StagnationWindow& w : f.stagnation) {
    if (!w.valid) continue;
    zones += w.stationary > 0;
    lo = std::min(lo, w.theta_deg), hi = std::max(hi, w.theta_deg);
  }
  char buf[320];
  std::snprintf(buf, sizeof buf, "%zu particle-frames in %zu frames, %zu with gradients; ", t.rows(), frames, valid);
  std::string s = buf;
  if (f.stagnation.empty()) return s + "no stagnation analysis";
  std::snprintf(buf, sizeof buf, "stagnation zone in %zu of %zu windows", zones, f.stagnation.size());
  s += buf;
  if (lo <= hi) {
    std::snprintf(buf, sizeof buf, ", θ %.1f–%.1f°", lo, hi);
    s += buf;
  }
  return s;
}

namespace {
void probe_sim_h5_kind(const std::string& path) { (void)is_sim_h5(path); }
}  // namespace

bool is_sim_h5(const std::filesystem::path& path) {
  h5::silence_errors();
  try {
    if (!std::filesystem::is_regular_file(path) || !H5::H5File::isHdf5(path.string())) return false;
    // Opening the file and looking up two groups already runs libhdf5's metadata code on it.
    h5::validate_in_worker(path, probe_sim_h5_kind, "grainflow track (tracks.h5) or grainflow simulate (sim.h5)");
    const H5::H5File file = h5::open_file_for_reading(path);
    return file.nameExists("/particles") && file.nameExists("/particles/grains");
  } catch (const H5::Exception&) {
    return false;
  }
}

TrackTable read_tracks_any(const std::filesystem::path& path, const KinematicsParams& params,
                           std::vector<std::string>* warnings) {
  if (!std::filesystem::exists(path)) throw InputError("tracks file '" + path.string() + "' does not exist");
  h5::silence_errors();
  bool hdf5 = false;
  try {
    hdf5 = H5::H5File::isHdf5(path.string());
  } catch (const H5::Exception&) {
  }
  if (hdf5) return read_tracks_h5(path);
  TrackTable t = read_tracks_csv(path);
  if (warnings && !params.camera_given)
    warnings->push_back("'" + path.string() +
                        "' is a CSV without a pixel size or frame rate: using camera.pixel_size_mm = " +
                        shortest(params.camera.pixel_size_mm) + " and camera.fps = " + shortest(params.camera.fps) +
                        " (the paper's); give a camera block in -c for your camera");
  t.pixel_size_mm = params.camera.pixel_size_mm;
  t.fps = params.camera.fps;
  t.punch_speed_mm_s = params.punch.speed_mm_s;
  return t;
}

bool is_simulation(const std::filesystem::path& path) { return detect_sim_file(path) != SimFileKind::none; }

Fields compute_fields_file(const std::filesystem::path& path, const KinematicsParams& params, const RunOptions& run) {
  if (is_sim_h5(path)) return compute_fields_sim(path, params, run);
  if (detect_sim_file(path) != SimFileKind::none) {
    const auto sim = open_simulation(path, params);
    return compute_fields_frames(*sim, path.string(), params, run);
  }
  std::vector<std::string> read_warnings;
  Fields fields = compute_fields(read_tracks_any(path, params, &read_warnings), params, run);
  fields.warnings.insert(fields.warnings.begin(), read_warnings.begin(), read_warnings.end());
  fields.meta.source = path.string();
  return fields;
}

}  // namespace grainflow::kinematics
