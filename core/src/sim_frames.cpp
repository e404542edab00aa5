// SPDX-License-Identifier: MIT
// Readers of foreign simulations (sim_frames.hpp): LAMMPS/LIGGGHTS `dump custom` text and another code's H5MD.
#include "grainflow/core/sim_frames.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "grainflow/core/config.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"

namespace grainflow {
namespace fs = std::filesystem;

namespace {

double length_factor(const std::string& unit) {
  static const std::map<std::string, double> mm_per = {{"m", 1e3},   {"cm", 10},  {"mm", 1},         {"um", 1e-3},
                                                       {"nm", 1e-6}, {"A", 1e-7}, {"Angstrom", 1e-7}};
  const auto it = mm_per.find(unit);
  return it == mm_per.end() ? 0.0 : it->second;
}

double time_factor(const std::string& unit) {
  static const std::map<std::string, double> s_per = {{"s", 1},     {"ms", 1e-3},  {"us", 1e-6},
                                                      {"ns", 1e-9}, {"ps", 1e-12}, {"fs", 1e-15}};
  const auto it = s_per.find(unit);
  return it == s_per.end() ? 0.0 : it->second;
}

}  // namespace

ForeignSimParams read_foreign_sim_params(const ConfigDocument& doc) {
  ForeignSimParams p;
  ConfigBlock b = doc.block("foreign");
  std::string length_unit, time_unit = "s", punch = "speed";
  b.get_choice("length_unit", length_unit, {"", "m", "cm", "mm", "um"})
      .get_choice("time_unit", time_unit, {"s", "ms", "us"})
      .get("timestep", p.timestep, 0, 1e9)
      .get_choice("punch", punch, {"speed", "type", "column"})
      .get("punch_speed_mm_s", p.punch_speed_mm_s, 0, 1e9)
      .get("punch_start_y_mm", p.punch_start_y_mm, -1e9, 1e9)
      .get("punch_start_time_s", p.punch_start_time_s, -1e9, 1e9)
      .get("punch_type", p.punch_type, 0, 1e9)
      .get("punch_column", p.punch_column)
      .get("punch_width_mm", p.punch_width_mm, 0, 1e9)
      .get("radius_mm", p.radius_mm, 0, 1e9)
      .get("origin_mm", p.origin_mm, -1e9, 1e9);
  p.length_unit_given = !length_unit.empty();
  p.length_mm_per_unit = p.length_unit_given ? length_factor(length_unit) : 1.0;
  p.time_s_per_unit = time_factor(time_unit);
  p.punch = punch == "type" ? PunchSource::type : punch == "column" ? PunchSource::column : PunchSource::speed;
  if (p.origin_mm.size() != 3) b.fail("origin_mm", "must be [x, y, z] in mm (the file point that becomes 0, 0, 0)");
  if (p.punch == PunchSource::type && p.punch_type < 1)
    b.fail("punch_type", "must be the `type` of the punch's particles (>= 1) with punch: type");
  if (p.punch == PunchSource::column && p.punch_column.empty())
    b.fail("punch_column", "must name the dump column that holds y_p with punch: column");
  if (p.punch == PunchSource::speed && !(p.punch_speed_mm_s > 0))
    b.fail("punch_speed_mm_s", "must be > 0 (the punch's downward speed) with punch: speed");
  b.finish();
  return p;
}

SimFileKind detect_sim_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return SimFileKind::none;
  {
    std::ifstream in(path, std::ios::binary);
    std::string first;
    std::getline(in, first);
    if (first.rfind("ITEM: TIMESTEP", 0) == 0) return SimFileKind::lammps_dump;
  }
  h5::silence_errors();
  try {
    if (!H5::H5File::isHdf5(path.string())) return SimFileKind::none;
  } catch (const H5::Exception&) {
    return SimFileKind::none;
  }
  // Looking up groups runs libhdf5's metadata code on the file: the validation worker probes it first.
  h5::validate_in_worker(
      path, [](const std::string& p) { (void)detect_sim_file(p); }, "the simulation that wrote it");
  try {
    const H5::H5File file = h5::open_file_for_reading(path);
    if (!file.nameExists("particles")) return SimFileKind::none;
    if (file.nameExists("particles/grains") && file.nameExists("parameters")) return SimFileKind::grainflow_sim;
    return file.nameExists("h5md") ? SimFileKind::foreign_h5md : SimFileKind::none;
  } catch (const H5::Exception&) {
    return SimFileKind::none;
  }
}

