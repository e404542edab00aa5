// SPDX-License-Identifier: MIT
#pragma once
// `grainflow reproduce`: the paper's study (Viswanathan et al. 2015, Sec. 3) from our own simulations. For each
// case (μ, seed, punch speed): simulate → render at the paper's camera scale → track → kinematics (θ(Y) per
// window, vortices, layers, η), plus the 3D analyses of sim.h5; then DIR/metrics.json and DIR/index.html with
// R1–R9 beside the paper's values. Resumes: every stage whose output exists is skipped (docs/reproduce.md).
#include <filesystem>
#include <string>

#include "grainflow/core/progress.hpp"
#include "grainflow/pipeline/study.hpp"

namespace grainflow::pipeline {

struct ReproduceParams {
  StudyOptions study;
  std::filesystem::path output_dir;   ///< DIR: cases/<case>/..., metrics.json, index.html, figures/
  std::filesystem::path samples_dir;  ///< data_samples/ (scenarios/<scale's base file>)
  std::string command_line;           ///< recorded in metrics.json and the report
};

/// What one invocation did (for the CLI's last lines and the tests).
struct ReproduceResult {
  std::filesystem::path metrics_json, index_html;
  int cases = 0;
  int simulations_run = 0;                    ///< cases whose sim.h5 was started or continued in this invocation
  int stages_skipped = 0;                     ///< stage outputs found complete and reused
  int results_passed = 0, results_total = 0;  ///< R1–R9 with a verdict
  double seconds = 0;
};

/// Run the study. Prints one line per case and stage to stdout (progress bars on a terminal come from the
/// stages). All case scenarios are checked before any work. InputError on bad options, a case folder that holds
/// another scenario, or a stage input that is unusable.
ReproduceResult run_reproduce(const ReproduceParams& params, const RunOptions& options);

}  // namespace grainflow::pipeline
