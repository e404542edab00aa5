// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/reproduce.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "case_metrics.hpp"
#include "case_stages.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/scenario.hpp"
#include "study_report.hpp"

namespace grainflow::pipeline {
namespace fs = std::filesystem;

namespace {

struct PlannedCase {
  CaseSpec spec;
  detail::CasePaths paths;
  nscd::Scenario scenario;
  double full_travel_mm = 0;  ///< the scale's scenario's travel (the cost projection's target)
};

/// Every case's scenario, adopted (written or checked) before any stage runs, so that a mismatching folder
/// stops the study before an hour of simulation rather than after it.
std::vector<PlannedCase> plan(const ReproduceParams& p, const ScaleSpec& spec) {
  const fs::path base = p.samples_dir / "scenarios" / spec.base_scenario;
  std::error_code ec;
  if (!fs::is_regular_file(base, ec))
    throw InputError("the " + std::string(scale_name(spec.scale)) + " scale's scenario '" + base.string() +
                     "' is missing; pass the data_samples directory with --samples");
  const nscd::Scenario base_scenario = nscd::load_scenario(base);
  std::vector<PlannedCase> out;
  for (const CaseSpec& c : study_cases(p.study, base_scenario.punch.speed_mm_s, base_scenario.output.every_steps)) {
    PlannedCase pc;
    pc.spec = c;
    pc.paths.dir = p.output_dir / "cases" / c.name();
    adopt_case_scenario(pc.paths.dir, case_scenario_yaml(base, spec, c));
    pc.scenario = nscd::load_scenario(pc.paths.scenario());
    pc.full_travel_mm = base_scenario.punch.travel_mm;
    out.push_back(std::move(pc));
  }
  return out;
}

std::string speed_check_reason(const StudyOptions& o, const ScaleSpec& spec) {
  if (o.speed_check == 0) return "the speed check was switched off (--no-speed-check)";
  return std::string("the ") + scale_name(spec.scale) + " scale runs no speed check by default; pass --speed-check";
}

}  // namespace

ReproduceResult run_reproduce(const ReproduceParams& p, const RunOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (p.output_dir.empty()) throw InputError("reproduce: no output directory; pass one with -o");
  const ScaleSpec spec = scale_spec(p.study.scale);
  std::error_code ec;
  fs::create_directories(p.output_dir, ec);
  if (ec) throw InputError("cannot create output directory '" + p.output_dir.string() + "': " + ec.message());
  const std::vector<PlannedCase> cases = plan(p, spec);

  ReproduceResult result;
  result.cases = int(cases.size());
  std::printf("reproduce --scale %s: %zu cases in %s\n", scale_name(spec.scale), cases.size(), p.output_dir.c_str());
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string label =
        "[" + std::to_string(k + 1) + "/" + std::to_string(cases.size()) + " " + cases[k].spec.name() + "]";
    const detail::CaseRun run = detail::run_case_stages(cases[k].paths, cases[k].scenario, label, options);
    result.simulations_run += run.simulated;
    result.stages_skipped += run.skipped;
  }

  std::printf("[report] metrics.json, figures/, index.html\n");
  std::fflush(stdout);
  detail::StudyReport report;
  report.scale = scale_name(spec.scale);
  report.command_line = p.command_line;
  for (const PlannedCase& c : cases) {
    report.cases.push_back(detail::case_metrics(c.paths, c.spec, c.scenario.punch.travel_mm));
    report.cases.back().cost = detail::case_cost(c.paths.sim_h5(), c.scenario, c.full_travel_mm);
    if (!std::isfinite(report.cases.back().cost.first_mm.cpu_s_per_step))
      report.cases.back().warnings.push_back(
          "sim.h5 records no CPU time per step (written by an earlier version, "
          "or no indentation step): the cost is projected from nothing");
  }
  report.summary = detail::summarise(report.cases);
  report.speed_difference = detail::speed_check_difference(report.cases);
  if (!report.speed_difference) report.speed_check_reason = speed_check_reason(p.study, spec);
  report.results = detail::judge(report.cases, report.summary, report.speed_difference);
  for (const detail::CaseMetrics& c : report.cases)
    for (const std::string& w : c.warnings) std::printf("  warning (%s): %s\n", c.name.c_str(), w.c_str());
  detail::write_metrics_json(report, p.output_dir);
  detail::write_study_html(report, p.output_dir);

  result.metrics_json = p.output_dir / "metrics.json";
  result.index_html = p.output_dir / "index.html";
  for (const detail::ResultRow& r : report.results) {
    result.results_total += r.pass.has_value();
    result.results_passed += r.pass.value_or(false);
    std::printf("  %s %s: %s — %s%s\n", r.id.c_str(),
                !r.pass   ? "not judged"
                : *r.pass ? "pass"
                          : "FAIL",
                r.ours.c_str(), r.paper.c_str(), r.reason.empty() ? "" : (" (" + r.reason + ")").c_str());
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace grainflow::pipeline
