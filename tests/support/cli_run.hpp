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

/// Run `grainflow <args>` through the shell (args are passed verbatim: quote paths yourself). With
/// `limit_s` > 0 the run is killed after that many seconds (coreutils timeout; exit code 137), so that a test
/// of an input that once hung fails instead of waiting for ctest's timeout.
inline CliResult run_cli(const std::string& args, int limit_s = 0) {
  CliResult r;
  const std::string limit = limit_s > 0 ? "timeout -s KILL " + std::to_string(limit_s) + " " : "";
  std::string cmd = limit + std::string(GRAINFLOW_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace grainflow::test
