// SPDX-License-Identifier: MIT
// compare_runs: analysis of both sides on one grid, the figures, metrics.json and the self-contained index.html.
#include "grainflow/compare/report.hpp"
#include "grainflow/compare/html.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "figures.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/core/paper.hpp"
#include "grainflow/kinematics/kinematics.hpp"

namespace grainflow::compare {
namespace fs = std::filesystem;
using detail::SideFields;

namespace {

struct FrameRange {
  long long first = 0, last = 0;
};

FrameRange frame_range(const TrackTable& t) {
  FrameRange r{t.frame.front(), t.frame.front()};
  for (long long f : t.frame) {
    r.first = std::min(r.first, f);
    r.last = std::max(r.last, f);
  }
  return r;
}

double penetration_mm(const Side& s, double frame) {
  return s.view.start_penetration_mm + std::abs(s.tracks.punch_speed_mm_s) * frame / s.tracks.fps;
}
double frame_at(const Side& s, double penetration) {
  return (penetration - s.view.start_penetration_mm) * s.tracks.fps / std::abs(s.tracks.punch_speed_mm_s);
}

// Bounding box of the tracked positions, mm, punch frame.
void extent_mm(const Side& s, double& xlo, double& xhi, double& ylo, double& yhi) {
  xlo = ylo = std::numeric_limits<double>::infinity();
  xhi = yhi = -xlo;
  for (std::size_t r = 0; r < s.tracks.rows(); ++r) {
    if (std::isnan(s.tracks.x[r]) || std::isnan(s.tracks.y[r])) continue;
    double x, y;
    image_to_mm(s.view, s.tracks.pixel_size_mm, s.tracks.x[r], s.tracks.y[r], x, y);
    xlo = std::min(xlo, x), xhi = std::max(xhi, x), ylo = std::min(ylo, y), yhi = std::max(yhi, y);
  }
}

// gnuplot strings are single-quoted in the scripts: labels lose the characters that would end or escape them.
std::string plot_label(std::string s) {
  for (char& c : s)
    if (c == '\'' || c == '"' || c == '\\' || c == '\t' || c == '\n' || c == '\r') c = ' ';
  return s;
}

// θ(Y) of one side from kinematics' averaged windows (average_theta), Y shifted by run.yaml's
// start_penetration_mm; NaN where no window of the group had a zone.
std::vector<ThetaPoint> theta_series(const Side& s, const kinematics::Fields& k) {
  std::vector<ThetaPoint> out;
  for (const kinematics::ThetaAverage& t : k.theta)
    out.push_back(
        {t.penetration_mm + s.view.start_penetration_mm, t.windows > 0 ? t.theta_deg : kNaN, t.theta_std_deg});
  return out;
}

bool in_range(double y, double lo, double hi) { return y >= lo - 1e-9 && y <= hi + 1e-9; }

// Vortex centres of one side: mean of kinematics' valid window centres inside the common range [lo, hi] of
// penetration, in mm (X, Y are in units of the half-width the kinematics run used).
VortexCentres vortex_centres_of(const Side& s, const kinematics::Fields& k, double lo, double hi) {
  const double D = 0.5 * k.meta.punch_width_mm;
  double n[2] = {0, 0}, sx[2] = {0, 0}, sy[2] = {0, 0};
  for (const kinematics::VortexWindow& w : k.vortices) {
    if (!in_range(w.penetration_mm + s.view.start_penetration_mm, lo, hi)) continue;
    if (w.left_valid) n[0] += 1, sx[0] += w.left_X, sy[0] += w.left_Y;
    if (w.right_valid) n[1] += 1, sx[1] += w.right_X, sy[1] += w.right_Y;
  }
  VortexCentres out;
  for (int side = 0; side < 2; ++side) {
    if (n[side] == 0) continue;
    VortexCentre& c = side == 0 ? out.left : out.right;
    c.found = true;
    c.x_mm = sx[side] / n[side] * D;
    c.y_mm = sy[side] / n[side] * D;
  }
  return out;
}

// Kinematics' per-particle ω and ε̇S (Delaunay gradients) interpolated onto the common grid's cell centres with
// kinematics::interpolate_to_grid (inside the material only) and averaged over up to 20 evenly spread frames of
// [f0, f1]; they replace the grid's finite-difference ω and ε̇S (maps, layers and correlations).
void kinematics_rates_on_grid(const Side& s, const kinematics::Fields& k, long long f0, long long f1, int parity,
                              GridField& g) {
  const kinematics::FieldsTable& t = k.particles;
  std::vector<std::pair<std::size_t, std::size_t>> frames;  // row ranges of the frames in [f0, f1]
  for (std::size_t r = 0; r < t.rows();) {
    std::size_t e = r;
    while (e < t.rows() && t.frame[e] == t.frame[r]) ++e;
    if (t.frame[r] >= f0 && t.frame[r] <= f1 && (parity < 0 || (t.frame[r] & 1) == parity)) frames.push_back({r, e});
    r = e;
  }
  const std::size_t cells = std::size_t(g.nx) * std::size_t(g.ny), use = std::min<std::size_t>(20, frames.size());
  std::vector<double> sum_w(cells, 0.0), sum_e(cells, 0.0);
  std::vector<int> n_w(cells, 0), n_e(cells, 0);
  const kinematics::GradientParams filter;  // the stage's default material-triangle filter
  const double d_mm = k.meta.diameter * s.tracks.pixel_size_mm;
  for (std::size_t q = 0; q < use; ++q) {
    check_interrupted();
    const auto [r0, r1] = frames[use > 1 ? q * (frames.size() - 1) / (use - 1) : 0];
    std::vector<double> x, y, w, e;
    for (std::size_t r = r0; r < r1; ++r) {
      double xm, ym;
      image_to_mm(s.view, s.tracks.pixel_size_mm, t.x[r], t.y[r], xm, ym);
      x.push_back(xm), y.push_back(ym), w.push_back(t.vorticity[r]), e.push_back(t.strain_rate_invariant[r]);
    }
    for (int which = 0; which < 2; ++which) {
      kinematics::Grid grid;
      grid.x0 = g.x_mm(0), grid.y0 = g.y_mm(0), grid.spacing = g.cell_mm;
      grid.nx = std::size_t(g.nx), grid.ny = std::size_t(g.ny);
      grid.values.assign(cells, kNaN);
      kinematics::interpolate_to_grid(x, y, which == 0 ? w : e, filter, d_mm, grid);
      std::vector<double>& sum = which == 0 ? sum_w : sum_e;
      std::vector<int>& n = which == 0 ? n_w : n_e;
      for (std::size_t c = 0; c < cells; ++c)
        if (std::isfinite(grid.values[c])) sum[c] += grid.values[c], ++n[c];
    }
  }
  for (std::size_t c = 0; c < cells; ++c) {
    const bool data = !std::isnan(g.u_mm_s[c]);  // compare only where the velocity grid has data too
    g.vorticity[c] = data && n_w[c] ? sum_w[c] / n_w[c] : kNaN;
    g.strain_rate[c] = data && n_e[c] ? sum_e[c] / n_e[c] : kNaN;
  }
}

// Outline of the last stagnation window inside [lo, hi] with a zone: the punch's left bottom corner, the apex as
// kinematics' θ method reads it, the right bottom corner — attached to the punch face.
void zone_outline(const Side& s, const kinematics::Fields& k, double lo, double hi, std::vector<double>& xs,
                  std::vector<double>& ys) {
  xs.clear(), ys.clear();
  const double D = 0.5 * k.meta.punch_width_mm;
  for (const kinematics::StagnationWindow& w : k.stagnation) {
    if (!w.valid || w.stationary < 3 || !in_range(w.penetration_mm + s.view.start_penetration_mm, lo, hi)) continue;
    double x, y;
    image_to_mm(s.view, s.tracks.pixel_size_mm, w.apex_x, w.apex_y, x, y);
    xs = {-D, x, D}, ys = {0.0, y, 0.0};
  }
}

// θ of `series` at Y, linear between its finite points, constant beyond them; NaN without finite points.
double theta_at(const std::vector<ThetaPoint>& series, double y) {
  std::vector<ThetaPoint> pts;
  for (const ThetaPoint& p : series)
    if (!std::isnan(p.theta_deg)) pts.push_back(p);
  if (pts.empty()) return kNaN;
  if (y <= pts.front().penetration_mm) return pts.front().theta_deg;
  if (y >= pts.back().penetration_mm) return pts.back().theta_deg;
  for (std::size_t i = 1; i < pts.size(); ++i) {
    if (y <= pts[i].penetration_mm) {
      const double w = (y - pts[i - 1].penetration_mm) / (pts[i].penetration_mm - pts[i - 1].penetration_mm);
      return (1.0 - w) * pts[i - 1].theta_deg + w * pts[i].theta_deg;
    }
  }
  return pts.back().theta_deg;
}

double offset_d(const VortexCentre& a, const VortexCentre& b, double d) {
  return a.found && b.found ? std::hypot(a.x_mm - b.x_mm, a.y_mm - b.y_mm) / d : kNaN;
}

// ---- output helpers ----------------------------------------------------------------------------------------

nlohmann::ordered_json json_vortex(const VortexCentre& c) {
  if (!c.found) return nullptr;
  return {{"x_mm", c.x_mm}, {"y_mm", c.y_mm}};
}

nlohmann::ordered_json json_fields(const FieldMetrics& f) {
  return {{"cells", f.cells},
          {"rms_velocity_difference_over_vp", f.rms_velocity_difference},
          {"vorticity_correlation", f.vorticity_correlation},
          {"strain_rate_correlation", f.strain_rate_correlation}};
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string fmt(double v, int digits = 3) {
  if (std::isnan(v)) return "–";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// metrics.json, schema 2: every number of the report, the configuration that produced it, NaN as null.
std::string metrics_json(const Metrics& m, const Side& e, const Side& s, const CompareParams& p) {
  using json = nlohmann::ordered_json;
  auto series = [](const std::vector<ThetaPoint>& t, auto member) {
    json a = json::array();
    for (const ThetaPoint& x : t) a.push_back(x.*member);
    return a;
  };
  json j;
  j["schema_version"] = 2;
  j["grainflow"] = "compare";
  j["experiment"] = {
      {"label", e.label}, {"source", e.source.string()}, {"punch_speed_mm_s", m.punch_speed_experiment_mm_s}};
  j["simulation"] = {
      {"label", s.label}, {"source", s.source.string()}, {"punch_speed_mm_s", m.punch_speed_simulation_mm_s}};
  j["friction"] = m.friction > 0 ? json(m.friction) : json(nullptr);
  j["common_penetration_mm"] = {m.common_penetration_from_mm, m.common_penetration_to_mm};
  j["stagnation"] = {{"method", kinematics::theta_method_name(p.stagnation.method)},
                     {"window_mm", p.stagnation.window_mm},
                     {"windows", p.stagnation.windows},
                     {"stationary_fraction", p.stagnation.stationary_fraction},
                     {"depth_D", p.stagnation.depth_D}};
  j["theta"] = {{"experiment_Y_mm", series(m.theta_experiment, &ThetaPoint::penetration_mm)},
                {"experiment_deg", series(m.theta_experiment, &ThetaPoint::theta_deg)},
                {"experiment_sd_deg", series(m.theta_experiment, &ThetaPoint::theta_sd_deg)},
                {"simulation_Y_mm", series(m.theta_simulation, &ThetaPoint::penetration_mm)},
                {"simulation_deg", series(m.theta_simulation, &ThetaPoint::theta_deg)},
                {"simulation_sd_deg", series(m.theta_simulation, &ThetaPoint::theta_sd_deg)},
                {"difference_Y_mm", m.theta_difference_penetration_mm},
                {"difference_deg", m.theta_difference_deg},
                {"mean_difference_deg", m.mean_theta_difference_deg}};
  j["vortex_centres"] = {
      {"experiment",
       {{"left", json_vortex(m.vortex_experiment.left)}, {"right", json_vortex(m.vortex_experiment.right)}}},
      {"simulation",
       {{"left", json_vortex(m.vortex_simulation.left)}, {"right", json_vortex(m.vortex_simulation.right)}}},
      {"offset_left_d", m.vortex_offset_left_d},
      {"offset_right_d", m.vortex_offset_right_d}};
  j["rms_velocity_difference_over_vp"] = m.rms_velocity_difference;
  j["vorticity_correlation"] = m.vorticity_correlation;
  j["strain_rate_correlation"] = m.strain_rate_correlation;
  j["common_cells"] = m.common_cells;
  j["cells"] = {{"grid_mm", p.grid_mm},
                {"min_particles_per_frame", p.min_particles_per_frame},
                {"experiment", m.cells_experiment},
                {"simulation", m.cells_simulation},
                {"common", m.common_cells}};
  j["self_consistency"] = {{"method", "each side's even frames against its odd frames, same grid and cells rule"},
                           {"experiment", json_fields(m.self_experiment)},
                           {"simulation", json_fields(m.self_simulation)},
                           {"simulation_seeds", m.seed_to_seed_present ? json_fields(m.seed_to_seed) : json(nullptr)}};
  if (m.seed_to_seed_present)
    j["self_consistency"]["simulation_seeds"]["mean_theta_difference_deg"] = m.seed_to_seed_theta_difference_deg;
  const Simulation3d& d = m.simulation_3d;
  if (!d.present) {
    j["simulation_3d"] = nullptr;
  } else {
    j["simulation_3d"] = {{"sim_h5", d.sim_h5},
                          {"vz_z_mm", d.vz_z_mm},
                          {"vz_mean_abs_over_vp", d.vz_mean_abs_over_vp},
                          {"surface_particles", d.surface_particles},
                          {"surface_mean_dy_mm", d.surface_mean_dy_mm},
                          {"column_particles", d.column_particles},
                          {"column_mean_dy_mm", d.column_mean_dy_mm},
                          {"plane_particles", d.plane_particles},
                          {"plane_max_abs_v_parallel_over_vp", d.plane_max_abs_v_parallel_over_vp},
                          {"eta_particles", d.eta_particles},
                          {"eta_mean", d.eta_mean},
                          {"eta_max", d.eta_max}};
  }
  j["configuration"] = p.effective_yaml;
  return j.dump(2) + "\n";
}

std::string vortex_text(const VortexCentre& c, double D) {
  return c.found ? "(" + fmt(c.x_mm / D, 2) + ", " + fmt(c.y_mm / D, 2) + ")" : "none";
}

std::string html_page(const Metrics& m, const Side& e, const Side& s, const std::vector<detail::Figure>& figures,
                      const fs::path& dir, double D, const std::string& notes) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
    << "<title>grainflow: " << html_escape(e.label) << " vs " << html_escape(s.label) << "</title>\n"
    << "<style>body{font-family:'DejaVu Sans',sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}"
    << "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 10px;text-align:right}"
    << "th{background:#eee}td:first-child,th:first-child{text-align:left}figure{margin:1.5em 0}"
    << "figure img{max-width:100%;border:1px solid #ccc}figcaption{font-size:90%;color:#444}</style>\n"
    << "</head><body>\n";
  h << "<h1>Experiment vs simulation</h1>\n<p><b>Experiment:</b> " << html_escape(e.label) << " ("
    << html_escape(e.source.string()) << ")<br><b>Simulation:</b> " << html_escape(s.label) << " ("
    << html_escape(s.source.string()) << ")<br>Common punch penetration range: " << fmt(m.common_penetration_from_mm, 2)
    << "–" << fmt(m.common_penetration_to_mm, 2) << " mm. Coordinates in units of D (punch half-width, " << fmt(D, 2)
    << " mm), rates in units of v_p/d.</p>\n";
  h << "<h2>Metrics</h2>\n<table id=\"metrics\">\n<tr><th>quantity</th><th>experiment</th><th>simulation</th>"
    << "<th>difference</th></tr>\n";
  for (std::size_t i = 0; i < m.theta_difference_deg.size(); ++i) {
    const double y = m.theta_difference_penetration_mm[i];
    const double te = theta_at(m.theta_experiment, y);
    h << "<tr><td>θ at Y = " << fmt(y, 2) << " mm (deg)</td><td>" << fmt(te, 2) << "</td><td>"
      << fmt(te + m.theta_difference_deg[i], 2) << "</td><td>" << fmt(m.theta_difference_deg[i], 2) << "</td></tr>\n";
  }
  h << "<tr><td>mean θ difference (deg)</td><td></td><td></td><td>" << fmt(m.mean_theta_difference_deg, 2)
    << "</td></tr>\n";
  h << "<tr><td>left vortex centre (x/D, y/D), offset in d</td><td>" << vortex_text(m.vortex_experiment.left, D)
    << "</td><td>" << vortex_text(m.vortex_simulation.left, D) << "</td><td>" << fmt(m.vortex_offset_left_d, 2)
    << "</td></tr>\n";
  h << "<tr><td>right vortex centre (x/D, y/D), offset in d</td><td>" << vortex_text(m.vortex_experiment.right, D)
    << "</td><td>" << vortex_text(m.vortex_simulation.right, D) << "</td><td>" << fmt(m.vortex_offset_right_d, 2)
    << "</td></tr>\n";
  h << "<tr><td>RMS velocity difference / v_p (" << m.common_cells << " common cells)</td><td></td><td></td><td>"
    << fmt(m.rms_velocity_difference, 4) << "</td></tr>\n";
  h << "<tr><td>correlation of ω fields</td><td></td><td></td><td>" << fmt(m.vorticity_correlation, 4)
    << "</td></tr>\n";
  h << "<tr><td>correlation of ε̇S fields</td><td></td><td></td><td>" << fmt(m.strain_rate_correlation, 4)
    << "</td></tr>\n</table>\n<p>The same numbers are in <a href=\"metrics.json\">metrics.json</a>.</p>\n";
  h << "<h2>Figures</h2>\n";
  for (const detail::Figure& f : figures) {
    // Plots embedded as SVG (sharp at any zoom), images as PNG; both as data URIs so that the page is offline.
    const bool svg = f.has_svg;
    const fs::path file = dir / (f.id + (svg ? ".svg" : ".png"));
    h << "<figure id=\"fig-" << f.id << "\"><h3>" << f.title << "</h3>\n<img class=\"figure\" alt=\"" << f.title
      << "\" src=\"data:" << (svg ? "image/svg+xml" : "image/png") << ";base64," << base64(read_bytes(file))
      << "\">\n<figcaption>" << f.caption << " Files: <a href=\"" << f.id << ".png\">" << f.id << ".png</a>"
      << (svg ? ", <a href=\"" + f.id + ".svg\">" + f.id + ".svg</a>" : std::string()) << ".</figcaption></figure>\n";
  }
  if (!notes.empty()) h << "<h2>Not shown</h2>\n<p>" << notes << "</p>\n";
  // Marks how many figures decoded, for the headless-browser test (tests/compare) and for the reader.
  h << "<p id=\"load-status\">figures: checking…</p>\n<script>\nwindow.addEventListener('load', function () {\n"
    << "  var imgs = Array.prototype.slice.call(document.querySelectorAll('img.figure'));\n"
    << "  var ok = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;\n"
    << "  document.body.setAttribute('data-figures-total', imgs.length);\n"
    << "  document.body.setAttribute('data-figures-loaded', ok);\n"
    << "  document.getElementById('load-status').textContent = 'figures: ' + ok + ' of ' + imgs.length + ' loaded';\n"
    << "});\n</script>\n</body></html>\n";
  return h.str();
}

// One side's grid fields over the common range [lo, hi] of penetration (parity: −1 all frames, 0/1 even/odd).
SideFields side_fields(const Side& side, const kinematics::Fields& k, const GridSpec& grid, double lo, double hi,
                       const CompareParams& p, int parity) {
  SideFields sf;
  sf.label = plot_label(side.label);
  sf.punch_speed_mm_s = std::abs(side.tracks.punch_speed_mm_s);
  const long long f0 = (long long)std::ceil(frame_at(side, lo) - 1e-9);
  const long long f1 = (long long)std::floor(frame_at(side, hi) + 1e-9);
  sf.field = grid_fields(side.tracks, side.view, grid, f0, f1, p.min_particles_per_frame, parity);
  kinematics_rates_on_grid(side, k, f0, f1, parity, sf.field);
  zone_outline(side, k, lo, hi, sf.zone_x_mm, sf.zone_y_mm);
  sf.vortices = vortex_centres_of(side, k, lo, hi);
  return sf;
}

// η of one side's particles at its last frame inside the common range (kinematics' accumulated strain).
detail::EtaSnapshot eta_snapshot(const Side& side, const kinematics::Fields& k, double hi) {
  detail::EtaSnapshot out;
  out.label = plot_label(side.label);
  const long long f1 = (long long)std::floor(frame_at(side, hi) + 1e-9);
  const kinematics::FieldsTable& t = k.particles;
  long long frame = std::numeric_limits<long long>::min();
  for (std::size_t r = 0; r < t.rows(); ++r)
    if (t.frame[r] <= f1 && std::isfinite(t.eta[r])) frame = std::max(frame, t.frame[r]);
  out.penetration_mm = penetration_mm(side, double(frame));
  for (std::size_t r = 0; r < t.rows(); ++r) {
    if (t.frame[r] != frame || !std::isfinite(t.eta[r])) continue;
    double x, y;
    image_to_mm(side.view, side.tracks.pixel_size_mm, t.x[r], t.y[r], x, y);
    out.x_mm.push_back(x), out.y_mm.push_back(y), out.eta.push_back(t.eta[r]);
  }
  return out;
}

std::size_t material_cells(const SideFields& f) {
  return std::size_t(
      std::count_if(f.field.u_mm_s.begin(), f.field.u_mm_s.end(), [](double u) { return !std::isnan(u); }));
}

// The field metrics of b against a on the cells where both have material; velocities in units of each side's v_p,
// so that runs at different punch speeds compare.
FieldMetrics field_metrics(const SideFields& a, const SideFields& b) {
  FieldMetrics m;
  double sq = 0;
  std::vector<double> wa, wb, ea, eb;
  for (std::size_t k = 0; k < a.field.u_mm_s.size(); ++k) {
    if (std::isnan(a.field.u_mm_s[k]) || std::isnan(b.field.u_mm_s[k])) continue;
    const double du = b.field.u_mm_s[k] / b.punch_speed_mm_s - a.field.u_mm_s[k] / a.punch_speed_mm_s;
    const double dv = b.field.v_mm_s[k] / b.punch_speed_mm_s - a.field.v_mm_s[k] / a.punch_speed_mm_s;
    sq += du * du + dv * dv;
    ++m.cells;
    wa.push_back(a.field.vorticity[k]), wb.push_back(b.field.vorticity[k]);
    ea.push_back(a.field.strain_rate[k]), eb.push_back(b.field.strain_rate[k]);
  }
  m.rms_velocity_difference = m.cells ? std::sqrt(sq / double(m.cells)) : kNaN;
  m.vorticity_correlation = correlation(wa, wb);
  m.strain_rate_correlation = correlation(ea, eb);
  return m;
}

}  // namespace

kinematics::Fields side_kinematics(const Side& s, const CompareParams& p, double punch_width_mm,
                                   const RunOptions& options) {
  kinematics::KinematicsParams kp;
  kp.camera.pixel_size_mm = s.tracks.pixel_size_mm;
  kp.camera.fps = s.tracks.fps;
  kp.punch.speed_mm_s = std::abs(s.tracks.punch_speed_mm_s);
  kp.punch.width_mm = punch_width_mm;
  kp.gradients.diameter_px = p.ball_diameter_mm / s.tracks.pixel_size_mm;
  kp.geometry.punch_bottom_px = {s.view.origin_x_px, s.view.origin_y_px};
  kp.geometry.frame = kinematics::ReferenceFrame::punch;
  kp.geometry.start_frame = 0;
  kp.stagnation = p.stagnation;
  return kinematics::compute_fields(s.tracks, kp, RunOptions{true, options.threads});
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double sa = 0, sb = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i])) sa += a[i], sb += b[i], ++n;
  if (n < 3) return kNaN;
  const double ma = sa / double(n), mb = sb / double(n);
  double cab = 0, caa = 0, cbb = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (std::isfinite(a[i]) && std::isfinite(b[i]))
      cab += (a[i] - ma) * (b[i] - mb), caa += (a[i] - ma) * (a[i] - ma), cbb += (b[i] - mb) * (b[i] - mb);
  if (!(caa > 0.0) || !(cbb > 0.0)) return kNaN;
  return cab / std::sqrt(caa * cbb);
}

