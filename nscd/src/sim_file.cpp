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
#include <map>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/internal/h5md.hpp"
#include "grainflow/core/internal/sim_layout.hpp"
#include "grainflow/core/numeric.hpp"

namespace grainflow::nscd {
namespace fs = std::filesystem;
using h5::append_rows;
using h5::close_element;
using h5::create_element;
using h5::create_extendable;
using h5::describe;
using h5::Element;
using h5::finite_attribute;
using h5::open_element;
using h5::rows_of;
using h5::set_unit;
using h5::truncate_rows;
using h5::write_resizable;
using sim_layout::is_integer_column;
using sim_layout::kGrains;
using sim_layout::kInfoAttrs;
using sim_layout::kSolverColumns;
using sim_layout::kWriter;
using sim_layout::solver_column_unit;

namespace {
/// A solver column of a file being continued. A file from before the `cpu_s` column gets it, NaN for the rows
/// already there (their CPU time was not recorded), so that the columns stay row for row.
H5::DataSet open_solver_column(H5::Group& solver, const char* name) {
  if (solver.nameExists(name)) return solver.openDataSet(name);
  const bool integer = is_integer_column(name);
  H5::DataSet ds =
      create_extendable(solver, name, integer ? H5::PredType::NATIVE_LLONG : H5::PredType::NATIVE_DOUBLE, {});
  H5::DataSet step = solver.openDataSet("step");
  const hsize_t rows = rows_of(step);
  step.close();
  const std::vector<double> nan(rows, kNaN);
  const std::vector<long long> zero(rows, 0);
  append_rows(ds, integer ? static_cast<const void*>(zero.data()) : nan.data(),
              integer ? H5::PredType::NATIVE_LLONG : H5::PredType::NATIVE_DOUBLE, rows);
  return ds;
}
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
    throw InputError(
        "no author for sim.h5's /h5md/author/name: the user has no passwd entry and $USER is unset; "
        "set the scenario key output.author");
  return name;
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

  /// /restart's datasets, kept open: closing one writes its chunk at once, so that a kill before the frame's flush
  /// would leave new data under the old record's sizes and attributes.
  std::map<std::string, H5::DataSet> restart_sets;

  bool closed = false;
  /// SWMR writing (docs/nscd.md, "Watching a run"): a file in the 1.10 format can switch to it, once every object
  /// exists; `swmr` tells whether it did. Files written before (superblock version < 3) are continued without.
  bool swmr_capable = false;
  bool swmr = false;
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