// ---- the common part: frames in memory, converted and mapped --------------------------------------------

namespace {

/// One frame as read, in the file's units, before the mapping.
struct RawFrame {
  long long step = 0;
  double time = 0;                         ///< file time unit (a dump: step × timestep)
  std::vector<double> position, velocity;  ///< 3N, file units (velocity: length / time)
  std::vector<double> radius;              ///< N (empty: none in the file)
  std::vector<long long> type;             ///< N (empty: none in the file)
  double punch_y = NAN;                    ///< from a punch column, file length unit
};

/// Frames of a foreign file mapped onto grainflow's conventions (SimFrames over memory).
class MappedFrames final : public SimFrames {
 public:
  const SimInfo& info() const override { return info_; }
  std::size_t frame_count() const override { return frames_.size(); }
  SimFrame frame(std::size_t index) const override {
    if (index >= frames_.size())
      throw InputError("frame " + std::to_string(index) + " does not exist in '" + source_ + "' (it has " +
                       std::to_string(frames_.size()) + " frames)");
    return frames_[index];
  }

  /// Convert `raw` (all frames with the same particles, in file units) with `p`; `box_file` = extents.
  MappedFrames(const std::string& source, std::vector<RawFrame> raw, const ForeignSimParams& p, double mm_per_length,
               double s_per_time, const double box_file[3]);

 private:
  std::string source_;
  SimInfo info_;
  std::vector<SimFrame> frames_;
};

/// y_p of the punch particles (type): min(y − r), and their x extent (for the width), in mm.
void punch_from_particles(const SimFrame& f, const std::vector<bool>& is_punch, const std::vector<double>& r_mm,
                          double& bottom_y, double& width) {
  double lo = INFINITY, x0 = INFINITY, x1 = -INFINITY;
  for (std::size_t i = 0; i < is_punch.size(); ++i) {
    if (!is_punch[i]) continue;
    lo = std::min(lo, f.position_mm[3 * i + 1] - r_mm[i]);
    x0 = std::min(x0, f.position_mm[3 * i] - r_mm[i]);
    x1 = std::max(x1, f.position_mm[3 * i] + r_mm[i]);
  }
  bottom_y = lo;
  width = x1 - x0;
}

MappedFrames::MappedFrames(const std::string& source, std::vector<RawFrame> raw, const ForeignSimParams& p,
                           double mm_per_length, double s_per_time, const double box_file[3])
    : source_(source) {
  const std::size_t n = raw.front().position.size() / 3;
  std::vector<double> r_mm(n, p.radius_mm);
  if (!raw.front().radius.empty())
    for (std::size_t i = 0; i < n; ++i) r_mm[i] = raw.front().radius[i] * mm_per_length;
  if (!(*std::min_element(r_mm.begin(), r_mm.end()) > 0))
    throw InputError("'" + source + "' has no radius column or dataset: set foreign.radius_mm (the spheres' radius)");
  std::vector<bool> is_punch(n, false);
  if (p.punch == PunchSource::type) {
    if (raw.front().type.empty())
      throw InputError("'" + source + "' has no type column: foreign.punch: type needs one (or use punch: speed)");
    for (std::size_t i = 0; i < n; ++i) is_punch[i] = raw.front().type[i] == p.punch_type;
    if (std::none_of(is_punch.begin(), is_punch.end(), [](bool b) { return b; }))
      throw InputError("'" + source + "' has no particle of type " + std::to_string(p.punch_type) +
                       " (foreign.punch_type)");
  }
  std::vector<std::size_t> grains;
  for (std::size_t i = 0; i < n; ++i)
    if (!is_punch[i]) grains.push_back(i);
  const double v_mm_s = mm_per_length / s_per_time;
  double measured_width = 0;
  for (const RawFrame& rf : raw) {
    SimFrame full;
    full.step = rf.step;
    full.time_s = rf.time * s_per_time;
    full.position_mm.resize(3 * n);
    for (std::size_t j = 0; j < 3 * n; ++j) full.position_mm[j] = rf.position[j] * mm_per_length - p.origin_mm[j % 3];
    if (p.punch == PunchSource::type) {
      punch_from_particles(full, is_punch, r_mm, full.punch_bottom_y_mm, measured_width);
    } else if (p.punch == PunchSource::column) {
      full.punch_bottom_y_mm = rf.punch_y * mm_per_length - p.origin_mm[1];
    } else {
      full.punch_bottom_y_mm = p.punch_start_y_mm - p.punch_speed_mm_s * (full.time_s - p.punch_start_time_s);
    }
    SimFrame f;
    f.step = full.step;
    f.time_s = full.time_s;
    f.punch_bottom_y_mm = full.punch_bottom_y_mm;
    for (std::size_t i : grains)
      for (int c = 0; c < 3; ++c) {
        f.position_mm.push_back(full.position_mm[3 * i + c]);
        f.velocity_mm_s.push_back(rf.velocity.empty() ? NAN : rf.velocity[3 * i + c] * v_mm_s);
      }
    frames_.push_back(std::move(f));
  }
  info_.particle_count = grains.size();
  for (std::size_t i : grains) info_.radius_mm.push_back(r_mm[i]);
  info_.box_length_mm = box_file[0] * mm_per_length;
  info_.box_height_mm = box_file[1] * mm_per_length;
  info_.box_thickness_mm = box_file[2] * mm_per_length;
  info_.punch_width_mm = p.punch_width_mm > 0 ? p.punch_width_mm : measured_width;
  info_.punch_thickness_mm = info_.box_thickness_mm;
  // The punch speed: given, or the mean downward speed of y_p over the frames.
  info_.punch_speed_mm_s = p.punch_speed_mm_s;
  if (p.punch != PunchSource::speed && frames_.size() > 1 && frames_.back().time_s > frames_.front().time_s)
    info_.punch_speed_mm_s = (frames_.front().punch_bottom_y_mm - frames_.back().punch_bottom_y_mm) /
                             (frames_.back().time_s - frames_.front().time_s);
  for (const SimFrame& f : frames_)
    if (!std::isfinite(f.punch_bottom_y_mm))
      throw InputError("'" + source + "': the punch position of step " + std::to_string(f.step) +
                       " is not a number; check foreign.punch and its keys");
}

}  // namespace

