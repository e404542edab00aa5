// SPDX-License-Identifier: MIT
#include "validation_worker.hpp"

#include <H5Cpp.h>
#include <malloc.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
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
  return __start___sancov_cntrs && __stop___sancov_cntrs
             ? static_cast<std::size_t>(__stop___sancov_cntrs - __start___sancov_cntrs)
             : 0;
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
  return send_all(fd, &kind, 1) && send_all(fd, &flags, 1) && send_string(fd, out.detail) && send_string(fd, coverage);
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
  // Every file open has libhdf5 clear a metadata-cache block of several hundred kB. Above glibc's default
  // thresholds it is mapped fresh, or its heap top trimmed, at each open, and each of its pages faults again;
  // kept in the heap, a long-lived worker reuses it (a fifth of a fuzz input's page faults, docs/BENCHMARKS.md).
  ::mallopt(M_MMAP_THRESHOLD, 32 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 128 << 20);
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
  pid_t owner = -1;         // the process that asked for it: a fork of ours (without exec) must not use it
  bool via_zygote = false;  // the zygote's child, not ours: the zygote waits for it
};

Worker g_worker;
std::mutex g_mutex;

// ---- waiting for a child: in the parent, or in the zygote for its workers ----------------------------------

/// kPoll: return at once; kBlock: until it ends; kGrace: up to 2 s (a worker that closed its socket is about
/// to exit), then kill it.
enum class WaitMode : std::uint8_t { kPoll, kBlock, kGrace };

/// Waits for `pid`, a child of this process; true if it was reaped, its wait status in `status`.
bool wait_child(pid_t pid, WaitMode mode, int& status) {
  status = 0;
  if (mode == WaitMode::kPoll) return ::waitpid(pid, &status, WNOHANG) == pid;
  if (mode == WaitMode::kGrace) {
    const auto until = Clock::now() + std::chrono::seconds(2);
    pid_t r = 0;
    while ((r = ::waitpid(pid, &status, WNOHANG)) == 0 && Clock::now() < until) ::usleep(1000);
    if (r == pid) return true;
    if (r < 0 && errno != EINTR) return false;
    ::kill(pid, SIGKILL);  // closed its socket but still runs: not a state of ours, so end it
  }
  pid_t r = 0;
  while ((r = ::waitpid(pid, &status, 0)) < 0 && errno == EINTR) {
  }
  return r == pid;
}

// ---- the zygote --------------------------------------------------------------------------------------------
// A process forked once, at the first request, that forks the workers. The parent then never forks again: a
// fork makes every page of the parent copy-on-write, and the parent faults on each page it writes afterwards
// (a fuzzer's tables; libhdf5's metadata-cache block, which every file open clears). Here a page fault costs
// about 20 us of CPU, and a fresh worker cost ~800 of them, 24 ms of CPU, most of a fuzz input's time
// (docs/BENCHMARKS.md, "Fuzzing"). The zygote runs no probe and never touches libhdf5, so each worker starts
// from the state of libhdf5 at the zygote's fork, as a direct fork of the parent would.

struct Zygote {
  pid_t pid = -1;
  int fd = -1;
  pid_t owner = -1;
};

Zygote g_zygote;

enum ZygoteOp : std::uint8_t { kSpawn = 1, kWait = 2 };

/// One byte of payload and room for one descriptor: the message of send_fd and recv_fd (SCM_RIGHTS).
struct FdMessage {
  char byte = 0;
  iovec iov{&byte, 1};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(int))] = {};
  msghdr msg{};
  FdMessage() {
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
  }
  FdMessage(const FdMessage&) = delete;  // msg points into this object
  FdMessage& operator=(const FdMessage&) = delete;
};

/// Passes a descriptor over a unix socket.
bool send_fd(int sock, int fd) {
  FdMessage m;
  cmsghdr* c = CMSG_FIRSTHDR(&m.msg);
  c->cmsg_level = SOL_SOCKET;
  c->cmsg_type = SCM_RIGHTS;
  c->cmsg_len = CMSG_LEN(sizeof(int));
  std::memcpy(CMSG_DATA(c), &fd, sizeof(int));
  ssize_t w = 0;
  while ((w = ::sendmsg(sock, &m.msg, MSG_NOSIGNAL)) < 0 && errno == EINTR) {
  }
  return w == 1;
}

