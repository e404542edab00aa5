// SPDX-License-Identifier: MIT
#include "validation_worker.hpp"

#include <H5Cpp.h>
#include <poll.h>
#include <signal.h>
#include <time.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <atomic>
#include <mutex>
#include <optional>

#include "grainflow/core/errors.hpp"

// Set by the sanitizers' runtime (weak: absent in a build without them). libFuzzer registers a death callback
// that writes a crash- file; in the worker, whose faults are contained and reported to the parent as an
// InputError, that callback must not run.
extern "C" void __sanitizer_set_death_callback(void (*callback)()) __attribute__((weak));
// The inline 8-bit coverage counters of a build with -fsanitize=fuzzer(-no-link), bounds set by the linker
// (weak: null without them). libFuzzer is guided by the counters of its own process; the probes run in the
// worker, so the worker sends its counters back with each answer and the parent adds them to its own.
extern "C" std::uint8_t __start___sancov_cntrs[] __attribute__((weak));
extern "C" std::uint8_t __stop___sancov_cntrs[] __attribute__((weak));

namespace grainflow::detail {

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::uint32_t kMaxPathBytes = 1u << 16;
constexpr std::uint32_t kMaxMessageBytes = 1u << 20;
// The wall-time bound of a probe, from its CPU-time bound: generous, since on a loaded machine the worker may
// get a tenth of a core; it only has to catch a worker that blocks instead of computing.
constexpr int kWallFactor = 20;
constexpr std::chrono::milliseconds kWallMargin{10000};

bool g_in_worker = false;
std::atomic<unsigned long> g_hdf5_errors{0};
// The worker's exit status when a sanitizer finds an error in it (see __asan_on_error below).
constexpr int kSanitizerExit = 99;

std::size_t coverage_size() {
  return __start___sancov_cntrs && __stop___sancov_cntrs ? static_cast<std::size_t>(__stop___sancov_cntrs - __start___sancov_cntrs) : 0;
}

/// Adds the worker's counters to ours (saturating, as libFuzzer's own counters do).
void merge_coverage(const std::string& counters) {
  if (counters.size() != coverage_size()) return;
  for (std::size_t i = 0; i < counters.size(); ++i) {
    const unsigned sum = unsigned{__start___sancov_cntrs[i]} + static_cast<std::uint8_t>(counters[i]);
    __start___sancov_cntrs[i] = static_cast<std::uint8_t>(std::min(sum, 255u));
  }
}

// ---- framing over the socket: both sides ------------------------------------------------------------------

bool send_all(int fd, const void* data, std::size_t n) {
  const char* p = static_cast<const char*>(data);
  while (n > 0) {
    // MSG_NOSIGNAL: a dead peer is an EPIPE to handle, not a SIGPIPE that ends this process.
    const ssize_t w = ::send(fd, p, n, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

enum class Received { kAll, kEof, kTimeout };

/// Reads exactly `n` bytes; without a deadline it waits for ever (the worker waiting for its next request).
Received recv_all(int fd, void* data, std::size_t n, std::optional<Clock::time_point> deadline) {
  char* p = static_cast<char*>(data);
  while (n > 0) {
    if (deadline) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(*deadline - Clock::now()).count();
      if (left <= 0) return Received::kTimeout;
      pollfd pfd{fd, POLLIN, 0};
      const int r = ::poll(&pfd, 1, static_cast<int>(std::min<long long>(left, 1 << 30)));
      if (r < 0 && errno == EINTR) continue;
      if (r == 0) return Received::kTimeout;
      if (r < 0) return Received::kEof;
    }
    const ssize_t got = ::recv(fd, p, n, 0);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return Received::kEof;
    p += got;
    n -= static_cast<std::size_t>(got);
  }
  return Received::kAll;
}

/// A length-prefixed string.
bool send_string(int fd, const std::string& s) {
  const auto n = static_cast<std::uint32_t>(s.size());
  return send_all(fd, &n, sizeof n) && send_all(fd, s.data(), s.size());
}

Received recv_string(int fd, std::string& s, std::uint32_t max, std::optional<Clock::time_point> deadline) {
  std::uint32_t n = 0;
  if (const Received r = recv_all(fd, &n, sizeof n, deadline); r != Received::kAll) return r;
  if (n > max) return Received::kEof;  // not our protocol: treat as a broken worker
  s.resize(n);
  return recv_all(fd, s.data(), n, deadline);
}

// ---- the worker --------------------------------------------------------------------------------------------

/// Objects libhdf5 holds open in this process: a probe that leaves one open (a path of libhdf5 or of ours
/// that forgot a close) retires the worker, whose next answer might otherwise depend on it.
ssize_t open_hdf5_objects() { return H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL); }

/// The worker inherits the parent's signal handlers: faults must end it by their signal (the parent reports
/// them), and Ctrl-C is the parent's to handle (the worker ends when the parent closes the socket).
void reset_inherited_handlers() {
  if (__sanitizer_set_death_callback) __sanitizer_set_death_callback(nullptr);
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTERM, SIGXCPU}) ::signal(sig, SIG_DFL);
  ::signal(SIGINT, SIG_IGN);
  const rlimit no_core{0, 0};  // a fault the parent reports leaves no core file behind
  ::setrlimit(RLIMIT_CORE, &no_core);
}