// ---- LAMMPS / LIGGGHTS `dump custom` text ----------------------------------------------------------------

namespace {

/// Line-by-line reader of a dump with positions for messages ("file:line:column").
class DumpText {
 public:
  DumpText(std::string file, std::string text) : file_(std::move(file)), text_(std::move(text)) {}
  /// The next line (without its newline) or false at the end.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t end = std::min(text_.find('\n', pos_), text_.size());
    line = std::string_view(text_).substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++line_;
    return true;
  }
  std::string_view need(const char* what) {
    std::string_view line;
    if (!next(line)) fail(1, std::string("the file ends where ") + what + " should follow; is it truncated?");
    return line;
  }
  [[noreturn]] void fail(std::size_t column, const std::string& what) const {
    throw InputError("'" + file_ + "':" + std::to_string(line_) + ":" + std::to_string(column) + ": " + what);
  }
  long line() const { return line_; }
  const std::string& file() const { return file_; }

 private:
  std::string file_, text_;
  std::size_t pos_ = 0;
  long line_ = 0;
};

/// Whitespace-separated tokens of `line` with their 1-based columns.
std::vector<std::pair<std::string_view, std::size_t>> tokens(std::string_view line) {
  std::vector<std::pair<std::string_view, std::size_t>> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.emplace_back(line.substr(start, i - start), start + 1);
  }
  return out;
}

template <class T>
T number(DumpText& in, std::string_view token, std::size_t column, const char* what) {
  T v{};
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || end != token.data() + token.size() || (std::is_floating_point_v<T> && !std::isfinite(v)))
    in.fail(column, "'" + std::string(token) + "' is not a " + (std::is_integral_v<T> ? "whole" : "finite") +
                        " number (" + what + ")");
  return v;
}

/// Column indices of the ITEM: ATOMS header; -1 = absent.
struct DumpColumns {
  int id = -1, type = -1, x = -1, y = -1, z = -1, vx = -1, vy = -1, vz = -1, radius = -1, diameter = -1, punch = -1;
  std::size_t count = 0;
};