/// The descriptor sent by send_fd, or -1.
int recv_fd(int sock) {
  FdMessage m;
  ssize_t r = 0;
  while ((r = ::recvmsg(sock, &m.msg, MSG_CMSG_CLOEXEC)) < 0 && errno == EINTR) {
  }
  const cmsghdr* c = r == 1 ? CMSG_FIRSTHDR(&m.msg) : nullptr;
  if (!c || c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_RIGHTS) return -1;
  int fd = -1;
  std::memcpy(&fd, CMSG_DATA(c), sizeof(int));
  return fd;
}

/// The zygote's loop: kSpawn (with the worker's end of a socket) forks a worker and answers its pid; kWait
/// (pid, mode) waits for one of its workers and answers (reaped, status). It ends with the parent's socket.
[[noreturn]] void zygote_main(int fd, pid_t parent) {
  reset_inherited_handlers();
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // and its workers with it: theirs is the zygote's death
  if (::getppid() != parent) _exit(0);
  const pid_t self = ::getpid();
  for (;;) {
    std::uint8_t op = 0;
    if (recv_all(fd, &op, 1, std::nullopt) != Received::kAll) _exit(0);
    if (op == kSpawn) {
      const int worker_fd = recv_fd(fd);
      std::int32_t pid = -1;
      if (worker_fd >= 0) {
        pid = ::fork();
        if (pid == 0) {
          ::close(fd);
          worker_main(worker_fd, self);
        }
        ::close(worker_fd);
      }
      if (!send_all(fd, &pid, sizeof pid)) _exit(0);
    } else if (op == kWait) {
      std::int32_t pid = 0;
      WaitMode mode{};
      if (recv_all(fd, &pid, sizeof pid, std::nullopt) != Received::kAll ||
          recv_all(fd, &mode, sizeof mode, std::nullopt) != Received::kAll)
        _exit(0);
      int status = 0;
      const std::int32_t answer[2] = {wait_child(pid, mode, status) ? 1 : 0, status};
      if (!send_all(fd, answer, sizeof answer)) _exit(0);
    } else {
      _exit(0);
    }
  }
}

/// Forks a child that runs `child_main(its end of a new socket, our pid)`; the child's pid and our end.
bool fork_with_socket(void (*child_main)(int fd, pid_t parent), pid_t& pid, int& fd) {
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) return false;
  const pid_t parent = ::getpid();
  pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]), ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    ::close(fds[0]);
    child_main(fds[1], parent);
    _exit(0);
  }
  ::close(fds[1]);
  fd = fds[0];
  return true;
}

void stop_zygote() {
  if (g_zygote.fd >= 0) ::close(g_zygote.fd);  // it exits on the closed socket
  if (g_zygote.pid > 0) {
    int status = 0;
    ::kill(g_zygote.pid, SIGKILL);
    while (::waitpid(g_zygote.pid, &status, 0) < 0 && errno == EINTR) {
    }
  }
  g_zygote = Zygote{};
}

/// The zygote of this process, forked if none runs; false if it cannot be.
bool ensure_zygote() {
  if (g_zygote.pid > 0 && g_zygote.owner != ::getpid()) g_zygote = Zygote{};  // inherited: the parent's
  if (g_zygote.pid > 0) {
    int status = 0;
    if (::waitpid(g_zygote.pid, &status, WNOHANG) == g_zygote.pid) {  // killed from outside
      ::close(g_zygote.fd);
      g_zygote = Zygote{};
    }
  }
  if (g_zygote.pid > 0) return true;
  pid_t pid = -1;
  int fd = -1;
  if (!fork_with_socket(zygote_main, pid, fd)) return false;
  g_zygote = Zygote{pid, fd, ::getpid()};
  return true;
}

/// Asks the zygote to fork a worker on `worker_fd` (the worker's end of its socket); its pid, or -1.
pid_t spawn_from_zygote(int worker_fd) {
  const std::uint8_t op = kSpawn;
  std::int32_t pid = -1;
  if (!send_all(g_zygote.fd, &op, 1) || !send_fd(g_zygote.fd, worker_fd) ||
      recv_all(g_zygote.fd, &pid, sizeof pid, std::nullopt) != Received::kAll) {
    stop_zygote();  // broken: the next request forks a fresh one
    return -1;
  }
  return pid;
}

