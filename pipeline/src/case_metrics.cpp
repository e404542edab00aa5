// SPDX-License-Identifier: MIT
#include "case_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "grainflow/compare/report.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/kinematics/fields_io.hpp"

namespace grainflow::pipeline::detail {
namespace fs = std::filesystem;

namespace {
constexpr double kSteadyFrom = 2.0 / 3.0;  ///< θ steady: windows whose middle lies in the last third of the travel
constexpr double kInitialMm = 1.0;         ///< θ initial: windows that end within the first mm

double mean_of(const std::vector<double>& v) {
  double s = 0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n ? s / double(n) : kNaN;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

double deg_atan(double mu) { return std::atan(mu) * 180.0 / M_PI; }

/// lo ≤ v ≤ hi, false for NaN (quiet comparisons: the tests trap FE_INVALID).
bool within(double v, double lo, double hi) { return std::islessequal(lo, v) && std::islessequal(v, hi); }

void theta_numbers(CaseMetrics& m, const kinematics::Fields& f, double start_mm) {
  std::vector<double> initial, steady, stationary;
  for (const kinematics::StagnationWindow& w : f.stagnation) {
    ThetaWindow t;
    t.penetration_mm = w.penetration_mm + start_mm, t.travel_mm = w.travel_mm;
    t.theta_deg = w.valid ? w.theta_deg : kNaN, t.theta_sd_deg = w.theta_sd_deg;
    t.stationary = w.stationary, t.candidates = w.candidates, t.valid = w.valid;
    m.windows.push_back(t);
    if (!w.valid) continue;
    if (t.penetration_mm + 0.5 * t.travel_mm <= kInitialMm + 1e-9) initial.push_back(t.theta_deg);
    if (t.penetration_mm >= kSteadyFrom * m.travel_mm)
      steady.push_back(t.theta_deg), stationary.push_back(double(w.stationary));
  }
  m.theta_initial_deg = mean_of(initial), m.theta_steady_deg = mean_of(steady);
  m.stationary_steady = mean_of(stationary);
  if (initial.empty()) m.warnings.push_back("no valid θ window inside the first mm of travel: θ initial is undefined");
  if (steady.empty()) m.warnings.push_back("no valid θ window in the last third of the travel: θ steady is undefined");
}

void vortex_numbers(CaseMetrics& m, const kinematics::Fields& f, double start_mm) {
  std::vector<double> ax, ay;
  for (const kinematics::VortexWindow& v : f.vortices) {
    if (v.penetration_mm + start_mm < kSteadyFrom * m.travel_mm) continue;
    if (v.left_valid) ax.push_back(std::abs(v.left_X)), ay.push_back(v.left_Y);
    if (v.right_valid) ax.push_back(std::abs(v.right_X)), ay.push_back(v.right_Y);
  }
  m.vortex_abs_x_over_D = mean_of(ax), m.vortex_y_over_D = mean_of(ay);
  if (ax.empty()) m.warnings.push_back("kinematics found no vortex centre in the last third of the travel");
}

void eta_snapshot(CaseMetrics& m, const kinematics::Fields& f, const compare::Side& side, double D_mm) {
  const kinematics::FieldsTable& t = f.particles;
  if (t.rows() == 0) return m.warnings.push_back("the camera path has no particles: no η map");
  const long long last = *std::max_element(t.frame.begin(), t.frame.end());
  const double px_per_D = D_mm / side.tracks.pixel_size_mm;
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.frame[i] != last || !std::isfinite(t.eta[i])) continue;
    m.eta_X.push_back((t.x[i] - side.view.origin_x_px) / px_per_D);
    m.eta_Y.push_back((side.view.origin_y_px - t.y[i]) / px_per_D);  // image rows grow downwards
    m.eta.push_back(t.eta[i]);
  }
  if (m.eta.empty()) m.warnings.push_back("no particle with a valid η at the last frame");
}
}  // namespace

CaseMetrics case_metrics(const CasePaths& paths, const CaseSpec& spec, double travel_mm) {
  CaseMetrics m;
  m.spec = spec, m.name = spec.name(), m.travel_mm = travel_mm;
  const kinematics::Fields f = kinematics::read_fields_h5(paths.fields());
  const compare::Side side = compare::load_side(paths.rendered(), m.name);
  const double start_mm = side.view.start_penetration_mm;
  theta_numbers(m, f, start_mm);
  vortex_numbers(m, f, start_mm);
  m.layers = f.layers;
  eta_snapshot(m, f, side, 0.5 * f.meta.punch_width_mm);
  m.sim = read_sim_analyses(paths.sim_analyses());
  return m;
}