/// A CPU-time bound for each probe: a probe that loops is killed by SIGXCPU (default action: terminate).
/// CPU time, not wall time, so that a loaded machine does not turn a slow good file into a "loop"; the
/// parent's wall-time bound only catches a worker that blocks.
class CpuAlarm {
 public:
  CpuAlarm() {
    sigevent ev{};
    ev.sigev_notify = SIGEV_SIGNAL;
    ev.sigev_signo = SIGXCPU;
    armed_ = ::timer_create(CLOCK_PROCESS_CPUTIME_ID, &ev, &timer_) == 0;
  }
  void set(std::uint32_t ms) {
    itimerspec t{};
    t.it_value.tv_sec = ms / 1000;
    t.it_value.tv_nsec = static_cast<long>(ms % 1000) * 1000000L;
    if (armed_) ::timer_settime(timer_, 0, &t, nullptr);  // all zero: disarmed
  }

 private:
  timer_t timer_{};
  bool armed_ = false;
};

/// Runs one probe and returns its outcome as (kind, message).
ProbeOutcome run_here(Probe probe, const std::string& path) {
  try {
    probe(path);
    return {};
  } catch (const InputError& e) {
    return {ProbeOutcome::kInputError, e.what()};
  } catch (const H5::Exception& e) {  // not a std::exception
    return {ProbeOutcome::kOtherError, e.getFuncName() + ": " + e.getDetailMsg()};
  } catch (const std::exception& e) {
    return {ProbeOutcome::kOtherError, e.what()};
  } catch (...) {
    return {ProbeOutcome::kOtherError, "an unknown exception"};
  }
}

/// An answer: kind, flags (kRetire: the worker exits after it; kDirty: libhdf5 has been through an error path
/// in this worker), the message, the coverage counters.
constexpr std::uint8_t kRetire = 1, kDirty = 2;

bool send_answer(int fd, ProbeOutcome& out, bool retire, bool dirty) {
  const auto kind = static_cast<std::uint8_t>(out.kind);
  const std::uint8_t flags = (retire ? kRetire : 0) | (dirty ? kDirty : 0);
  if (out.detail.size() > kMaxMessageBytes) out.detail.resize(kMaxMessageBytes);
  const std::string coverage(reinterpret_cast<const char*>(__start___sancov_cntrs), coverage_size());
  return send_all(fd, &kind, 1) && send_all(fd, &flags, 1) && send_string(fd, out.detail) &&
         send_string(fd, coverage);
}

/// The worker's loop: a request is (probe address, path), an answer (kind, message). _exit, never exit: the
/// parent's atexit handlers (libhdf5's H5close, which would flush the parent's open files, a fuzzer's) must
/// not run in the worker.
[[noreturn]] void worker_main(int fd, pid_t parent) {
  reset_inherited_handlers();
  // The parent may die without closing the socket cleanly (SIGKILL): then this worker must not linger.
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) _exit(0);
  // The worker only reads. libhdf5 1.10 locks files it opens (flock), and the parent may be writing the file
  // it asks about (a sim.h5 that a running simulation extends): a shared lock would fail against its own.
  ::setenv("HDF5_USE_FILE_LOCKING", "FALSE", 1);
  g_in_worker = true;
  CpuAlarm alarm;
  const ssize_t baseline = open_hdf5_objects();
  for (;;) {
    Probe probe = nullptr;
    std::uint32_t cpu_ms = 0;
    std::string path;
    if (recv_all(fd, &probe, sizeof probe, std::nullopt) != Received::kAll ||
        recv_all(fd, &cpu_ms, sizeof cpu_ms, std::nullopt) != Received::kAll ||
        recv_string(fd, path, kMaxPathBytes, std::nullopt) != Received::kAll)
      _exit(0);  // the parent closed the socket: it is done or gone
    if (coverage_size()) std::memset(__start___sancov_cntrs, 0, coverage_size());
    H5Eset_auto2(H5E_DEFAULT, note_hdf5_error, nullptr);  // whatever the parent had: count, print nothing
    alarm.set(std::max<std::uint32_t>(cpu_ms, 1));
    ProbeOutcome out = run_here(probe, path);
    alarm.set(0);
    if (out.kind == ProbeOutcome::kOk && open_hdf5_objects() != baseline)
      out = {ProbeOutcome::kOtherError, "the probe left HDF5 objects open"};
    const bool retire = out.kind != ProbeOutcome::kOk && out.kind != ProbeOutcome::kInputError;
    if (!send_answer(fd, out, retire, g_hdf5_errors != 0) || retire) _exit(0);
  }
}