DumpColumns parse_atoms_header(DumpText& in, std::string_view line, const ForeignSimParams& p) {
  DumpColumns c;
  const auto words = tokens(line.substr(std::string_view("ITEM: ATOMS").size()));
  c.count = words.size();
  for (std::size_t k = 0; k < words.size(); ++k) {
    const std::string w(words[k].first);
    const int i = static_cast<int>(k);
    if (w == "id")
      c.id = i;
    else if (w == "type")
      c.type = i;
    else if (w == "x" || w == "xu")
      c.x = i;
    else if (w == "y" || w == "yu")
      c.y = i;
    else if (w == "z" || w == "zu")
      c.z = i;
    else if (w == "vx")
      c.vx = i;
    else if (w == "vy")
      c.vy = i;
    else if (w == "vz")
      c.vz = i;
    else if (w == "radius")
      c.radius = i;
    else if (w == "diameter")
      c.diameter = i;
    if (p.punch == PunchSource::column && w == p.punch_column) c.punch = i;
  }
  for (auto [col, name] :
       {std::pair{c.id, "id"}, {c.x, "x"}, {c.y, "y"}, {c.z, "z"}, {c.vx, "vx"}, {c.vy, "vy"}, {c.vz, "vz"}})
    if (col < 0)
      in.fail(12, std::string("the ITEM: ATOMS header has no column '") + name +
                      "'; write the dump with `dump ... custom ... id type x y z vx vy vz radius`");
  if (p.punch == PunchSource::column && c.punch < 0)
    in.fail(12, "the ITEM: ATOMS header has no column '" + p.punch_column + "' (foreign.punch_column)");
  return c;
}

/// One ITEM: ATOMS block of `n` rows into `f`, rows put in id order by the caller.
void parse_atoms(DumpText& in, const DumpColumns& c, std::size_t n, RawFrame& f, std::vector<long long>& ids) {
  f.position.resize(3 * n);
  f.velocity.resize(3 * n);
  f.radius.assign(c.radius >= 0 || c.diameter >= 0 ? n : 0, 0.0);
  f.type.assign(c.type >= 0 ? n : 0, 0);
  ids.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    const auto w = tokens(in.need("an atom row"));
    if (w.size() != c.count)
      in.fail(1, "this row has " + std::to_string(w.size()) + " columns, the ITEM: ATOMS header " +
                     std::to_string(c.count));
    auto real = [&](int col, const char* what) { return number<double>(in, w[col].first, w[col].second, what); };
    ids[r] = number<long long>(in, w[c.id].first, w[c.id].second, "id");
    const int pc[3] = {c.x, c.y, c.z}, vc[3] = {c.vx, c.vy, c.vz};
    for (int k = 0; k < 3; ++k) {
      f.position[3 * r + k] = real(pc[k], "position");
      f.velocity[3 * r + k] = real(vc[k], "velocity");
    }
    if (c.radius >= 0)
      f.radius[r] = real(c.radius, "radius");
    else if (c.diameter >= 0)
      f.radius[r] = 0.5 * real(c.diameter, "diameter");
    if (c.type >= 0) f.type[r] = number<long long>(in, w[c.type].first, w[c.type].second, "type");
    if (c.punch >= 0) {
      const double y = real(c.punch, "punch column");
      if (r > 0 && y != f.punch_y) in.fail(w[c.punch].second, "the punch column differs between rows of one frame");
      f.punch_y = y;
    }
  }
}

/// Reorder the rows of `f` by id; the ids must be those of the first frame.
void sort_by_id(DumpText& in, long item_line, RawFrame& f, const std::vector<long long>& ids,
                std::vector<long long>& first_ids) {
  std::vector<std::size_t> order(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
  std::vector<long long> sorted(ids.size());
  for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = ids[order[i]];
  for (std::size_t i = 1; i < sorted.size(); ++i)
    if (sorted[i] == sorted[i - 1]) in.fail(1, "id " + std::to_string(sorted[i]) + " appears twice in this frame");
  if (first_ids.empty())
    first_ids = sorted;
  else if (sorted != first_ids)
    throw InputError("'" + in.file() + "':" + std::to_string(item_line) +
                     ": this frame has other particle ids than the first: grainflow needs a fixed set of particles "
                     "(no insertion or deletion while dumping)");
  RawFrame out = f;
  for (std::size_t i = 0; i < order.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      out.position[3 * i + k] = f.position[3 * order[i] + k];
      out.velocity[3 * i + k] = f.velocity[3 * order[i] + k];
    }
    if (!f.radius.empty()) out.radius[i] = f.radius[order[i]];
    if (!f.type.empty()) out.type[i] = f.type[order[i]];
  }
  f = std::move(out);
}

