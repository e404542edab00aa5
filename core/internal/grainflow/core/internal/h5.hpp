// SPDX-License-Identifier: MIT
#pragma once
// Small helpers over the HDF5 C++ API for the datasets and attributes of grainflow's files. Internal to the modules
// that read or write HDF5 (target grainflow_core_h5): no public header names an HDF5 type.
//
// Writers close every object they open (explicitly, so that a failed close is an exception, not a silent
// destructor), and files are opened with the "semi" close degree: closing a file that still has an open
// object is an error instead of a close deferred to process exit.
//
// Readers validate before they allocate: rank, type class, and an element count bounded by the file's own
// size (a corrupt header cannot ask for 64 GB); every failure is an InputError naming file and dataset.
#include <H5Cpp.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace grainflow::h5 {

/// How every reader opens an HDF5 file: read-only, as a SWMR reader. sim.h5 is written in SWMR mode
/// (docs/nscd.md, "Watching a run"): its superblock says "open for writing" while `simulate` runs and after a
/// kill -9, and libhdf5 refuses a plain open of such a file; a SWMR reader sees every frame flushed so far.
/// On a file not written in SWMR mode (tracks.h5, fields.h5, older sim.h5) it reads as a plain open. A file this
/// process already holds open without SWMR (h5py in the same Python process, a writer) cannot be opened again
/// as a SWMR reader (libhdf5: "SWMR read access flag not the same"): then it is opened as the holder did.
/// Files with a superblock older than version 3 (tracks.h5, fields.h5: libhdf5's earliest format) cannot have
/// been written in SWMR mode and are opened plainly. A SWMR reader retries a metadata read whose checksum fails,
/// since a writer may be half-way through that block: kSwmrReadAttempts bounds that (libhdf5's default is 100).
/// Throws H5::Exception.
H5::H5File open_file_for_reading(const std::filesystem::path& path);

/// How many times a SWMR reader reads a metadata block whose checksum fails before it gives up. libhdf5 sleeps
/// 1 ns, 2 ns, 4 ns, ... between attempts: 20 attempts wait a few milliseconds in all, longer than a writer takes to
/// write one block, while the default of 100 lets one corrupt block of a crafted file cost seconds.
constexpr unsigned kSwmrReadAttempts = 20;

/// The version of the superblock of the HDF5 file at `path` (0 to 3), or -1 when it cannot be read or holds
/// no HDF5 signature at offset 0, 512, 1024, ...
int superblock_version(const std::filesystem::path& path);

/// open_file_for_reading, checked first: throws InputError naming the file if it is missing or not HDF5.
H5::H5File open_read(const std::filesystem::path& path);

/// File-access properties of every file grainflow writes: close degree "semi" (see above).
H5::FileAccPropList strict_access();

/// An HDF5 file assembled in memory (core driver, no backing store) and written to disk in one step by
/// grainflow's own checked I/O, so that a full disk is an error of ours and never reaches libhdf5 half-way
/// through its metadata. Costs the (compressed) file's size in memory.
class MemoryFile {
 public:
  explicit MemoryFile(const std::string& label);
  ~MemoryFile();
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  H5::H5File& file() { return file_; }
  /// Check that every object is closed (a bug otherwise), take the file image, close the file and write the
  /// image to `path` (created or truncated); throws InputError naming `path` on any I/O error.
  void save(const std::filesystem::path& path);

 private:
  H5::H5File file_;
  std::string label_;
};

/// Number of objects (groups, datasets, datatypes, attributes) still open in `file`.
std::size_t open_object_count(const H5::H5File& file);

/// A new group `name` in `file` without creation and modification times, so that the same data make the same
/// file bit for bit (libhdf5 stamps objects with the clock by default).
H5::Group create_group(H5::H5File& file, const std::string& name);

/// Write a 1-D dataset (chunked and deflate-compressed when large, no timestamps); every object is closed
/// before returning.
void write_vector(H5::Group& group, const std::string& name, const std::vector<double>& data);
void write_vector(H5::Group& group, const std::string& name, const std::vector<float>& data);
void write_vector(H5::Group& group, const std::string& name, const std::vector<long long>& data);
void write_vector(H5::Group& group, const std::string& name, const std::vector<int>& data);