  /// From here on the file takes no new object or attribute (SWMR's rule) and readers in other processes see
  /// every flushed frame. Called before the first frame and the first flush, after any structural change (a
  /// restart's cut back, its new scenario).
  void start_swmr() {
    if (swmr || !swmr_capable) return;
    file.flush(H5F_SCOPE_GLOBAL);
    if (H5Fstart_swmr_write(file.getId()) < 0)
      throw InputError("cannot switch '" + path.string() +
                       "' to SWMR writing (is it on a file system with POSIX "
                       "write semantics?)");
    swmr = true;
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
    for (auto& [name, ds] : restart_sets) ds.close();
    restart_sets.clear();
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
        if (col == "step")
          ints[i] = r.step;
        else if (col == "iterations")
          ints[i] = r.iterations;
        else if (col == "converged")
          ints[i] = r.converged ? 1 : 0;
        else if (col == "contacts")
          ints[i] = r.contacts;
        else if (col == "active_contacts")
          ints[i] = r.active_contacts;
        else if (col == "time")
          reals[i] = r.time_s;
        else if (col == "residual")
          reals[i] = r.residual;
        else if (col == "max_overlap_mm")
          reals[i] = r.max_overlap_mm;
        else if (col == "normal_impulse_sum")
          reals[i] = r.normal_impulse_sum;
        else if (col == "wall_s")
          reals[i] = r.wall_s;
        else
          reals[i] = r.cpu_s;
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
/// /restart: the state of the last frame, overwritten in place per frame (datasets resized, attributes
/// rewritten), so that a SWMR writer never creates an object. Written once at creation with step = -1 ("no
/// restart state yet"); `step` is written last, its value marks the record complete.
void write_restart_record(H5::Group& g, std::map<std::string, H5::DataSet>& open, const RestartState& r) {
  const auto i64 = H5::PredType::NATIVE_LLONG;
  const auto f64 = H5::PredType::NATIVE_DOUBLE;
  auto put = [&](const char* name, const void* data, std::size_t n, const H5::PredType& type) {
    auto it = open.find(name);
    if (it == open.end()) it = open.emplace(name, h5::open_resizable(g, name, type)).first;
    h5::write_resizable(it->second, data, n, type);
  };
  put("position", r.position.data(), r.position.size(), f64);
  put("velocity", r.velocity.data(), r.velocity.size(), f64);
  put("angular_velocity", r.angular_velocity.data(), r.angular_velocity.size(), f64);
  put("orientation", r.orientation.data(), r.orientation.size(), f64);
  put("punch_centre", r.punch_centre.data(), r.punch_centre.size(), f64);
  put("punch_velocity", r.punch_velocity.data(), r.punch_velocity.size(), f64);
  put("cache_key", r.cache_key.data(), r.cache_key.size(), H5::PredType::NATIVE_UINT64);
  put("cache_impulse", r.cache_impulse.data(), r.cache_impulse.size(), f64);
  // The generator's state as bytes: a dataset can be resized under SWMR, a variable-length attribute cannot be
  // rewritten (files before SWMR held it as an attribute; read_restart_state reads either).
  put("rng_state", r.rng_state.data(), r.rng_state.size(), H5::PredType::NATIVE_CHAR);
  h5::set_scalar_attribute(g, "time", f64, &r.time);
  h5::set_scalar_attribute(g, "surface_y", f64, &r.surface_y);
  h5::set_scalar_attribute(g, "frame_count", i64, &r.frame_count);
  h5::set_scalar_attribute(g, "solver_rows", i64, &r.solver_rows);
  test_flush_pause();
  h5::set_scalar_attribute(g, "step", i64, &r.step);
}

/// A restart record from before SWMR (rng_state an attribute) takes the dataset form, so that a continued run
/// writes it in place.
void upgrade_restart_record(H5::Group& g, const RestartState& state) {
  if (g.nameExists("rng_state")) return;
  write_resizable(g, "rng_state", state.rng_state.data(), state.rng_state.size(), H5::PredType::NATIVE_CHAR);
  if (g.attrExists("rng_state")) g.removeAttr("rng_state");
}

/// File-access properties of a new sim.h5: the 1.10 format (superblock 3), which SWMR writing needs.
H5::FileAccPropList swmr_format_access() {
  H5::FileAccPropList fapl;
  H5Pset_libver_bounds(fapl.getId(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
  return fapl;
}

/// File-access properties that reopen a sim.h5 left by a killed SWMR writer: its superblock still says "open for
/// writing", which libhdf5 refuses; h5clear's property (looked up by name, a no-op where it does not exist)
/// clears the mark, as `h5clear -s` would.
H5::FileAccPropList restart_access() {
  H5::FileAccPropList fapl;
  hbool_t clear = true;
  if (H5Pexist(fapl.getId(), "clear_status_flags") > 0) H5Pset(fapl.getId(), "clear_status_flags", &clear);
  return fapl;
}

/// Whether the open file's format allows SWMR writing (superblock version 3 or later).
bool swmr_capable(const H5::H5File& file) {
  H5F_info2_t info{};
  return H5Fget_info2(file.getId(), &info) >= 0 && info.super.version >= 3;
}

/// /h5md: the H5MD version, author, creator and the units module, every string fixed-length (H5MD 1.1).
void write_h5md_header(H5::H5File& f, const std::string& author_name) {
  H5::Group h5md = f.createGroup("h5md");
  h5::write_int_array_attribute(h5md, "version", {1, 1});
  H5::Group author = h5md.createGroup("author");
  h5::write_fixed_string_attribute(author, "name", author_name);
  author.close();
  H5::Group creator = h5md.createGroup("creator");
  h5::write_fixed_string_attribute(creator, "name", "grainflow simulate");
  h5::write_fixed_string_attribute(creator, "version", GRAINFLOW_VERSION);
  creator.close();
  H5::Group modules = h5md.createGroup("modules");
  H5::Group units = modules.createGroup("units");
  h5::write_int_array_attribute(units, "version", {1, 0});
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
  h5::write_scalar_int_attribute(box, "dimension", 3);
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
    impl->file = H5::H5File(path.string(), H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, swmr_format_access());
    impl->swmr_capable = true;
  } catch (const H5::Exception& e) {
    throw InputError("cannot create '" + path.string() + "': " + describe(e) +
                     "; check the directory exists and is "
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
    for (const ObservableSpec& o :
         {ObservableSpec{"punch_bottom_y", {}, "mm"}, {"punch_force", {3}, "N"}, {"dt", {}, "s"}}) {
      Element el = create_element(obs, o.name, o.row, o.unit);
      close_element(el);
    }
    obs.close();
    H5::Group solver = f.createGroup("solver");
    for (const char* c : kSolverColumns) {
      H5::DataSet ds = create_extendable(
          solver, c, is_integer_column(c) ? H5::PredType::NATIVE_LLONG : H5::PredType::NATIVE_DOUBLE, {});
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
    h5::write_fixed_string_attribute(
        params, "coordinates",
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
    RestartState none;
    none.step = -1;
    write_restart_record(impl->restart, impl->restart_sets, none);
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
  h5::validate_in_worker(path, probe_restart_reopen, kWriter);
  state_out = read_restart_state(path);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  try {
    impl->file = H5::H5File(path.string(), H5F_ACC_RDWR, H5::FileCreatPropList::DEFAULT, restart_access());
  } catch (const H5::Exception& e) {
    // Readers hold a shared lock on the file (h5py, grainflow's reader, even of a SWMR file): a writer cannot open it.
    throw InputError("cannot reopen '" + path.string() + "' to continue the run: " + describe(e) +
                     "; is a reader "
                     "(h5py, grainflow kinematics, ...) still holding it open? Close it, then restart");
  }
  try {
    impl->swmr_capable = swmr_capable(impl->file);
    impl->open_datasets();
    upgrade_restart_record(impl->restart, state_out);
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
  GF_ASSERT(!impl_->swmr);  // SWMR writing creates no attribute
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
    w.start_swmr();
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
    write_restart_record(w.restart, w.restart_sets, restart);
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
    impl_->start_swmr();
    impl_->write_pending();
    impl_->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw InputError("cannot write solver statistics to '" + impl_->path.string() + "': " + describe(e));
  }
}

const fs::path& SimWriter::path() const { return impl_->path; }
long long SimWriter::frame_count() const { return impl_->frames; }

}  // namespace grainflow::nscd