/// One frame from its ITEM: TIMESTEP line on; `box` gets the extents.
RawFrame parse_dump_frame(DumpText& in, const ForeignSimParams& p, double box[3], std::vector<long long>& first_ids) {
  RawFrame f;
  const long item_line = in.line();
  const auto step_words = tokens(in.need("the timestep"));
  if (step_words.size() != 1) in.fail(1, "expected the step number after ITEM: TIMESTEP");
  f.step = number<long long>(in, step_words[0].first, step_words[0].second, "timestep");
  f.time = static_cast<double>(f.step) * p.timestep;
  std::size_t n = 0;
  std::string_view line;
  while (in.next(line)) {
    if (line.rfind("ITEM: TIME", 0) == 0 && line.size() == 10) {
      const auto w = tokens(in.need("the time"));
      f.time = number<double>(in, w.at(0).first, w.at(0).second, "time");
    } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      const auto w = tokens(in.need("the atom count"));
      n = number<std::size_t>(in, w.at(0).first, w.at(0).second, "number of atoms");
    } else if (line.rfind("ITEM: BOX BOUNDS", 0) == 0) {
      if (line.find("xy") != std::string_view::npos) in.fail(18, "a triclinic box is not supported");
      for (int k = 0; k < 3; ++k) {
        const auto w = tokens(in.need("the box bounds"));
        if (w.size() != 2) in.fail(1, "expected two numbers, the box's lower and upper bound");
        box[k] = number<double>(in, w[1].first, w[1].second, "box bound") -
                 number<double>(in, w[0].first, w[0].second, "box bound");
      }
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      if (n == 0) in.fail(1, "ITEM: ATOMS before a positive ITEM: NUMBER OF ATOMS");
      const DumpColumns c = parse_atoms_header(in, line, p);
      std::vector<long long> ids;
      parse_atoms(in, c, n, f, ids);
      sort_by_id(in, item_line, f, ids, first_ids);
      return f;
    } else {
      in.fail(1, "unexpected line '" + std::string(line.substr(0, 40)) + "' in a dump (expected an ITEM: line)");
    }
  }
  in.fail(1, "the frame that starts at line " + std::to_string(item_line) + " has no ITEM: ATOMS block");
}

std::unique_ptr<SimFrames> open_dump(const fs::path& path, const ForeignSimParams& p) {
  const std::string file = path.string();
  if (!p.length_unit_given)
    throw InputError("'" + file +
                     "' is a dump, which states no units: set foreign.length_unit (m for LIGGGHTS "
                     "`units si`) in the config");
  if (!(p.timestep > 0))
    throw InputError("'" + file +
                     "' is a dump, which has steps and no times: set foreign.timestep (the `timestep` "
                     "of the input script, in foreign.time_unit)");
  std::ifstream is(path, std::ios::binary);
  std::ostringstream all;
  all << is.rdbuf();
  DumpText in(file, all.str());
  std::vector<RawFrame> frames;
  std::vector<long long> first_ids;
  double box[3] = {0, 0, 0};
  std::string_view line;
  while (in.next(line)) {
    if (line.empty()) continue;
    if (line.rfind("ITEM: TIMESTEP", 0) != 0) in.fail(1, "expected ITEM: TIMESTEP (the start of a frame)");
    frames.push_back(parse_dump_frame(in, p, box, first_ids));
    if (frames.size() > 1 && frames.back().step <= frames[frames.size() - 2].step)
      in.fail(1, "the steps of the frames must increase (a dump appended twice?)");
  }
  if (frames.empty()) throw InputError("'" + file + "' holds no frame");
  return std::make_unique<MappedFrames>(file, std::move(frames), p, p.length_mm_per_unit, p.time_s_per_unit, box);
}

}  // namespace

// ---- another code's H5MD (LAMMPS `dump h5md`) ------------------------------------------------------------