/// Read a 1-D numeric dataset, converting to the requested type; throws InputError naming file and dataset
/// if it is missing, not 1-D, not numeric, or larger than the file could hold.
std::vector<double> read_vector_double(const H5::Group& group, const std::string& name);
std::vector<long long> read_vector_int64(const H5::Group& group, const std::string& name);
std::vector<std::uint64_t> read_vector_uint64(const H5::Group& group, const std::string& name);

/// Element count of a dataset whose rows will be read: throws InputError if it is not numeric or if
/// `count × element_bytes` exceeds what the file's size can encode (about 1100× the file with deflate).
void check_numeric_dataset(const H5::DataSet& ds, const std::string& what);

/// Variable-length UTF-8 string attribute (the form MDAnalysis and h5py read).
void write_string_attribute(H5::H5Object& object, const std::string& name, const std::string& value);
/// Fixed-length, NUL-terminated ASCII string attribute, scalar: the form H5MD 1.1 prescribes for its attributes
/// (`unit`, author and creator names, ...). read_string_attribute reads it back.
void write_fixed_string_attribute(H5::H5Object& object, const std::string& name, const std::string& value);
/// Fixed-length ASCII string attribute: a 1-D array of `values` (one width, the longest), or a scalar if
/// `scalar` (then `values` holds one string). H5MD's `box@boundary` is such an array.
void write_fixed_string_array_attribute(H5::H5Object& object, const std::string& name,
                                        const std::vector<std::string>& values, bool scalar = false);
/// A new numeric attribute of `type` (the memory and the file type): a scalar holding values[0] if `scalar`,
/// otherwise a 1-D array of `count` values.
void write_numeric_attribute(H5::H5Object& object, const std::string& name, const H5::PredType& type,
                             const void* values, std::size_t count, bool scalar);
inline void write_double_attribute(H5::H5Object& object, const std::string& name, double value) {
  write_numeric_attribute(object, name, H5::PredType::NATIVE_DOUBLE, &value, 1, true);
}
/// Reads a scalar string attribute, fixed- or variable-length, through the C API with every pointer and size
/// checked; at most 64 MiB. A corrupt variable-length string can crash libhdf5 itself: call it only on a file
/// that validate_in_worker has probed.
std::string read_string_attribute(const H5::H5Object& object, const std::string& name);
/// Reads a scalar numeric attribute; throws InputError if it is missing, not numeric or not a single value.
double read_double_attribute(const H5::H5Object& object, const std::string& name);
long long read_int64_attribute(const H5::H5Object& object, const std::string& name);
bool has_attribute(const H5::H5Object& object, const std::string& name);

/// A probe of an untrusted file: opens `path` and does the HDF5 work that its reader will do (in practice it
/// calls the reader), throwing InputError on a bad file. A plain function: it is sent to another process.
using Probe = void (*)(const std::string& path);

/// Runs `probe(path)` in grainflow's validation worker, a process forked on first use and forked again after
/// any answer but success, so that libhdf5's own faults on a crafted file (a crash, a sanitizer's abort, a
/// loop) cannot reach this process. Returns if the probe succeeded; rethrows its InputError; a worker that
/// dies or runs past its time (5 s and 1 s per 4 MiB of file) is an InputError naming the file, saying to
/// rewrite it with `writer` (e.g. "grainflow track"). Every reader of an HDF5 file calls it first; inside the
/// worker it returns at once (the probe is the read).
void validate_in_worker(const std::filesystem::path& path, Probe probe, const std::string& writer);

/// Process id of the validation worker, 0 if none runs (for tests).
int validation_worker_pid();

/// How validate_in_worker bounds the worker. The default is the CLI's; a fuzz harness tightens it
/// (fuzz/fuzz_h5.hpp), which makes each input several times cheaper (docs/BENCHMARKS.md, "Fuzzing").
struct ValidationPolicy {
  /// The CPU time a probe may take (s); 0: 0.25 s plus 1 s per 4 MiB of file. A harness's small files need a
  /// few ms; the inputs on which libhdf5 loops then stop sooner (rejected either way).
  double probe_cpu_s = 0;
};

/// Sets the policy of every later validate_in_worker call in this process.
void set_validation_policy(const ValidationPolicy& policy);

/// Turns HDF5's automatic error printing off (errors surface as exceptions with our messages).
void silence_errors();

}  // namespace grainflow::h5
