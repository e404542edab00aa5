// SPDX-License-Identifier: MIT
#include "grainflow/core/internal/h5.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "h5_deflate.hpp"
#include "validation_worker.hpp"

namespace grainflow::h5 {

namespace {

constexpr std::size_t kMaxStringBytes = 64u << 20;
constexpr std::size_t kMaxDirectBytes = 64u << 20;  // always allowed, whatever the file's size
constexpr double kAlwaysReadBytes = 64 << 10;       // read whatever the dataset's own storage claims
constexpr double kMaxExpansion = 1100.0;            // deflate cannot expand more than ~1032×
// The CPU time of one probe: it reads about what its reader reads, at most the file (a sim.h5's frames beyond
// a budget are skipped). The fuzz seeds (30-60 kB) take 2-8 ms of CPU under ASan, 21-49 ms as a fresh
// worker's first probe (measured); 0.25 s leaves 5x that and keeps a looping fuzz input cheap. Larger files
// get 1 s per 4 MiB on top (libhdf5 itself is not instrumented: reading runs near release speed).
constexpr double kProbeBaseSeconds = 0.25;
constexpr double kProbeBytesPerSecond = 4.0 * (1 << 20);
constexpr double kProbeMaxSeconds = 600.0;
std::atomic<double> g_probe_cpu_s{0.0};  // ValidationPolicy::probe_cpu_s

/// A C-API identifier closed on scope exit.
struct Id {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Id() {
    if (id >= 0) close(id);
  }
};

std::string object_name(const H5::H5Object& o) {
  try {
    return o.getObjName();
  } catch (const H5::Exception&) {
    return "?";
  }
}

std::string file_name(const H5::H5Location& o) {
  try {
    return o.getFileName();
  } catch (const H5::Exception&) {
    return "?";
  }
}

std::string where_attr(const H5::H5Object& o, const std::string& name) {
  return "attribute '" + name + "' on '" + object_name(o) + "' in '" + file_name(o) + "'";
}

/// One numeric value per attribute: the class is integer or float and the dataspace holds one element.
void check_scalar_numeric(const H5::Attribute& attr, const std::string& what) {
  Id type{H5Aget_type(attr.getId()), H5Tclose};
  Id space{H5Aget_space(attr.getId()), H5Sclose};
  if (type.id < 0 || space.id < 0) throw InputError(what + " cannot be read (corrupt file?)");
  const H5T_class_t c = H5Tget_class(type.id);
  if (c != H5T_INTEGER && c != H5T_FLOAT) throw InputError(what + " must be a number");
  if (H5Sget_simple_extent_npoints(space.id) != 1) throw InputError(what + " must hold exactly one value");
}

/// The variable-length read itself. libhdf5 loops for ever (H5HG_read) or crashes on some corrupt global
/// heaps, and the heap reference cannot be checked through its API before H5Aread follows it: every reader of
/// an untrusted file has the whole read probed in the validation worker first (validate_in_worker).
std::string read_variable_string(hid_t aid, hid_t file_type, hid_t space, const std::string& what) {
  Id mem{H5Tcopy(H5T_C_S1), H5Tclose};
  if (mem.id < 0 || H5Tset_size(mem.id, H5T_VARIABLE) < 0 || H5Tset_cset(mem.id, H5Tget_cset(file_type)) < 0)
    throw InputError(what + " cannot be read");
  char* ptr = nullptr;
  if (H5Aread(aid, mem.id, &ptr) < 0) throw InputError(what + " cannot be read (corrupt file?)");
  if (!ptr) throw InputError(what + " is a null string (corrupt file?)");
  const std::size_t len = strnlen(ptr, kMaxStringBytes + 1);
  std::string value(ptr, std::min(len, kMaxStringBytes));
  H5Dvlen_reclaim(mem.id, space, H5P_DEFAULT, &ptr);
  if (len > kMaxStringBytes) throw InputError(what + " is longer than 64 MiB");
  return value;
}

}  // namespace

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, detail::note_hdf5_error, nullptr); }

