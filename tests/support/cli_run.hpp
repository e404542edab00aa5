// SPDX-License-Identifier: MIT
#pragma once
// Runs the real `grainflow` binary for CLI tests and captures exit code and output.
#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <string>

namespace grainflow::test {

struct CliResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Run `grainflow <args>` through the shell (args are passed verbatim: quote paths yourself), with the
/// environment assignments `env` ("NAME=value ...") before it. With `limit_s` > 0 the run is killed after that
/// many seconds (coreutils timeout; exit code 137), so that a test of an input that once hung fails instead of
/// waiting for ctest's timeout.
inline CliResult run_cli_with(const std::string& args, const std::string& env, int limit_s) {
  CliResult r;
  const std::string limit = limit_s > 0 ? "timeout -s KILL " + std::to_string(limit_s) + " " : "";
  std::string cmd = env + " " + limit + std::string(GRAINFLOW_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline CliResult run_cli(const std::string& args, const std::string& env = "") { return run_cli_with(args, env, 0); }
inline CliResult run_cli(const std::string& args, int limit_s) { return run_cli_with(args, "", limit_s); }

}  // namespace grainflow::test
