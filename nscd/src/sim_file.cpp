// SPDX-License-Identifier: MIT
#include "grainflow/nscd/sim_file.hpp"

#include <H5Cpp.h>
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/h5.hpp"

namespace grainflow::nscd {
namespace fs = std::filesystem;

namespace {

constexpr const char* kGrains = "/particles/grains";

std::string describe(const H5::Exception& e) { return e.getFuncName() + ": " + e.getDetailMsg(); }

/// Extendable dataset of rows of shape `row` (frames × row...), chunked one row per chunk.
H5::DataSet create_extendable(H5::Group& group, const std::string& name, const H5::PredType& type,
                              const std::vector<hsize_t>& row) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{1};
  for (hsize_t r : row) {
    dims.push_back(r);
    maxdims.push_back(r);
    chunk.push_back(std::max<hsize_t>(r, 1));
  }
  // 1-D series (one number per step) get larger chunks: a chunk per row would be mostly overhead.
  if (row.empty()) chunk[0] = 1024;
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data(), maxdims.data());
  H5::DSetCreatPropList props;
  props.setChunk(static_cast<int>(chunk.size()), chunk.data());
  H5::DataSet ds = group.createDataSet(name, type, space, props);
  props.close();
  space.close();
  return ds;
}

/// Append `rows` rows to an extendable dataset.
void append_rows(H5::DataSet& ds, const void* data, const H5::PredType& type, hsize_t rows) {
  if (rows == 0) return;
  H5::DataSpace space = ds.getSpace();
  const int rank = space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  space.getSimpleExtentDims(dims.data());
  const hsize_t old_rows = dims[0];
  dims[0] = old_rows + rows;
  ds.extend(dims.data());
  H5::DataSpace file_space = ds.getSpace();
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = old_rows;
  count[0] = rows;
  file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace mem_space(rank, count.data());
  ds.write(data, type, mem_space, file_space);
  mem_space.close();
  file_space.close();
  space.close();
}

hsize_t rows_of(const H5::DataSet& ds) {
  H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  return dims.empty() ? 0 : dims[0];
}

void truncate_rows(H5::DataSet ds, hsize_t rows) {
  H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  if (dims[0] > rows) {
    dims[0] = rows;
    ds.extend(dims.data());  // H5Dset_extent semantics in the C++ API: shrinking is allowed
  }
}

/// Read row `index` of a (frames × ...) dataset into `out` (resized to the row's size).
template <class T>
void read_row(const H5::DataSet& ds, hsize_t index, const H5::PredType& type, std::vector<T>& out) {
  H5::DataSpace file_space = ds.getSpace();
  const int rank = file_space.getSimpleExtentNdims();
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  file_space.getSimpleExtentDims(dims.data());
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = index;
  count[0] = 1;
  hsize_t n = 1;
  for (std::size_t k = 1; k < count.size(); ++k) n *= count[k];
  out.resize(n);
  file_space.selectHyperslab(H5S_SELECT_SET, count.data(), start.data());
  H5::DataSpace mem_space(rank, count.data());
  ds.read(out.data(), type, mem_space, file_space);
}

void write_int_array_attribute(H5::H5Object& obj, const std::string& name, const std::vector<int>& v) {
  hsize_t n = v.size();
  H5::DataSpace space(1, &n);
  H5::Attribute a = obj.createAttribute(name, H5::PredType::NATIVE_INT, space);
  a.write(H5::PredType::NATIVE_INT, v.data());
  a.close();
  space.close();
}

void write_scalar_int_attribute(H5::H5Object& obj, const std::string& name, int v) {
  H5::DataSpace scalar(H5S_SCALAR);
  H5::Attribute a = obj.createAttribute(name, H5::PredType::NATIVE_INT, scalar);
  a.write(H5::PredType::NATIVE_INT, &v);
  a.close();
  scalar.close();
}

/// H5MD units module: a `unit` attribute (fixed-length string, e.g. "mm s-1") on a dataset.
void set_unit(H5::DataSet& ds, const std::string& unit) { h5::write_fixed_string_attribute(ds, "unit", unit); }

/// Scalar attribute that may already exist (rewritten in place, so the file does not grow per frame).
template <class T>
void set_scalar_attribute(H5::H5Object& obj, const std::string& name, const H5::PredType& type, T value) {
  H5::Attribute a = obj.attrExists(name) ? obj.openAttribute(name)
                                         : obj.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, &value);
  a.close();
}

/// A finite number read from the scalar numeric attribute `name` (h5::read_double_attribute checks the shape).
double finite_attribute(const H5::H5Object& obj, const std::string& name, const std::string& file) {
  const double v = h5::read_double_attribute(obj, name);
  if (!std::isfinite(v))
    throw InputError("'" + file + "': attribute '" + obj.getObjName() + "/" + name + "' is " + std::to_string(v) +
                     ", not a finite number; the file is corrupt");
  return v;
}

/// All finite, else InputError naming the dataset.
void require_finite(const std::vector<double>& v, const std::string& file, const std::string& dataset) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw InputError("'" + file + "': " + dataset + " holds a non-finite value at index " + std::to_string(i) +
                       "; the file is corrupt");
}

