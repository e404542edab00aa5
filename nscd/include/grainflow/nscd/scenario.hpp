// SPDX-License-Identifier: MIT
#pragma once
// The NSCD scenario file: one parameter struct per YAML block, the user's numbers in PHYSICAL units (mm, s,
// mm/s, m/s², kg/m³) as the paper gives them, and the unit system the simulation runs in (`units.rescale`).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "grainflow/core/config.hpp"
#include "grainflow/core/paper.hpp"
#include "grainflow/core/params.hpp"   // CameraSpec, the scenario's block `camera`
#include "grainflow/nscd/stepper.hpp"  // SweepOrder

namespace grainflow::nscd {

/// Block `box`: the container. x ∈ [−L/2, L/2] (punch centre line at x = 0), z ∈ [0, T] (z = 0 the glass),
/// floor at y = −(bed height) so that the free surface of the bed is at y = 0.
struct BoxParams {
  double length_mm = 140.0;    ///< L, along x (paper: 140)
  double height_mm = 65.0;     ///< H, along y (paper: 65); the bed may fill less than H
  double thickness_mm = 25.0;  ///< T, along z, glass to back wall (paper: 25)
  /// Periodic along z with period T instead of the glass and the back wall: a slab of an infinitely thick bed
  /// (no wall friction, no layering against flat faces). The punch must then span T.
  bool periodic_z = false;
};

/// Block `punch`: the flat punch, centred on x = 0, its bottom face starting at the free surface y = 0.
struct PunchSpec {
  double width_mm = paper::kPunchWidthMm;     ///< 2D along x (paper: 35)
  double height_mm = 53.0;                    ///< Lp along y (paper: 53)
  double thickness_mm = 25.0;                 ///< Tp along z, from the glass (paper: 25 = the box thickness)
  double speed_mm_s = paper::kPunchSpeedMmS;  ///< v_p, enforced every step (paper: 0.02, 0.2, 0.5, 2.0)
  double travel_mm = 15.0;                    ///< penetration depth at which the run ends (paper: 15)
};

/// Block `particles`: monodisperse spheres. Give `count` or `packing_fraction` (exactly one).
struct ParticleParams {
  double diameter_mm = 1.0;       ///< d (paper: 1)
  long count = 0;                 ///< number of spheres (paper: 233,069); 0 = derive from packing_fraction
  double packing_fraction = 0.0;  ///< fill the whole box height at this solid fraction; 0 = use count
  double density_kg_m3 = 7850.0;  ///< steel; only scales masses and impulses, not the kinematics
};

/// Block `materials`: Coulomb friction coefficient μ per pair (paper: 0.4 for every pair).
struct MaterialParams {
  double ball_ball = 0.4;
  double ball_punch = 0.4;
  double ball_wall = 0.4;  ///< floor, side walls, back wall and the glass
  /// μ of the glass and the back wall only (the z faces); negative (the default) = `ball_wall`. 0 makes the
  /// faces of a thin slice frictionless, so that it behaves like a slab cut out of a thicker bed.
  double ball_glass = -1;
  /// Rolling-resistance coefficient η of every pair (World::set_rolling: |M| ≤ η R* r_n); 0 = free rolling.
  double rolling = 0;
  /// Rolling resistance of the ball–punch pair only; negative (the default) = `rolling`. A large value (≥ 1)
  /// with a large `ball_punch` makes a sphere pressed by the face neither slide nor roll on it: a face as
  /// rough as a layer of glued spheres.
  double punch_rolling = -1;
};

/// Block `gravity`.
struct GravityParams {
  double g_m_s2 = 9.81;  ///< physical gravity; with `units.rescale: paper` the simulation uses g = 10 (paper)
};

/// Block `units`: the unit system the solver runs in.
/// - `paper` (the paper's rescaling): lengths ×10³ from metres (so d = 1 mm → 1), time ×31.645 from seconds,
///   speeds ×(10³/31.645 = 31.60, the paper rounds to 31.62) from m/s, and g = 10.
/// - `none`: mm, s, mm/s and g = g_m_s2 × 10³ mm/s².
/// Output files are always in physical mm and s whichever is chosen.
enum class UnitRescale : std::uint8_t { paper, none };

/// The name `units.rescale` gives a choice ("paper", "none"), as sim.h5 records it.
const char* unit_rescale_name(UnitRescale rescale);

struct UnitsParams {
  UnitRescale rescale = UnitRescale::paper;  ///< paper | none
};

/// Block `time`.
struct TimeParams {
  double step = 1e-3;        ///< time step h in SIMULATION time units (paper rescaling: 1e-3 ≙ 31.6 µs)
  double settle_time = 2.0;  ///< settling under gravity before the punch moves, simulation time units
};

/// Block `solver`: the Signorini–Coulomb contact solver.
struct SolverSpec {
  double tolerance = 1e-4;    ///< relative change of the impulses at convergence
  int max_iterations = 1000;  ///< Gauss–Seidel sweep cap per step
  /// Fraction of an existing overlap removed per step (StepParams::overlap_recovery); 0 = never push apart.
  /// A small value (0.1) bounds the overlap creep of loose tolerances.
  double overlap_recovery = 0.0;
  /// Contact visiting order: `key` (by body pair; the bodies are numbered bottom up by the packing) or
  /// `height` (contact points top down), as StepParams::sweep_order.
  SweepOrder sweep_order = SweepOrder::key;
  bool symmetric = false;   ///< alternate forward and backward sweeps (symmetric Gauss–Seidel)
  double relaxation = 1.0;  ///< over-relaxation ω of the normal impulses, in (0, 2); 1 = plain Gauss–Seidel
  /// Sweep the bed as `domains` slabs of equal sphere count, concurrently on the run's threads
  /// (StepParams::parallel_solver). The result is the same for any thread count, but not the same as the
  /// unpartitioned sweep (another visiting order), so it is a choice of the scenario and not of --threads.
  bool partitioned = false;
  int domains = 4;  ///< slabs of the partitioned sweep (≥ 2; more than the threads keeps them busy)
};

/// Block `packing`: how the initial bed is made (see packing.hpp).
struct PackingSpec {
  double target_fraction = 0.60;  ///< solid fraction of the whole bed region before settling (≤ 0.63); the walls
                                  ///< keep their first layer loose, so the bulk is denser (thin slices: ~0.53)
  int max_sweeps = 4000;          ///< cap on overlap-removal sweeps
  /// Coulomb μ of every pair while the bed settles under gravity; the `materials` values apply from the first
  /// indentation step on. Negative (the default) = settle with the `materials` values. A low value (0 =
  /// frictionless) lets the bed compact towards random close packing before friction locks it, the usual way
  /// to prepare a dense frictional bed in DEM; a loose bed is compacted by the punch instead of forming a
  /// stagnation zone under it.
  double settle_friction = -1;
};

/// Block `output`.
struct OutputParams {
  int every_steps = 100;  ///< write one sim.h5 frame every k steps
  /// sim.h5's /h5md/author/name (H5MD); empty: the user running the simulation (nscd::resolve_author)
  std::string author;
};

/// Block `run`.
struct RunParams {
  long seed = 1;    ///< seeds the packing (std::mt19937_64); same scenario + seed → same sim.h5
  int threads = 0;  ///< worker threads, 0 = all; the CLI's --threads overrides it
};

/// The conversion between the physical units of the files and the simulation's units.
struct UnitSystem {
  double length_per_mm = 1.0;  ///< simulation length units per mm
  double time_per_s = 1.0;     ///< simulation time units per second
  double gravity = 9810.0;     ///< g in simulation units (length / time²)

