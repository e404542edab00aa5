// SPDX-License-Identifier: MIT
#pragma once
// One case of the study, stage by stage, each skipped when its output is complete (private to pipeline).
#include <filesystem>
#include <string>

#include "grainflow/core/progress.hpp"
#include "grainflow/nscd/scenario.hpp"

namespace grainflow::pipeline::detail {

/// A case folder DIR/cases/<name>/ and its stage outputs.
struct CasePaths {
  std::filesystem::path dir;
  std::filesystem::path scenario() const { return dir / "scenario.yaml"; }
  std::filesystem::path sim_h5() const { return dir / "sim.h5"; }
  std::filesystem::path rendered() const { return dir / "rendered"; }  ///< frames/, run.yaml, track.yaml
  std::filesystem::path tracks() const { return rendered() / "tracks.h5"; }
  std::filesystem::path fields() const { return rendered() / "fields.h5"; }
  std::filesystem::path sim_analyses() const { return dir / "sim_analyses.json"; }
};

/// How far a sim.h5 got, judged from the file itself.
struct SimProgress {
  bool exists = false;
  long long frames = 0;
  double penetration_mm = 0;  ///< of its last frame
  bool complete = false;      ///< the punch reached the scenario's travel_mm
};
/// InputError naming the file when it exists but cannot be read (e.g. another process is writing it).
SimProgress sim_progress(const std::filesystem::path& sim_h5, const nscd::Scenario& scenario);

/// What running a case's stages did.
struct CaseRun {
  bool simulated = false;  ///< a simulation was started or continued
  int skipped = 0;         ///< stages whose output was already complete
};

/// Run the stages of case `label` (shown as "[k/n] name") whose outputs are missing: simulate (continuing an
/// incomplete sim.h5), render at the paper's 60 µm/px, track, kinematics through the camera path, the 3D
/// analyses. One line per stage on stdout.
CaseRun run_case_stages(const CasePaths& paths, const nscd::Scenario& scenario, const std::string& label,
                        const RunOptions& options);

}  // namespace grainflow::pipeline::detail
