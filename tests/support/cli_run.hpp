// SPDX-License-Identifier: MIT
#pragma once
// Runs the real `grainflow` binary for CLI tests and captures exit code and output.
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace grainflow::test {

struct CliResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Run `grainflow <args>` through the shell (args are passed verbatim: quote paths yourself), with the
/// environment assignments `env` ("NAME=value ...") before it.
inline CliResult run_cli(const std::string& args, const std::string& env = "") {
  CliResult r;
  std::string cmd = env + " " + std::string(GRAINFLOW_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace grainflow::test