MeanSd mean_sd(const std::vector<double>& values) {
  MeanSd r;
  double s = 0;
  for (double v : values)
    if (std::isfinite(v)) s += v, ++r.n;
  r.mean = r.n ? s / double(r.n) : kNaN;
  double q = 0;
  for (double v : values)
    if (std::isfinite(v)) q += (v - r.mean) * (v - r.mean);
  r.sd = r.n > 1 ? std::sqrt(q / double(r.n - 1)) : kNaN;
  return r;
}

std::vector<MuSummary> summarise(const std::vector<CaseMetrics>& cases) {
  std::vector<MuSummary> out;
  for (const CaseMetrics& c : cases) {
    if (c.spec.speed_check) continue;
    if (std::none_of(out.begin(), out.end(), [&](const MuSummary& s) { return s.mu == c.spec.mu; }))
      out.push_back(MuSummary{c.spec.mu, {}, {}, {}, {}, {}});
  }
  std::sort(out.begin(), out.end(), [](const MuSummary& a, const MuSummary& b) { return a.mu < b.mu; });
  for (MuSummary& s : out) {
    std::vector<double> ti, ts, vx, vy, vp;
    for (const CaseMetrics& c : cases) {
      if (c.spec.speed_check || c.spec.mu != s.mu) continue;
      ti.push_back(c.theta_initial_deg), ts.push_back(c.theta_steady_deg);
      vx.push_back(c.vortex_abs_x_over_D), vy.push_back(c.vortex_y_over_D), vp.push_back(c.sim.v_perp.peak_over_vp);
    }
    s.theta_initial = mean_sd(ti), s.theta_steady = mean_sd(ts), s.vortex_abs_x = mean_sd(vx);
    s.vortex_y = mean_sd(vy), s.v_perp_peak = mean_sd(vp);
  }
  return out;
}

std::optional<double> speed_check_difference(const std::vector<CaseMetrics>& cases) {
  for (const CaseMetrics& fast : cases) {
    if (!fast.spec.speed_check) continue;
    for (const CaseMetrics& base : cases)
      if (!base.spec.speed_check && base.spec.mu == fast.spec.mu && base.spec.seed == fast.spec.seed)
        return fast.theta_steady_deg - base.theta_steady_deg;
  }
  return std::nullopt;
}