/// Waits for the worker `w` (ours or the zygote's child); true if it was reaped (or cannot be waited for any more: its
/// zygote is gone), its wait status in `status`, or no status when the zygote that had to reap it is gone.
bool wait_worker(const Worker& w, WaitMode mode, std::optional<int>& status) {
  status.reset();
  if (!w.via_zygote) {
    int s = 0;
    const bool reaped = wait_child(w.pid, mode, s);
    if (reaped) status = s;
    return reaped;
  }
  if (g_zygote.pid <= 0 || g_zygote.owner != ::getpid()) return true;  // the zygote is gone, and its workers
  const std::uint8_t op = kWait;
  const std::int32_t pid = w.pid;
  std::int32_t answer[2] = {0, 0};
  if (!send_all(g_zygote.fd, &op, 1) || !send_all(g_zygote.fd, &pid, sizeof pid) ||
      !send_all(g_zygote.fd, &mode, sizeof mode) ||
      recv_all(g_zygote.fd, answer, sizeof answer, std::nullopt) != Received::kAll) {
    stop_zygote();
    return true;
  }
  if (answer[0] != 0) status = answer[1];
  return answer[0] != 0;
}

/// Kills and reaps the worker; returns its wait status, if it could be had.
std::optional<int> stop(Worker& w) {
  std::optional<int> status;
  if (w.fd >= 0) ::close(w.fd);
  if (w.pid > 0) {
    ::kill(w.pid, SIGKILL);
    wait_worker(w, WaitMode::kBlock, status);
  }
  w = Worker{};
  return status;
}

/// The wait status of a worker that closed its end (died), after a short wait for it to be reapable; none if it
/// could not be had.
std::optional<int> reap_dead(Worker& w) {
  std::optional<int> status;
  if (w.fd >= 0) ::close(w.fd);
  wait_worker(w, WaitMode::kGrace, status);
  w = Worker{};
  return status;
}

void stop_at_exit() {
  const std::lock_guard<std::mutex> lock(g_mutex);
  if (g_worker.owner == ::getpid()) stop(g_worker);
  if (g_zygote.owner == ::getpid()) stop_zygote();
}

/// Starts a worker: forked by the zygote, or by this process if no zygote can run. A fork copies only the
/// calling thread: the zygote and the workers run nothing but probes, which use libhdf5 (not thread-safe in
/// Debian's build, so no other thread of ours is inside it) and malloc (which glibc makes fork-safe).
bool start(Worker& w) {
  static const bool registered = std::atexit(stop_at_exit) == 0;
  (void)registered;
  // The zygote first: forked after the socket, it would hold the worker's ends, and the worker's death would
  // never reach us as an end of file.
  const pid_t parent = ::getpid();
  if (!ensure_zygote()) {
    pid_t pid = -1;
    int fd = -1;
    if (!fork_with_socket(worker_main, pid, fd)) return false;
    w = Worker{pid, fd, parent, false};
    return true;
  }
  int fds[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds) != 0) return false;
  const pid_t pid = spawn_from_zygote(fds[1]);
  ::close(fds[1]);
  if (pid <= 0) {
    ::close(fds[0]);
    return false;
  }
  w = Worker{pid, fds[0], parent, true};
  return true;
}

/// A worker that can take a request: ours, alive, or a fresh one.
bool ensure_running(Worker& w) {
  if (w.pid > 0 && w.owner != ::getpid()) w = Worker{};  // inherited through a fork: the parent's, not ours
  if (w.pid > 0) {
    std::optional<int> status;
    if (wait_worker(w, WaitMode::kPoll, status)) {  // died between requests (killed from outside)
      ::close(w.fd);
      w = Worker{};
    }
  }
  return w.pid > 0 || start(w);
}

std::string describe_death(std::optional<int> wait_status) {
  if (!wait_status)
    return "the reading process ended, and so did the validation zygote that forked it, which alone could say "
           "how it ended";
  const int status = *wait_status;
  if (WIFSIGNALED(status) && WTERMSIG(status) == SIGXCPU) return "the reading process used up its CPU time";
  if (WIFSIGNALED(status)) {
    const char* name = ::strsignal(WTERMSIG(status));
    return "the reading process died of signal " + std::to_string(WTERMSIG(status)) +
           (name ? std::string(" (") + name + ")" : "");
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
    return {ProbeOutcome::kOtherError,
            std::string("the validation process cannot be started: ") + std::strerror(errno)};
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
    const std::optional<int> status = reap_dead(w);
    const bool cpu = status && WIFSIGNALED(*status) && WTERMSIG(*status) == SIGXCPU;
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