namespace {
std::chrono::milliseconds probe_limit(const std::filesystem::path& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const double s = g_probe_cpu_s > 0
                       ? g_probe_cpu_s.load()
                       : kProbeBaseSeconds + (ec ? 0.0 : static_cast<double>(size) / kProbeBytesPerSecond);
  return std::chrono::milliseconds(static_cast<long long>(1000 * std::min(s, kProbeMaxSeconds)));
}

std::string seconds_text(std::chrono::milliseconds ms) {
  const std::string s = std::to_string(static_cast<double>(ms.count()) / 1000.0);
  return s.substr(0, s.find('.') + 3);  // to 10 ms
}

/// True when this process holds `path` open through libhdf5 (a file it is writing, e.g. a sim.h5 between
/// flushes): libhdf5 shares the open file with a new reader in-process, while the worker, another process, is
/// refused by the file's lock. Such a file is this process's own output, so it is not probed.
bool open_in_this_process(const std::filesystem::path& path) {
  const ssize_t n = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_FILE);
  if (n <= 0) return false;
  std::vector<hid_t> ids(static_cast<std::size_t>(n));
  const ssize_t got = H5Fget_obj_ids(H5F_OBJ_ALL, H5F_OBJ_FILE, ids.size(), ids.data());
  std::error_code ec;
  const auto wanted = std::filesystem::weakly_canonical(path, ec);
  for (ssize_t i = 0; i < got && !ec; ++i) {
    char name[4096];
    const ssize_t len = H5Fget_name(ids[std::size_t(i)], name, sizeof name);
    if (len <= 0 || std::size_t(len) >= sizeof name) continue;
    std::error_code ec2;
    if (std::filesystem::weakly_canonical(std::filesystem::path(name), ec2) == wanted && !ec2) return true;
  }
  return false;
}
}  // namespace

void validate_in_worker(const std::filesystem::path& path, Probe probe, const std::string& writer) {
  if (detail::in_validation_worker()) return;  // this is the probe: read in-process
  if (open_in_this_process(path)) return;
  const auto limit = probe_limit(path);
  const detail::ProbeOutcome out = detail::run_probe(probe, path.string(), limit);
  const std::string file = "HDF5 file '" + path.string() + "'";
  const std::string rewrite = ": the file is corrupt; rewrite it with " + writer;
  switch (out.kind) {
    case detail::ProbeOutcome::kOk:
      return;
    case detail::ProbeOutcome::kInputError:
      throw InputError(out.detail);
    case detail::ProbeOutcome::kTimedOut:
      throw InputError(file + ": libhdf5 loops on it (" + out.detail + "; it may use " + seconds_text(limit) + " s)" +
                       rewrite);
    case detail::ProbeOutcome::kDied:
    case detail::ProbeOutcome::kOtherError:
      break;
  }
  throw InputError(file + ": libhdf5 fails on it (" + out.detail + ")" + rewrite);
}

int validation_worker_pid() { return detail::validation_worker_pid(); }

void set_validation_policy(const ValidationPolicy& policy) {
  if (!(policy.probe_cpu_s >= 0 && policy.probe_cpu_s <= kProbeMaxSeconds))
    throw std::invalid_argument("ValidationPolicy::probe_cpu_s must be in [0, 600] s");
  g_probe_cpu_s = policy.probe_cpu_s;
}

int superblock_version(const std::filesystem::path& path) {
  static constexpr unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  int version = -1;
  // The superblock sits at 0, 512, 1024, 2048, ... (a user block may come first).
  for (off_t at = 0; version < 0 && at <= (off_t(1) << 40); at = at == 0 ? 512 : 2 * at) {
    unsigned char head[9];
    const ssize_t got = ::pread(fd, head, sizeof head, at);
    if (got < static_cast<ssize_t>(sizeof head)) break;
    if (std::memcmp(head, kSignature, sizeof kSignature) == 0) version = head[8];
  }
  ::close(fd);
  return version;
}

