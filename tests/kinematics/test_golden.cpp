// SPDX-License-Identifier: MIT
// Pinned behaviour: the kinematics of the golden tracks give the committed golden per-particle fields
// (scripts/make_goldens.sh regenerates both when a change of results is intended), at one and two threads.
#include <cmath>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "grainflow/core/config.hpp"
#include "grainflow/core/progress.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/kinematics.hpp"

using namespace grainflow;

namespace {

struct Csv {
  std::vector<std::string> names;
  std::vector<std::vector<double>> rows;
  std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return i;
    FAIL("golden CSV has no column " << name);
    return 0;
  }
};

Csv read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  REQUIRE(in);
  Csv csv;
  std::string line, cell;
  std::getline(in, line);
  for (std::istringstream h(line); std::getline(h, cell, ',');) csv.names.push_back(cell);
  while (std::getline(in, line)) {
    std::vector<double>& row = csv.rows.emplace_back();
    for (std::istringstream r(line); std::getline(r, cell, ',');)
      row.push_back(cell == "nan" || cell == "NaN" || cell.empty() ? std::nan("") : std::stod(cell));
  }
  return csv;
}

bool same(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
  return std::abs(a - b) <= 1e-8 * std::max(1.0, std::abs(b));  // the CSV keeps 10 significant digits
}

}  // namespace

TEST_CASE("the kinematics of the golden tracks reproduce data_samples/golden/fields.csv", "[golden]") {
  const std::filesystem::path golden_dir = std::filesystem::path(GRAINFLOW_SOURCE_DIR) / "data_samples" / "golden";
  const Csv golden = read_csv(golden_dir / "fields.csv");
  REQUIRE(golden.rows.size() > 1000);
  const kinematics::KinematicsParams params =
      kinematics::read_kinematics_params(ConfigDocument::load_file(golden_dir / "kinematics.yaml"));
  const TrackTable tracks = kinematics::read_tracks_any(golden_dir / "tracks.csv", params, nullptr);
  const int threads = GENERATE(1, 2);
  INFO("threads: " << threads);
  RunOptions run;
  run.threads = threads;
  run.quiet = true;
  const kinematics::Fields fields = kinematics::compute_fields(tracks, params, run);
  const kinematics::FieldsTable& t = fields.particles;
  REQUIRE(t.rows() == golden.rows.size());
  CHECK(!fields.stagnation.empty());  // the golden configuration measures θ: it must keep doing so
  std::ifstream summary(golden_dir / "kinematics_summary.txt");
  std::string golden_summary;
  std::getline(summary, golden_summary);
  CHECK(kinematics::summary_line(fields) == golden_summary);
  const std::pair<const char*, const std::vector<double>*> columns[] = {
      {"x", &t.x},       {"y", &t.y},        {"u", &t.u},
      {"v", &t.v},       {"dudx", &t.dudx},  {"dudy", &t.dudy},
      {"dvdx", &t.dvdx}, {"dvdy", &t.dvdy},  {"vorticity", &t.vorticity},
      {"eta", &t.eta},   {"d2min", &t.d2min}};
  for (const auto& [name, values] : columns) {
    const std::size_t c = golden.column(name);
    std::size_t mismatches = 0, first = 0;
    for (std::size_t i = 0; i < t.rows(); ++i)
      if (!same((*values)[i], golden.rows[i][c]) && mismatches++ == 0) first = i;
    INFO("column " << name << ": " << mismatches << " rows differ; first row " << first);
    CHECK(mismatches == 0);
  }
}
