// SPDX-License-Identifier: MIT
#include "grainflow/pipeline/study.hpp"

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "case_stages.hpp"
#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/nscd/scenario.hpp"

namespace grainflow::pipeline {
namespace fs = std::filesystem;

namespace {

/// The shortest text that reads back as `v` ("0.4", "15", "2.5e-05"): case names and scenario values.
std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool same_mu(double a, double b) { return std::abs(a - b) < 1e-12; }

}  // namespace

Scale parse_scale(const std::string& text) {
  if (text == "quick") return Scale::quick;
  if (text == "standard") return Scale::standard;
  if (text == "paper") return Scale::paper;
  throw InputError("--scale '" + text + "' is not a scale; use quick, standard or paper");
}

const char* scale_name(Scale scale) {
  switch (scale) {
    case Scale::quick:
      return "quick";
    case Scale::standard:
      return "standard";
    case Scale::paper:
      return "paper";
  }
  return "?";
}

ScaleSpec scale_spec(Scale scale) {
  ScaleSpec s;
  s.scale = scale;
  switch (scale) {
    case Scale::quick:
      s.base_scenario = "quick.yaml";
      s.walls_follow_mu = false;
      break;
    case Scale::standard:
      s.base_scenario = "standard.yaml";
      s.mu = {0.2, 0.4, 0.8};
      s.seeds = 3;
      s.speed_check = true;
      break;
    case Scale::paper:
      s.base_scenario = "paper.yaml";
      break;
  }
  return s;
}

std::string CaseSpec::name() const {
  return "mu" + shortest(mu) + "_seed" + std::to_string(seed) + "_v" + shortest(speed_mm_s);
}

std::vector<CaseSpec> study_cases(const StudyOptions& o, double base_speed_mm_s, int base_every_steps) {
  const ScaleSpec spec = scale_spec(o.scale);
  const std::vector<double> mus = o.mu.empty() ? spec.mu : o.mu;
  const int seeds = o.seeds == 0 ? spec.seeds : o.seeds;
  const bool speed_check = o.speed_check < 0 ? spec.speed_check : o.speed_check == 1;
  if (seeds < 1) throw InputError("--seeds " + std::to_string(seeds) + ": give at least 1 seed");
  for (std::size_t i = 0; i < mus.size(); ++i) {
    if (!(mus[i] > 0) || !std::isfinite(mus[i]) || mus[i] > 10)
      throw InputError("--mu " + shortest(mus[i]) + ": each μ must be in (0, 10], e.g. --mu 0.2,0.4,0.8");
    for (std::size_t j = 0; j < i; ++j)
      if (same_mu(mus[i], mus[j])) throw InputError("--mu lists " + shortest(mus[i]) + " twice");
  }
  if (mus.empty()) throw InputError("--mu is empty; give at least one μ, e.g. --mu 0.4");
  if (o.travel_mm != 0 && !(o.travel_mm > 0 && o.travel_mm <= 1000))
    throw InputError("--travel-mm " + shortest(o.travel_mm) +
                     ": the punch travel must be in (0, 1000] mm, e.g. "
                     "--travel-mm 1");
  // The seed study is at the paper's μ = 0.4 when it is asked for, else at the first μ given.
  double seed_mu = mus.front();
  for (double m : mus)
    if (same_mu(m, 0.4)) seed_mu = m;
  std::vector<CaseSpec> cases;
  auto add = [&](double mu, long seed, bool fast) {
    CaseSpec c;
    c.mu = mu, c.seed = seed, c.speed_check = fast, c.travel_mm = o.travel_mm;
    c.speed_mm_s = fast ? base_speed_mm_s * kSpeedFactor : base_speed_mm_s;
    // Integer division keeps the punch travel per frame (at most) the base's: 50 → 12 at 4×.
    c.every_steps = fast ? std::max(1, base_every_steps / kSpeedFactor) : base_every_steps;
    cases.push_back(c);
  };
  for (long s = 1; s <= seeds; ++s) add(seed_mu, s, false);
  for (double m : mus)
    if (!same_mu(m, seed_mu)) add(m, 1, false);
  if (speed_check) add(seed_mu, 1, true);
  return cases;
}

std::string case_scenario_yaml(const fs::path& base_scenario, const ScaleSpec& scale, const CaseSpec& c) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(base_scenario.string());
  } catch (const YAML::Exception& e) {
    throw InputError("cannot read the scale's base scenario '" + base_scenario.string() + "': " + e.what());
  }
  if (!root.IsMap()) throw InputError("'" + base_scenario.string() + "' is not a scenario (no YAML mapping)");
  root["materials"]["ball_ball"] = shortest(c.mu);
  if (scale.walls_follow_mu) root["materials"]["ball_wall"] = shortest(c.mu);
  root["run"]["seed"] = std::to_string(c.seed);
  root["punch"]["speed_mm_s"] = shortest(c.speed_mm_s);
  root["output"]["every_steps"] = std::to_string(c.every_steps);
  if (c.travel_mm > 0) root["punch"]["travel_mm"] = shortest(c.travel_mm);
  YAML::Emitter out;
  out << root;
  std::string text = std::string(out.c_str()) + "\n";
  nscd::scenario_from_string(text, base_scenario.string() + " (case " + c.name() + ")");  // validates
  return text;
}

