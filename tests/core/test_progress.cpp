// SPDX-License-Identifier: MIT
#include <fcntl.h>
#include <pty.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <string>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/progress.hpp"

using namespace grainflow;

namespace {
// Runs `body` with stderr redirected to a pseudo-terminal (or a pipe when `tty` is false) and returns what it wrote.
template <class F>
std::string capture_stderr(bool tty, F body) {
  int read_fd = -1, write_fd = -1;
  if (tty) {
    REQUIRE(openpty(&read_fd, &write_fd, nullptr, nullptr, nullptr) == 0);
  } else {
    int fds[2];
    REQUIRE(pipe(fds) == 0);
    read_fd = fds[0];
    write_fd = fds[1];
  }
  fflush(stderr);
  int saved = dup(STDERR_FILENO);
  dup2(write_fd, STDERR_FILENO);
  body();
  fflush(stderr);
  dup2(saved, STDERR_FILENO);
  close(saved);
  close(write_fd);
  fcntl(read_fd, F_SETFL, O_NONBLOCK);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(read_fd, buf, sizeof buf)) > 0) out.append(buf, std::size_t(n));
  close(read_fd);
  return out;
}
}  // namespace

TEST_CASE("the progress bar draws on a terminal and is silent when quiet or redirected", "[progress]") {
  auto run = [](bool enabled) {
    ProgressBar bar("frames", 10, enabled);
    for (int i = 0; i < 10; ++i) bar.tick();
    bar.finish();
  };
  const std::string on_tty = capture_stderr(true, [&] { run(true); });
  CHECK(on_tty.find("frames [") != std::string::npos);
  CHECK(on_tty.find("10/10") != std::string::npos);
  CHECK(capture_stderr(true, [&] { run(false); }).empty());  // --quiet
  CHECK(capture_stderr(false, [&] { run(true); }).empty());  // stderr is a file or pipe
}

TEST_CASE("an interrupt request surfaces as Interrupted at the next check", "[progress]") {
  set_interrupt_requested(false);
  REQUIRE_NOTHROW(check_interrupted());
  set_interrupt_requested(true);
  REQUIRE_THROWS_AS(check_interrupted(), Interrupted);
  set_interrupt_requested(false);
}

TEST_CASE("thread count resolves to at least one", "[progress]") {
  CHECK(resolve_threads(RunOptions{false, 3}) == 3);
  CHECK(resolve_threads(RunOptions{false, 0}) >= 1);
}