namespace {

/// The punch width both sides share, mm: refuses sides that cannot be compared (no tracks, different scales or
/// punch widths), naming the files.
double check_comparable(const Side& e, const Side& s, const CompareParams& p) {
  for (const Side* side : {&e, &s})
    if (side->tracks.rows() == 0) throw InputError("'" + side->source.string() + "' has no tracked particles");
  const double pe = e.tracks.pixel_size_mm, ps = s.tracks.pixel_size_mm;
  if (std::abs(pe - ps) > 1e-6 * std::max(pe, ps))
    throw InputError("different scales: the experiment '" + e.source.string() + "' has " + fmt(pe, 5) +
                     " mm/px, the simulation '" + s.source.string() + "' " + fmt(ps, 5) +
                     " mm/px; render the simulation at the experiment's pixel size (render.pixel_size_mm)");
  if (e.punch_width_mm > 0 && s.punch_width_mm > 0 && std::abs(e.punch_width_mm - s.punch_width_mm) > 1e-6)
    throw InputError("different punch widths: experiment " + fmt(e.punch_width_mm, 2) + " mm, simulation " +
                     fmt(s.punch_width_mm, 2) + " mm (run.yaml punch_width_mm); compare runs of one geometry");
  return p.punch_width_mm > 0   ? p.punch_width_mm
         : e.punch_width_mm > 0 ? e.punch_width_mm
         : s.punch_width_mm > 0 ? s.punch_width_mm
                                : paper::kPunchWidthMm;
}

/// The range of punch penetration both sides cover, mm.
struct PenetrationRange {
  double lo_mm, hi_mm;
};

PenetrationRange common_penetration(const Side& e, const Side& s) {
  const FrameRange re = frame_range(e.tracks), rs = frame_range(s.tracks);
  const double lo = std::max(penetration_mm(e, double(re.first)), penetration_mm(s, double(rs.first)));
  const double hi = std::min(penetration_mm(e, double(re.last)), penetration_mm(s, double(rs.last)));
  if (!(hi > lo))
    throw InputError("no overlapping penetration range: the experiment covers Y = " +
                     fmt(penetration_mm(e, double(re.first)), 2) + "–" + fmt(penetration_mm(e, double(re.last)), 2) +
                     " mm, the simulation Y = " + fmt(penetration_mm(s, double(rs.first)), 2) + "–" +
                     fmt(penetration_mm(s, double(rs.last)), 2) +
                     " mm; check start_penetration_mm in run.yaml or simulate/track a matching stretch");
  return {lo, hi};
}

/// The intersection of both fields of view, snapped to whole cells of `cell_mm`.
GridSpec common_grid(const Side& e, const Side& s, double cell_mm) {
  double exl, exh, eyl, eyh, sxl, sxh, syl, syh;
  extent_mm(e, exl, exh, eyl, eyh);
  extent_mm(s, sxl, sxh, syl, syh);
  const double c = cell_mm;
  GridSpec grid;
  grid.cell_mm = c;
  grid.x0_mm = std::ceil(std::max(exl, sxl) / c) * c;
  grid.y0_mm = std::ceil(std::max(eyl, syl) / c) * c;
  grid.nx = int(std::floor((std::min(exh, sxh) - grid.x0_mm) / c));
  grid.ny = int(std::floor((std::min(eyh, syh) - grid.y0_mm) / c));
  if (grid.nx < 3 || grid.ny < 3)
    throw InputError("the fields of view of '" + e.source.string() + "' and '" + s.source.string() +
                     "' do not overlap by 3 grid cells (" + fmt(c, 2) +
                     " mm); check origin_x_px/origin_y_px in run.yaml");
  return grid;
}

/// θ_sim − θ_exp at each experiment window inside [lo, hi] where both are defined, and their mean.
void theta_difference(const PenetrationRange& range, Metrics& m) {
  double sum = 0;
  std::size_t n = 0;
  for (const ThetaPoint& t : m.theta_experiment) {
    if (t.penetration_mm < range.lo_mm - 1e-9 || t.penetration_mm > range.hi_mm + 1e-9 || std::isnan(t.theta_deg))
      continue;
    const double ts = theta_at(m.theta_simulation, t.penetration_mm);
    if (std::isnan(ts)) continue;
    m.theta_difference_penetration_mm.push_back(t.penetration_mm);
    m.theta_difference_deg.push_back(ts - t.theta_deg);
    sum += ts - t.theta_deg;
    ++n;
  }
  m.mean_theta_difference_deg = n ? sum / double(n) : kNaN;
}

/// The field metrics of the simulation against the experiment on the common grid; refuses sides with no cell
/// of material in common.
void field_comparison(const SideFields& fe, const SideFields& fs_, const PenetrationRange& range, Metrics& m) {
  const FieldMetrics common = field_metrics(fe, fs_);
  if (common.cells == 0)
    throw InputError("the experiment and the simulation have no grid cell with material in common over Y = " +
                     fmt(range.lo_mm, 2) + "–" + fmt(range.hi_mm, 2) + " mm (" + std::to_string(material_cells(fe)) +
                     " and " + std::to_string(material_cells(fs_)) +
                     " cells with material); lower compare.min_particles_per_frame "
                     "or raise compare.grid_mm, or check the view geometry in run.yaml");
  m.common_cells = common.cells;
  m.cells_experiment = material_cells(fe);
  m.cells_simulation = material_cells(fs_);
  m.rms_velocity_difference = common.rms_velocity_difference;
  m.vorticity_correlation = common.vorticity_correlation;
  m.strain_rate_correlation = common.strain_rate_correlation;
}

/// The simulation against a second seed of it: the noise floor of the comparison.
void seed_to_seed(const Side& s, const SideFields& fs_, const Side& seed2, const GridSpec& grid,
                  const PenetrationRange& range, const CompareParams& p, double width_mm, const RunOptions& options,
                  Metrics& m) {
  const double ps = s.tracks.pixel_size_mm;
  if (std::abs(seed2.tracks.pixel_size_mm - ps) > 1e-6 * ps)
    throw InputError("the second seed '" + seed2.source.string() + "' has another pixel size than the simulation '" +
                     s.source.string() + "'; render both seeds alike");
  const kinematics::Fields k2 = side_kinematics(seed2, p, width_mm, options);
  m.seed_to_seed_present = true;
  m.seed_to_seed = field_metrics(fs_, side_fields(seed2, k2, grid, range.lo_mm, range.hi_mm, p, -1));
  const std::vector<ThetaPoint> t2 = theta_series(seed2, k2);
  double sum2 = 0;
  std::size_t n2 = 0;
  for (const ThetaPoint& t : m.theta_simulation) {
    const double other = theta_at(t2, t.penetration_mm);
    if (std::isnan(t.theta_deg) || std::isnan(other)) continue;
    sum2 += other - t.theta_deg, ++n2;
  }
  m.seed_to_seed_theta_difference_deg = n2 ? sum2 / double(n2) : kNaN;
}

/// Everything the figures are drawn from.
struct ReportInputs {
  const Side& e;
  const Side& s;
  const kinematics::Fields& ke;
  const kinematics::Fields& ks;
  const SideFields& fe;
  const SideFields& fs_;
  const CompareParams& p;
  PenetrationRange range;
  double width_mm;
};

/// The 2D figures of both sides, into `dir`.
std::vector<detail::Figure> side_figures(const fs::path& dir, const ReportInputs& in, const Metrics& m,
                                         ProgressBar& bar) {
  const double D = 0.5 * in.width_mm, c = in.p.grid_mm;
  std::vector<detail::Figure> figures;
  std::string caption;
  check_interrupted();
  if (detail::write_streak_figure(dir, "streaks", in.e, in.s, caption))
    figures.push_back({"streaks", "Streak composites (experiment above, simulation below)", caption, false});
  bar.tick();
  detail::plot_theta(dir, "theta", m.theta_experiment, m.theta_simulation, plot_label(in.e.label),
                     plot_label(in.s.label), m.friction);
  figures.push_back({"theta", "Stagnation-zone base angle θ against punch penetration Y",
                     std::string("θ by the kinematics stage (stagnation.method: ") +
                         kinematics::theta_method_name(in.p.stagnation.method) +
                         "): the base angle of the stagnation zone, the particles that moved less than " +
                         fmt(in.p.stagnation.stationary_fraction, 2) +
                         " of the punch travel relative to the punch in "
                         "windows of " +
                         fmt(in.p.stagnation.window_mm, 2) +
                         " mm of travel; error bars: 1 σ of each window; dashed: tan⁻¹ μ.",
                     true});
  bar.tick();
  detail::plot_field_pair(dir, "vorticity", "vorticity", in.fe, in.fs_, D);
  figures.push_back(
      {"vorticity", "Velocity over the vorticity field",
       "ω = ∂u/∂y − ∂v/∂x on a " + fmt(c, 2) +
           " mm grid, one colour scale for both; arrows: "
           "lab-frame velocity; green: stagnation zone and circles: vortex centres (both from the kinematics stage).",
       true});
  detail::plot_field_pair(dir, "strain_rate", "strain_rate", in.fe, in.fs_, D);
  figures.push_back({"strain_rate", "Velocity over the strain-rate invariant ε̇S",
                     "ε̇S (paper Sec. 2.3) on the same grid and shared scale.", true});
  bar.tick();
  detail::plot_eta_pair(dir, "eta", eta_snapshot(in.e, in.ke, in.range.hi_mm),
                        eta_snapshot(in.s, in.ks, in.range.hi_mm), D);
  figures.push_back({"eta", "Accumulated strain η of both sides",
                     "η (kinematics, Falk–Langer F from each side's first tracked frame, docs/kinematics.md) of every "
                     "tracked particle at the last frame of the common range; punch in grey. Shear bands from the "
                     "punch edges accumulate η.",
                     true});
  detail::plot_layers(dir, "layers", in.fe, in.fs_, D);
  figures.push_back({"layers", "ω and ε̇S against x/D in the three layers under the punch",
                     "Grid rows of " + fmt(c, 2) + " mm adjoining the punch bottom face (layer 1 on top).", true});
  bar.tick();
  return figures;
}

/// The simulation-only 3D analyses (the kinematics stage on the simulation's sim.h5, slab3d defaults) and their
/// figures, into `dir`; returns the page's note when the simulation side has no sim.h5.
std::string simulation_3d_figures(const fs::path& dir, const ReportInputs& in, const RunOptions& options,
                                  std::vector<detail::Figure>& figures, Metrics& m) {
  const Side& s = in.s;
  if (s.sim_h5.empty())
    return "Simulation-only 3D analyses (η map, mean |v_z|/v_p against z, free-surface layer, column under the "
           "punch, v∥ on the tilted plane) need the simulation's sim.h5: give --sim-h5 or a run directory made "
           "by grainflow render (run.yaml sim_h5).";
  check_interrupted();
  if (!kinematics::is_simulation(s.sim_h5))
    throw InputError("'" + s.sim_h5.string() +
                     "' is not a simulation (sim.h5, H5MD or a LAMMPS dump; run.yaml "
                     "sim_h5 / --sim-h5)");
  kinematics::KinematicsParams kp;
  kp.punch.width_mm = in.width_mm;
  kp.stagnation = in.p.stagnation;  // the same windows as the sides' (a short foreign run needs wider ones)
  kp.foreign = in.p.foreign;
  kp.foreign_given = in.p.foreign_given;
  const auto sim = kinematics::open_simulation(s.sim_h5, kp);
  const kinematics::Fields k3 =
      kinematics::compute_fields_frames(*sim, s.sim_h5.string(), kp, RunOptions{true, options.threads});
  detail::plot_simulation_3d(dir, k3, figures, m.simulation_3d);
  return {};
}

/// The report folder: figures, metrics.json and index.html, written into a temporary folder renamed into place.
void write_report(const fs::path& report_dir, const ReportInputs& in, const RunOptions& options, Metrics& m,
                  ProgressBar& bar) {
  AtomicOutput out(report_dir, "report");
  const fs::path dir = out.temp_path();
  fs::create_directories(dir);
  std::vector<detail::Figure> figures = side_figures(dir, in, m, bar);
  const std::string notes = simulation_3d_figures(dir, in, options, figures, m);
  {
    std::ofstream json(dir / "metrics.json");
    json << metrics_json(m, in.e, in.s, in.p);
    std::ofstream html(dir / "index.html");
    html << html_page(m, in.e, in.s, figures, dir, 0.5 * in.width_mm, notes);
    if (!json || !html) throw InputError("cannot write the report into '" + report_dir.string() + "'");
  }
  check_interrupted();
  out.commit();
}

}  // namespace

