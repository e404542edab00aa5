// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/sim_analyses.hpp"

#include <H5Cpp.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <optional>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/nscd/scenario.hpp"

namespace grainflow::pipeline {
namespace fs = std::filesystem;

namespace {

/// Accumulates ⟨|v_z|⟩ per z-plane over the steady frames.
struct VPerpSum {
  std::vector<double> sum;
  std::vector<long long> n;
  void add(const SimFrame& f, double bin_mm, double half_width_mm, double depth_mm) {
    const double y_min = f.punch_bottom_y_mm - depth_mm;
    for (std::size_t i = 0; 3 * i + 2 < f.position_mm.size(); ++i) {
      const double x = f.position_mm[3 * i], y = f.position_mm[3 * i + 1], z = f.position_mm[3 * i + 2];
      if (std::abs(x) > half_width_mm || y < y_min) continue;
      const long k = std::clamp(long(std::floor(z / bin_mm)), 0L, long(sum.size()) - 1);
      sum[std::size_t(k)] += std::abs(f.velocity_mm_s[3 * i + 2]);
      ++n[std::size_t(k)];
    }
  }
};

/// Accumulates ⟨|Δz|⟩ / Δt per z-plane between consecutive frames (plane of the later frame, same region).
struct VPerpFrameSum {
  std::vector<double> sum;
  std::vector<long long> n;
  void add(const SimFrame& before, const SimFrame& f, double bin_mm, double half_width_mm, double depth_mm,
           double period_mm) {
    const double dt = f.time_s - before.time_s;
    if (!(dt > 0)) return;
    const double y_min = f.punch_bottom_y_mm - depth_mm;
    for (std::size_t i = 0; 3 * i + 2 < f.position_mm.size(); ++i) {
      const double x = f.position_mm[3 * i], y = f.position_mm[3 * i + 1], z = f.position_mm[3 * i + 2];
      if (std::abs(x) > half_width_mm || y < y_min) continue;
      double dz = z - before.position_mm[3 * i + 2];
      if (period_mm > 0) dz -= period_mm * std::round(dz / period_mm);  // the nearest image across the period
      const long k = std::clamp(long(std::floor(z / bin_mm)), 0L, long(sum.size()) - 1);
      sum[std::size_t(k)] += std::abs(dz) / dt;
      ++n[std::size_t(k)];
    }
  }
};

/// Highest sphere top per x bin.
std::vector<double> surface_heights(const SimFrame& f, const std::vector<double>& radius, double x0_mm, double bin_mm,
                                    std::size_t bins) {
  std::vector<double> top(bins, -std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < radius.size(); ++i) {
    const long k = long(std::floor((f.position_mm[3 * i] - x0_mm) / bin_mm));
    if (k < 0 || k >= long(bins)) continue;
    top[std::size_t(k)] = std::max(top[std::size_t(k)], f.position_mm[3 * i + 1] + radius[i]);
  }
  for (double& t : top)
    if (!std::isfinite(t)) t = kNaN;
  return top;
}

/// Slope b of the least-squares line x = a + b·y.
double slope_x_on_y(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), syy += (y[i] - my) * (y[i] - my);
  return syy > 0 ? sxy / syy : 0.0;
}

ColumnTrace trace_column(const SimFrame& first, const SimFrame& last, const SimAnalyses& a, const SimAnalysisParams& p,
                         const fs::path& sim_h5) {
  const double d = a.diameter_mm, xc = p.column_x_D * 0.5 * a.punch_width_mm, zc = 0.5 * a.thickness_mm;
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; 3 * i + 2 < first.position_mm.size(); ++i)
    if (std::abs(first.position_mm[3 * i] - xc) < p.column_half_width_d * d &&
        std::abs(first.position_mm[3 * i + 2] - zc) < 0.5 * p.column_slab_d * d && first.position_mm[3 * i + 1] < 0)
      ids.push_back(i);
  if (ids.size() < 3)
    throw InputError("'" + sim_h5.string() + "': only " + std::to_string(ids.size()) +
                     " spheres in the column at x = " + std::to_string(xc) + " mm, z = " + std::to_string(zc) +
                     " mm; the column analysis needs 3");
  std::sort(ids.begin(), ids.end(),
            [&](std::size_t i, std::size_t j) { return first.position_mm[3 * i + 1] > first.position_mm[3 * j + 1]; });
  ColumnTrace c;
  for (std::size_t i : ids) {
    c.start_x_mm.push_back(first.position_mm[3 * i]), c.start_y_mm.push_back(first.position_mm[3 * i + 1]);
    c.end_x_mm.push_back(last.position_mm[3 * i]), c.end_y_mm.push_back(last.position_mm[3 * i + 1]);
    const double dx = std::abs(last.position_mm[3 * i] - first.position_mm[3 * i]);
    if (dx > c.max_lateral_mm) c.max_lateral_mm = dx, c.max_lateral_y_mm = first.position_mm[3 * i + 1];
  }
  c.start_tilt_deg = std::atan(slope_x_on_y(c.start_x_mm, c.start_y_mm)) * 180.0 / M_PI;
  c.end_tilt_deg = std::atan(slope_x_on_y(c.end_x_mm, c.end_y_mm)) * 180.0 / M_PI;
  return c;
}

