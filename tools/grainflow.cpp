// SPDX-License-Identifier: MIT
// The grainflow CLI. Exit codes: 0 success, 2 bad usage or bad input, 1 internal failure, 130 interrupted.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>

#include "cli_common.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/memory.hpp"
#include "grainflow/core/version.hpp"

namespace {
int run(int argc, char** argv) {
  using namespace grainflow;
  CLI::App app{"grainflow: measure and simulate slow, dense granular flow (tracking, kinematics, NSCD, comparison)"};
  app.set_version_flag("--version", std::string("grainflow ") + kVersion + " (git " + source_revision() + ")");
  app.require_subcommand(1);
  cli::register_track(app);
  cli::register_kinematics(app);
  cli::register_simulate(app);
  cli::register_render(app);
  cli::register_compare(app);
  cli::register_demo(app);
  cli::register_reproduce(app);

  install_interrupt_handlers();
  // Per-frame work (triangulations, frame buffers) would otherwise re-fault its freed pages every frame.
  retain_freed_memory();
  h5::silence_errors();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const InputError& e) {
    std::fprintf(stderr, "grainflow: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // Sizes come from the input (frames, particles, files): too large an input is the user's to fix.
    std::fprintf(stderr,
                 "grainflow: error: not enough memory for this input; use a smaller input (fewer frames "
                 "with --first/--last, a --roi) or a machine with more memory\n");
    return 2;
  } catch (const std::length_error& e) {
    std::fprintf(stderr, "grainflow: error: a size in the input is too large (%s); check the input files\n", e.what());
    return 2;
  } catch (const Interrupted&) {
    std::fprintf(stderr, "grainflow: interrupted; no partial output was left behind\n");
    return 130;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grainflow: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  const int code = run(argc, argv);
  if (code != 0) {
    // After a failed write (a full disk) libhdf5's exit handler may try again to flush a file it could not
    // close, and crash. Every output of ours is closed, committed or removed by now: skip the exit handlers.
    std::fflush(nullptr);
    std::_Exit(code);
  }
  return 0;
}