namespace {

/// The fixed- or variable-length string attribute `unit` of `ds`, "" if absent.
std::string unit_of(const H5::DataSet& ds) {
  return h5::has_attribute(ds, "unit") ? h5::read_string_attribute(ds, "unit") : "";
}

/// A whole numeric dataset of rank `rank` (first dimension free), its dims in `dims`.
std::vector<double> read_whole(const H5::Group& g, const std::string& name, int rank, std::vector<hsize_t>& dims) {
  const std::string what = "dataset '" + g.getObjName() + "/" + name + "' in '" + g.getFileName() + "'";
  if (!g.nameExists(name) || g.childObjType(name) != H5O_TYPE_DATASET) throw InputError(what + " is missing");
  H5::DataSet ds = g.openDataSet(name);
  h5::check_numeric_dataset(ds, what);
  H5::DataSpace space = ds.getSpace();
  if (space.getSimpleExtentNdims() != rank)
    throw InputError(what + " must be " + std::to_string(rank) + "-D, it is " +
                     std::to_string(space.getSimpleExtentNdims()) + "-D");
  dims.assign(static_cast<std::size_t>(rank), 0);
  space.getSimpleExtentDims(dims.data());
  std::vector<double> out(static_cast<std::size_t>(space.getSimpleExtentNpoints()));
  if (!out.empty()) ds.read(out.data(), H5::PredType::NATIVE_DOUBLE);
  return out;
}

/// mm per file length unit of `element` (its value@unit, else foreign.length_unit).
double element_length_factor(const H5::DataSet& value, const ForeignSimParams& p, const std::string& what) {
  const std::string unit = unit_of(value);
  if (unit.empty()) {
    if (!p.length_unit_given)
      throw InputError(what + " states no unit: set foreign.length_unit (m, cm, mm, um) in the config");
    return p.length_mm_per_unit;
  }
  const double f = length_factor(unit);
  if (!(f > 0))
    throw InputError(what + " has unit '" + unit + "', which grainflow does not know (m, cm, mm, um, nm, A)");
  return f;
}

/// s per file time unit of `time` (its unit, else foreign.time_unit).
double element_time_factor(const H5::DataSet& time, const ForeignSimParams& p, const std::string& what) {
  const std::string unit = unit_of(time);
  if (unit.empty()) return p.time_s_per_unit;
  const double f = time_factor(unit);
  if (!(f > 0))
    throw InputError(what + " has unit '" + unit + "', which grainflow does not know (s, ms, us, ns, ps, fs)");
  return f;
}

/// The particles group: /particles/all (LAMMPS) if present, else the only one.
H5::Group particles_group(const H5::H5File& f, const std::string& file) {
  H5::Group particles = f.openGroup("particles");
  if (particles.nameExists("all")) return particles.openGroup("all");
  if (particles.getNumObjs() != 1)
    throw InputError("'" + file + "' has several groups under /particles and none is 'all': grainflow reads one");
  return particles.openGroup(particles.getObjnameByIdx(0));
}

/// The box lengths from box/edges, a dataset (D) or (D, D) or a time-dependent element (LAMMPS: value (frames,
/// D)), first frame; left 0 without edges (a non-periodic H5MD box may have none: then the slab analyses take
/// z from 0).
void read_h5md_box(const H5::Group& g, double box[3]) {
  // Look the box up one level at a time: H5Lexists fails on a path whose group is missing.
  if (!g.nameExists("box") || !g.openGroup("box").nameExists("edges")) return;
  const H5::Group b = g.openGroup("box");
  const bool element = b.childObjType("edges") == H5O_TYPE_GROUP;
  const H5::Group holder = element ? b.openGroup("edges") : b;
  const std::string name = element ? "value" : "edges";
  const H5::DataSet ds = holder.openDataSet(name);
  const int rank = ds.getSpace().getSimpleExtentNdims();
  std::vector<hsize_t> dims;
  const std::vector<double> e = read_whole(holder, name, rank, dims);
  // The first D numbers are the lengths of a vector form; a matrix's diagonal is at 0, D+1, 2D+2.
  const bool matrix = (!element && rank == 2) || (element && rank == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t at = matrix ? 4 * k : k;
    if (at < e.size()) box[k] = e[at];
  }
}

/// Frames of an H5MD file in file units; `box` the extents, `mm`, `s` the unit factors of position and time.
std::vector<RawFrame> read_h5md_frames(const H5::Group& g, const ForeignSimParams& p, double box[3], double& mm,
                                       double& s) {
  const std::string base = "'" + g.getFileName() + "': " + g.getObjName();
  std::vector<hsize_t> pd, vd, td;
  const H5::Group pos = g.openGroup("position");
  const std::vector<double> position = read_whole(pos, "value", 3, pd);
  if (pd[2] != 3) throw InputError(base + "/position/value must be (frames, N, 3)");
  mm = element_length_factor(pos.openDataSet("value"), p, base + "/position/value");
  if (!g.nameExists("velocity"))
    throw InputError(base + "/velocity is missing: write the velocities (LAMMPS: dump h5md ... position velocity)");
  const H5::Group vel = g.openGroup("velocity");
  std::vector<double> velocity = read_whole(vel, "value", 3, vd);
  if (vd != pd) throw InputError(base + "/velocity/value must have the shape of position/value");
  std::vector<double> time;
  if (pos.nameExists("time")) {
    time = read_whole(pos, "time", 1, td);
    s = element_time_factor(pos.openDataSet("time"), p, base + "/position/time");
  } else {
    s = p.time_s_per_unit;
  }
  std::vector<double> step = read_whole(pos, "step", 1, td);
  if (step.size() != pd[0] || (!time.empty() && time.size() != pd[0]))
    throw InputError(base + "/position: step, time and value have different frame counts");
  std::vector<double> radius, species;
  std::vector<hsize_t> rd;
  if (g.nameExists("radius") && g.childObjType("radius") == H5O_TYPE_DATASET) radius = read_whole(g, "radius", 1, rd);
  if (g.nameExists("species") && g.childObjType("species") == H5O_TYPE_DATASET)
    species = read_whole(g, "species", 1, rd);
  const std::size_t n = pd[1];
  if ((!radius.empty() && radius.size() != n) || (!species.empty() && species.size() != n))
    throw InputError(base + ": radius and species must have one value per particle (" + std::to_string(n) + ")");
  read_h5md_box(g, box);
  std::vector<RawFrame> frames(pd[0]);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    RawFrame& f = frames[k];
    f.step = static_cast<long long>(step[k]);
    f.time = time.empty() ? static_cast<double>(f.step) * p.timestep : time[k];
    f.position.assign(position.begin() + static_cast<long>(3 * n * k),
                      position.begin() + static_cast<long>(3 * n * (k + 1)));
    f.velocity.assign(velocity.begin() + static_cast<long>(3 * n * k),
                      velocity.begin() + static_cast<long>(3 * n * (k + 1)));
    f.radius = radius;
    for (double t : species) f.type.push_back(static_cast<long long>(t));
  }
  if (frames.empty()) throw InputError(base + "/position holds no frame");
  return frames;
}