SurfaceProfile surface_profile(const SimFrame& first, const SimFrame& last, const SimInfo& info, const SimAnalyses& a,
                               const SimAnalysisParams& p) {
  const double bin = p.surface_bin_d * a.diameter_mm, x0 = -0.5 * info.box_length_mm;
  const auto bins = std::size_t(std::max(1.0, std::ceil(info.box_length_mm / bin)));
  SurfaceProfile s;
  s.start_y_mm = surface_heights(first, info.radius_mm, x0, bin, bins);
  s.end_y_mm = surface_heights(last, info.radius_mm, x0, bin, bins);
  s.pileup_mm = -std::numeric_limits<double>::infinity();
  const double D = 0.5 * a.punch_width_mm;
  for (std::size_t k = 0; k < bins; ++k) {
    const double xl = x0 + double(k) * bin;
    s.x_mm.push_back(xl + 0.5 * bin);
    // Only bins wholly beside the punch: under it the surface is the punch face.
    if (!(xl >= D || xl + bin <= -D)) continue;
    const double rise = s.end_y_mm[k] - s.start_y_mm[k];
    if (std::isfinite(rise) && rise > s.pileup_mm) s.pileup_mm = rise, s.pileup_x_mm = s.x_mm.back();
  }
  if (!std::isfinite(s.pileup_mm)) s.pileup_mm = kNaN;  // no bin beside the punch holds spheres at both frames
  return s;
}
/// Mean |r(last) − r(first)| / (t_last − t_first) of the spheres in the floor band at `first`: the net flow,
/// which the rattling of a static bed does not give. NaN when the steady part is a single frame.
double net_floor_speed(const SimFrame& first, const SimFrame& last, const SimAnalyses& a, const SimAnalysisParams& p) {
  const double dt = last.time_s - first.time_s;
  if (!(dt > 0)) return kNaN;
  double sum = 0;
  long long n = 0;
  for (std::size_t i = 0; 3 * i + 2 < first.position_mm.size(); ++i) {
    if (first.position_mm[3 * i + 1] - a.floor.floor_y_mm >= p.floor_band_d * a.diameter_mm) continue;
    sum += std::hypot(last.position_mm[3 * i] - first.position_mm[3 * i],
                      last.position_mm[3 * i + 1] - first.position_mm[3 * i + 1],
                      last.position_mm[3 * i + 2] - first.position_mm[3 * i + 2]);
    ++n;
  }
  return n ? sum / double(n) / dt : kNaN;
}
}  // namespace

