// SPDX-License-Identifier: MIT
#pragma once
// The validation worker: one process, forked on first use, that runs the probes of untrusted HDF5 files
// (h5::validate_in_worker) so that libhdf5's own faults on a crafted file (a crash, a sanitizer's abort, an
// endless loop) end the worker instead of grainflow. A persistent worker instead of a fork per file: under
// AddressSanitizer a fork costs tens of milliseconds of CPU in the parent and the child, which kept the HDF5
// fuzz targets at 1–3 executions per second (docs/BENCHMARKS.md, "Fuzzing (issue 12)").
// Workers are forked by a zygote, itself forked once at the first request, so that this process never forks
// again and its pages are not made copy-on-write by each fresh worker (docs/BENCHMARKS.md, "zygote").
#include <H5Epublic.h>

#include <chrono>
#include <string>

namespace grainflow::detail {

/// A probe: a plain function, so that its address means the same code in the worker (a fork of this process)
/// and can be sent as bytes. It throws InputError on a bad file.
using Probe = void (*)(const std::string& path);

/// How the worker's run of one probe ended.
struct ProbeOutcome {
  enum Kind { kOk, kInputError, kOtherError, kDied, kTimedOut } kind = kOk;
  std::string detail;  // the InputError's message, the exception's, or how the worker died
};

/// Sends (probe, path) to the worker, starting it if none runs; the probe may use `cpu_limit` of CPU time
/// (then it is killed: kTimedOut), and the answer must come within 20 times that plus 10 s of wall time.
/// The worker exits, and a fresh one is forked on the next call, after a probe that failed inside libhdf5,
/// after any outcome but kOk and kInputError, and after a probe that left objects open, so that a fault on
/// one file cannot poison a later answer. Serialised by a mutex (one worker, one request at a time).
ProbeOutcome run_probe(Probe probe, const std::string& path, std::chrono::milliseconds cpu_limit);

/// True inside the worker: a reader called by a probe reads in-process (it is the probe).
bool in_validation_worker();

/// libhdf5's error handler in every process (h5::silence_errors installs it): prints nothing, counts the
/// failures of libhdf5's API calls, so that the worker knows whether a probe went through libhdf5's error
/// paths.
herr_t note_hdf5_error(hid_t stack, void* unused);

/// The worker's process id, 0 if none runs (tests kill it from outside).
int validation_worker_pid();

}  // namespace grainflow::detail
