// SPDX-License-Identifier: MIT
#include "child_call.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "grainflow/core/errors.hpp"

// Set by AddressSanitizer's runtime (weak: absent in a build without it). libFuzzer registers a death
// callback that writes a crash- file; in the child, whose faults are contained and reported to the parent as
// an InputError, that callback must not run.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));

namespace grainflow::detail {

namespace {

constexpr char kOk = 'O';
constexpr char kInputError = 'E';

void write_all(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return;  // the parent gave up (timeout): nothing left to tell
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

/// The child's side: one status byte, then the value or the error message. _exit, never exit: the
/// parent's atexit handlers (libhdf5's H5close, a fuzzer's) must not run twice.
[[noreturn]] void child_main(int fd, const std::function<std::string()>& work) {
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(nullptr);
  // A fault in the child ends it by its signal, which the parent reports; no inherited handler (a
  // sanitizer's, a fuzzer's) turns it into a report of the parent's.
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) ::signal(sig, SIG_DFL);
  char status = kOk;
  std::string out;
  try {
    out = work();
  } catch (const InputError& e) {
    status = kInputError, out = e.what();
  } catch (...) {
    _exit(3);
  }
  write_all(fd, &status, 1);
  write_all(fd, out.data(), out.size());
  _exit(0);
}

/// Reads until EOF or the deadline; false on timeout.
bool read_until_eof(int fd, std::chrono::steady_clock::time_point deadline, std::string& out) {
  char buf[65536];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return true;
    out.append(buf, static_cast<std::size_t>(n));
  }
}

int reap(pid_t child) {
  int status = 0;
  while (::waitpid(child, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

std::string call_in_child(const std::function<std::string()>& work, std::chrono::milliseconds limit,
                          const std::string& what) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw InputError(what + " cannot be read: no pipe (" + std::strerror(errno) + ")");
  const auto deadline = std::chrono::steady_clock::now() + limit;
  const pid_t child = ::fork();
  if (child < 0) {
    ::close(fds[0]), ::close(fds[1]);
    throw InputError(what + " cannot be read: cannot fork (" + std::strerror(errno) + ")");
  }
  if (child == 0) {
    ::close(fds[0]);
    child_main(fds[1], work);
  }
  ::close(fds[1]);
  std::string reply;
  const bool finished = read_until_eof(fds[0], deadline, reply);
  ::close(fds[0]);
  if (!finished) ::kill(child, SIGKILL);
  const int status = reap(child);
  const std::string seconds = std::to_string(limit.count() / 1000.0).substr(0, 4);
  if (!finished)
    throw InputError(what + " could not be read within " + seconds +
                     " s: libhdf5 loops on it, the file is corrupt (rewrite it with this version of grainflow)");
  if (WIFSIGNALED(status))
    throw InputError(what + " crashes libhdf5 (signal " + std::to_string(WTERMSIG(status)) +
                     "): the file is corrupt (rewrite it with this version of grainflow)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || reply.empty())
    throw InputError(what + " cannot be read (corrupt file?)");
  if (reply[0] == kInputError) throw InputError(reply.substr(1));
  return reply.substr(1);
}

}  // namespace grainflow::detail
