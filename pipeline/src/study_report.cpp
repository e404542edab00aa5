// SPDX-License-Identifier: MIT
#include "study_report.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "grainflow/compare/gnuplot.hpp"
#include "grainflow/compare/html.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"

namespace grainflow::pipeline::detail {
namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

namespace {

json mean_sd_json(const MeanSd& m) { return {{"mean", m.mean}, {"sd", m.sd}, {"n", m.n}}; }

json step_cost_json(const StepCost& c) {
  return {{"steps", c.steps},
          {"cpu_s", c.cpu_s},
          {"wall_s", c.wall_s},
          {"cpu_s_per_step", c.cpu_s_per_step},
          {"wall_s_per_step", c.wall_s_per_step},
          {"sweeps_per_step", c.sweeps_per_step},
          {"capped_fraction", c.capped_fraction},
          {"contacts_per_step", c.contacts_per_step},
          {"active_contacts_per_step", c.active_contacts_per_step}};
}

json cost_json(const CaseCost& c) {
  return {{"spheres", c.spheres},
          {"settle", step_cost_json(c.settle)},
          {"indentation", step_cost_json(c.indentation)},
          {"first_mm", step_cost_json(c.first_mm)},
          {"first_mm_travel_mm", c.first_mm_travel_mm},
          {"travel_done_mm", c.travel_done_mm},
          {"full_travel_mm", c.full_travel_mm},
          {"full_indentation_steps", c.full_indentation_steps},
          {"projected_cpu_s", c.projected_cpu_s},
          {"projected_wall_s", c.projected_wall_s}};
}

json case_json(const CaseMetrics& c) {
  json theta = {{"Y_mm", json::array()},
                {"deg", json::array()},
                {"sd_deg", json::array()},
                {"stationary", json::array()},
                {"candidates", json::array()}};
  for (const ThetaWindow& w : c.windows) {
    theta["Y_mm"].push_back(w.penetration_mm), theta["deg"].push_back(w.theta_deg);
    theta["sd_deg"].push_back(w.theta_sd_deg), theta["stationary"].push_back(w.stationary);
    theta["candidates"].push_back(w.candidates);
  }
  const SimAnalyses& a = c.sim;
  return {{"name", c.name},
          {"mu", c.spec.mu},
          {"seed", c.spec.seed},
          {"speed_mm_s", c.spec.speed_mm_s},
          {"speed_check", c.spec.speed_check},
          {"travel_mm", c.travel_mm},
          {"theta_initial_deg", c.theta_initial_deg},
          {"theta_steady_deg", c.theta_steady_deg},
          {"stationary_steady", c.stationary_steady},
          {"vortex_abs_x_over_D", c.vortex_abs_x_over_D},
          {"vortex_y_over_D", c.vortex_y_over_D},
          {"v_perp_peak_over_vp", a.v_perp.peak_over_vp},
          {"v_perp_peak_z_mm", a.v_perp.peak_z_mm},
          {"v_perp_frame_peak_over_vp", a.v_perp.frame_peak_over_vp},
          {"floor_speed_over_vp", a.floor.mean_speed_over_vp},
          {"floor_net_speed_over_vp", a.floor.net_speed_over_vp},
          {"surface_pileup_mm", a.surface.pileup_mm},
          {"column_end_tilt_deg", a.column.end_tilt_deg},
          {"column_max_lateral_mm", a.column.max_lateral_mm},
          {"theta_windows", theta},
          {"cost", cost_json(c.cost)},
          {"warnings", c.warnings}};
}

void write_text_atomic(const fs::path& path, const std::string& text) {
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f << text;
    if (!f) throw InputError("cannot write '" + path.string() + "'");
  }
  out.commit();
}

std::string num(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void write_dat(const fs::path& file, const std::string& header, const std::vector<std::vector<double>>& cols) {
  std::ofstream out(file);
  out << "# " << header << "\n";
  for (std::size_t i = 0; !cols.empty() && i < cols[0].size(); ++i) {
    for (std::size_t k = 0; k < cols.size(); ++k) out << (k ? " " : "") << num(cols[k][i]);
    out << "\n";
  }
  if (!out) throw InputError("cannot write '" + file.string() + "'");
}

/// A case name as a gnuplot title: '_' would start a subscript in enhanced text.
std::string plain_label(std::string s) {
  for (char& ch : s)
    if (ch == '_') ch = ' ';
  return s;
}

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

/// θ(Y) per μ: mean ± sd over the seeds at the base speed, window by window (the seeds share the windows).
void plot_theta(const fs::path& dir, const StudyReport& r) {
  std::ostringstream b;
  b << "set xlabel 'punch penetration Y (mm)'\nset ylabel 'stagnation-zone base angle θ (deg)'\nset grid\n"
    << "set key outside bottom center horizontal\nset yrange [0:*]\nplot ";
  std::size_t k = 0;
  for (const MuSummary& s : r.summary) {
    std::vector<double> y, mean, sd;
    for (std::size_t w = 0;; ++w) {
      std::vector<double> v;
      double at = NAN;
      for (const CaseMetrics& c : r.cases)
        if (!c.spec.speed_check && c.spec.mu == s.mu && w < c.windows.size())
          v.push_back(c.windows[w].theta_deg), at = c.windows[w].penetration_mm;
      if (!std::isfinite(at)) break;
      const MeanSd m = mean_sd(v);
      y.push_back(at), mean.push_back(m.mean), sd.push_back(std::isfinite(m.sd) ? m.sd : 0.0);
    }
    const std::string id = "theta_mu" + num(s.mu);
    write_dat(dir / (id + ".dat"), "Y_mm theta_mean_deg theta_sd_deg", {y, mean, sd});
    const char* col = kColours[k++ % 6];
    b << (k > 1 ? ", \\\n     " : "") << "'" << id << ".dat' using 1:2:3 with yerrorlines pt 7 lc rgb '" << col
      << "' title 'μ = " << num(s.mu) << " (" << s.theta_steady.n << " seed" << (s.theta_steady.n == 1 ? "" : "s")
      << ")', \\\n     " << num(std::atan(s.mu) * 180 / M_PI) << " with lines dt 2 lw 2 lc rgb '" << col
      << "' title 'tan^{-1} " << num(s.mu) << "'";
  }
  compare::plot_png_svg(dir, "theta", 850, 520, b.str() + "\n");
}

void plot_layers(const fs::path& dir, const CaseMetrics& c) {
  std::ostringstream b;
  b << "set xlabel 'x / D'\nset ylabel 'mean ω (1/s)'\nset grid\nset key outside bottom center horizontal\nplot ";
  const auto& l = c.layers;
  int layers = 0;
  for (int v : l.layer) layers = std::max(layers, v + 1);
  for (int k = 0; k < layers; ++k) {
    std::vector<double> x, w;
    for (std::size_t i = 0; i < l.layer.size(); ++i)
      if (l.layer[i] == k) x.push_back(l.x_over_D[i]), w.push_back(l.vorticity_mean[i]);
    write_dat(dir / ("layer" + std::to_string(k + 1) + ".dat"), "x_over_D vorticity_mean_1_s", {x, w});
    b << (k ? ", " : "") << "'layer" << k + 1 << ".dat' using 1:2 with linespoints pt 7 ps 0.5 lc rgb '"
      << kColours[k % 6] << "' title 'layer " << k + 1 << "'";
  }
  if (layers == 0) b << "0 title 'no layer profiles'";
  compare::plot_png_svg(dir, "layers", 850, 480, b.str() + "\n");
}

void plot_vperp(const fs::path& dir, const StudyReport& r, double mu) {
  std::ostringstream b;
  b << "set xlabel 'z (mm)'\nset ylabel 'v⊥ / v_p = ⟨|v_z|⟩ / v_p'\nset grid\nset key outside bottom center "
       "horizontal\n"
    << "set yrange [0:*]\nplot ";
  std::size_t k = 0;
  for (const CaseMetrics& c : r.cases) {
    if (c.spec.mu != mu) continue;
    write_dat(dir / ("vperp_" + c.name + ".dat"), "z_mm v_perp_over_vp",
              {c.sim.v_perp.z_mm, c.sim.v_perp.mean_abs_vz_over_vp});
    b << (k ? ", " : "") << "'vperp_" << c.name << ".dat' using 1:2 with linespoints pt 7 lc rgb '" << kColours[k % 6]
      << "' title '" << plain_label(c.name) << "'";
    ++k;
  }
  compare::plot_png_svg(dir, "vperp", 800, 480, b.str() + "\n");
}

void plot_eta(const fs::path& dir, const CaseMetrics& c) {
  write_dat(dir / "eta.dat", "X_over_D Y_over_D eta", {c.eta_X, c.eta_Y, c.eta});
  std::ostringstream b;
  b << "set xlabel 'x / D'\nset ylabel 'y / D'\nset size ratio -1\nset palette rgb 33,13,10\nset cblabel 'η'\n"
    << "set cbrange [0:*]\nset object 1 rect from -1,0 to 1,0.4 fc rgb '#888888' fs solid 0.5\n"
    << "plot 'eta.dat' using 1:2:3 with points pt 7 ps 0.45 lc palette notitle\n";
  compare::plot_png_svg(dir, "eta", 900, 560, b.str());
}

void plot_surface_and_column(const fs::path& dir, const CaseMetrics& c) {
  const SimAnalyses& a = c.sim;
  write_dat(dir / "surface.dat", "x_mm start_y_mm end_y_mm",
            {a.surface.x_mm, a.surface.start_y_mm, a.surface.end_y_mm});
  const double D = 0.5 * a.punch_width_mm;
  std::ostringstream s;
  s << "set xlabel 'x (mm)'\nset ylabel 'free surface: highest sphere top (mm)'\nset grid\n"
    << "set key outside bottom center horizontal\nset arrow from " << -D << ", graph 0 to " << -D
    << ", graph 1 nohead dt 3\nset arrow from " << D << ", graph 0 to " << D << ", graph 1 nohead dt 3\n"
    << "plot 'surface.dat' using 1:2 with steps lc rgb '#1f77b4' title 'start', "
    << "'surface.dat' using 1:3 with steps lc rgb '#d62728' title 'end (Y = " << num(a.final_penetration_mm)
    << " mm)'\n";
  compare::plot_png_svg(dir, "surface", 850, 450, s.str());
  write_dat(dir / "column.dat", "start_x_mm start_y_mm end_x_mm end_y_mm",
            {a.column.start_x_mm, a.column.start_y_mm, a.column.end_x_mm, a.column.end_y_mm});
  std::ostringstream k;
  k << "set xlabel 'x (mm)'\nset ylabel 'y (mm)'\nset grid\nset key outside bottom center vertical\n"
    << "plot 'column.dat' using 1:2 with linespoints pt 6 lc rgb '#1f77b4' title 'marked at the start', "
    << "'column.dat' using 3:4 with linespoints pt 7 lc rgb '#d62728' title 'the same spheres at the end'\n";
  compare::plot_png_svg(dir, "column", 700, 800, k.str());
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError("cannot read figure '" + p.string() + "'");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

struct FigureText {
  const char* id;
  const char* title;
  const char* caption;
};
const FigureText kFigures[] = {
    {"theta", "R1–R3: θ(Y) per μ",
     "Mean ± sd over the seeds at the base speed, per 0.4 mm window of the camera path (render → track → kinematics, "
     "`flank`); dashed: tan⁻¹ μ."},
    {"layers", "R4–R5: ω in the layers under the punch",
     "Mean ω per 2 d layer under the face against x/D (layer 1 adjoins the face), the reference case."},
    {"vperp", "R7: out-of-plane velocity",
     "⟨|v_z|⟩ / v_p per 1 d plane in z, steady part (last third), from sim.h5, the reference μ's cases."},
    {"eta", "R6: accumulated strain η",
     "η at the last frame through the camera path, punch frame (punch face grey), the reference case."},
    {"surface", "R8: the free surface",
     "Highest sphere top per 1 d bin of x, first and last frame (punch edges dotted), from sim.h5."},
    {"column", "R8: a vertical column",
     "Spheres of the mid-plane under the punch's centre line marked at the start (open) and the same spheres at the "
     "end (x drawn larger than y, to show the buckling)."},
};

void write_results_table(std::ostringstream& h, const StudyReport& r) {
  h << "<table>\n<tr><th>#</th><th>result</th><th>paper</th><th>ours</th><th>verdict</th></tr>\n";
  for (const ResultRow& row : r.results) {
    const char* verdict = !row.pass ? "not judged" : *row.pass ? "pass" : "FAIL";
    h << "<tr class=\""
      << (!row.pass   ? "na"
          : *row.pass ? "pass"
                      : "fail")
      << "\"><td>" << row.id << "</td><td>" << compare::html_escape(row.claim) << "</td><td>"
      << compare::html_escape(row.paper) << "</td><td>" << compare::html_escape(row.ours) << "</td><td>" << verdict
      << (row.reason.empty() ? "" : ": " + compare::html_escape(row.reason)) << "</td></tr>\n";
  }
  h << "</table>\n";
}

void write_cases_table(std::ostringstream& h, const StudyReport& r) {
  h << "<h2>Cases</h2>\n<table>\n<tr><th>case</th><th>θ initial (°)</th><th>θ steady (°)</th><th>stationary "
       "(steady)</th><th>vortex |x|/D, y/D</th><th>v⊥ peak / v_p</th><th>floor net flow / "
       "v_p</th><th>notes</th></tr>\n";
  for (const CaseMetrics& c : r.cases) {
    std::string notes;
    for (const std::string& w : c.warnings) notes += (notes.empty() ? "" : "; ") + w;
    h << "<tr><td>" << c.name << "</td><td>" << num(c.theta_initial_deg) << "</td><td>" << num(c.theta_steady_deg)
      << "</td><td>" << num(c.stationary_steady) << "</td><td>" << num(c.vortex_abs_x_over_D) << ", "
      << num(c.vortex_y_over_D) << "</td><td>" << num(c.sim.v_perp.peak_over_vp) << "</td><td>"
      << num(c.sim.floor.net_speed_over_vp) << "</td><td>" << compare::html_escape(notes) << "</td></tr>\n";
  }
  h << "</table>\n";
}

void write_cost_table(std::ostringstream& h, const StudyReport& r) {
  h << "<h2>Cost of the simulations</h2>\n<p>CPU of every thread, from sim.h5's per-step solver records; the cost "
       "per step is that of the first mm of travel (or of the travel done when shorter), and the projection is the "
       "settling as measured plus the scale's full travel at that cost per step.</p>\n<table>\n<tr><th>case</th>"
       "<th>spheres</th><th>settle: steps, CPU s</th><th>travel done (mm)</th><th>first mm: steps, CPU s/step, "
       "sweeps/step, capped</th><th>full travel (mm), steps</th><th>projected CPU (h)</th></tr>\n";
  for (const CaseMetrics& c : r.cases) {
    const CaseCost& k = c.cost;
    h << "<tr><td>" << c.name << "</td><td>" << k.spheres << "</td><td>" << k.settle.steps << ", "
      << num(k.settle.cpu_s) << "</td><td>" << num(k.travel_done_mm) << "</td><td>" << k.first_mm.steps << ", "
      << num(k.first_mm.cpu_s_per_step) << ", " << num(k.first_mm.sweeps_per_step) << ", "
      << num(100 * k.first_mm.capped_fraction) << " %</td><td>" << num(k.full_travel_mm) << ", "
      << k.full_indentation_steps << "</td><td>" << num(k.projected_cpu_s / 3600) << "</td></tr>\n";
  }
  h << "</table>\n";
}

}  // namespace

void write_metrics_json(const StudyReport& r, const fs::path& dir) {
  json j;
  j["scale"] = r.scale;
  j["command"] = r.command_line;
  j["cases"] = json::array();
  for (const CaseMetrics& c : r.cases) j["cases"].push_back(case_json(c));
  j["summary"] = json::object();
  for (const MuSummary& s : r.summary)
    j["summary"][num(s.mu)] = {{"theta_initial_deg", mean_sd_json(s.theta_initial)},
                               {"theta_steady_deg", mean_sd_json(s.theta_steady)},
                               {"vortex_abs_x_over_D", mean_sd_json(s.vortex_abs_x)},
                               {"vortex_y_over_D", mean_sd_json(s.vortex_y)},
                               {"v_perp_peak_over_vp", mean_sd_json(s.v_perp_peak)}};
  if (r.speed_difference) {
    j["speed_check"] = {{"theta_steady_difference_deg", *r.speed_difference}};
  } else {
    j["speed_check"] = nullptr;
    j["speed_check_reason"] = r.speed_check_reason;
  }
  j["results"] = json::array();
  for (const ResultRow& row : r.results)
    j["results"].push_back({{"id", row.id},
                            {"claim", row.claim},
                            {"paper", row.paper},
                            {"ours", row.ours},
                            {"pass", row.pass ? json(*row.pass) : json(nullptr)},
                            {"reason", row.reason.empty() ? json(nullptr) : json(row.reason)}});
  write_text_atomic(dir / "metrics.json", j.dump(1) + "\n");
}

void write_study_html(const StudyReport& r, const fs::path& dir) {
  const CaseMetrics& ref = reference_case(r.cases);
  {
    AtomicOutput figs(dir / "figures", "reproduce-figures");
    const fs::path f = figs.temp_path();
    plot_theta(f, r);
    plot_layers(f, ref);
    plot_vperp(f, r, ref.spec.mu);
    plot_eta(f, ref);
    plot_surface_and_column(f, ref);
    figs.commit();
  }
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>grainflow reproduce: " << r.scale
    << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;margin:auto}table{border-collapse:collapse}"
       "td,th{border:1px solid #ccc;padding:3px 6px;vertical-align:top}tr.pass td:last-child{color:#1a7f37}"
       "tr.fail td:last-child{color:#c62828;font-weight:bold}tr.na td:last-child{color:#777}"
       "img{max-width:100%}</style></head><body>\n";
  h << "<h1>Reproduction of Viswanathan et al. (Granular Matter 2015), scale " << r.scale << "</h1>\n<p>Command: <code>"
    << compare::html_escape(r.command_line) << "</code>. Reference case of the single-case figures: " << ref.name
    << ". Numbers in <a href=\"metrics.json\">metrics.json</a>; definitions in docs/reproduce.md.</p>\n";
  h << "<h2>The paper's results</h2>\n";
  write_results_table(h, r);
  write_cases_table(h, r);
  write_cost_table(h, r);
  h << "<h2>Figures</h2>\n";
  for (const FigureText& fig : kFigures)
    h << "<figure><h3>" << fig.title << "</h3><img alt=\"" << fig.title << "\" src=\"data:image/png;base64,"
      << compare::base64(read_bytes(dir / "figures" / (std::string(fig.id) + ".png"))) << "\"><figcaption>"
      << compare::html_escape(fig.caption) << "</figcaption></figure>\n";
  h << "</body></html>\n";
  write_text_atomic(dir / "index.html", h.str());
}

}  // namespace grainflow::pipeline::detail