H5::H5File open_file_for_reading(const std::filesystem::path& path) {
  // Only a version-3 superblock can be open for SWMR writing. Any other file is opened plainly: as a SWMR
  // reader libhdf5 retries every metadata read whose checksum fails, which turns a corrupt file into seconds
  // of sleeping before it is refused.
  if (superblock_version(path) < 3) return H5::H5File(path.string(), H5F_ACC_RDONLY);
  H5::FileAccPropList fapl;
  if (H5Pset_metadata_read_attempts(fapl.getId(), kSwmrReadAttempts) < 0)
    throw std::runtime_error("H5Pset_metadata_read_attempts failed");
  try {
    return H5::H5File(path.string(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5::FileCreatPropList::DEFAULT, fapl);
  } catch (const H5::Exception&) {
    return H5::H5File(path.string(), H5F_ACC_RDONLY);
  }
}

H5::H5File open_read(const std::filesystem::path& path) {
  silence_errors();
  if (!std::filesystem::exists(path)) throw InputError("file '" + path.string() + "' does not exist");
  if (std::filesystem::is_directory(path))
    throw InputError("'" + path.string() + "' is a directory; give an HDF5 file");
  try {
    if (!H5::H5File::isHdf5(path.string())) throw InputError("file '" + path.string() + "' is not an HDF5 file");
    return open_file_for_reading(path);
  } catch (const H5::Exception& e) {
    throw InputError("cannot open HDF5 file '" + path.string() + "': " + e.getDetailMsg());
  }
}

H5::FileAccPropList strict_access() {
  H5::FileAccPropList fapl;
  fapl.setFcloseDegree(H5F_CLOSE_SEMI);
  return fapl;
}

std::size_t open_object_count(const H5::H5File& file) {
  const ssize_t n = H5Fget_obj_count(
      file.getId(), (H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR) | H5F_OBJ_LOCAL);
  return n < 0 ? 0 : static_cast<std::size_t>(n);
}

MemoryFile::MemoryFile(const std::string& label) : label_(label) {
  silence_errors();
  H5::FileAccPropList fapl = strict_access();
  fapl.setCore(1 << 20, false);
  file_ = H5::H5File(label, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
  fapl.close();
}

MemoryFile::~MemoryFile() = default;

void MemoryFile::save(const std::filesystem::path& path) {
  file_.flush(H5F_SCOPE_GLOBAL);
  if (const std::size_t open = open_object_count(file_))
    throw std::logic_error("internal error: " + std::to_string(open) + " HDF5 objects of '" + label_ +
                           "' are still open when it is saved");
  const ssize_t size = H5Fget_file_image(file_.getId(), nullptr, 0);
  if (size <= 0) throw InputError("cannot assemble '" + path.string() + "' in memory");
  std::vector<char> image(static_cast<std::size_t>(size));
  if (H5Fget_file_image(file_.getId(), image.data(), image.size()) != size)
    throw InputError("cannot assemble '" + path.string() + "' in memory");
  file_.close();

  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError("cannot create '" + path.string() + "': " + std::strerror(errno));
  std::size_t done = 0;
  bool paused = false;
  while (done < image.size()) {
    const std::size_t chunk = paused ? image.size() - done : std::max<std::size_t>(1, image.size() / 2);
    const ssize_t w = ::write(fd, image.data() + done, std::min(chunk, image.size() - done));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : ENOSPC;
      ::close(fd);
      throw InputError("cannot write '" + path.string() + "': " + std::strerror(err) +
                       " (is the disk full?); the previous file, if any, is untouched");
    }
    done += static_cast<std::size_t>(w);
    if (!paused) test_flush_pause(), paused = true;
  }
  if (::close(fd) != 0)
    throw InputError("cannot write '" + path.string() + "': " + std::strerror(errno) + " (is the disk full?)");
}

H5::Group create_group(H5::H5File& file, const std::string& name) {
  const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
  H5Pset_obj_track_times(gcpl, false);
  const hid_t id = H5Gcreate2(file.getId(), name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
  H5Pclose(gcpl);
  if (id < 0) throw InputError("cannot create group '" + name + "' in '" + file.getFileName() + "'");
  H5::Group group(id);
  H5Gclose(id);  // the Group holds its own reference
  return group;
}

namespace {
template <class T>
void write_impl(H5::Group& group, const std::string& name, const std::vector<T>& data, const H5::PredType& type) {
  hsize_t dims[1] = {data.size()};
  H5::DataSpace space(1, dims);
  H5::DSetCreatPropList props;
  H5Pset_obj_track_times(props.getId(), false);
  const bool compressed = data.size() > 4096;
  const std::size_t chunk = std::min(data.size(), detail::kChunkValues);
  if (compressed) detail::set_shuffle_deflate(props.getId(), chunk);
  H5::DataSet ds = group.createDataSet(name, type, space, props);
  if (compressed)
    detail::write_shuffled_deflated(ds.getId(), data.data(), data.size(), sizeof(T), chunk);
  else if (!data.empty())
    ds.write(data.data(), type);
  ds.close();
  props.close();
  space.close();
}

template <class T>
std::vector<T> read_impl(const H5::Group& group, const std::string& name, const H5::PredType& type) {
  const std::string what = "dataset '" + object_name(group) + "/" + name + "' in '" + file_name(group) + "'";
  if (!group.nameExists(name)) throw InputError(what + " is missing");
  if (group.childObjType(name) != H5O_TYPE_DATASET) throw InputError(what + " is not a dataset");
  H5::DataSet ds = group.openDataSet(name);
  H5::DataSpace space = ds.getSpace();
  if (space.getSimpleExtentNdims() != 1) throw InputError(what + " must be 1-D");
  check_numeric_dataset(ds, what);
  hsize_t n = 0;
  space.getSimpleExtentDims(&n);
  std::vector<T> out(n);
  if (n) ds.read(out.data(), type);
  return out;
}
}  // namespace

void check_numeric_dataset(const H5::DataSet& ds, const std::string& what) {
  Id type{H5Dget_type(ds.getId()), H5Tclose};
  Id space{H5Dget_space(ds.getId()), H5Sclose};
  if (type.id < 0 || space.id < 0) throw InputError(what + " cannot be read (corrupt file?)");
  const H5T_class_t c = H5Tget_class(type.id);
  if (c != H5T_INTEGER && c != H5T_FLOAT) throw InputError(what + " must hold numbers (integer or float)");
  // libhdf5 sizes its conversion buffers by the file's element size: a corrupt type of 4 GB per element
  // makes one read allocate terabytes.
  const std::size_t element = H5Tget_size(type.id);
  if (c == H5T_INTEGER ? (element == 0 || element > 8) : (element != 4 && element != 8))
    throw InputError(what + " has elements of " + std::to_string(element) + " bytes; expected " +
                     (c == H5T_INTEGER ? "integers of 1 to 8 bytes" : "32- or 64-bit floats") + " (corrupt file?)");
  if (H5Sget_simple_extent_type(space.id) == H5S_NULL) throw InputError(what + " has no dataspace");
  const hssize_t n = H5Sget_simple_extent_npoints(space.id);
  if (n < 0) throw InputError(what + " has an unreadable shape (corrupt file?)");
  hsize_t file_size = 0;
  {
    Id file{H5Iget_file_id(ds.getId()), H5Fclose};
    if (file.id < 0 || H5Fget_filesize(file.id, &file_size) < 0) file_size = 0;
  }
  const double bytes = 8.0 * static_cast<double>(n);
  if (bytes > kMaxDirectBytes && bytes > kMaxExpansion * static_cast<double>(file_size))
    throw InputError(what + " claims " + std::to_string(n) + " values, more than a file of " +
                     std::to_string(file_size) + " bytes can hold: the file is corrupt or truncated");
  // What the dataset itself stores (its chunks or its contiguous block): values beyond it would be fill
  // values, which no writer of grainflow leaves, read at the cost of the claimed size.
  const double stored = static_cast<double>(H5Dget_storage_size(ds.getId()));
  if (bytes > kAlwaysReadBytes && bytes > kMaxExpansion * stored)
    throw InputError(what + " claims " + std::to_string(n) + " values but stores only " +
                     std::to_string(static_cast<long long>(stored)) + " bytes: the file is corrupt or truncated");
}

void write_vector(H5::Group& g, const std::string& n, const std::vector<double>& d) {
  write_impl(g, n, d, H5::PredType::NATIVE_DOUBLE);
}
void write_vector(H5::Group& g, const std::string& n, const std::vector<float>& d) {
  write_impl(g, n, d, H5::PredType::NATIVE_FLOAT);
}
void write_vector(H5::Group& g, const std::string& n, const std::vector<long long>& d) {
  write_impl(g, n, d, H5::PredType::NATIVE_LLONG);
}
void write_vector(H5::Group& g, const std::string& n, const std::vector<int>& d) {
  write_impl(g, n, d, H5::PredType::NATIVE_INT);
}

std::vector<double> read_vector_double(const H5::Group& g, const std::string& n) {
  return read_impl<double>(g, n, H5::PredType::NATIVE_DOUBLE);
}
std::vector<long long> read_vector_int64(const H5::Group& g, const std::string& n) {
  return read_impl<long long>(g, n, H5::PredType::NATIVE_LLONG);
}
std::vector<std::uint64_t> read_vector_uint64(const H5::Group& g, const std::string& n) {
  return read_impl<std::uint64_t>(g, n, H5::PredType::NATIVE_UINT64);
}

void write_string_attribute(H5::H5Object& object, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  H5::DataSpace scalar(H5S_SCALAR);
  H5::Attribute attr = object.createAttribute(name, type, scalar);
  attr.write(type, value);
  attr.close();
  scalar.close();
  type.close();
}

void write_fixed_string_attribute(H5::H5Object& object, const std::string& name, const std::string& value) {
  write_fixed_string_array_attribute(object, name, {value}, /*scalar=*/true);
}

void write_fixed_string_array_attribute(H5::H5Object& object, const std::string& name,
                                        const std::vector<std::string>& values, bool scalar) {
  GF_ASSERT(!values.empty() && (!scalar || values.size() == 1));
  // One width for every element (the longest plus its terminator), each element NUL-padded to it.
  std::size_t width = 1;
  for (const std::string& v : values) width = std::max(width, v.size() + 1);
  std::vector<char> packed(width * values.size(), '\0');
  for (std::size_t i = 0; i < values.size(); ++i)
    std::copy(values[i].begin(), values[i].end(), packed.begin() + i * width);
  H5::StrType type(H5::PredType::C_S1, width);
  type.setStrpad(H5T_STR_NULLTERM);
  // ASCII as H5MD says; a text with other bytes (a YAML comment in UTF-8) is marked UTF-8 instead of mangled.
  bool ascii = true;
  for (const std::string& v : values)
    for (unsigned char c : v) ascii = ascii && c < 0x80;
  type.setCset(ascii ? H5T_CSET_ASCII : H5T_CSET_UTF8);
  const hsize_t n = values.size();
  H5::DataSpace space = scalar ? H5::DataSpace(H5S_SCALAR) : H5::DataSpace(1, &n);
  H5::Attribute attr = object.createAttribute(name, type, space);
  attr.write(type, packed.data());
  attr.close();
  space.close();
  type.close();
}

void write_numeric_attribute(H5::H5Object& object, const std::string& name, const H5::PredType& type,
                             const void* values, std::size_t count, bool scalar) {
  const hsize_t n = count;
  H5::DataSpace space = scalar ? H5::DataSpace(H5S_SCALAR) : H5::DataSpace(1, &n);
  H5::Attribute attr = object.createAttribute(name, type, space);
  attr.write(type, values);
  attr.close();
  space.close();
}

bool has_attribute(const H5::H5Object& object, const std::string& name) { return object.attrExists(name); }

std::string read_string_attribute(const H5::H5Object& object, const std::string& name) {
  const std::string what = where_attr(object, name);
  if (!object.attrExists(name)) throw InputError(what + " is missing");
  H5::Attribute attr = object.openAttribute(name);
  const hid_t aid = attr.getId();
  Id type{H5Aget_type(aid), H5Tclose};
  Id space{H5Aget_space(aid), H5Sclose};
  if (type.id < 0 || space.id < 0) throw InputError(what + " cannot be read (corrupt file?)");
  if (H5Tget_class(type.id) != H5T_STRING) throw InputError(what + " must be a string");
  if (H5Sget_simple_extent_npoints(space.id) != 1) throw InputError(what + " must be a single string");
  const htri_t variable = H5Tis_variable_str(type.id);
  if (variable < 0) throw InputError(what + " has an unreadable string type (corrupt file?)");
  if (variable) return read_variable_string(aid, type.id, space.id, what);
  const std::size_t size = H5Tget_size(type.id);
  if (size == 0 || size > kMaxStringBytes) throw InputError(what + " has an implausible length");
  Id mem{H5Tcopy(type.id), H5Tclose};
  std::vector<char> buf(size + 1, '\0');
  if (mem.id < 0 || H5Aread(aid, mem.id, buf.data()) < 0) throw InputError(what + " cannot be read (corrupt file?)");
  return std::string(buf.data(), strnlen(buf.data(), size));
}

double read_double_attribute(const H5::H5Object& object, const std::string& name) {
  const std::string what = where_attr(object, name);
  if (!object.attrExists(name)) throw InputError(what + " is missing");
  H5::Attribute attr = object.openAttribute(name);
  check_scalar_numeric(attr, what);
  double v = 0;
  attr.read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}

long long read_int64_attribute(const H5::H5Object& object, const std::string& name) {
  const std::string what = where_attr(object, name);
  if (!object.attrExists(name)) throw InputError(what + " is missing");
  H5::Attribute attr = object.openAttribute(name);
  check_scalar_numeric(attr, what);
  long long v = 0;
  attr.read(H5::PredType::NATIVE_LLONG, &v);
  return v;
}

}  // namespace grainflow::h5