// ---- the parent's side -------------------------------------------------------------------------------------

struct Worker {
  pid_t pid = -1;
  int fd = -1;
  pid_t owner = -1;  // the process that forked it: a fork of ours (without exec) must not use our worker
};

Worker g_worker;
std::mutex g_mutex;

/// Kills and reaps the worker; returns its wait status (0 if there was none).
int stop(Worker& w) {
  int status = 0;
  if (w.fd >= 0) ::close(w.fd);
  if (w.pid > 0) {
    ::kill(w.pid, SIGKILL);
    while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  w = Worker{};
  return status;
}

/// The wait status of a worker that closed its end (died), after a short wait for it to be reapable.
int reap_dead(Worker& w) {
  int status = 0;
  if (w.fd >= 0) ::close(w.fd);
  const auto until = Clock::now() + std::chrono::seconds(2);
  pid_t r = 0;
  while ((r = ::waitpid(w.pid, &status, WNOHANG)) == 0 && Clock::now() < until) ::usleep(1000);
  if (r == 0) {  // closed its socket but still runs: not a state of ours, so end it
    ::kill(w.pid, SIGKILL);
    while (::waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  w = Worker{};
  return status;
}

void stop_at_exit() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (g_worker.owner == ::getpid()) stop(g_worker);
}

/// Forks the worker. The fork copies only the calling thread: the worker runs nothing but probes, which use
/// libhdf5 (not thread-safe in Debian's build, so no other thread of ours is inside it) and malloc (which
/// glibc makes fork-safe).
bool start(Worker& w) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) return false;
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]), ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    ::close(fds[0]);
    worker_main(fds[1], parent);
  }
  ::close(fds[1]);
  static const bool registered = std::atexit(stop_at_exit) == 0;
  (void)registered;
  w = Worker{pid, fds[0], parent};
  return true;
}

/// A worker that can take a request: ours, alive, or a fresh one.
bool ensure_running(Worker& w) {
  if (w.pid > 0 && w.owner != ::getpid()) w = Worker{};  // inherited through a fork: the parent's, not ours
  if (w.pid > 0) {
    int status = 0;
    if (::waitpid(w.pid, &status, WNOHANG) == w.pid) {  // died between requests (killed from outside)
      ::close(w.fd);
      w = Worker{};
    }
  }
  return w.pid > 0 || start(w);
}

std::string describe_death(int status) {
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU) return "the reading process used up its CPU time";
  if (WIFSIGNALED(status)) {
    const char* name = ::strsignal(WTERMSIG(status));
    return "the reading process died of signal " + std::to_string(WTERMSIG(status)) + (name ? std::string(" (") + name + ")" : "");
  }
  if (WIFEXITED(status))
    return WEXITSTATUS(status) == kSanitizerExit
               ? std::string("AddressSanitizer found a memory error in the reading process")
               : "the reading process stopped with status " + std::to_string(WEXITSTATUS(status)) +
                     (WEXITSTATUS(status) == 1 ? " (a sanitizer's report?)" : "");
  return "the reading process died";
}

/// Sends the request; a worker killed from outside is noticed by waitpid or, if it is not yet reapable, by
/// the failed send (EPIPE): then once more with a fresh one.
bool send_request(Worker& w, Probe probe, const std::string& path, std::chrono::milliseconds cpu_limit) {
  const auto cpu_ms = static_cast<std::uint32_t>(std::min<long long>(cpu_limit.count(), 1LL << 31));
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!ensure_running(w)) return false;
    if (send_all(w.fd, &probe, sizeof probe) && send_all(w.fd, &cpu_ms, sizeof cpu_ms) && send_string(w.fd, path))
      return true;
    reap_dead(w);
  }
  return false;
}