/// A 1-D dataset that is overwritten in place every frame (resized to the data).
template <class T>
void write_resizable(H5::Group& g, const std::string& name, const std::vector<T>& data, const H5::PredType& type) {
  H5::DataSet ds;
  hsize_t n = data.size();
  if (g.nameExists(name)) {
    ds = g.openDataSet(name);
    ds.extend(&n);
  } else {
    hsize_t zero = 0, maxd = H5S_UNLIMITED, chunk = 4096;
    H5::DataSpace space(1, &zero, &maxd);
    H5::DSetCreatPropList props;
    props.setChunk(1, &chunk);
    ds = g.createDataSet(name, type, space, props);
    props.close();
    space.close();
    ds.extend(&n);
  }
  if (n) ds.write(data.data(), type);
  ds.close();
}

template <class T>
std::vector<T> read_all(const H5::Group& g, const std::string& name, const H5::PredType& type) {
  const std::string what = "dataset '" + g.getObjName() + "/" + name + "' in '" + g.getFileName() + "'";
  if (!g.nameExists(name)) throw InputError(what + " is missing");
  if (g.childObjType(name) != H5O_TYPE_DATASET) throw InputError(what + " is not a dataset");
  H5::DataSet ds = g.openDataSet(name);
  h5::check_numeric_dataset(ds, what);
  H5::DataSpace space = ds.getSpace();
  if (space.getSimpleExtentNdims() != 1) throw InputError(what + " must be 1-D");
  hsize_t n = static_cast<hsize_t>(space.getSimpleExtentNpoints());
  std::vector<T> out(n);
  if (n) ds.read(out.data(), type);
  return out;
}

/// The time-dependent H5MD element `name` under `parent`: {step, time, value}.
struct Element {
  H5::DataSet step, time, value;
};

/// A new element whose value is in `unit` and whose time is in seconds (H5MD units module).
Element create_element(H5::Group& parent, const std::string& name, const std::vector<hsize_t>& row,
                       const std::string& unit) {
  H5::Group g = parent.createGroup(name);
  Element e{create_extendable(g, "step", H5::PredType::NATIVE_LLONG, {}),
            create_extendable(g, "time", H5::PredType::NATIVE_DOUBLE, {}),
            create_extendable(g, "value", H5::PredType::NATIVE_DOUBLE, row)};
  set_unit(e.time, "s");
  set_unit(e.value, unit);
  g.close();
  return e;
}

void close_element(Element& e) {
  e.step.close();
  e.time.close();
  e.value.close();
}

Element open_element(const H5::Group& parent, const std::string& name) {
  if (!parent.nameExists(name))
    throw InputError("group '" + parent.getObjName() + "/" + name + "' is missing in '" + parent.getFileName() +
                     "'; is this a grainflow sim.h5?");
  H5::Group g = parent.openGroup(name);
  for (const char* d : {"step", "time", "value"})
    if (!g.nameExists(d) || g.childObjType(d) != H5O_TYPE_DATASET)
      throw InputError("dataset '" + g.getObjName() + "/" + d + "' is missing in '" + g.getFileName() + "'");
  Element e{g.openDataSet("step"), g.openDataSet("time"), g.openDataSet("value")};
  const std::string base = "dataset '" + g.getObjName() + "/";
  h5::check_numeric_dataset(e.step, base + "step'");
  h5::check_numeric_dataset(e.time, base + "time'");
  h5::check_numeric_dataset(e.value, base + "value'");
  for (const H5::DataSet* ds : {&e.step, &e.time})
    if (ds->getSpace().getSimpleExtentNdims() != 1)
      throw InputError(base + (ds == &e.step ? "step" : "time") + "' in '" + g.getFileName() + "' must be 1-D");
  g.close();
  return e;
}

/// Dimensions of an element's value dataset; throws InputError unless it is (frames, row...).
std::vector<hsize_t> value_dims(const Element& e, const std::string& what, std::size_t rank) {
  H5::DataSpace vs = e.value.getSpace();
  const int nd = vs.getSimpleExtentNdims();
  if (nd != static_cast<int>(rank))
    throw InputError(what + " must be " + std::to_string(rank) + "-D, it is " + std::to_string(nd) + "-D");
  std::vector<hsize_t> dims(rank);
  vs.getSimpleExtentDims(dims.data());
  return dims;
}

const char* const kSolverColumns[] = {"step",     "time",          "iterations",         "residual", "converged",
                                      "contacts", "active_contacts", "max_overlap_mm", "normal_impulse_sum",
                                      "wall_s",   "cpu_s"};

bool is_integer_column(const std::string& c) {
  return c == "step" || c == "iterations" || c == "converged" || c == "contacts" || c == "active_contacts";
}

/// The unit of a /solver column, "" for counts and simulation-unit sums.
std::string solver_column_unit(const std::string& c) {
  if (c == "time" || c == "wall_s" || c == "cpu_s") return "s";
  if (c == "max_overlap_mm") return "mm";
  return "";
}

