// SPDX-License-Identifier: MIT
#include "cli_common.hpp"
#include "grainflow/core/errors.hpp"

namespace grainflow::cli {

void register_compare(CLI::App& app) {
  auto* cmd = app.add_subcommand("compare", "(being built) compare");
  auto options = std::make_shared<CommonOptions>();
  add_common_options(*cmd, *options, false, "output path");
  cmd->callback([] { throw std::runtime_error("'grainflow compare' is not implemented yet"); });
}

}  // namespace grainflow::cli