namespace {
const MuSummary* at_mu(const std::vector<MuSummary>& s, double mu) {
  for (const MuSummary& m : s)
    if (std::abs(m.mu - mu) < 1e-12) return &m;
  return nullptr;
}
ResultRow verdict(ResultRow r, bool ok, std::string why_not) {
  r.pass = ok;
  while (why_not.size() >= 2 && why_not.compare(why_not.size() - 2, 2, "; ") == 0) why_not.resize(why_not.size() - 2);
  if (!ok) r.reason = why_not;
  return r;
}

/// Peak |ω| of one layer of the profiles.
double layer_peak(const kinematics::LayerProfiles& l, int layer) {
  double peak = -1;
  for (std::size_t i = 0; i < l.layer.size(); ++i)
    if (l.layer[i] == layer && std::isfinite(l.vorticity_mean[i])) peak = std::max(peak, std::abs(l.vorticity_mean[i]));
  return peak < 0 ? kNaN : peak;
}

/// Mean η of the particles in a box of the punch frame (X/D, Y/D).
double eta_in(const CaseMetrics& c, double x_lo, double x_hi, double y_lo, double y_hi) {
  std::vector<double> v;
  for (std::size_t i = 0; i < c.eta.size(); ++i)
    if (std::abs(c.eta_X[i]) >= x_lo && std::abs(c.eta_X[i]) <= x_hi && c.eta_Y[i] >= y_lo && c.eta_Y[i] <= y_hi)
      v.push_back(c.eta[i]);
  return mean_of(v);
}

std::vector<ResultRow> judge_theta(const std::vector<MuSummary>& summary, const std::optional<double>& speed) {
  std::vector<ResultRow> rows;
  const MuSummary* m4 = at_mu(summary, 0.4);
  ResultRow r1{"R1",
               "θ(Y): a large initial value, then a limiting value",
               "θ ≈ 50° at first (40–60°); θ steady → tan⁻¹ 0.4 = 21.8° (±3°)",
               "",
               std::nullopt,
               ""};
  if (!m4) {
    r1.reason = "no μ = 0.4 case in this study";
    rows.push_back(r1);
  } else {
    r1.ours = "θ initial " + fmt("%.1f°", m4->theta_initial.mean) + ", θ steady " + fmt("%.1f°", m4->theta_steady.mean);
    const bool init_ok = within(m4->theta_initial.mean, 40, 60);
    const bool steady_ok = within(m4->theta_steady.mean, deg_atan(0.4) - 3, deg_atan(0.4) + 3);
    rows.push_back(verdict(r1, init_ok && steady_ok,
                           std::string(init_ok ? "" : "θ initial outside 40–60°; ") +
                               (steady_ok ? "" : "θ steady more than 3° from 21.8°")));
  }
  ResultRow r2{
      "R2", "the limit does not depend on the punch speed", "same θ at two speeds (within 3°)", "", std::nullopt, ""};
  if (!speed) {
    r2.reason = "no speed-check case in this study (reproduce --speed-check)";
    rows.push_back(r2);
  } else {
    r2.ours = "θ steady at 4× the speed minus at the base speed: " + fmt("%+.1f°", *speed);
    rows.push_back(verdict(r2, within(*speed, -3, 3), "θ steady differs by more than 3° between the speeds"));
  }
  ResultRow r3{"R3", "θ grows with μ", "θ steady within 4° of tan⁻¹ μ at μ = 0.2 and 0.8, 0.2 < 0.4 < 0.8",
               "",   std::nullopt,     ""};
  if (summary.size() < 2) {
    r3.reason = "one μ only";
    rows.push_back(r3);
    return rows;
  }
  bool ordered = true, near = true;
  for (std::size_t i = 0; i < summary.size(); ++i) {
    r3.ours += (i ? ", " : "") + fmt("μ %.2g: ", summary[i].mu) + fmt("%.1f°", summary[i].theta_steady.mean);
    if (i > 0 && !std::isgreater(summary[i].theta_steady.mean, summary[i - 1].theta_steady.mean)) ordered = false;
    const double t = deg_atan(summary[i].mu);
    if (std::abs(summary[i].mu - 0.4) > 1e-12 && !within(summary[i].theta_steady.mean, t - 4, t + 4)) near = false;
  }
  rows.push_back(verdict(r3, ordered && near,
                         std::string(ordered ? "" : "θ steady does not grow with μ; ") +
                             (near ? "" : "θ steady more than 4° from tan⁻¹ μ at a μ other than 0.4")));
  return rows;
}

std::vector<ResultRow> judge_flow(const CaseMetrics& ref, const std::vector<MuSummary>& summary) {
  std::vector<ResultRow> rows;
  const MuSummary* m4 = at_mu(summary, ref.spec.mu);
  ResultRow r4{"R4",
               "two counter-rotating vortices beside the zone, just below the punch face",
               "layer-1 ω peaks at |x/D| ≈ 1.25 (±0.2), within 0.6 D below the face",
               "",
               std::nullopt,
               ""};
  const double vx = m4 ? m4->vortex_abs_x.mean : kNaN, vy = m4 ? m4->vortex_y.mean : kNaN;
  r4.ours = "|x/D| " + fmt("%.2f", vx) + ", y/D " + fmt("%.2f", vy);
  rows.push_back(verdict(r4, within(vx, 1.05, 1.45) && within(vy, -0.6, 0),
                         std::isfinite(vx) ? "the centres lie outside 1.25 ± 0.2 D or not just below the face"
                                           : "no vortex centre found"));
  ResultRow r5{"R5",
               "ω decays fast with depth; velocities differ from v_p only near the punch",
               "Fig. 6: layer-3 peak |ω| well below layer 1's (here: < ½)",
               "",
               std::nullopt,
               ""};
  const double p1 = layer_peak(ref.layers, 0), p3 = layer_peak(ref.layers, 2);
  r5.ours = "peak |ω| layer 1 " + fmt("%.3g", p1) + " 1/s, layer 3 " + fmt("%.3g", p3) + " 1/s";
  rows.push_back(verdict(r5, std::isless(p3, 0.5 * p1), "layer 3's peak |ω| is not below half of layer 1's"));
  ResultRow r6{"R6",
               "shear bands from the punch edges bound the zone; η accumulates there",
               "Fig. 7: η high along the bands (here: mean η at 0.8 ≤ |X| ≤ 1.2, −1 ≤ Y ≤ 0 over twice that at "
               "|X| ≤ 0.3, −0.5 ≤ Y ≤ 0)",
               "",
               std::nullopt,
               ""};
  const double band = eta_in(ref, 0.8, 1.2, -1, 0), core = eta_in(ref, 0, 0.3, -0.5, 0);
  r6.ours = "mean η bands " + fmt("%.3f", band) + ", zone core " + fmt("%.3f", core);
  rows.push_back(verdict(r6, std::isgreater(band, 2 * core), "η along the bands is not twice that of the zone's core"));
  const SimAnalyses& a = ref.sim;
  ResultRow r7{"R7",
               "v⊥ = ⟨|v_z|⟩ per z-plane peaks just inside the front and back faces",
               "≈ 3.5 % of v_p (here: 2–5 %), within 3 d of a face",
               "",
               std::nullopt,
               ""};
  const double peak = m4 ? m4->v_perp_peak.mean : a.v_perp.peak_over_vp;
  const double to_face = std::min(a.v_perp.peak_z_mm, a.thickness_mm - a.v_perp.peak_z_mm);
  r7.ours = "peak " + fmt("%.2f %%", 100 * peak) + " of v_p at z = " + fmt("%.1f mm", a.v_perp.peak_z_mm) +
            (a.periodic_z ? " (periodic z: no faces)" : "") + "; from frame-to-frame displacements (not judged) " +
            fmt("%.2f %%", 100 * a.v_perp.frame_peak_over_vp) + " at z = " + fmt("%.1f mm", a.v_perp.frame_peak_z_mm);
  const bool face_ok = a.periodic_z || std::islessequal(to_face, 3 * a.diameter_mm);
  const bool peak_ok = within(peak, 0.02, 0.05);
  rows.push_back(verdict(
      r7, peak_ok && face_ok,
      std::string(peak_ok ? "" : "peak outside 2–5 % of v_p; ") + (face_ok ? "" : "the peak is not beside a face")));
  ResultRow r8{"R8",
               "the free surface piles up beside the punch; a vertical column under it buckles",
               "Figs. 9–10 (here: pile-up > ½ d and a column sphere displaced sideways by > ½ d)",
               "",
               std::nullopt,
               ""};
  r8.ours = "pile-up " + fmt("%.2f mm", a.surface.pileup_mm) + " at x = " + fmt("%.1f mm", a.surface.pileup_x_mm) +
            ", column max sideways " + fmt("%.2f mm", a.column.max_lateral_mm) + ", end tilt " +
            fmt("%.1f°", a.column.end_tilt_deg);
  rows.push_back(verdict(r8,
                         std::isgreater(a.surface.pileup_mm, 0.5 * a.diameter_mm) &&
                             std::isgreater(a.column.max_lateral_mm, 0.5 * a.diameter_mm),
                         "no pile-up above ½ d or no column sphere moved sideways by ½ d"));
  ResultRow r9{"R9",
               "no flow along the container floor",
               "Sec. 3.2 (here: net flow of the spheres within 2 d of the floor, steady part, < 5 % of v_p)",
               "",
               std::nullopt,
               ""};
  r9.ours = "floor net flow " + fmt("%.2f %%", 100 * a.floor.net_speed_over_vp) + " of v_p (instantaneous |v| " +
            fmt("%.2f %%", 100 * a.floor.mean_speed_over_vp) + ")";
  rows.push_back(verdict(r9, std::isless(a.floor.net_speed_over_vp, 0.05), "the spheres along the floor flow"));
  return rows;
}
}  // namespace

// The case the figures and the single-case checks use: μ = 0.4 seed 1 at the base speed, else the first.
const CaseMetrics& reference_case(const std::vector<CaseMetrics>& cases) {
  for (const CaseMetrics& c : cases)
    if (!c.spec.speed_check && std::abs(c.spec.mu - 0.4) < 1e-12 && c.spec.seed == 1) return c;
  return cases.front();
}

std::vector<ResultRow> judge(const std::vector<CaseMetrics>& cases, const std::vector<MuSummary>& summary,
                             const std::optional<double>& speed_difference) {
  std::vector<ResultRow> rows = judge_theta(summary, speed_difference);
  const std::vector<ResultRow> flow = judge_flow(reference_case(cases), summary);
  rows.insert(rows.end(), flow.begin(), flow.end());
  return rows;
}

}  // namespace grainflow::pipeline::detail