/// A solver column of a file being continued. A file from before the `cpu_s` column gets it, NaN for the rows
/// already there (their CPU time was not recorded), so that the columns stay row for row.
H5::DataSet open_solver_column(H5::Group& solver, const char* name) {
  if (solver.nameExists(name)) return solver.openDataSet(name);
  const bool integer = is_integer_column(name);
  H5::DataSet ds = create_extendable(solver, name, integer ? H5::PredType::NATIVE_LLONG : H5::PredType::NATIVE_DOUBLE, {});
  H5::DataSet step = solver.openDataSet("step");
  const hsize_t rows = rows_of(step);
  step.close();
  const std::vector<double> nan(rows, std::numeric_limits<double>::quiet_NaN());
  const std::vector<long long> zero(rows, 0);
  append_rows(ds, integer ? static_cast<const void*>(zero.data()) : nan.data(),
              integer ? H5::PredType::NATIVE_LLONG : H5::PredType::NATIVE_DOUBLE, rows);
  return ds;
}

struct InfoAttr {
  const char* name;
  double SimInfo::*member;
};
const InfoAttr kInfoAttrs[] = {
    {"box_length_mm", &SimInfo::box_length_mm},       {"box_height_mm", &SimInfo::box_height_mm},
    {"box_thickness_mm", &SimInfo::box_thickness_mm}, {"punch_width_mm", &SimInfo::punch_width_mm},
    {"punch_height_mm", &SimInfo::punch_height_mm},   {"punch_thickness_mm", &SimInfo::punch_thickness_mm},
    {"punch_speed_mm_s", &SimInfo::punch_speed_mm_s}, {"friction", &SimInfo::friction},
};

}  // namespace

std::string resolve_author(const std::string& configured) {
  if (!configured.empty()) return configured;
  // The passwd entry's full name (GECOS: "Full Name,room,phone,..."), else its login name, else the shell's.
  std::string name;
  passwd entry{};
  passwd* found = nullptr;
  std::vector<char> buf(16384);
  if (getpwuid_r(getuid(), &entry, buf.data(), buf.size(), &found) == 0 && found) {
    if (found->pw_gecos) name = std::string(found->pw_gecos).substr(0, std::string(found->pw_gecos).find(','));
    if (name.empty() && found->pw_name) name = found->pw_name;
  }
  for (const char* var : {"USER", "LOGNAME"})
    if (const char* v = std::getenv(var); name.empty() && v && *v) name = v;
  if (name.empty())
    throw InputError("no author for sim.h5's /h5md/author/name: the user has no passwd entry and $USER is unset; "
                     "set the scenario key output.author");
  return name;
}

// ---- SimReader -------------------------------------------------------------------------------------------

struct SimReader::Impl {
  fs::path path;
  H5::H5File file;
  SimInfo info;
  Element position, velocity, punch_y;
  std::size_t frames = 0;
};

namespace {
constexpr const char* kSimWriter = "grainflow simulate";
// Frames the probe reads in full before it skips to the last: a sim.h5 of a few hundred MB is read twice
// (once here, once by the caller's frames); beyond that only the first frames and the last are probed.
constexpr double kProbeFrameBytes = 256.0 * (1 << 20);

/// The validation worker's probe of SimReader: the constructor's reads, then the frames as render and compare
/// read them. An InputError of a frame is left to the caller's frame() (the libhdf5 part of the read is done
/// by then; it is our own check that failed), so that a file with one bad frame still opens.
void probe_sim_frames(const std::string& path) {
  const SimReader reader(path);
  const std::size_t n = reader.frame_count();
  const double frame_bytes = 48.0 * static_cast<double>(reader.info().particle_count) + 24.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k + 1 < n && static_cast<double>(k) * frame_bytes > kProbeFrameBytes) k = n - 1;
    try {
      (void)reader.frame(k);
    } catch (const InputError&) {
    }
  }
}
}  // namespace

SimReader::SimReader(const fs::path& sim_h5) : impl_(std::make_unique<Impl>()) {
  h5::validate_in_worker(sim_h5, probe_sim_frames, kSimWriter);
  impl_->path = sim_h5;
  impl_->file = h5::open_read(sim_h5);
  const std::string where = "'" + sim_h5.string() + "'";
  try {
    if (!impl_->file.nameExists("h5md") || !impl_->file.nameExists("parameters") ||
        !impl_->file.nameExists("particles"))
      throw InputError(where + " is not a grainflow sim.h5 (needs /h5md, /particles and /parameters); write one "
                       "with 'grainflow simulate'");
    H5::Group params = impl_->file.openGroup("parameters");
    SimInfo& info = impl_->info;
    const std::string file = sim_h5.string();
    for (const auto& a : kInfoAttrs) info.*(a.member) = finite_attribute(params, a.name, file);
    for (const auto& a : kInfoAttrs)
      if (info.*(a.member) < 0 || info.*(a.member) > 1e9)
        throw InputError(where + ": /parameters/" + a.name + " = " + std::to_string(info.*(a.member)) +
                         " is outside [0, 1e9]; the file is corrupt");
    info.scenario_yaml = h5::read_string_attribute(params, "scenario");
    H5::Group grains = impl_->file.openGroup(kGrains);
    info.radius_mm = h5::read_vector_double(grains, "radius");
    info.particle_count = info.radius_mm.size();
    for (std::size_t i = 0; i < info.radius_mm.size(); ++i)
      if (!std::isfinite(info.radius_mm[i]) || info.radius_mm[i] <= 0 || info.radius_mm[i] >= 1e6)
        throw InputError(where + ": /particles/grains/radius[" + std::to_string(i) + "] = " +
                         std::to_string(info.radius_mm[i]) + " is not a radius in (0, 1e6) mm; the file is corrupt");
    impl_->position = open_element(grains, "position");
    impl_->velocity = open_element(grains, "velocity");
    impl_->punch_y = open_element(impl_->file.openGroup("observables"), "punch_bottom_y");
    // A run stopped between datasets leaves them one frame apart: count only the frames complete in all.
    impl_->frames = static_cast<std::size_t>(std::min({rows_of(impl_->position.value), rows_of(impl_->position.time),
                                                       rows_of(impl_->velocity.value), rows_of(impl_->punch_y.value)}));
    for (const char* e : {"position", "velocity"}) {
      const Element& el = std::string(e) == "position" ? impl_->position : impl_->velocity;
      const std::string name = std::string("/particles/grains/") + e + "/value";
      const auto dims = value_dims(el, where + ": " + name, 3);
      if (dims[1] != info.particle_count || dims[2] != 3)
        throw InputError(where + ": " + name + " has " + std::to_string(dims[1]) + " particles × " +
                         std::to_string(dims[2]) + " columns but /particles/grains/radius lists " +
                         std::to_string(info.particle_count) + " particles × 3; the file is inconsistent");
    }
    (void)value_dims(impl_->punch_y, where + ": /observables/punch_bottom_y/value", 1);
  } catch (const H5::Exception& e) {
    throw InputError("cannot read sim.h5 " + where + ": " + describe(e));
  }
}