  double length(double mm) const { return mm * length_per_mm; }
  double time(double s) const { return s * time_per_s; }
  double speed(double mm_s) const { return mm_s * length_per_mm / time_per_s; }
  double length_mm(double sim) const { return sim / length_per_mm; }
  double time_s(double sim) const { return sim / time_per_s; }
  double speed_mm_s(double sim) const { return sim * time_per_s / length_per_mm; }
};

/// The paper's rescaling (Sec. 2.2): lengths ×10³ from metres, time ×31.645 from seconds, g = 10.
inline constexpr double kPaperLengthPerMetre = 1e3;
inline constexpr double kPaperTimePerSecond = 31.645;
inline constexpr double kPaperGravity = 10.0;

/// A complete scenario, validated.
struct Scenario {
  BoxParams box;
  PunchSpec punch;
  ParticleParams particles;
  MaterialParams materials;
  GravityParams gravity;
  UnitsParams units;
  TimeParams time;
  SolverSpec solver;
  PackingSpec packing;
  OutputParams output;
  CameraSpec camera;
  RunParams run;

  std::string source;  ///< file name or "<string>", for messages
  std::string yaml;    ///< the effective YAML (every key with the value used), stored in sim.h5

  UnitSystem unit_system() const;
  /// Number of spheres: `particles.count`, or the count that fills the box at `particles.packing_fraction`.
  long sphere_count() const;
  /// Height of the bed (floor to free surface) at the packing's solid fraction `fraction`, mm.
  double bed_height_mm(double fraction) const;
  /// Steps of the indentation phase: travel / (speed · h), rounded up.
  long indentation_steps() const;
  long settle_steps() const;
};

/// Blocks a scenario file may contain.
const std::vector<std::string>& scenario_blocks();

/// Read and validate every block of `doc` (unknown blocks and keys are ConfigErrors naming file and line;
/// out-of-range or inconsistent values — negative sizes, μ < 0, a punch wider than the box, more spheres than
/// fit — are ConfigErrors that say how to fix them).
Scenario read_scenario(const ConfigDocument& doc);
Scenario load_scenario(const std::filesystem::path& path);
Scenario scenario_from_string(const std::string& yaml, const std::string& source_name = "<string>");

/// True when the effective scenarios `a` and `b` (Scenario::yaml) describe the same run except, at most, for
/// `punch.travel_mm`: up to the shorter travel the two runs are the same step for step, so a run of one can be
/// continued, or stopped, as a run of the other.
bool same_run_but_travel(const std::string& a, const std::string& b);

}  // namespace grainflow::nscd
