// SPDX-License-Identifier: MIT
#pragma once
#include <filesystem>

namespace grainflow {

/// An output path written through a temporary sibling and renamed into place on `commit()`, so that a
/// failed or interrupted run never leaves a half-written output. Works for files and for directories.
class AtomicOutput {
 public:
  /// Checks that the parent directory exists and is writable; throws InputError naming `final_path` if not.
  explicit AtomicOutput(std::filesystem::path final_path);
  ~AtomicOutput();  ///< removes the temporary unless committed
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  /// Where to write (a sibling of the final path, same filesystem).
  const std::filesystem::path& temp_path() const { return temp_; }
  const std::filesystem::path& final_path() const { return final_; }
  /// Rename the temporary over the final path (replacing an existing file or directory).
  void commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  bool committed_ = false;
};

}  // namespace grainflow
