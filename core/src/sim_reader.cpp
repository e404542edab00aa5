// SPDX-License-Identifier: MIT
// sim.h5's reader (grainflow/core/sim_file.hpp): frames, the restart state and the solver statistics. nscd's
// writer shares the element helpers (internal/h5md.hpp) and the layout's names (internal/sim_layout.hpp).
#include "grainflow/core/sim_file.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/internal/h5md.hpp"
#include "grainflow/core/internal/sim_layout.hpp"
#include "grainflow/core/numeric.hpp"

namespace grainflow {
namespace fs = std::filesystem;
using h5::describe;
using h5::Element;
using h5::finite_attribute;
using h5::open_element;
using h5::read_row;
using h5::require_finite;
using h5::rows_of;
using h5::value_dims;
using sim_layout::kGrains;
using sim_layout::kInfoAttrs;
using sim_layout::kWriter;

// ---- SimReader -------------------------------------------------------------------------------------------

struct SimReader::Impl {
  fs::path path;
  H5::H5File file;
  SimInfo info;
  Element position, velocity, punch_y;
  std::size_t frames = 0;
};

namespace {
/// A run stopped between datasets (or seen between two of a frame's appends) leaves them one frame apart: count
/// only the frames complete in every dataset that frame() reads.
std::size_t complete_frames(const Element& position, const Element& velocity, const Element& punch_y) {
  return static_cast<std::size_t>(std::min({rows_of(position.step), rows_of(position.time), rows_of(position.value),
                                            rows_of(velocity.value), rows_of(punch_y.value)}));
}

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
  h5::validate_in_worker(sim_h5, probe_sim_frames, kWriter);
  impl_->path = sim_h5;
  impl_->file = h5::open_read(sim_h5);
  const std::string where = "'" + sim_h5.string() + "'";
  try {
    if (!impl_->file.nameExists("h5md") || !impl_->file.nameExists("parameters") ||
        !impl_->file.nameExists("particles"))
      throw InputError(where +
                       " is not a grainflow sim.h5 (needs /h5md, /particles and /parameters); write one "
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
    impl_->frames = complete_frames(impl_->position, impl_->velocity, impl_->punch_y);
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

std::size_t SimReader::refresh() {
  for (const H5::DataSet* ds : {&impl_->position.step, &impl_->position.time, &impl_->position.value,
                                &impl_->velocity.value, &impl_->punch_y.value})
    if (H5Drefresh(ds->getId()) < 0)
      throw InputError("cannot re-read the frames of '" + impl_->path.string() + "' (was it replaced?)");
  impl_->frames = std::max(impl_->frames, complete_frames(impl_->position, impl_->velocity, impl_->punch_y));
  return impl_->frames;
}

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
    throw InputError("cannot read frame " + std::to_string(index) + " of '" + impl_->path.string() +
                     "': " + describe(e));
  }
  return f;
}

namespace {
void probe_restart_state(const std::string& path) { (void)read_restart_state(path); }
}  // namespace

namespace {
/// /restart/rng_state: bytes in a dataset (SWMR files), or a string attribute (files written before).
std::string read_rng_state(const H5::Group& g, const std::string& file) {
  if (!g.nameExists("rng_state")) return h5::read_string_attribute(g, "rng_state");
  const std::vector<long long> bytes = h5::read_vector_int64(g, "rng_state");
  std::string text(bytes.size(), '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    if (bytes[i] < -128 || bytes[i] > 255)
      throw InputError("'" + file + "': /restart/rng_state[" + std::to_string(i) + "] = " + std::to_string(bytes[i]) +
                       " is not a byte; the file is corrupt, run without --restart");
    text[i] = static_cast<char>(bytes[i]);
  }
  return text;
}
}  // namespace

RestartState read_restart_state(const fs::path& path) {
  h5::validate_in_worker(path, probe_restart_state, kWriter);
  H5::H5File f = h5::open_read(path);
  RestartState s;
  try {
    // The writer creates /restart with step = -1 and writes the first real record with the first frame.
    if (!f.nameExists("restart") || !f.openGroup("restart").attrExists("step") ||
        h5::read_int64_attribute(f.openGroup("restart"), "step") == -1)
      throw InputError("'" + path.string() +
                       "' has no restart state; it was not written by 'grainflow simulate' "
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
    s.rng_state = read_rng_state(g, file);
    s.position = h5::read_vector_double(g, "position");
    s.velocity = h5::read_vector_double(g, "velocity");
    s.angular_velocity = h5::read_vector_double(g, "angular_velocity");
    s.orientation = h5::read_vector_double(g, "orientation");
    s.punch_centre = h5::read_vector_double(g, "punch_centre");
    s.punch_velocity = h5::read_vector_double(g, "punch_velocity");
    s.cache_key = h5::read_vector_uint64(g, "cache_key");
    s.cache_impulse = h5::read_vector_double(g, "cache_impulse");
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
    // The warm start's keys are written sorted; anything else is a torn or damaged record.
    for (std::size_t i = 1; i < s.cache_key.size(); ++i)
      if (s.cache_key[i] <= s.cache_key[i - 1])
        throw InputError("'" + file + "': /restart/cache_key is not strictly ascending at index " + std::to_string(i) +
                         "; the restart record is damaged, run without --restart");
  } catch (const H5::Exception& e) {
    throw InputError("cannot read the restart state of '" + path.string() + "': " + describe(e));
  }
  return s;
}

namespace {
void probe_solver_records(const std::string& path) { (void)read_solver_records(path); }
}  // namespace

std::vector<SolverRecord> read_solver_records(const fs::path& path) {
  h5::validate_in_worker(path, probe_solver_records, kWriter);
  H5::H5File f = h5::open_read(path);
  std::vector<SolverRecord> out;
  try {
    if (!f.nameExists("solver")) throw InputError("'" + path.string() + "' has no /solver; is it a grainflow sim.h5?");
    H5::Group g = f.openGroup("solver");
    auto step = h5::read_vector_int64(g, "step");
    auto iters = h5::read_vector_int64(g, "iterations");
    auto conv = h5::read_vector_int64(g, "converged");
    auto contacts = h5::read_vector_int64(g, "contacts");
    auto active = h5::read_vector_int64(g, "active_contacts");
    auto time = h5::read_vector_double(g, "time");
    auto res = h5::read_vector_double(g, "residual");
    auto ov = h5::read_vector_double(g, "max_overlap_mm");
    auto rn = h5::read_vector_double(g, "normal_impulse_sum");
    auto wall = h5::read_vector_double(g, "wall_s");
    // Files written before the CPU column existed have wall times only.
    auto cpu = g.nameExists("cpu_s") ? h5::read_vector_double(g, "cpu_s") : std::vector<double>(step.size(), kNaN);
    const std::size_t n = std::min({step.size(), iters.size(), conv.size(), contacts.size(), active.size(), time.size(),
                                    res.size(), ov.size(), rn.size(), wall.size(), cpu.size()});
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      out[i] = {
          step[i], time[i], static_cast<int>(iters[i]), res[i], conv[i] != 0, contacts[i], active[i], ov[i], rn[i],
          wall[i], cpu[i]};
  } catch (const H5::Exception& e) {
    throw InputError("cannot read solver statistics of '" + path.string() + "': " + describe(e));
  }
  return out;
}

namespace {
void probe_floor_y_mm(const std::string& path) { (void)read_floor_y_mm(path); }
}  // namespace

double read_floor_y_mm(const fs::path& sim_h5) {
  h5::validate_in_worker(sim_h5, probe_floor_y_mm, kWriter);
  const H5::H5File file = h5::open_read(sim_h5);
  const std::string where = "'" + sim_h5.string() + "' has no /parameters";
  try {
    if (!file.nameExists("parameters")) throw InputError(where + " group (not a grainflow sim.h5?)");
    const H5::Group params = file.openGroup("parameters");
    if (!h5::has_attribute(params, "floor_y_mm"))
      throw InputError(where + " attribute floor_y_mm (not a grainflow sim.h5?)");
    return h5::finite_attribute(params, "floor_y_mm", sim_h5.string());
  } catch (const H5::Exception& e) {
    throw InputError("cannot read /parameters/floor_y_mm of '" + sim_h5.string() + "': " + describe(e));
  }
}

}  // namespace grainflow
