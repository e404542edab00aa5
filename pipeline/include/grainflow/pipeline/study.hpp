// SPDX-License-Identifier: MIT
#pragma once
// The reproduction study's plan: which scale, which cases (μ, seed, punch speed), and the scenario of each case,
// derived from one base scenario file (docs/reproduce.md, "Scales" and "Case layout").
#include <filesystem>
#include <string>
#include <vector>

namespace grainflow::pipeline {

/// `--scale`: the size of the study.
enum class Scale {
  quick,     ///< data_samples/scenarios/quick.yaml: walled 3 mm slice, 2 mm of travel, μ 0.4, one seed
  standard,  ///< data_samples/scenarios/standard.yaml: periodic 5 mm slab, 6 mm of travel, 3 μ, 3 seeds, speed check
  paper,     ///< data_samples/scenarios/paper.yaml: the paper's box and 233,069 spheres with the standard's choices
};
/// "quick" | "standard" | "paper"; InputError naming --scale and the valid values otherwise.
Scale parse_scale(const std::string& text);
const char* scale_name(Scale scale);

/// What a scale means (its defaults; the options override them).
struct ScaleSpec {
  Scale scale = Scale::quick;
  std::string base_scenario;       ///< file under data_samples/scenarios/
  std::vector<double> mu = {0.4};  ///< ball–ball μ of the cases
  int seeds = 1;                   ///< seeds 1..N at μ = 0.4, seed 1 at the other μ
  bool speed_check = false;        ///< add the μ = 0.4, seed 1 case at speed_factor × the base speed
  /// The walls' μ follows the case's μ (standard, paper: one μ for every pair but the punch face). quick keeps
  /// its base file's ball_wall (0.2, the glass of a 3 mm slice that would otherwise dominate the flow).
  bool walls_follow_mu = true;
};
ScaleSpec scale_spec(Scale scale);

/// The speed check's punch speed over the base speed (the issue: at least 4× apart).
inline constexpr int kSpeedFactor = 4;

/// One simulation of the study.
struct CaseSpec {
  double mu = 0.4;           ///< ball–ball (and, with walls_follow_mu, ball–wall) Coulomb μ
  long seed = 1;             ///< run.seed (the packing)
  double speed_mm_s = 15;    ///< punch.speed_mm_s
  int every_steps = 50;      ///< output.every_steps: the base's divided by the speed factor (same travel per frame)
  bool speed_check = false;  ///< the fast case of the speed check
  double travel_mm = 0;      ///< punch.travel_mm; 0 = the base scenario's
  /// "mu{μ}_seed{s}_v{speed}", e.g. mu0.4_seed1_v15: the case's folder under DIR/cases/.
  std::string name() const;
};

/// What the options ask for; empty `mu` / `seeds` = 0 / `speed_check` unset = the scale's defaults.
struct StudyOptions {
  Scale scale = Scale::quick;
  std::vector<double> mu;
  int seeds = 0;
  int speed_check = -1;  ///< −1 = the scale's default, 0 = off, 1 = on
  /// Punch travel of every case, mm; 0 = the scale's. A shorter travel measures a scale's cost per step
  /// (metrics.json projects it to the scale's travel) where the whole run would not fit (`--scale paper`).
  double travel_mm = 0;
};

/// The cases in run order: μ = 0.4 (or the first μ) seeds 1..N, then the other μ at seed 1, then the speed check.
/// `base_speed_mm_s` and `base_every_steps` come from the base scenario. InputError for μ ≤ 0, seeds < 1, a
/// speed check without μ = 0.4 among the cases' μ, a travel that is not in (0, 1000] mm.
std::vector<CaseSpec> study_cases(const StudyOptions& options, double base_speed_mm_s, int base_every_steps);

/// The case's scenario as YAML text: the base file's blocks (comments dropped) with materials.ball_ball (and
/// ball_wall when the scale says so) = μ, run.seed, punch.speed_mm_s and output.every_steps of the case, and
/// punch.travel_mm when the case sets one.
/// Validated by the scenario reader (ConfigError naming the base file otherwise).
std::string case_scenario_yaml(const std::filesystem::path& base_scenario, const ScaleSpec& scale, const CaseSpec& c);

/// Write `yaml` as case_dir/scenario.yaml (atomically) when absent; when present, check that it describes the
/// same scenario (the parsed scenarios compared, not the text). One that differs only in punch.travel_mm is the
/// same run to another travel: it is rewritten, sim.h5 kept (the simulate stage continues it, or it is already
/// long enough), and the camera path and 3D analyses of the old travel removed. InputError naming the file, the
/// first differing key and how to fix it otherwise.
void adopt_case_scenario(const std::filesystem::path& case_dir, const std::string& yaml);

}  // namespace grainflow::pipeline
