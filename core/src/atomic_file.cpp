// SPDX-License-Identifier: MIT
#include "grainflow/core/atomic_file.hpp"

#include <unistd.h>

#include <system_error>

#include "grainflow/core/errors.hpp"

namespace grainflow {
namespace fs = std::filesystem;

AtomicOutput::AtomicOutput(fs::path final_path) : final_(std::move(final_path)) {
  if (final_.empty()) throw InputError("output path is empty; pass one with -o/--output");
  fs::path parent = final_.parent_path();
  if (parent.empty()) parent = ".";
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw InputError("cannot write output '" + final_.string() + "': directory '" + parent.string() +
                     "' does not exist; create it or choose another -o/--output");
  if (access(parent.c_str(), W_OK) != 0)
    throw InputError("cannot write output '" + final_.string() + "': directory '" + parent.string() +
                     "' is not writable; choose another -o/--output");
  temp_ = parent / ("." + final_.filename().string() + ".tmp-" + std::to_string(getpid()));
  fs::remove_all(temp_, ec);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void AtomicOutput::commit() {
  std::error_code ec;
  if (fs::is_directory(final_, ec) && fs::is_directory(temp_, ec)) fs::remove_all(final_, ec);
  fs::rename(temp_, final_, ec);
  if (ec) throw InputError("cannot move finished output into place at '" + final_.string() + "': " + ec.message());
  committed_ = true;
}

}  // namespace grainflow
