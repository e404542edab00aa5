// SPDX-License-Identifier: MIT
#include "figures.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/core/text.hpp"
#include "opencv_io.hpp"  // imwrite of the composed figure

namespace grainflow::compare::detail {
namespace fs = std::filesystem;
using compare::plot_png_svg;

namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string num(double v) {
  if (std::isnan(v)) return "NaN";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// OpenCV's Hershey fonts are ASCII only.
std::string ascii(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text.compare(i, 2, "θ") == 0) {
      out += "theta", ++i;
    } else if (text.compare(i, 2, "°") == 0) {
      out += " deg", ++i;
    } else if (text.compare(i, 2, "μ") == 0) {
      out += "mu", ++i;
    } else if ((unsigned char)text[i] < 0x80) {
      out += text[i];
    }
  }
  return out;
}

double percentile_abs(std::vector<double> values, double q) {
  std::vector<double> a;
  for (double v : values)
    if (!std::isnan(v)) a.push_back(std::abs(v));
  if (a.empty()) return 0.0;
  const std::size_t k = std::min(a.size() - 1, std::size_t(q * double(a.size() - 1)));
  std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(k), a.end());
  return a[k];
}

const std::vector<double>& quantity_of(const GridField& f, const std::string& quantity) {
  return quantity == "vorticity" ? f.vorticity : f.strain_rate;
}

// Grid values scaled by d/v_p (taken as the cell size over v_p) so that runs at different speeds share a scale.
double rate_scale(const SideFields& s) { return s.field.cell_mm / std::abs(s.punch_speed_mm_s); }

void write_field_data(const fs::path& dir, const std::string& stem, const SideFields& s, const std::string& quantity,
                      double half_width_mm) {
  const GridField& f = s.field;
  const std::vector<double>& q = quantity_of(f, quantity);
  const double k = rate_scale(s), D = half_width_mm, vp = std::abs(s.punch_speed_mm_s);
  std::ofstream map(dir / (stem + ".map.dat")), arrows(dir / (stem + ".arrows.dat")), zone(dir / (stem + ".zone.dat")),
      vort(dir / (stem + ".vortex.dat"));
  map << "# x/D y/D value(" << quantity << " × d/v_p)\n";
  for (int j = 0; j < f.ny; ++j) {
    for (int i = 0; i < f.nx; ++i)
      map << num(f.x_mm(i) / D) << ' ' << num(f.y_mm(j) / D) << ' ' << num(q[f.index(i, j)] * k) << '\n';
    map << '\n';
  }
  // Lab-frame arrows (the punch moves down at v_p), every other cell, one v_p drawn 1.6 cells long.
  arrows << "# x/D y/D du dv (lab frame, 1.6 cells per v_p)\n";
  const double len = 1.6 * f.cell_mm / D;
  for (int j = 0; j < f.ny; j += 2)
    for (int i = 0; i < f.nx; i += 2) {
      const std::size_t c = f.index(i, j);
      if (std::isnan(f.u_mm_s[c])) continue;
      arrows << num(f.x_mm(i) / D) << ' ' << num(f.y_mm(j) / D) << ' ' << num(f.u_mm_s[c] / vp * len) << ' '
             << num((f.v_mm_s[c] - vp) / vp * len) << '\n';
    }
  zone << "# stagnation-zone outline x/D y/D (kinematics: punch corner, apex, punch corner)\n";
  for (std::size_t i = 0; i < s.zone_x_mm.size(); ++i)
    zone << num(s.zone_x_mm[i] / D) << ' ' << num(s.zone_y_mm[i] / D) << '\n';
  zone << "NaN NaN\n";  // never empty, so that gnuplot draws nothing rather than failing
  // The reference arrow, one v_p long, downwards in the lower right corner (the punch's own lab-frame velocity).
  std::ofstream ref(dir / (stem + ".ref.dat"));
  ref << "# x/D y/D du dv: the reference arrow of length v_p\n"
      << num((f.x0_mm + (f.nx - 3) * f.cell_mm) / D) << ' ' << num((f.y0_mm + 4 * f.cell_mm) / D) << ' ' << 0 << ' '
      << num(-len) << '\n';
  vort << "# vortex centres x/D y/D\n";
  for (const VortexCentre* c : {&s.vortices.left, &s.vortices.right})
    if (c->found) vort << num(c->x_mm / D) << ' ' << num(c->y_mm / D) << '\n';
  vort << "NaN NaN\n";
}

}  // namespace