/// One request to the worker and its answer; `dirty` tells whether the worker's libhdf5 has been through an
/// error path since it was forked.
ProbeOutcome ask(Worker& w, Probe probe, const std::string& path, std::chrono::milliseconds cpu_limit, bool& dirty) {
  if (!send_request(w, probe, path, cpu_limit))
    return {ProbeOutcome::kOtherError, std::string("the validation process cannot be started: ") + std::strerror(errno)};
  const auto wall = kWallFactor * cpu_limit + kWallMargin;
  const auto deadline = Clock::now() + wall;
  std::uint8_t kind = 0, flags = 0;
  std::string message, coverage;
  Received r = recv_all(w.fd, &kind, 1, deadline);
  if (r == Received::kAll) r = recv_all(w.fd, &flags, 1, deadline);
  if (r == Received::kAll) r = recv_string(w.fd, message, kMaxMessageBytes, deadline);
  if (r == Received::kAll) r = recv_string(w.fd, coverage, kMaxMessageBytes, deadline);
  if (r == Received::kTimeout) {
    stop(w);
    return {ProbeOutcome::kTimedOut, "no answer within " + std::to_string(wall.count() / 1000) + " s"};
  }
  if (r == Received::kEof || kind > ProbeOutcome::kOtherError) {
    const int status = reap_dead(w);
    const bool cpu = WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU;
    return {cpu ? ProbeOutcome::kTimedOut : ProbeOutcome::kDied, describe_death(status)};
  }
  merge_coverage(coverage);
  dirty = (flags & kDirty) != 0;
  if (flags & kRetire) reap_dead(w);  // it exits after such an answer; the next request forks a fresh one
  return {static_cast<ProbeOutcome::Kind>(kind), message};
}

}  // namespace

bool in_validation_worker() { return g_in_worker; }

herr_t note_hdf5_error(hid_t, void*) {
  ++g_hdf5_errors;
  return 0;
}

int validation_worker_pid() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  return g_worker.pid > 0 && g_worker.owner == ::getpid() ? static_cast<int>(g_worker.pid) : 0;
}

ProbeOutcome run_probe(Probe probe, const std::string& path, std::chrono::milliseconds cpu_limit) {
  const std::lock_guard<std::mutex> lock(g_mutex);
  bool dirty = false;
  ProbeOutcome out = ask(g_worker, probe, path, cpu_limit, dirty);
  // The worker stays after an InputError, also one from libhdf5's error paths: forking a fresh worker after
  // each of those cost 28 ms of CPU per fuzz input instead of 7 (docs/BENCHMARKS.md, "Fuzzing (issue 12)").
  // Those paths are where libhdf5's faults live, and its free lists hide a use-after-free from ASan; so an
  // "OK" from a worker that has been through them is not trusted: a fresh worker answers again. A rejection
  // from it stands (it cannot make this process read a bad file; in the CLI the first one ends the run).
  if (out.kind == ProbeOutcome::kOk && dirty) {
    stop(g_worker);
    out = ask(g_worker, probe, path, cpu_limit, dirty);
  }
  return out;
}

}  // namespace grainflow::detail

// AddressSanitizer calls this hook (weak in its runtime) when it starts a report. In the worker the error is
// libhdf5's on a crafted file, contained and reported to the parent as an InputError: the report itself, and
// above all its symbolisation (an llvm-symbolizer process loading this binary's debug information, measured
// at a quarter of a fuzz run's CPU), would be wasted. GRAINFLOW_WORKER_REPORTS=1 keeps the reports.
#if defined(__SANITIZE_ADDRESS__)
#define GRAINFLOW_WORKER_ASAN 1
#elif defined(__has_feature)  // clang; GCC 12 cannot parse __has_feature(...) in a condition it lacks
#if __has_feature(address_sanitizer)
#define GRAINFLOW_WORKER_ASAN 1
#endif
#endif
#ifdef GRAINFLOW_WORKER_ASAN
extern "C" void __asan_on_error() {
  if (grainflow::detail::in_validation_worker() && !std::getenv("GRAINFLOW_WORKER_REPORTS"))
    _exit(grainflow::detail::kSanitizerExit);
}
#endif
