// SPDX-License-Identifier: MIT
#pragma once
#include <CLI/CLI.hpp>

#include <string>

#include "grainflow/core/config.hpp"
#include "grainflow/core/progress.hpp"

namespace grainflow::cli {

/// Options every subcommand shares (design.md: -c/--config, -o/--output, --quiet, --threads).
struct CommonOptions {
  std::string config_path;
  std::string output_path;
  bool quiet = false;
  int threads = 0;

  RunOptions run_options() const { return RunOptions{quiet, threads}; }
  /// The config file given with -c, or an empty document (all defaults).
  ConfigDocument load_config() const;
};

/// Adds -c/--config, -o/--output (required when `output_required`), --quiet and --threads to `command`.
void add_common_options(CLI::App& command, CommonOptions& options, bool output_required,
                        const std::string& output_help);

// One per subcommand, each defined in cmd_<name>.cpp.
void register_track(CLI::App& app);
void register_kinematics(CLI::App& app);
void register_simulate(CLI::App& app);
void register_render(CLI::App& app);
void register_compare(CLI::App& app);
void register_demo(CLI::App& app);
void register_reproduce(CLI::App& app);

}  // namespace grainflow::cli