SimAnalyses analyse_sim(const fs::path& sim_h5, const SimAnalysisParams& p) {
  const SimReader reader(sim_h5);
  const SimInfo& info = reader.info();
  const std::size_t nf = reader.frame_count();
  if (nf < 2)
    throw InputError("'" + sim_h5.string() + "' has " + std::to_string(nf) + " frames; the 3D analyses need 2");
  SimAnalyses a;
  a.punch_speed_mm_s = std::abs(info.punch_speed_mm_s);
  a.punch_width_mm = info.punch_width_mm;
  a.thickness_mm = info.box_thickness_mm;
  a.diameter_mm = 2 * std::accumulate(info.radius_mm.begin(), info.radius_mm.end(), 0.0) / double(info.particle_count);
  a.periodic_z =
      nscd::scenario_from_string(info.scenario_yaml, sim_h5.string() + " /parameters/scenario").box.periodic_z;
  if (!(a.punch_speed_mm_s > 0)) throw InputError("'" + sim_h5.string() + "' has no punch speed");
  const SimFrame first = reader.frame(0), last = reader.frame(nf - 1);
  a.final_penetration_mm = -last.punch_bottom_y_mm;
  const double from_mm = p.steady_from_fraction * a.final_penetration_mm, d = a.diameter_mm;
  const double D = 0.5 * a.punch_width_mm;

  VPerpSum vp;
  VPerpFrameSum vpf;
  const double zbin = p.z_bin_d * d;
  const auto zbins = std::size_t(std::max(1.0, std::round(a.thickness_mm / zbin)));
  vp.sum.assign(zbins, 0.0), vp.n.assign(zbins, 0);
  vpf.sum.assign(zbins, 0.0), vpf.n.assign(zbins, 0);
  std::optional<SimFrame> previous;
  a.floor.floor_y_mm = read_floor_y_mm(sim_h5);
  double floor_sum = 0;
  std::optional<SimFrame> steady_first;
  for (std::size_t k = 0; k < nf; ++k) {
    check_interrupted();
    SimFrame f = k + 1 == nf ? last : reader.frame(k);
    if (-f.punch_bottom_y_mm < from_mm) {
      previous = std::move(f);
      continue;
    }
    if (!steady_first) steady_first = f;
    ++a.v_perp.frames;
    vp.add(f, a.thickness_mm / double(zbins), p.region_half_width_D * D, p.region_depth_D * D);
    if (previous)
      vpf.add(*previous, f, a.thickness_mm / double(zbins), p.region_half_width_D * D, p.region_depth_D * D,
              a.periodic_z ? a.thickness_mm : 0.0);
    for (std::size_t i = 0; i < info.particle_count; ++i) {
      if (f.position_mm[3 * i + 1] - a.floor.floor_y_mm >= p.floor_band_d * d) continue;
      floor_sum += std::hypot(f.velocity_mm_s[3 * i], f.velocity_mm_s[3 * i + 1], f.velocity_mm_s[3 * i + 2]);
      ++a.floor.samples;
    }
    previous = std::move(f);
  }
  if (a.v_perp.frames == 0)
    throw InputError("'" + sim_h5.string() + "' has no frame past " + std::to_string(from_mm) + " mm of penetration");
  if (a.floor.samples == 0)
    throw InputError("'" + sim_h5.string() + "': no sphere within " + std::to_string(p.floor_band_d) +
                     " d of the floor at y = " + std::to_string(a.floor.floor_y_mm) + " mm");
  a.floor.mean_speed_over_vp = floor_sum / double(a.floor.samples) / a.punch_speed_mm_s;
  a.floor.net_speed_over_vp = net_floor_speed(*steady_first, last, a, p) / a.punch_speed_mm_s;

  a.v_perp.peak_over_vp = -1;
  for (std::size_t k = 0; k < zbins; ++k) {
    a.v_perp.z_mm.push_back((double(k) + 0.5) * a.thickness_mm / double(zbins));
    a.v_perp.samples.push_back(vp.n[k]);
    const double v = vp.n[k] > 0 ? vp.sum[k] / double(vp.n[k]) / a.punch_speed_mm_s : kNaN;
    a.v_perp.mean_abs_vz_over_vp.push_back(v);
    if (std::isfinite(v) && v > a.v_perp.peak_over_vp)
      a.v_perp.peak_over_vp = v, a.v_perp.peak_z_mm = a.v_perp.z_mm.back();
    const double vf = vpf.n[k] > 0 ? vpf.sum[k] / double(vpf.n[k]) / a.punch_speed_mm_s : kNaN;
    a.v_perp.frame_abs_dz_dt_over_vp.push_back(vf);
    if (std::isfinite(vf) && !(vf <= a.v_perp.frame_peak_over_vp))
      a.v_perp.frame_peak_over_vp = vf, a.v_perp.frame_peak_z_mm = a.v_perp.z_mm.back();
  }
  if (a.v_perp.frame_peak_over_vp == 0 && std::none_of(vpf.n.begin(), vpf.n.end(), [](long long n) { return n > 0; }))
    a.v_perp.frame_peak_over_vp = a.v_perp.frame_peak_z_mm = kNaN;  // one frame: no displacement to measure
  if (a.v_perp.peak_over_vp < 0)
    throw InputError("'" + sim_h5.string() + "': no sphere in the flow region for the v⊥ profile");
  a.surface = surface_profile(first, last, info, a, p);
  a.column = trace_column(first, last, a, p, sim_h5);
  return a;
}

