// SPDX-License-Identifier: MIT
#pragma once
// Names of sim.h5's layout (grainflow/core/sim_file.hpp) that its reader (core) and writer (nscd) share.
#include <cstddef>
#include <string>

#include "grainflow/core/sim_frames.hpp"

namespace grainflow::sim_layout {

inline constexpr const char* kGrains = "/particles/grains";
/// The writer named in "rewrite it with ..." messages.
inline constexpr const char* kWriter = "grainflow simulate";

/// /solver's columns, one row per time step, in SolverRecord's order.
inline constexpr const char* kSolverColumns[] = {"step",
                                                 "time",
                                                 "iterations",
                                                 "residual",
                                                 "converged",
                                                 "contacts",
                                                 "active_contacts",
                                                 "max_overlap_mm",
                                                 "normal_impulse_sum",
                                                 "wall_s",
                                                 "cpu_s"};
inline constexpr std::size_t kSolverColumnCount = std::size(kSolverColumns);

/// int64 columns (counts and flags); the others are float64.
inline bool is_integer_column(const std::string& c) {
  return c == "step" || c == "iterations" || c == "converged" || c == "contacts" || c == "active_contacts";
}

/// The unit of a /solver column, "" for counts and simulation-unit sums.
inline std::string solver_column_unit(const std::string& c) {
  if (c == "time" || c == "wall_s" || c == "cpu_s") return "s";
  if (c == "max_overlap_mm") return "mm";
  return "";
}

/// The SimInfo members stored as attributes of /parameters.
struct InfoAttr {
  const char* name;
  double SimInfo::*member;
};
inline constexpr InfoAttr kInfoAttrs[] = {
    {"box_length_mm", &SimInfo::box_length_mm},       {"box_height_mm", &SimInfo::box_height_mm},
    {"box_thickness_mm", &SimInfo::box_thickness_mm}, {"punch_width_mm", &SimInfo::punch_width_mm},
    {"punch_height_mm", &SimInfo::punch_height_mm},   {"punch_thickness_mm", &SimInfo::punch_thickness_mm},
    {"punch_speed_mm_s", &SimInfo::punch_speed_mm_s}, {"friction", &SimInfo::friction},
};

}  // namespace grainflow::sim_layout