Metrics compare_runs(const Side& e, const Side& s, const CompareParams& p, const fs::path& report_dir,
                     const RunOptions& options, const Side* seed2) {
  const double width = check_comparable(e, s, p);
  const PenetrationRange range = common_penetration(e, s);
  const GridSpec grid = common_grid(e, s, p.grid_mm);

  ProgressBar bar("compare", 8, !options.quiet);
  Metrics m;
  m.punch_speed_experiment_mm_s = std::abs(e.tracks.punch_speed_mm_s);
  m.punch_speed_simulation_mm_s = std::abs(s.tracks.punch_speed_mm_s);
  m.friction = p.friction > 0 ? p.friction : s.friction;
  m.common_penetration_from_mm = range.lo_mm;
  m.common_penetration_to_mm = range.hi_mm;

  // θ(Y), the stagnation zone and the vortex centres are the kinematics stage's (paper's method).
  const kinematics::Fields ke = side_kinematics(e, p, width, options);
  bar.tick();
  const kinematics::Fields ks = side_kinematics(s, p, width, options);
  bar.tick();
  m.theta_experiment = theta_series(e, ke);
  m.theta_simulation = theta_series(s, ks);
  theta_difference(range, m);

  // Fields over the whole common range, one per side, and each side's split halves for the noise floor.
  const double lo = range.lo_mm, hi = range.hi_mm;
  const SideFields fe = side_fields(e, ke, grid, lo, hi, p, -1), fs_ = side_fields(s, ks, grid, lo, hi, p, -1);
  bar.tick();
  m.vortex_experiment = fe.vortices;
  m.vortex_simulation = fs_.vortices;
  m.vortex_offset_left_d = offset_d(fe.vortices.left, fs_.vortices.left, p.ball_diameter_mm);
  m.vortex_offset_right_d = offset_d(fe.vortices.right, fs_.vortices.right, p.ball_diameter_mm);
  field_comparison(fe, fs_, range, m);
  m.self_experiment = field_metrics(side_fields(e, ke, grid, lo, hi, p, 0), side_fields(e, ke, grid, lo, hi, p, 1));
  m.self_simulation = field_metrics(side_fields(s, ks, grid, lo, hi, p, 0), side_fields(s, ks, grid, lo, hi, p, 1));
  if (seed2) seed_to_seed(s, fs_, *seed2, grid, range, p, width, options, m);

  write_report(report_dir, ReportInputs{e, s, ke, ks, fe, fs_, p, range, width}, options, m, bar);
  bar.tick();
  bar.finish();
  return m;
}

}  // namespace grainflow::compare
