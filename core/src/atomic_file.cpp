// SPDX-License-Identifier: MIT
#include "grainflow/core/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <system_error>
#include <thread>

#include "grainflow/core/errors.hpp"

namespace grainflow {
namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

fs::path parent_of(const fs::path& p) {
  fs::path parent = p.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

/// Remove `.NAME.tmp-PID` and `.NAME.tmp-PID-old` siblings whose process no longer runs (a run that was killed).
void remove_stale_temporaries(const fs::path& parent, const std::string& name) {
  const std::string prefix = "." + name + ".tmp-";
  std::error_code ec;
  fs::directory_iterator it(parent, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string f = it->path().filename().string();
    if (f.rfind(prefix, 0) != 0) continue;
    std::string rest = f.substr(prefix.size());
    if (rest.size() > 4 && rest.compare(rest.size() - 4, 4, "-old") == 0) rest.resize(rest.size() - 4);
    if (rest.empty() || rest.size() > 9 || rest.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(rest));
    if (pid == getpid()) continue;
    if (kill(pid, 0) == 0 || errno != ESRCH) continue;  // still running (or not ours to judge)
    std::error_code rm;
    fs::remove_all(it->path(), rm);
  }
}

std::string marker_text(const std::string& kind) { return "grainflow " + kind + "\n"; }

/// The kind recorded in DIR's marker, or empty if DIR holds none.
std::string marker_kind(const fs::path& dir) {
  std::ifstream in(dir / AtomicOutput::kMarker);
  std::string line;
  if (!in || !std::getline(in, line) || line.rfind("grainflow ", 0) != 0) return "";
  return line.substr(10);
}

void sync_tree(const fs::path& dir) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const auto st = it->symlink_status(ec);
    if (fs::is_regular_file(st) || fs::is_directory(st)) fsync_path(it->path());
  }
  if (ec) throw InputError("cannot list " + quoted(dir) + " to make it durable: " + ec.message());
  fsync_path(dir);
}

}  // namespace

