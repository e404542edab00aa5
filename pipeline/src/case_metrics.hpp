// SPDX-License-Identifier: MIT
#pragma once
// The numbers of one case, read from its stage outputs (fields.h5 of the camera path, sim_analyses.json), and
// the study's summary and R1–R9 verdicts (private to pipeline).
#include <optional>
#include <string>
#include <vector>

#include "case_cost.hpp"
#include "case_stages.hpp"
#include "grainflow/kinematics/flow_features.hpp"
#include "grainflow/pipeline/sim_analyses.hpp"
#include "grainflow/pipeline/study.hpp"

namespace grainflow::pipeline::detail {

/// One θ window of the camera path.
struct ThetaWindow {
  double penetration_mm = 0, travel_mm = 0;  ///< middle of the window, its length
  double theta_deg = 0, theta_sd_deg = 0;
  std::size_t stationary = 0, candidates = 0;
  bool valid = false;
};

struct CaseMetrics {
  CaseSpec spec;
  std::string name;
  double travel_mm = 0;
  std::vector<ThetaWindow> windows;
  double theta_initial_deg = 0;  ///< mean θ of the valid windows inside the first mm of travel (NaN: none)
  double theta_steady_deg = 0;   ///< mean θ of the valid windows whose middle is in the last third
  double stationary_steady = 0;  ///< mean stationary particles per window, last third
  double vortex_abs_x_over_D = 0, vortex_y_over_D = 0;  ///< mean of both centres over the last third's windows
  kinematics::LayerProfiles layers;
  std::vector<double> eta_X, eta_Y, eta;  ///< accumulated strain at the last frame, punch-frame X/D, Y/D
  SimAnalyses sim;
  CaseCost cost;                      ///< of the simulation, from sim.h5's solver records
  std::vector<std::string> warnings;  ///< empty or missing results, said once each
};

/// Read a case's outputs (InputError naming the file if one is missing or unreadable).
CaseMetrics case_metrics(const CasePaths& paths, const CaseSpec& spec, double travel_mm);

/// The case the figures and the single-case checks (R4–R9) use: μ = 0.4, seed 1, base speed; else the first.
const CaseMetrics& reference_case(const std::vector<CaseMetrics>& cases);

/// mean and sample sd (NaN sd for one value; both NaN for none) of the finite values.
struct MeanSd {
  double mean = 0, sd = 0;
  std::size_t n = 0;
};
MeanSd mean_sd(const std::vector<double>& values);

/// Per μ, over the seeds at the base speed.
struct MuSummary {
  double mu = 0;
  MeanSd theta_initial, theta_steady, vortex_abs_x, vortex_y, v_perp_peak;
};
std::vector<MuSummary> summarise(const std::vector<CaseMetrics>& cases);

/// θ steady of the speed-check case minus that of the same μ and seed at the base speed (nullopt: no check).
std::optional<double> speed_check_difference(const std::vector<CaseMetrics>& cases);

/// One of R1–R9 beside the paper.
struct ResultRow {
  std::string id, claim, paper, ours;
  std::optional<bool> pass;  ///< nullopt: not judged (the study lacks the cases it needs)
  std::string reason;        ///< why it failed or was not judged
};
std::vector<ResultRow> judge(const std::vector<CaseMetrics>& cases, const std::vector<MuSummary>& summary,
                             const std::optional<double>& speed_difference);

}  // namespace grainflow::pipeline::detail
