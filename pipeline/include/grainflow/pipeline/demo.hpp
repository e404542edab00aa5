// SPDX-License-Identifier: MIT
#pragma once
// `grainflow demo`: the whole chain on data_samples/ — track the experiment sample, simulate the small scenario,
// render it, track the rendered frames, kinematics on both, compare.
#include <filesystem>
#include <string>

#include "grainflow/compare/report.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/render/synthetic_flow.hpp"

namespace grainflow::pipeline {

struct DemoParams {
  std::filesystem::path output_dir = "demo_out";  ///< experiment/, simulation/, report/ are written here
  std::filesystem::path samples_dir;              ///< data_samples/ (experiment/, scenarios/quick.yaml)
  bool short_run = false;                         ///< CI: a shorter punch travel (about a third of the run time)
};

struct DemoResult {
  std::filesystem::path report_dir;
  compare::Metrics metrics;
  double seconds = 0.0;
};

/// Run the chain; prints one line per stage to stdout. Throws InputError if data_samples/ is incomplete.
DemoResult run_demo(const DemoParams& params, const RunOptions& options);

/// The analytic sequence that data_samples/experiment/ holds (README there): geometry of quick.yaml,
/// 0.1 mm/px, 30 frames, wedge θ = tan⁻¹ 0.4.
render::SyntheticRunParams experiment_sample_params();

/// Regenerate data_samples/experiment/ into `dir` (frames/, run.yaml, track.yaml), atomically.
void write_experiment_sample(const std::filesystem::path& dir, const RunOptions& options);

}  // namespace grainflow::pipeline
