// SPDX-License-Identifier: MIT
#pragma once
// DIR/metrics.json, DIR/figures/ and DIR/index.html of the study (private to pipeline).
#include <filesystem>
#include <string>
#include <vector>

#include "case_metrics.hpp"

namespace grainflow::pipeline::detail {

struct StudyReport {
  std::string scale;
  std::string command_line;
  std::vector<CaseMetrics> cases;
  std::vector<MuSummary> summary;
  std::optional<double> speed_difference;
  std::string speed_check_reason;  ///< why there is no speed check (when speed_difference is empty)
  std::vector<ResultRow> results;
};

/// Write DIR/metrics.json (atomically). Its content depends only on the stage outputs, so that a resumed run
/// gives the same file.
void write_metrics_json(const StudyReport& r, const std::filesystem::path& dir);
/// Draw the figures into DIR/figures/ (atomically, as a directory) and write DIR/index.html (atomically) with
/// the figures embedded.
void write_study_html(const StudyReport& r, const std::filesystem::path& dir);

}  // namespace grainflow::pipeline::detail