void fsync_path(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw InputError("cannot open " + quoted(path) + " to flush it to disk: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  // Directories on some filesystems refuse fsync (EINVAL): nothing more can be done for them.
  if (rc != 0 && !(err == EINVAL && fs::is_directory(path)))
    throw InputError("cannot flush " + quoted(path) + " to disk: " + std::strerror(err) +
                     " (is the disk full?); the previous output, if any, is untouched");
}

void claim_output_directory(const fs::path& dir, const std::string& kind) {
  { AtomicOutput probe(dir, kind); }  // path forms, parent, and an existing directory's marker
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create " + quoted(dir) + ": " + ec.message());
  std::ofstream marker(dir / AtomicOutput::kMarker);
  marker << marker_text(kind);
  marker.close();
  if (!marker) throw InputError("cannot write into " + quoted(dir) + " (is the disk full?)");
}

void test_flush_pause() {
  if (const char* ms = std::getenv("GRAINFLOW_TEST_FLUSH_SLEEP_MS"))
    std::this_thread::sleep_for(std::chrono::milliseconds(std::atol(ms)));
}

AtomicOutput::AtomicOutput(fs::path final_path) : AtomicOutput(std::move(final_path), std::string()) {}

AtomicOutput::AtomicOutput(fs::path final_path, std::string directory_kind)
    : final_(std::move(final_path)), kind_(std::move(directory_kind)) {
  check_final_path();
  const fs::path parent = parent_of(final_);
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw InputError("cannot write output " + quoted(final_) + ": directory " + quoted(parent) +
                     " does not exist; create it or choose another -o/--output");
  if (access(parent.c_str(), W_OK) != 0)
    throw InputError("cannot write output " + quoted(final_) + ": directory " + quoted(parent) +
                     " is not writable; choose another -o/--output");
  const std::string name = final_.filename().string();
  remove_stale_temporaries(parent, name);
  temp_ = parent / ("." + name + ".tmp-" + std::to_string(getpid()));
  fs::remove_all(temp_, ec);
  if (!kind_.empty()) {
    if (!fs::create_directory(temp_, ec) || ec)
      throw InputError("cannot create a directory beside " + quoted(final_) + ": " + ec.message() +
                       "; check that its directory is writable");
    std::ofstream marker(temp_ / kMarker);
    marker << marker_text(kind_);
    marker.close();
    if (!marker) {
      fs::remove_all(temp_, ec);  // no destructor runs for an object whose constructor throws
      throw InputError("cannot write into the directory of " + quoted(final_) +
                       " (is the disk full?); free some space or choose another -o/--output");
    }
  }
}

void AtomicOutput::check_final_path() const {
  const std::string what = kind_.empty() ? "output file" : "output directory";
  const std::string s = final_.string();
  if (s.empty()) throw InputError("output path is empty; pass one with -o/--output");
  if (s.back() == '/')
    throw InputError(what + " '" + s + "' ends with '/'; give the output's own name without it (e.g. -o " +
                     s.substr(0, s.find_last_not_of('/') + 1) + ")");
  const std::string name = final_.filename().string();
  if (name == "." || name == "..")
    throw InputError(what + " '" + s + "' is '" + name + "'; grainflow writes a new entry: give a name such as -o " +
                     (kind_.empty() ? "out.h5" : "out_" + kind_));
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(fs::absolute(final_), ec);
  const fs::path cwd = fs::current_path(ec);
  if (!ec) {
    const auto [t_end, c_end] = std::mismatch(target.begin(), target.end(), cwd.begin(), cwd.end());
    if (t_end == target.end())
      throw InputError(what + " '" + s +
                       "' is the current directory or one of its parents; give a new name "
                       "such as -o " +
                       (kind_.empty() ? "out.h5" : "out_" + kind_));
  }
  const auto st = fs::status(final_, ec);
  if (!fs::exists(st)) return;
  if (kind_.empty()) {
    if (fs::is_directory(st))
      throw InputError(what + " '" + s + "' is an existing directory; give a file name (e.g. " +
                       (final_ / "out.h5").string() + ")");
    return;
  }
  if (!fs::is_directory(st))
    throw InputError(what + " '" + s + "' exists and is not a directory; remove it or choose another -o/--output");
  const std::string found = marker_kind(final_);
  if (found != kind_)
    throw InputError(what + " '" + s + "' already exists and " +
                     (found.empty() ? std::string("was not written by grainflow")
                                    : "holds a grainflow " + found + " output, not a " + kind_ + " output") +
                     " (no '" + kMarker + "' of kind " + kind_ +
                     " in it); grainflow replaces only its own "
                     "previous output: choose a new -o/--output, or remove the directory yourself");
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void AtomicOutput::commit() {
  GF_ASSERT(!committed_);
  const fs::path parent = parent_of(final_);
  test_flush_pause();
  if (kind_.empty()) {
    fsync_path(temp_);
    if (std::rename(temp_.c_str(), final_.c_str()) != 0)
      throw InputError("cannot move finished output into place at " + quoted(final_) + ": " + std::strerror(errno));
  } else {
    sync_tree(temp_);
    check_final_path();  // the directory may have changed during the run
    std::error_code ec;
    if (fs::exists(final_, ec)) {
      // Swap the new directory with the old one atomically, then remove the old (now at temp_).
      if (::renameat2(AT_FDCWD, temp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
        if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP)
          throw InputError("cannot move finished output into place at " + quoted(final_) + ": " + std::strerror(errno));
        // No atomic exchange on this filesystem: move the old aside, the new in, then drop the old.
        const fs::path old = temp_.string() + "-old";
        if (std::rename(final_.c_str(), old.c_str()) != 0)
          throw InputError("cannot replace " + quoted(final_) + ": " + std::strerror(errno));
        if (std::rename(temp_.c_str(), final_.c_str()) != 0) {
          const int err = errno;
          std::rename(old.c_str(), final_.c_str());
          throw InputError("cannot move finished output into place at " + quoted(final_) + ": " + std::strerror(err));
        }
        fs::remove_all(old, ec);
      }
      fs::remove_all(temp_, ec);  // the old directory, after the exchange
    } else if (std::rename(temp_.c_str(), final_.c_str()) != 0) {
      throw InputError("cannot move finished output into place at " + quoted(final_) + ": " + std::strerror(errno));
    }
  }
  committed_ = true;
  fsync_path(parent);
}

}  // namespace grainflow
