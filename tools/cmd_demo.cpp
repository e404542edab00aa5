// SPDX-License-Identifier: MIT
#include "cli_common.hpp"
#include "grainflow/core/errors.hpp"

namespace grainflow::cli {

void register_demo(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "(being built) demo");
  auto options = std::make_shared<CommonOptions>();
  add_common_options(*cmd, *options, false, "output path");
  cmd->callback([] { throw std::runtime_error("'grainflow demo' is not implemented yet"); });
}

}  // namespace grainflow::cli
