// SPDX-License-Identifier: MIT
#pragma once
#include <filesystem>
#include <string>

namespace grainflow {

/// An output path written through a temporary sibling and renamed into place on `commit()`, so that a
/// failed or interrupted run never leaves a half-written output and never damages the previous one.
///
/// - `commit()` fsyncs what was written (every file of a directory output), renames, and fsyncs the parent
///   directory; any failure leaves the previous output untouched and the temporary is removed.
/// - Temporaries of runs that were killed (named `.NAME.tmp-PID` with PID no longer running) are removed when
///   the next run writes the same output.
/// - A directory output replaces an existing directory only if that holds a previous grainflow output of the
///   same kind (the marker file `.grainflow-output`, written into every directory output); `.`, `..`, the
///   current directory, its parents and paths ending in '/' are refused. grainflow never deletes what it did
///   not create.
class AtomicOutput {
 public:
  /// A file output. Checks that the parent directory exists and is writable and that `final_path` is not a
  /// directory; throws InputError naming `final_path` if not.
  explicit AtomicOutput(std::filesystem::path final_path);
  /// A directory output of `kind` (e.g. "render", "report"): the temporary directory is created (holding the
  /// marker); an existing `final_path` must be a previous grainflow output of the same kind.
  AtomicOutput(std::filesystem::path final_path, std::string directory_kind);
  ~AtomicOutput();  ///< removes the temporary unless committed
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  /// Where to write (a sibling of the final path, same filesystem).
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// Make the temporary durable and rename it over the final path; throws InputError (previous output kept).
  void commit();

  /// The marker file's name inside directory outputs.
  static constexpr const char* kMarker = ".grainflow-output";

 private:
  void check_final_path() const;
  std::filesystem::path final_;
  std::filesystem::path temp_;
  std::string kind_;  ///< empty: a file output
  bool committed_ = false;
};

/// For outputs written in place (the demo's directory): the same checks as a directory AtomicOutput of
/// `kind`, then create `dir` if needed and mark it. Throws InputError if `dir` is not new and not marked `kind`.
void claim_output_directory(const std::filesystem::path& dir, const std::string& kind);

/// fsync one file or directory; throws InputError naming `path` (with errno's text) on failure.
void fsync_path(const std::filesystem::path& path);

/// Test hook: if the environment variable GRAINFLOW_TEST_FLUSH_SLEEP_MS is set, sleep that long (used inside
/// output flushes, so that kill tests land there).
void test_flush_pause();

}  // namespace grainflow
