// SPDX-License-Identifier: MIT
#pragma once
// Figures of the report: plots through gnuplot (PNG + SVG), images through OpenCV (PNG). Private to compare.
#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/compare/fields.hpp"
#include "grainflow/compare/gnuplot.hpp"
#include "grainflow/compare/report.hpp"

namespace grainflow::compare::detail {

/// One figure of the report.
struct Figure {
  std::string id;  ///< file stem in the report directory
  std::string title;
  std::string caption;
  bool has_svg = false;  ///< plots: <id>.svg beside <id>.png
};

using compare::run_gnuplot;  // grainflow/compare/gnuplot.hpp

/// The sides' streak composites (Side::streaks), experiment above, simulation below, labelled; written as
/// dir/<id>.png. False when neither side has one.
bool write_streak_figure(const std::filesystem::path& dir, const std::string& id, const Side& experiment,
                         const Side& simulation, std::string& caption);

/// One side's analysed field, as the plots need it.
struct SideFields {
  std::string label;
  GridField field;
  /// Stagnation zone outline from kinematics (left upper corner, lowest particle, right upper corner), mm in the
  /// punch frame; empty when kinematics found no zone.
  std::vector<double> zone_x_mm, zone_y_mm;
  VortexCentres vortices;
  double punch_speed_mm_s = 0.0;
};

/// θ against Y for both sides with tan⁻¹ μ dashed (μ ≤ 0: no line).
void plot_theta(const std::filesystem::path& dir, const std::string& id, const std::vector<ThetaPoint>& experiment,
                const std::vector<ThetaPoint>& simulation, const std::string& label_exp, const std::string& label_sim,
                double friction);

/// A field map (`quantity`: "vorticity" or "strain_rate") for both sides, experiment above, one shared colour
/// scale, lab-frame velocity arrows, the stagnation zone and the vortex centres marked.
void plot_field_pair(const std::filesystem::path& dir, const std::string& id, const std::string& quantity,
                     const SideFields& experiment, const SideFields& simulation, double half_width_mm);

/// One side's accumulated strain η (kinematics, from its tracks) at one frame: positions mm in the punch frame.
struct EtaSnapshot {
  std::string label;
  double penetration_mm = 0;
  std::vector<double> x_mm, y_mm, eta;
};
/// η maps of both sides, experiment above, one colour scale, the punch drawn.
void plot_eta_pair(const std::filesystem::path& dir, const std::string& id, const EtaSnapshot& experiment,
                   const EtaSnapshot& simulation, double half_width_mm);

/// ω and ε̇S against x/D in the three grid layers under the punch face, both sides.
void plot_layers(const std::filesystem::path& dir, const std::string& id, const SideFields& experiment,
                 const SideFields& simulation, double half_width_mm);

/// The simulation-only 3D figures from kinematics' analysis `k` of a sim.h5 (ids sim_vz, sim_surface,
/// sim_column, sim_plane, sim_eta), appended to `figures`; fills `out` with their numbers.
void plot_simulation_3d(const std::filesystem::path& dir, const kinematics::Fields& k, std::vector<Figure>& figures,
                        Simulation3d& out);

}  // namespace grainflow::compare::detail