namespace {
/// The first line where two effective scenarios differ, as "here: LINE; expected: LINE".
std::string first_difference(const std::string& have, const std::string& want) {
  std::istringstream a(have), b(want);
  std::string la, lb;
  while (true) {
    const bool ga = bool(std::getline(a, la)), gb = bool(std::getline(b, lb));
    if (!ga && !gb) return "";
    if (!ga) la = "(nothing)";
    if (!gb) lb = "(nothing)";
    if (la != lb || !ga || !gb) return "it has '" + la + "' where this study has '" + lb + "'";
  }
}

/// The same run to another travel (--travel-mm changed): sim.h5 stays (the simulate stage continues it, or it is
/// already long enough), and the stages computed from it for the old travel are redone.
void retravel_case(const fs::path& case_dir, double from_mm, double to_mm) {
  const detail::CasePaths p{case_dir};
  std::printf(
      "case folder %s: punch.travel_mm %s → %s mm; sim.h5 is kept and the camera path and 3D analyses "
      "are redone\n",
      case_dir.c_str(), shortest(from_mm).c_str(), shortest(to_mm).c_str());
  std::error_code ec;
  fs::remove_all(p.rendered(), ec);
  if (!ec) fs::remove(p.sim_analyses(), ec);
  if (ec) throw InputError("cannot clear the old stage outputs of '" + case_dir.string() + "': " + ec.message());
}
}  // namespace

void adopt_case_scenario(const fs::path& case_dir, const std::string& yaml) {
  const fs::path file = case_dir / "scenario.yaml";
  const nscd::Scenario want = nscd::scenario_from_string(yaml, "the study's scenario for " + file.string());
  std::error_code ec;
  if (fs::exists(file, ec)) {
    const nscd::Scenario have = nscd::load_scenario(file);
    // The effective YAML lists every key with the value the reader parsed (shortest round-trip form): equal
    // texts mean equal scenarios, whatever the files' layout, comments or number spelling.
    if (have.yaml == want.yaml) return;
    if (!nscd::same_run_but_travel(have.yaml, want.yaml))
      throw InputError("case folder '" + case_dir.string() + "' holds another scenario than this study's: " +
                       first_difference(have.yaml, want.yaml) + ". Its sim.h5 would not be this case; move the " +
                       "folder away, or give reproduce another -o directory");
    retravel_case(case_dir, have.punch.travel_mm, want.punch.travel_mm);
  }
  fs::create_directories(case_dir, ec);
  if (ec) throw InputError("cannot create case folder '" + case_dir.string() + "': " + ec.message());
  AtomicOutput out(file);
  {
    std::ofstream f(out.temp_path());
    f << yaml;
    if (!f) throw InputError("cannot write '" + file.string() + "'");
  }
  out.commit();
}

}  // namespace grainflow::pipeline
