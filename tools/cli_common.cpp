// SPDX-License-Identifier: MIT
#include "cli_common.hpp"

namespace grainflow::cli {

ConfigDocument CommonOptions::load_config() const {
  // ConfigDocument::load_file refuses directories, oversized files and malformed keys with the file's name.
  if (config_path.empty()) return ConfigDocument("<defaults>");
  return ConfigDocument::load_file(config_path);
}

void add_common_options(CLI::App& command, CommonOptions& options, bool output_required,
                        const std::string& output_help) {
  command.add_option("-c,--config", options.config_path, "YAML config file (unknown keys are errors)");
  auto* out = command.add_option("-o,--output", options.output_path, output_help);
  if (output_required) out->required();
  command.add_flag("--quiet", options.quiet, "no progress bar");
  command.add_option("--threads", options.threads, "worker threads, 0 to 1024 (0 = all cores)")
      ->check(CLI::Range(0, 1024));
}

}  // namespace grainflow::cli