void probe_foreign_h5md(const std::string& path) {
  ForeignSimParams p;
  p.length_unit_given = true;  // the probe reads; the units are checked by the caller's reader
  p.radius_mm = 1;
  (void)open_foreign_sim(path, p);
}

std::unique_ptr<SimFrames> open_foreign_h5md(const fs::path& path, const ForeignSimParams& p) {
  h5::validate_in_worker(path, probe_foreign_h5md, "the simulation that wrote it");
  const H5::H5File f = h5::open_read(path);
  try {
    double box[3] = {0, 0, 0}, mm = 1, s = 1;
    std::vector<RawFrame> frames = read_h5md_frames(particles_group(f, path.string()), p, box, mm, s);
    if (p.punch == PunchSource::column)
      throw InputError("'" + path.string() + "' is H5MD: foreign.punch: column is for dumps; use speed or type");
    return std::make_unique<MappedFrames>(path.string(), std::move(frames), p, mm, s, box);
  } catch (const H5::Exception& e) {
    throw InputError("cannot read the H5MD file '" + path.string() + "': " + e.getDetailMsg());
  }
}

}  // namespace

std::unique_ptr<SimFrames> open_foreign_sim(const fs::path& path, const ForeignSimParams& params) {
  switch (detect_sim_file(path)) {
    case SimFileKind::lammps_dump:
      return open_dump(path, params);
    case SimFileKind::foreign_h5md:
      return open_foreign_h5md(path, params);
    default:
      throw InputError("'" + path.string() +
                       "' is neither a LAMMPS/LIGGGHTS dump (ITEM: TIMESTEP first) nor an "
                       "H5MD file with /particles");
  }
}

}  // namespace grainflow