bool write_streak_figure(const fs::path& dir, const std::string& id, const Side& experiment, const Side& simulation,
                         std::string& caption) {
  std::vector<cv::Mat> panels;
  std::ostringstream cap;
  for (const Side* s : {&experiment, &simulation}) {
    if (s->streaks.empty()) {
      cap << s->label << ": no frames. ";
      continue;
    }
    const int w = s->streaks.width_px, h = s->streaks.height_px, used = s->streaks.frames;
    std::vector<unsigned char> px(s->streaks.grey.begin(), s->streaks.grey.end());
    cv::Mat grey(h, w, CV_8U, px.data()), colour;
    cv::cvtColor(grey, colour, cv::COLOR_GRAY2BGR);
    // Punch outline: |x| ≤ D, y ≥ 0 in the punch frame.
    const double half_px = 0.5 * (s->punch_width_mm > 0 ? s->punch_width_mm : 35.0) / s->tracks.pixel_size_mm;
    cv::rectangle(colour, cv::Point(int(std::lround(s->view.origin_x_px - half_px)), -10),
                  cv::Point(int(std::lround(s->view.origin_x_px + half_px)), int(std::lround(s->view.origin_y_px))),
                  cv::Scalar(40, 40, 220), 2);
    // Scale bar: 5 mm (or 1 mm on a narrow view), white on a dark box in the lower left corner.
    const double bar_mm = w * s->tracks.pixel_size_mm >= 20.0 ? 5.0 : 1.0;
    const int bar_px = int(std::lround(bar_mm / s->tracks.pixel_size_mm)), y0 = h - 14;
    cv::rectangle(colour, cv::Point(4, y0 - 22), cv::Point(16 + bar_px + 70, h - 4), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::line(colour, cv::Point(10, y0), cv::Point(10 + bar_px, y0), cv::Scalar(255, 255, 255), 3);
    cv::putText(colour, (bar_mm >= 5 ? "5 mm" : "1 mm"), cv::Point(16 + bar_px, y0 + 5), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    // The label is shrunk until it fits the panel's width, so that it is never cut off.
    const std::string text = ascii(s->label) + " (" + std::to_string(used) + " frames stacked)";
    double font = 0.7;
    int base = 0;
    while (font > 0.3 && cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, font, 2, &base).width > w - 16) font -= 0.05;
    cv::Mat band(34, w, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(band, text, cv::Point(8, 24), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
    cv::Mat panel;
    cv::vconcat(band, colour, panel);
    panels.push_back(panel);
    cap << s->label << ": " << used << " frames. ";
  }
  if (panels.empty()) {
    caption = cap.str();
    return false;
  }
  // Same scale on both sides is checked before; pad the narrower panel so that they stack.
  int w = 0;
  for (const auto& p : panels) w = std::max(w, p.cols);
  for (auto& p : panels)
    if (p.cols < w) cv::copyMakeBorder(p, p, 0, 0, 0, w - p.cols, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
  cv::Mat all;
  cv::vconcat(panels, all);
  if (!opencv_io::table().imwrite((dir / (id + ".png")).string(), all))
    throw std::runtime_error("cannot write " + (dir / (id + ".png")).string());
  caption =
      "Per-pixel maximum of consecutive punch-frame frames (bright balls trace their pathlines; the "
      "stagnation zone under the punch stays sharp). Punch outlined in red; scale bar lower left. " +
      cap.str();
  return true;
}

void plot_theta(const fs::path& dir, const std::string& id, const std::vector<ThetaPoint>& experiment,
                const std::vector<ThetaPoint>& simulation, const std::string& label_exp, const std::string& label_sim,
                double friction) {
  bool any = false;
  for (const auto& [name, pts] : {std::pair{"exp", &experiment}, std::pair{"sim", &simulation}}) {
    for (const ThetaPoint& p : *pts) any = any || std::isfinite(p.theta_deg);
    std::ofstream out(dir / (id + "." + name + ".dat"));
    out << "# Y_mm theta_deg theta_sd_deg\n";
    for (const ThetaPoint& p : *pts)
      out << num(p.penetration_mm) << ' ' << num(p.theta_deg) << ' ' << num(p.theta_sd_deg) << '\n';
    out << "NaN NaN NaN\n";
  }
  std::ostringstream b;
  b << "set xlabel 'punch penetration Y (mm)'\nset ylabel 'stagnation-zone base angle θ (deg)'\n"
    << "set key outside bottom center horizontal\nset grid\n"
    << (any ? "set yrange [0:*]\n" : "set yrange [0:90]\nset xrange [0:1]\n")
    << "set offsets graph 0.02, graph 0.02, 0, 0\n";
  b << "plot '" << id << ".exp.dat' using 1:2:3 with yerrorlines pt 7 lc rgb '#1f77b4' title '" << label_exp
    << "', \\\n"
    << "     '" << id << ".sim.dat' using 1:2:3 with yerrorlines pt 5 lc rgb '#d62728' title '" << label_sim << "'";
  if (friction > 0.0)
    // θ is the zone's base angle (kinematics), set beside tan⁻¹ μ as in the paper.
    b << ", \\\n     " << num(std::atan(friction) * 180.0 / M_PI) << " with lines dt 2 lw 2 lc rgb 'black' title "
      << "'tan^{-1} μ, μ = " << num(friction) << "'";
  b << "\n";
  plot_png_svg(dir, id, 800, 500, b.str());
}

void plot_field_pair(const fs::path& dir, const std::string& id, const std::string& quantity,
                     const SideFields& experiment, const SideFields& simulation, double half_width_mm) {
  const bool vort = quantity == "vorticity";
  std::vector<double> all;
  for (const SideFields* s : {&experiment, &simulation}) {
    const double k = rate_scale(*s);
    for (double v : quantity_of(s->field, quantity)) all.push_back(v * k);
  }
  double m = percentile_abs(all, 0.98);
  if (!(m > 0.0)) m = 1.0;
  write_field_data(dir, id + ".exp", experiment, quantity, half_width_mm);
  write_field_data(dir, id + ".sim", simulation, quantity, half_width_mm);
  const GridField& f = experiment.field;
  const double D = half_width_mm;
  std::ostringstream b;
  b << "set multiplot layout 2,1\nset size ratio -1\nset key outside right top vertical font ',9'\n";
  b << "set xrange [" << num(f.x0_mm / D) << ":" << num((f.x0_mm + f.nx * f.cell_mm) / D) << "]\n";
  b << "set yrange [" << num(f.y0_mm / D) << ":" << num((f.y0_mm + f.ny * f.cell_mm) / D) << "]\n";
  b << "set xlabel 'x/D'\nset ylabel 'y/D'\n";
  if (vort) {
    b << "set cbrange [" << num(-m) << ":" << num(m)
      << "]\nset palette defined (0 '#2166ac', 0.5 'white', 1 '#b2182b')\n"
      << "set cblabel 'ω d/v_p'\n";
  } else {
    b << "set cbrange [0:" << num(m)
      << "]\nset palette defined (0 'white', 0.3 '#fdae61', 0.7 '#d7191c', 1 '#67001f')\n"
      << "set cblabel 'ε̇_S d/v_p'\n";
  }
  b << "set object 1 rectangle from -1,0 to 1," << num((f.y0_mm + f.ny * f.cell_mm) / D)
    << " fc rgb '#888888' fs solid 0.6 front\n";
  for (const auto& [tag, s] : {std::pair{"exp", &experiment}, std::pair{"sim", &simulation}}) {
    b << "set title '" << s->label << "'\n";
    b << "plot '" << id << "." << tag << ".map.dat' using 1:2:3 with image notitle, \\\n"
      << "     '" << id << "." << tag << ".arrows.dat' using 1:2:3:4 with vectors head filled size screen 0.008,20 "
      << "lw 1.2 lc rgb '#222222' notitle, \\\n"
      << "     '" << id << "." << tag << ".ref.dat' using 1:2:3:4 with vectors head filled size screen 0.008,20 lw 2.5 "
      << "lc rgb 'black' title 'v_p (lab frame)', \\\n"
      << "     '" << id << "." << tag
      << ".zone.dat' using 1:2 with linespoints pt 7 ps 0.8 lw 2 lc rgb '#00a000' title "
      << "'stagnation zone', \\\n"
      << "     '" << id << "." << tag << ".vortex.dat' using 1:2 with points pt 6 ps 2.5 lw 3 lc rgb 'black' title "
      << "'vortex centre'\n";
  }
  b << "unset multiplot\nunset object 1\n";
  plot_png_svg(dir, id, 900, 900, b.str());
}

void plot_eta_pair(const fs::path& dir, const std::string& id, const EtaSnapshot& experiment,
                   const EtaSnapshot& simulation, double half_width_mm) {
  const double D = half_width_mm;
  std::vector<double> all;
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY;
  for (const auto& [tag, s] : {std::pair{"exp", &experiment}, std::pair{"sim", &simulation}}) {
    std::ofstream out(dir / (id + "." + tag + ".dat"));
    out << "# x/D y/D eta (accumulated strain from the side's first frame)\n";
    for (std::size_t i = 0; i < s->eta.size(); ++i) {
      out << num(s->x_mm[i] / D) << ' ' << num(s->y_mm[i] / D) << ' ' << num(s->eta[i]) << '\n';
      all.push_back(s->eta[i]);
      xlo = std::min(xlo, s->x_mm[i] / D), xhi = std::max(xhi, s->x_mm[i] / D), ylo = std::min(ylo, s->y_mm[i] / D);
    }
    out << "NaN NaN NaN\n";
  }
  double m = percentile_abs(all, 0.98);
  if (!(m > 0.0)) m = 1.0;
  if (!(xlo < xhi)) xlo = -2, xhi = 2, ylo = -2;
  std::ostringstream b;
  b << "set multiplot layout 2,1\nset size ratio -1\nset xlabel 'x/D'\nset ylabel 'y/D'\n"
    << "set xrange [" << num(xlo) << ":" << num(xhi) << "]\nset yrange [" << num(ylo) << ":0.3]\n"
    << "set cbrange [0:" << num(m) << "]\nset cblabel 'η'\n"
    << "set palette defined (0 'white', 0.3 '#9ecae1', 0.7 '#3182bd', 1 '#08306b')\n"
    << "set object 1 rectangle from -1,0 to 1,0.3 fc rgb '#888888' fs solid 0.6 front\n";
  for (const auto& [tag, s] : {std::pair{"exp", &experiment}, std::pair{"sim", &simulation}}) {
    b << "set title '" << s->label << ", Y = " << num(s->penetration_mm) << " mm'\n"
      << "plot '" << id << "." << tag << ".dat' using 1:2:3 with points pt 7 ps 0.35 lc palette notitle\n";
  }
  b << "unset multiplot\nunset object 1\n";
  plot_png_svg(dir, id, 900, 900, b.str());
}

void plot_layers(const fs::path& dir, const std::string& id, const SideFields& experiment, const SideFields& simulation,
                 double half_width_mm) {
  const double D = half_width_mm;
  bool any[4][2] = {};  // a finite ω / ε̇S in the layer: gnuplot cannot autoscale an axis without one
  for (const auto& [tag, s] : {std::pair{"exp", &experiment}, std::pair{"sim", &simulation}}) {
    const GridField& f = s->field;
    const double k = rate_scale(*s);
    std::ofstream out(dir / (id + "." + tag + ".dat"));
    out << "# layer x/D omega*d/v_p strain_rate*d/v_p (layer 1 adjoins the punch face)\n";
    int layer = 0;
    for (int j = f.ny - 1; j >= 0 && layer < 3; --j) {
      if (f.y_mm(j) >= 0.0) continue;
      ++layer;
      for (int i = 0; i < f.nx; ++i) {
        const std::size_t c = f.index(i, j);
        if (std::abs(f.x_mm(i)) > 1.5 * D || std::isnan(f.vorticity[c])) continue;
        out << layer << ' ' << num(f.x_mm(i) / D) << ' ' << num(f.vorticity[c] * k) << ' ' << num(f.strain_rate[c] * k)
            << '\n';
        any[layer][0] = any[layer][0] || std::isfinite(f.vorticity[c]);
        any[layer][1] = any[layer][1] || std::isfinite(f.strain_rate[c]);
      }
    }
    out << "0 NaN NaN NaN\n";
  }
  std::ostringstream b;
  b << "set multiplot layout 3,2\nset grid\nset xrange [-1.5:1.5]\nset key outside bottom center horizontal font "
       "',8'\n";
  for (int layer = 1; layer <= 3; ++layer) {
    for (int col = 0; col < 2; ++col) {
      const int c = col == 0 ? 3 : 4;
      b << (any[layer][col] ? "set autoscale y\n" : "set yrange [-1:1]\n");  // an empty panel, not a failed report
      b << "set title 'layer " << layer << " under the punch: " << (col == 0 ? "ω" : "ε̇_S") << "'\n"
        << "set xlabel 'x/D'\nset ylabel '" << (col == 0 ? "ω d/v_p" : "ε̇_S d/v_p") << "'\n"
        << "plot '" << id << ".exp.dat' using 2:($1==" << layer << " ? $" << c << " : NaN) with points pt 7 ps 0.6 "
        << "lc rgb '#1f77b4' title '" << experiment.label << "', \\\n"
        << "     '" << id << ".sim.dat' using 2:($1==" << layer << " ? $" << c << " : NaN) with points pt 5 ps 0.6 "
        << "lc rgb '#d62728' title '" << simulation.label << "'\n";
    }
  }
  b << "unset multiplot\n";
  plot_png_svg(dir, id, 1000, 1000, b.str());
}

namespace {
// Particles followed first → last frame: x/D y/D at the first (block 0) and the last frame (block 1).
std::size_t write_followed(const fs::path& file, const kinematics::FollowedParticles& f, double D, double& mean_dy) {
  std::ofstream out(file);
  out << "# x/D y/D; block 0: first frame, block 1: last frame\n";
  const std::size_t n = f.particle.size();
  double sum = 0;
  for (int block = 0; block < 2; ++block) {
    const std::vector<double>& pos = block == 0 ? f.first_position_mm : f.last_position_mm;
    for (std::size_t i = 0; i < n; ++i) out << num(pos[3 * i] / D) << ' ' << num(pos[3 * i + 1] / D) << '\n';
    out << "NaN NaN\n\n\n";
  }
  for (std::size_t i = 0; i < n; ++i) sum += f.last_position_mm[3 * i + 1] - f.first_position_mm[3 * i + 1];
  mean_dy = n ? sum / double(n) : kNaN;
  return n;
}

std::string followed_plot(const std::string& id, const std::string& what) {
  std::ostringstream b;
  b << "set xlabel 'x/D'\nset ylabel 'y/D'\nset grid\nset size ratio -1\nset key outside top center horizontal\n"
    << "plot '" << id << ".dat' index 0 using 1:2 with points pt 7 ps 0.4 lc rgb '#1f77b4' title '" << what
    << " at the start', \\\n     '" << id << ".dat' index 1 using 1:2 with points pt 7 ps 0.4 lc rgb '#d62728' "
    << "title 'the same particles at the end'\n";
  return b.str();
}
}  // namespace

namespace {
/// Mean |v_z|/v_p against z (the slab's departure from plane flow), sim_vz.*.
void plot_vz_profile(const fs::path& dir, const kinematics::Fields& k, std::vector<Figure>& figures,
                     Simulation3d& out) {
  out.vz_z_mm = k.vz.z_mm;
  out.vz_mean_abs_over_vp = k.vz.mean_abs_vz_over_vp;
  {
    std::ofstream f(dir / "sim_vz.dat");
    f << "# z_mm mean|v_z|/v_p count\n";
    for (std::size_t i = 0; i < k.vz.z_mm.size(); ++i)
      f << num(k.vz.z_mm[i]) << ' ' << num(k.vz.mean_abs_vz_over_vp[i]) << ' ' << k.vz.count[i] << '\n';
    f << "NaN NaN 0\n";
  }
  plot_png_svg(dir, "sim_vz", 700, 450,
               "set xlabel 'z (mm from the glass)'\nset ylabel 'mean |v_z| / v_p'\nset grid\nset yrange [0:*]\n"
               "plot 'sim_vz.dat' using 1:2 with linespoints pt 7 lc rgb '#d62728' title 'simulation, last frame'\n");
  figures.push_back({"sim_vz", "Simulation: mean |v_z|/v_p against the distance z from the glass",
                     "Out-of-plane speed in planes parallel to the glass (kinematics vz_profile), last frame: how "
                     "far from plane flow the slab seen by the camera is.",
                     true});
}

/// A followed set of particles at the start and the end, <id>.*; returns how many, and their mean y shift.
std::size_t plot_followed(const fs::path& dir, const std::string& id, const std::string& what,
                          const kinematics::FollowedParticles& f, double D, Figure figure, std::vector<Figure>& figures,
                          double& mean_dy) {
  const std::size_t n = write_followed(dir / (id + ".dat"), f, D, mean_dy);
  plot_png_svg(dir, id, 900, 500, followed_plot(id, what));
  figures.push_back(std::move(figure));
  return n;
}

/// v∥/v_p of the particles on the tilted plane through the punch corner, sim_plane.*.
void plot_tilted_plane(const fs::path& dir, const kinematics::Fields& k, std::vector<Figure>& figures,
                       Simulation3d& out) {
  const double D = 0.5 * k.meta.punch_width_mm, vp = std::abs(k.meta.punch_speed_mm_s);
  {
    std::ofstream f(dir / "sim_plane.dat");
    f << "# s/D z_mm v_parallel/v_p\n";
    double m = 0;
    for (std::size_t i = 0; i < k.plane.particle.size(); ++i) {
      const double v = vp > 0 ? k.plane.v_parallel_mm_s[i] / vp : kNaN;
      if (std::isfinite(v)) m = std::max(m, std::abs(v));
      f << num(k.plane.s_mm[i] / D) << ' ' << num(k.plane.z_mm[i]) << ' ' << num(v) << '\n';
    }
    f << "NaN NaN NaN\n";
    out.plane_particles = k.plane.particle.size();
    out.plane_max_abs_v_parallel_over_vp = m;
  }
  plot_png_svg(dir, "sim_plane", 900, 450,
               "set xlabel 's/D (along the tilted plane)'\nset ylabel 'z (mm)'\nset grid\nset cblabel 'v_∥ / v_p'\n"
               "set palette defined (0 '#2166ac', 0.5 'white', 1 '#b2182b')\n"
               "plot 'sim_plane.dat' using 1:2:3 with points pt 7 ps 0.8 palette notitle\n");
  figures.push_back({"sim_plane", "Simulation: in-plane velocity v∥ on the tilted plane",
                     "Particles within half a plane width of the vertical plane through the punch corner at the "
                     "slab3d angle (kinematics tilted_plane), last frame.",
                     true});
}

/// η of the mid-plane slab at the last frame, sim_eta.*.
void plot_eta_map(const fs::path& dir, const kinematics::Fields& k, std::vector<Figure>& figures, Simulation3d& out) {
  const double D = 0.5 * k.meta.punch_width_mm;
  {
    const kinematics::FieldsTable& t = k.particles;
    long long last = 0;
    for (long long f : t.frame) last = std::max(last, f);
    std::ofstream f(dir / "sim_eta.dat");
    f << "# x/D y/D eta (mid-plane slab, last frame)\n";
    double sum = 0, mx = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < t.rows(); ++i) {
      if (t.frame[i] != last || !std::isfinite(t.eta[i])) continue;
      f << num(t.x[i] / D) << ' ' << num(t.y[i] / D) << ' ' << num(t.eta[i]) << '\n';
      sum += t.eta[i], mx = std::max(mx, t.eta[i]), ++n;
    }
    f << "NaN NaN NaN\n";
    out.eta_particles = n;
    out.eta_mean = n ? sum / double(n) : kNaN;
    out.eta_max = n ? mx : kNaN;
  }
  plot_png_svg(dir, "sim_eta", 900, 550,
               "set xlabel 'x/D'\nset ylabel 'y/D'\nset grid\nset size ratio -1\nset cblabel 'η'\nset cbrange [0:*]\n"
               "set palette defined (0 'white', 0.3 '#fdae61', 0.7 '#d7191c', 1 '#67001f')\n"
               "plot 'sim_eta.dat' using 1:2:3 with points pt 7 ps 0.5 palette notitle\n");
  figures.push_back({"sim_eta", "Simulation: accumulated strain η in the mid-plane slab",
                     "von Mises shear strain η of the slab particles, last frame against the first (kinematics "
                     "accumulated strain).",
                     true});
}
}  // namespace

void plot_simulation_3d(const fs::path& dir, const kinematics::Fields& k, std::vector<Figure>& figures,
                        Simulation3d& out) {
  const double D = 0.5 * k.meta.punch_width_mm;
  out.present = true;
  out.sim_h5 = k.meta.source;
  plot_vz_profile(dir, k, figures, out);
  out.surface_particles =
      plot_followed(dir, "sim_surface", "free-surface layer", k.surface_layer, D,
                    {"sim_surface", "Simulation: the free-surface layer at the start and the end",
                     "Particles near the initial free surface (kinematics free_surface_layer), all z, "
                     "projected on the x–y plane.",
                     true},
                    figures, out.surface_mean_dy_mm);
  out.column_particles = plot_followed(dir, "sim_column", "column under the punch", k.column, D,
                                       {"sim_column", "Simulation: the column under the punch at the start and the end",
                                        "Mid-plane slab particles under the punch's centre at the start (kinematics "
                                        "punch_column).",
                                        true},
                                       figures, out.column_mean_dy_mm);
  plot_tilted_plane(dir, k, figures, out);
  plot_eta_map(dir, k, figures, out);
}

}  // namespace grainflow::compare::detail

namespace grainflow::compare {
namespace fs = std::filesystem;

void run_gnuplot(const fs::path& dir, const std::string& name, const std::string& script) {
  {
    std::ofstream out(dir / (name + ".gp"));
    out << script;
    if (!out) throw std::runtime_error("cannot write gnuplot script " + (dir / (name + ".gp")).string());
  }
  const fs::path log = dir / ("." + name + ".gnuplot.log");
  // An argument vector, not a shell line: any folder name (quotes, spaces) is passed through as it is.
  const std::string script_name = name + ".gp";
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("cannot start gnuplot: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(126);
    const int fd = open(log.filename().c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) _exit(126);
    dup2(fd, STDOUT_FILENO), dup2(fd, STDERR_FILENO), close(fd);
    execlp("gnuplot", "gnuplot", script_name.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string messages = detail::read_text(log);
  std::error_code ec;
  fs::remove(log, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("gnuplot failed on " + name + ".gp" +
                             (WIFEXITED(status) && WEXITSTATUS(status) == 127
                                  ? std::string(" (gnuplot is not installed: scripts/install-deps.sh)")
                                  : std::string()) +
                             ": " + messages);
}

// The same plot body once for pngcairo and once for svg, so that both files show the same figure.
void plot_png_svg(const fs::path& dir, const std::string& id, int width, int height, const std::string& body) {
  std::ostringstream s;
  s << "# Written by grainflow; run `gnuplot " << id << ".gp` in this directory to redraw.\n";
  s << "set encoding utf8\n";
  s << "set terminal pngcairo size " << width << "," << height << " font 'DejaVu Sans,11'\n";
  s << "set output '" << id << ".png'\n" << body << "\nunset output\n";
  s << "set terminal svg size " << width << "," << height << " dynamic font 'DejaVu Sans,11'\n";
  s << "set output '" << id << ".svg'\n" << body << "\nunset output\n";
  run_gnuplot(dir, id, s.str());
}

}  // namespace grainflow::compare