SimReader::~SimReader() = default;
SimReader::SimReader(SimReader&&) noexcept = default;
SimReader& SimReader::operator=(SimReader&&) noexcept = default;

const SimInfo& SimReader::info() const { return impl_->info; }
std::size_t SimReader::frame_count() const { return impl_->frames; }

SimFrame SimReader::frame(std::size_t index) const {
  if (index >= impl_->frames)
    throw InputError("frame " + std::to_string(index) + " does not exist in '" + impl_->path.string() + "' (it has " +
                     std::to_string(impl_->frames) + " frames)");
  SimFrame f;
  try {
    std::vector<long long> step;
    std::vector<double> t, y;
    read_row(impl_->position.step, index, H5::PredType::NATIVE_LLONG, step);
    read_row(impl_->position.time, index, H5::PredType::NATIVE_DOUBLE, t);
    read_row(impl_->punch_y.value, index, H5::PredType::NATIVE_DOUBLE, y);
    f.step = step.at(0);
    f.time_s = t.at(0);
    f.punch_bottom_y_mm = y.at(0);
    read_row(impl_->position.value, index, H5::PredType::NATIVE_DOUBLE, f.position_mm);
    read_row(impl_->velocity.value, index, H5::PredType::NATIVE_DOUBLE, f.velocity_mm_s);
    const std::string file = impl_->path.string(), at = " of frame " + std::to_string(index);
    require_finite({f.time_s, f.punch_bottom_y_mm}, file, "time or punch_bottom_y" + at);
    require_finite(f.position_mm, file, "/particles/grains/position/value" + at);
    require_finite(f.velocity_mm_s, file, "/particles/grains/velocity/value" + at);
    for (double p : f.position_mm)
      if (std::abs(p) > 1e9)
        throw InputError("'" + file + "': /particles/grains/position/value" + at + " holds " + std::to_string(p) +
                         " mm, beyond any box; the file is corrupt");
  } catch (const H5::Exception& e) {
    throw InputError("cannot read frame " + std::to_string(index) + " of '" + impl_->path.string() + "': " +
                     describe(e));
  }
  return f;
}

// ---- SimWriter -------------------------------------------------------------------------------------------

namespace {
/// The datasets a writer appends to.
struct WriterDatasets {
  Element position, velocity, punch_y, punch_force;
  // The box edges and the frame interval: absent from files written before H5MD 1.1 conformance, which are
  // continued in their own layout.
  bool has_edges_and_dt = false;
  Element edges, dt;
  std::vector<H5::DataSet> solver;  // in kSolverColumns order
  H5::Group restart;
};

/// The nominal frame interval: output_every_steps time steps, in seconds of the physical system.
double frame_interval_s(const SimParameters& p) {
  return static_cast<double>(p.output_every_steps) * p.dt_sim / p.time_per_s;
}

void open_writer_datasets(const H5::H5File& file, WriterDatasets& d) {
  H5::Group grains = file.openGroup(kGrains);
  d.position = open_element(grains, "position");
  d.velocity = open_element(grains, "velocity");
  H5::Group box = grains.openGroup("box");
  H5::Group obs = file.openGroup("observables");
  d.has_edges_and_dt = box.nameExists("edges") && obs.nameExists("dt");
  if (d.has_edges_and_dt) {
    d.edges = open_element(box, "edges");
    d.dt = open_element(obs, "dt");
  }
  box.close();
  grains.close();
  d.punch_y = open_element(obs, "punch_bottom_y");
  d.punch_force = open_element(obs, "punch_force");
  obs.close();
  H5::Group s = file.openGroup("solver");
  d.solver.clear();
  // The read-only probe of a restart sees files from before the cpu_s column without it (the writer adds it).
  for (const char* c : kSolverColumns)
    d.solver.push_back(std::string(c) != "cpu_s" || s.nameExists(c) ? s.openDataSet(c) : H5::DataSet());
  s.close();
  d.restart = file.openGroup("restart");
}
}  // namespace