void write_sim_analyses(const SimAnalyses& a, const fs::path& json_path) {
  nlohmann::ordered_json j;
  j["punch_speed_mm_s"] = a.punch_speed_mm_s, j["punch_width_mm"] = a.punch_width_mm;
  j["diameter_mm"] = a.diameter_mm, j["final_penetration_mm"] = a.final_penetration_mm;
  j["periodic_z"] = a.periodic_z, j["thickness_mm"] = a.thickness_mm;
  j["v_perp"] = {{"z_mm", a.v_perp.z_mm},
                 {"mean_abs_vz_over_vp", a.v_perp.mean_abs_vz_over_vp},
                 {"samples", a.v_perp.samples},
                 {"peak_over_vp", a.v_perp.peak_over_vp},
                 {"peak_z_mm", a.v_perp.peak_z_mm},
                 {"frames", a.v_perp.frames},
                 {"frame_abs_dz_dt_over_vp", a.v_perp.frame_abs_dz_dt_over_vp},
                 {"frame_peak_over_vp", a.v_perp.frame_peak_over_vp},
                 {"frame_peak_z_mm", a.v_perp.frame_peak_z_mm}};
  j["surface"] = {{"x_mm", a.surface.x_mm},
                  {"start_y_mm", a.surface.start_y_mm},
                  {"end_y_mm", a.surface.end_y_mm},
                  {"pileup_mm", a.surface.pileup_mm},
                  {"pileup_x_mm", a.surface.pileup_x_mm}};
  j["column"] = {{"start_x_mm", a.column.start_x_mm},
                 {"start_y_mm", a.column.start_y_mm},
                 {"end_x_mm", a.column.end_x_mm},
                 {"end_y_mm", a.column.end_y_mm},
                 {"start_tilt_deg", a.column.start_tilt_deg},
                 {"end_tilt_deg", a.column.end_tilt_deg},
                 {"max_lateral_mm", a.column.max_lateral_mm},
                 {"max_lateral_y_mm", a.column.max_lateral_y_mm}};
  j["floor"] = {{"floor_y_mm", a.floor.floor_y_mm},
                {"mean_speed_over_vp", a.floor.mean_speed_over_vp},
                {"net_speed_over_vp", a.floor.net_speed_over_vp},
                {"samples", a.floor.samples}};
  AtomicOutput out(json_path);
  {
    std::ofstream f(out.temp_path());
    f << j.dump(1) << "\n";
    if (!f) throw InputError("cannot write '" + json_path.string() + "'");
  }
  out.commit();
}

namespace {
/// JSON null (a NaN written by nlohmann) reads back as NaN.
double num(const nlohmann::json& j) { return j.is_null() ? kNaN : j.get<double>(); }
std::vector<double> nums(const nlohmann::json& j) {
  std::vector<double> v;
  for (const auto& e : j) v.push_back(num(e));
  return v;
}
}  // namespace

SimAnalyses read_sim_analyses(const fs::path& json_path) {
  std::ifstream in(json_path);
  if (!in) throw InputError("cannot read '" + json_path.string() + "'");
  try {
    const auto j = nlohmann::json::parse(in);
    SimAnalyses a;
    a.punch_speed_mm_s = num(j.at("punch_speed_mm_s")), a.punch_width_mm = num(j.at("punch_width_mm"));
    a.diameter_mm = num(j.at("diameter_mm")), a.final_penetration_mm = num(j.at("final_penetration_mm"));
    a.periodic_z = j.at("periodic_z").get<bool>(), a.thickness_mm = num(j.at("thickness_mm"));
    const auto& v = j.at("v_perp");
    a.v_perp.z_mm = nums(v.at("z_mm")), a.v_perp.mean_abs_vz_over_vp = nums(v.at("mean_abs_vz_over_vp"));
    a.v_perp.samples = v.at("samples").get<std::vector<long long>>();
    a.v_perp.peak_over_vp = num(v.at("peak_over_vp")), a.v_perp.peak_z_mm = num(v.at("peak_z_mm"));
    a.v_perp.frames = v.at("frames").get<std::size_t>();
    a.v_perp.frame_abs_dz_dt_over_vp = nums(v.at("frame_abs_dz_dt_over_vp"));
    a.v_perp.frame_peak_over_vp = num(v.at("frame_peak_over_vp"));
    a.v_perp.frame_peak_z_mm = num(v.at("frame_peak_z_mm"));
    const auto& s = j.at("surface");
    a.surface.x_mm = nums(s.at("x_mm")), a.surface.start_y_mm = nums(s.at("start_y_mm"));
    a.surface.end_y_mm = nums(s.at("end_y_mm"));
    a.surface.pileup_mm = num(s.at("pileup_mm")), a.surface.pileup_x_mm = num(s.at("pileup_x_mm"));
    const auto& c = j.at("column");
    a.column.start_x_mm = nums(c.at("start_x_mm")), a.column.start_y_mm = nums(c.at("start_y_mm"));
    a.column.end_x_mm = nums(c.at("end_x_mm")), a.column.end_y_mm = nums(c.at("end_y_mm"));
    a.column.start_tilt_deg = num(c.at("start_tilt_deg")), a.column.end_tilt_deg = num(c.at("end_tilt_deg"));
    a.column.max_lateral_mm = num(c.at("max_lateral_mm")), a.column.max_lateral_y_mm = num(c.at("max_lateral_y_mm"));
    const auto& fl = j.at("floor");
    a.floor.floor_y_mm = num(fl.at("floor_y_mm")), a.floor.mean_speed_over_vp = num(fl.at("mean_speed_over_vp"));
    a.floor.net_speed_over_vp = num(fl.at("net_speed_over_vp"));
    a.floor.samples = fl.at("samples").get<long long>();
    return a;
  } catch (const nlohmann::json::exception& e) {
    throw InputError("'" + json_path.string() + "' is not a sim_analyses.json of this version (" + e.what() +
                     "); delete it and rerun reproduce to recompute it");
  }
}

}  // namespace grainflow::pipeline