struct SimWriter::Impl : WriterDatasets {
  fs::path path;
  H5::H5File file;
  std::size_t particles = 0;
  std::vector<SolverRecord> pending;
  long long frames = 0;
  long long solver_rows = 0;

  bool closed = false;
  /// Box edge vectors (rows, mm: diag(L, H, T)) and nominal frame interval (s) written with every frame.
  double edges_mm[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  double interval_s = 0;

  /// Every element a frame appends a row to.
  std::vector<Element*> elements() {
    std::vector<Element*> out{&position, &velocity, &punch_y, &punch_force};
    if (has_edges_and_dt) out.insert(out.end(), {&edges, &dt});
    return out;
  }

  /// What every frame of a continued run appends to edges and dt, from the file's /parameters.
  void read_box_and_interval() {
    const H5::Group params = file.openGroup("parameters");
    const std::string name = path.string();
    edges_mm[0] = finite_attribute(params, "box_length_mm", name);
    edges_mm[4] = finite_attribute(params, "box_height_mm", name);
    edges_mm[8] = finite_attribute(params, "box_thickness_mm", name);
    SimParameters p;
    p.output_every_steps = static_cast<long long>(finite_attribute(params, "output_every_steps", name));
    p.dt_sim = finite_attribute(params, "dt_sim", name);
    p.time_per_s = finite_attribute(params, "time_per_s", name);
    interval_s = frame_interval_s(p);
  }

  void open_datasets() {
    // A file from before the cpu_s column gets it now (open_solver_column), so that every column is there.
    H5::Group s = file.openGroup("solver");
    for (const char* c : kSolverColumns) open_solver_column(s, c).close();
    s.close();
    open_writer_datasets(file, *this);
  }

  /// Close every object (a forgotten one is an error, counted before the file is closed), the file, then fsync.
  void close_all() {
    for (Element* e : elements()) close_element(*e);
    for (auto& ds : solver) ds.close();
    solver.clear();
    restart.close();
    file.flush(H5F_SCOPE_GLOBAL);
    if (const std::size_t open = h5::open_object_count(file))
      throw std::logic_error("internal error: " + std::to_string(open) + " HDF5 objects of '" + path.string() +
                             "' are still open when it is closed");
    file.close();
    closed = true;
    fsync_path(path);
    fsync_path(path.parent_path().empty() ? fs::path(".") : path.parent_path());
  }

  void write_pending() {
    if (pending.empty()) return;
    const hsize_t n = pending.size();
    std::vector<long long> ints(n);
    std::vector<double> reals(n);
    for (std::size_t c = 0; c < std::size(kSolverColumns); ++c) {
      const std::string col = kSolverColumns[c];
      for (std::size_t i = 0; i < n; ++i) {
        const SolverRecord& r = pending[i];
        if (col == "step") ints[i] = r.step;
        else if (col == "iterations") ints[i] = r.iterations;
        else if (col == "converged") ints[i] = r.converged ? 1 : 0;
        else if (col == "contacts") ints[i] = r.contacts;
        else if (col == "active_contacts") ints[i] = r.active_contacts;
        else if (col == "time") reals[i] = r.time_s;
        else if (col == "residual") reals[i] = r.residual;
        else if (col == "max_overlap_mm") reals[i] = r.max_overlap_mm;
        else if (col == "normal_impulse_sum") reals[i] = r.normal_impulse_sum;
        else if (col == "wall_s") reals[i] = r.wall_s;
        else reals[i] = r.cpu_s;
      }
      if (is_integer_column(col))
        append_rows(solver[c], ints.data(), H5::PredType::NATIVE_LLONG, n);
      else
        append_rows(solver[c], reals.data(), H5::PredType::NATIVE_DOUBLE, n);
    }
    solver_rows += static_cast<long long>(n);
    pending.clear();
  }
};

namespace {
/// /h5md: the H5MD version, author, creator and the units module, every string fixed-length (H5MD 1.1).
void write_h5md_header(H5::H5File& f, const std::string& author_name) {
  H5::Group h5md = f.createGroup("h5md");
  write_int_array_attribute(h5md, "version", {1, 1});
  H5::Group author = h5md.createGroup("author");
  h5::write_fixed_string_attribute(author, "name", author_name);
  author.close();
  H5::Group creator = h5md.createGroup("creator");
  h5::write_fixed_string_attribute(creator, "name", "grainflow simulate");
  h5::write_fixed_string_attribute(creator, "version", GRAINFLOW_VERSION);
  creator.close();
  H5::Group modules = h5md.createGroup("modules");
  H5::Group units = modules.createGroup("units");
  write_int_array_attribute(units, "version", {1, 0});
  units.close();
  modules.close();
  h5md.close();
}

/// /particles/grains: the box (scalar dimension, boundary, time-dependent edges), radius and the empty
/// position and velocity elements.
void write_grains_group(H5::H5File& f, const SimInfo& info, bool periodic_z) {
  f.createGroup("particles").close();
  H5::Group grains = f.createGroup(kGrains);
  H5::Group box = grains.createGroup("box");
  write_scalar_int_attribute(box, "dimension", 3);
  h5::write_fixed_string_array_attribute(box, "boundary", {"none", "none", periodic_z ? "periodic" : "none"});
  // A time-dependent element although the box is fixed, and the D × D form of a cuboid (edge vectors as rows):
  // MDAnalysis reads edges/value[frame] only, as three edge vectors.
  Element edges = create_element(box, "edges", {3, 3}, "mm");
  close_element(edges);
  box.close();
  h5::write_vector(grains, "radius", info.radius_mm);
  H5::DataSet radius = grains.openDataSet("radius");
  set_unit(radius, "mm");
  radius.close();
  const hsize_t n = info.particle_count;
  for (auto [e, unit] : {std::pair{"position", "mm"}, {"velocity", "mm s-1"}}) {
    Element el = create_element(grains, e, {n, 3}, unit);
    close_element(el);
  }
  grains.close();
}
}  // namespace

SimWriter::SimWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimWriter::~SimWriter() {
  if (!impl_ || impl_->closed) return;
  try {
    impl_->write_pending();
    impl_->close_all();
  } catch (...) {
    // A destructor must not throw; the frames already flushed are complete (each frame's restart record is
    // written after its data, so a frame that did not make it to disk is not counted).
  }
}
SimWriter::SimWriter(SimWriter&&) noexcept = default;
SimWriter& SimWriter::operator=(SimWriter&&) noexcept = default;

SimWriter SimWriter::create(const fs::path& path, const SimInfo& info, const SimParameters& p) {
  h5::silence_errors();
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->particles = info.particle_count;
  GF_ASSERT(info.radius_mm.size() == info.particle_count);
  try {
    // Default close degree (not h5::strict_access()): readers in this process may open the same file while it is
    // written, and HDF5 requires one degree per file; close_all() counts the open objects itself instead.
    impl->file = H5::H5File(path.string(), H5F_ACC_TRUNC);
  } catch (const H5::Exception& e) {
    throw InputError("cannot create '" + path.string() + "': " + describe(e) + "; check the directory exists and is "
                     "writable");
  }
  try {
    H5::H5File& f = impl->file;
    write_h5md_header(f, resolve_author(p.author));
    write_grains_group(f, info, p.periodic_z);

    // MDAnalysis's H5MD reader takes every child of /observables as a per-frame element (reads its
    // value[frame]): so the punch's elements sit directly in it, and the per-step solver rows outside it.
    H5::Group obs = f.createGroup("observables");
    struct ObservableSpec {
      const char* name;
      std::vector<hsize_t> row;
      const char* unit;
    };
    for (const ObservableSpec& o : {ObservableSpec{"punch_bottom_y", {}, "mm"}, {"punch_force", {3}, "N"},
                                    {"dt", {}, "s"}}) {
      Element el = create_element(obs, o.name, o.row, o.unit);
      close_element(el);
    }
    obs.close();
    H5::Group solver = f.createGroup("solver");
    for (const char* c : kSolverColumns) {
      H5::DataSet ds = create_extendable(solver, c, is_integer_column(c) ? H5::PredType::NATIVE_LLONG
                                                                         : H5::PredType::NATIVE_DOUBLE, {});
      if (const std::string unit = solver_column_unit(c); !unit.empty()) set_unit(ds, unit);
      ds.close();
    }
    solver.close();

    H5::Group params = f.createGroup("parameters");
    for (const auto& a : kInfoAttrs) h5::write_double_attribute(params, a.name, info.*(a.member));
    h5::write_fixed_string_attribute(params, "scenario", info.scenario_yaml);
    h5::write_fixed_string_attribute(params, "units",
                               "position: mm, velocity: mm/s, time: s, radius: mm, punch force: N (simulation "
                               "density in kg/m³), lengths of /parameters: mm; /restart holds the solver's own "
                               "units (see rescale)");
    h5::write_fixed_string_attribute(params, "coordinates",
                               "x along the punch width, 0 at its centre line; y up, 0 at the initial free surface; "
                               "z from the glass (0) into the material");
    h5::write_fixed_string_attribute(params, "rescale", p.rescale);
    h5::write_double_attribute(params, "length_per_mm", p.length_per_mm);
    h5::write_double_attribute(params, "time_per_s", p.time_per_s);
    h5::write_double_attribute(params, "gravity_sim", p.gravity_sim);
    h5::write_double_attribute(params, "dt_sim", p.dt_sim);
    h5::write_double_attribute(params, "floor_y_mm", p.floor_y_mm);
    h5::write_double_attribute(params, "output_every_steps", static_cast<double>(p.output_every_steps));
    h5::write_double_attribute(params, "settle_steps", static_cast<double>(p.settle_steps));
    h5::write_double_attribute(params, "seed", static_cast<double>(p.seed));
    params.close();
    f.createGroup("restart").close();
    impl->open_datasets();
    impl->edges_mm[0] = info.box_length_mm;
    impl->edges_mm[4] = info.box_height_mm;
    impl->edges_mm[8] = info.box_thickness_mm;
    impl->interval_s = frame_interval_s(p);
    f.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw InputError("cannot write '" + path.string() + "': " + describe(e));
  }
  return SimWriter(std::move(impl));
}

namespace {
void probe_restart_state(const std::string& path) { (void)read_restart_state(path); }
}  // namespace

RestartState read_restart_state(const fs::path& path) {
  h5::validate_in_worker(path, probe_restart_state, kSimWriter);
  H5::H5File f = h5::open_read(path);
  RestartState s;
  try {
    if (!f.nameExists("restart") || !f.openGroup("restart").attrExists("step"))
      throw InputError("'" + path.string() + "' has no restart state; it was not written by 'grainflow simulate' "
                       "or stopped before its first frame; run without --restart");
    H5::Group g = f.openGroup("restart");
    const std::string file = path.string();
    s.step = h5::read_int64_attribute(g, "step");
    s.time = finite_attribute(g, "time", file);
    s.surface_y = finite_attribute(g, "surface_y", file);
    s.frame_count = h5::read_int64_attribute(g, "frame_count");
    s.solver_rows = h5::read_int64_attribute(g, "solver_rows");
    if (s.step < 0 || s.frame_count < 1 || s.solver_rows < 0 || s.frame_count > s.step + 1 || s.solver_rows > s.step)
      throw InputError("'" + file + "': the counters of /restart (step " + std::to_string(s.step) + ", frame_count " +
                       std::to_string(s.frame_count) + ", solver_rows " + std::to_string(s.solver_rows) +
                       ") are inconsistent; the file is corrupt, run without --restart");
    s.rng_state = h5::read_string_attribute(g, "rng_state");
    const auto d = H5::PredType::NATIVE_DOUBLE;
    s.position = read_all<double>(g, "position", d);
    s.velocity = read_all<double>(g, "velocity", d);
    s.angular_velocity = read_all<double>(g, "angular_velocity", d);
    s.orientation = read_all<double>(g, "orientation", d);
    s.punch_centre = read_all<double>(g, "punch_centre", d);
    s.punch_velocity = read_all<double>(g, "punch_velocity", d);
    s.cache_key = read_all<std::uint64_t>(g, "cache_key", H5::PredType::NATIVE_UINT64);
    s.cache_impulse = read_all<double>(g, "cache_impulse", d);
    const std::size_t n3 = s.position.size();
    auto require_size = [&](const std::vector<double>& v, const char* name, std::size_t expected) {
      if (v.size() != expected)
        throw InputError("'" + file + "': /restart/" + name + " has " + std::to_string(v.size()) + " values, " +
                         std::to_string(expected) + " expected (from /restart/position's " + std::to_string(n3 / 3) +
                         " spheres); the file is inconsistent, run without --restart");
      require_finite(v, file, std::string("/restart/") + name);
    };
    if (n3 % 3 != 0) require_size(s.position, "position", n3 - n3 % 3);
    require_size(s.position, "position", n3);
    require_size(s.velocity, "velocity", n3);
    require_size(s.angular_velocity, "angular_velocity", n3);
    require_size(s.orientation, "orientation", n3 / 3 * 4);
    require_size(s.punch_centre, "punch_centre", 3);
    require_size(s.punch_velocity, "punch_velocity", 3);
    require_size(s.cache_impulse, "cache_impulse", 3 * s.cache_key.size());
  } catch (const H5::Exception& e) {
    throw InputError("cannot read the restart state of '" + path.string() + "': " + describe(e));
  }
  return s;
}

namespace {
/// What open_for_restart opens, read-only: the restart state and every dataset it reopens to append to.
void probe_restart_reopen(const std::string& path) {
  (void)read_restart_state(path);
  try {
    const H5::H5File file = h5::open_read(path);
    WriterDatasets datasets;
    open_writer_datasets(file, datasets);
  } catch (const H5::Exception& e) {
    throw InputError("cannot reopen '" + path + "' to continue the run: " + describe(e));
  }
}
}  // namespace

SimWriter SimWriter::open_for_restart(const fs::path& path, RestartState& state_out) {
  h5::validate_in_worker(path, probe_restart_reopen, kSimWriter);
  state_out = read_restart_state(path);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  try {
    impl->file = H5::H5File(path.string(), H5F_ACC_RDWR);
    impl->open_datasets();
    impl->particles = state_out.position.size() / 3;
    // Cut back anything written after the restart record (a stop between the two).
    const auto frames = static_cast<hsize_t>(state_out.frame_count);
    for (Element* e : impl->elements())
      for (H5::DataSet* ds : {&e->step, &e->time, &e->value}) truncate_rows(*ds, frames);
    if (impl->has_edges_and_dt) impl->read_box_and_interval();
    for (auto& ds : impl->solver) truncate_rows(ds, static_cast<hsize_t>(state_out.solver_rows));
    impl->frames = state_out.frame_count;
    impl->solver_rows = state_out.solver_rows;
    impl->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw InputError("cannot reopen '" + path.string() + "' to continue the run: " + describe(e));
  }
  return SimWriter(std::move(impl));
}

void SimWriter::add_solver_record(const SolverRecord& record) { impl_->pending.push_back(record); }

void SimWriter::replace_scenario_yaml(const std::string& yaml) {
  try {
    H5::Group params = impl_->file.openGroup("parameters");
    if (params.attrExists("scenario")) params.removeAttr("scenario");
    h5::write_fixed_string_attribute(params, "scenario", yaml);
    params.close();
  } catch (const H5::Exception& e) {
    throw InputError("cannot update the scenario of '" + impl_->path.string() + "': " + describe(e));
  }
}

void SimWriter::write_frame(const SimFrame& frame, const double punch_force_N[3], RestartState restart) {
  Impl& w = *impl_;
  GF_ASSERT(frame.position_mm.size() == 3 * w.particles && frame.velocity_mm_s.size() == 3 * w.particles);
  try {
    const auto i64 = H5::PredType::NATIVE_LLONG;
    const auto f64 = H5::PredType::NATIVE_DOUBLE;
    for (Element* e : w.elements()) {
      append_rows(e->step, &frame.step, i64, 1);
      append_rows(e->time, &frame.time_s, f64, 1);
    }
    if (w.has_edges_and_dt) {
      append_rows(w.edges.value, w.edges_mm, f64, 1);
      append_rows(w.dt.value, &w.interval_s, f64, 1);
    }
    append_rows(w.position.value, frame.position_mm.data(), f64, 1);
    append_rows(w.velocity.value, frame.velocity_mm_s.data(), f64, 1);
    append_rows(w.punch_y.value, &frame.punch_bottom_y_mm, f64, 1);
    append_rows(w.punch_force.value, punch_force_N, f64, 1);
    w.write_pending();
    ++w.frames;

    restart.frame_count = w.frames;
    restart.solver_rows = w.solver_rows;
    H5::Group& g = w.restart;
    write_resizable(g, "position", restart.position, f64);
    write_resizable(g, "velocity", restart.velocity, f64);
    write_resizable(g, "angular_velocity", restart.angular_velocity, f64);
    write_resizable(g, "orientation", restart.orientation, f64);
    write_resizable(g, "punch_centre", restart.punch_centre, f64);
    write_resizable(g, "punch_velocity", restart.punch_velocity, f64);
    write_resizable(g, "cache_key", restart.cache_key, H5::PredType::NATIVE_UINT64);
    write_resizable(g, "cache_impulse", restart.cache_impulse, f64);
    set_scalar_attribute(g, "time", f64, restart.time);
    set_scalar_attribute(g, "surface_y", f64, restart.surface_y);
    set_scalar_attribute(g, "frame_count", i64, restart.frame_count);
    set_scalar_attribute(g, "solver_rows", i64, restart.solver_rows);
    if (g.attrExists("rng_state")) g.removeAttr("rng_state");
    h5::write_string_attribute(g, "rng_state", restart.rng_state);
    // Written last: its presence marks the restart record complete.
    test_flush_pause();
    set_scalar_attribute(g, "step", i64, restart.step);
    w.file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw InputError("cannot append frame at step " + std::to_string(frame.step) + " to '" + w.path.string() +
                     "': " + describe(e) + " (is the disk full?)");
  }
}

void SimWriter::close() {
  try {
    impl_->write_pending();
    impl_->close_all();
  } catch (const H5::Exception& e) {
    throw InputError("cannot finish '" + impl_->path.string() + "': " + describe(e) + " (is the disk full?)");
  }
}

void SimWriter::flush() {
  try {
    impl_->write_pending();
    impl_->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw InputError("cannot write solver statistics to '" + impl_->path.string() + "': " + describe(e));
  }
}

const fs::path& SimWriter::path() const { return impl_->path; }
long long SimWriter::frame_count() const { return impl_->frames; }

namespace {
void probe_solver_records(const std::string& path) { (void)read_solver_records(path); }
}  // namespace

std::vector<SolverRecord> read_solver_records(const fs::path& path) {
  h5::validate_in_worker(path, probe_solver_records, kSimWriter);
  H5::H5File f = h5::open_read(path);
  std::vector<SolverRecord> out;
  try {
    if (!f.nameExists("solver"))
      throw InputError("'" + path.string() + "' has no /solver; is it a grainflow sim.h5?");
    H5::Group g = f.openGroup("solver");
    const auto i64 = H5::PredType::NATIVE_LLONG;
    const auto f64 = H5::PredType::NATIVE_DOUBLE;
    auto step = read_all<long long>(g, "step", i64);
    auto iters = read_all<long long>(g, "iterations", i64);
    auto conv = read_all<long long>(g, "converged", i64);
    auto contacts = read_all<long long>(g, "contacts", i64);
    auto active = read_all<long long>(g, "active_contacts", i64);
    auto time = read_all<double>(g, "time", f64);
    auto res = read_all<double>(g, "residual", f64);
    auto ov = read_all<double>(g, "max_overlap_mm", f64);
    auto rn = read_all<double>(g, "normal_impulse_sum", f64);
    auto wall = read_all<double>(g, "wall_s", f64);
    // Files written before the CPU column existed have wall times only.
    auto cpu = g.nameExists("cpu_s") ? read_all<double>(g, "cpu_s", f64)
                                     : std::vector<double>(step.size(), std::numeric_limits<double>::quiet_NaN());
    const std::size_t n = std::min({step.size(), iters.size(), conv.size(), contacts.size(), active.size(),
                                    time.size(), res.size(), ov.size(), rn.size(), wall.size(), cpu.size()});
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      out[i] = {step[i], time[i], static_cast<int>(iters[i]), res[i], conv[i] != 0, contacts[i], active[i], ov[i],
                rn[i], wall[i], cpu[i]};
  } catch (const H5::Exception& e) {
    throw InputError("cannot read solver statistics of '" + path.string() + "': " + describe(e));
  }
  return out;
}

}  // namespace grainflow::nscd
