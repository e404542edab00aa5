// SPDX-License-Identifier: MIT
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/core/text.hpp"
#include "grainflow/core/tracks.hpp"

namespace grainflow {
namespace {

// Sane bounds of what a tracks file may hold (a camera has < 1e7 px a side; frame indices fit a year at 30 fps).
constexpr double kMaxFrame = 1e9, kMaxParticle = 1e12, kMaxPosition = 1e7, kMaxValue = 1e15;

/// Bad values are InputErrors naming the file, the column and the row: frame and particle are whole numbers
/// in range, x and y finite and bounded, other columns NaN (undefined) or finite and bounded.
constexpr const char* kFileAdvice = "the file is corrupt or not a tracks file";

void validate(const TrackTable& t, const std::string& source, const std::string& advice = kFileAdvice) {
  auto bad = [&](const std::string& col, std::size_t row, const std::string& why) {
    throw InputError("'" + source + "': column '" + col + "', row " + std::to_string(row) + ": " + why + "; " + advice);
  };
  for (std::size_t i = 0; i < t.rows(); ++i) {
    if (t.frame[i] < 0 || t.frame[i] > kMaxFrame) bad("frame", i, std::to_string(t.frame[i]) + " is outside [0, 1e9]");
    if (t.particle[i] < -1 || t.particle[i] > kMaxParticle)
      bad("particle", i, std::to_string(t.particle[i]) + " is outside [-1, 1e12]");
    // isfinite first: an ordered comparison with NaN raises FE_INVALID (trapped in the tests).
    if (!std::isfinite(t.x[i]) || std::abs(t.x[i]) > kMaxPosition)
      bad("x", i, "must be a finite position within ±1e7 px");
    if (!std::isfinite(t.y[i]) || std::abs(t.y[i]) > kMaxPosition)
      bad("y", i, "must be a finite position within ±1e7 px");
  }
  for (const auto& [name, member] : track_double_columns()) {
    const auto& col = t.*member;
    for (std::size_t i = 0; i < col.size(); ++i)
      if (!std::isnan(col[i]) && (std::isinf(col[i]) || std::abs(col[i]) > kMaxValue))
        bad(name, i, "is not finite or beyond ±1e15");
  }
}

void validate_attributes(const TrackTable& t, const std::string& source,
                         const std::string& advice = "the file is corrupt") {
  auto bad = [&](const char* name, double v, const char* range) {
    throw InputError("'" + source + "': attribute '" + name + "' = " + std::to_string(v) + " is outside " + range +
                     "; " + advice);
  };
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v > lo && v <= hi; };
  if (!in(t.pixel_size_mm, 0, 1e3)) bad("pixel_size_mm", t.pixel_size_mm, "(0, 1000] mm");
  if (!in(t.fps, 0, 1e7)) bad("fps", t.fps, "(0, 1e7]");
  if (!in(t.punch_speed_mm_s, -1, 1e6) || t.punch_speed_mm_s < 0)
    bad("punch_speed_mm_s", t.punch_speed_mm_s, "[0, 1e6] mm/s");
}

/// A whole number in [lo, hi] from a CSV field already parsed as `v`.
long long whole_number(double v, double lo, double hi, const std::string& where) {
  if (!std::isfinite(v) || v < lo || v > hi || v != std::floor(v))
    throw InputError(where + ": must be a whole number in [" + std::to_string(static_cast<long long>(lo)) + ", " +
                     std::to_string(static_cast<long long>(hi)) + "]");
  return static_cast<long long>(v);
}
}  // namespace

void validate_tracks(const TrackTable& table, const std::string& source, const std::string& advice) {
  try {
    table.check_consistent();
  } catch (const std::logic_error&) {
    throw InputError("'" + source + "': the columns have different lengths; " + advice);
  }
  validate_attributes(table, source, advice);
  validate(table, source, advice);
}

const std::vector<TrackDoubleColumn>& track_double_columns() {
  static const std::vector<TrackDoubleColumn> cols = {{"x", &TrackTable::x},
                                                      {"y", &TrackTable::y},
                                                      {"mass", &TrackTable::mass},
                                                      {"size", &TrackTable::size},
                                                      {"ecc", &TrackTable::ecc},
                                                      {"signal", &TrackTable::signal},
                                                      {"raw_mass", &TrackTable::raw_mass},
                                                      {"ep", &TrackTable::ep},
                                                      {"u", &TrackTable::u},
                                                      {"v", &TrackTable::v}};
  return cols;
}

const std::vector<std::string>& track_columns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c = {"frame", "particle"};
    for (const auto& col : track_double_columns()) c.emplace_back(col.name);
    return c;
  }();
  return cols;
}

void TrackTable::push_back(long long frame_index, long long particle_id, double x_px, double y_px) {
  frame.push_back(frame_index);
  particle.push_back(particle_id);
  x.push_back(x_px);
  y.push_back(y_px);
  for (auto* col : {&mass, &size, &ecc, &signal, &raw_mass, &ep, &u, &v}) col->push_back(kNaN);
}

void TrackTable::check_consistent() const {
  const std::size_t n = x.size();
  bool ok = frame.size() == n && particle.size() == n;
  for (const auto& [name, member] : track_double_columns()) ok = ok && (this->*member).size() == n;
  if (!ok) throw std::logic_error("internal error: TrackTable columns have different lengths");
}

void TrackTable::sort() {
  check_consistent();
  std::vector<std::size_t> order(rows());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return frame[a] != frame[b] ? frame[a] < frame[b] : particle[a] < particle[b];
  });
  auto permute = [&](auto& col) {
    auto copy = col;
    for (std::size_t i = 0; i < order.size(); ++i) col[i] = copy[order[i]];
  };
  permute(frame);
  permute(particle);
  for (const auto& [name, member] : track_double_columns()) permute(this->*member);
}

void write_tracks_h5(const TrackTable& table, const std::filesystem::path& path) {
  table.check_consistent();
  AtomicOutput out(path);
  h5::silence_errors();
  try {
    h5::MemoryFile mem(path.string());
    H5::H5File& file = mem.file();
    H5::Group g = h5::create_group(file, "/tracks");
    h5::write_vector(g, "frame", table.frame);
    h5::write_vector(g, "particle", table.particle);
    for (const auto& [name, member] : track_double_columns()) h5::write_vector(g, name, table.*member);
    g.close();
    h5::write_double_attribute(file, "pixel_size_mm", table.pixel_size_mm);
    h5::write_double_attribute(file, "fps", table.fps);
    h5::write_double_attribute(file, "punch_speed_mm_s", table.punch_speed_mm_s);
    h5::write_string_attribute(file, "grainflow_version", GRAINFLOW_VERSION);
    h5::write_string_attribute(file, "config", table.config);
    mem.save(out.temp_path());
  } catch (const H5::Exception& e) {
    throw InputError("cannot write '" + path.string() + "': " + e.getDetailMsg());
  }
  out.commit();
}

namespace {
/// The validation worker's probe: the whole read (a tracks.h5 has nothing too large to read twice).
void probe_tracks_h5(const std::string& path) { (void)read_tracks_h5(path); }
}  // namespace

TrackTable read_tracks_h5(const std::filesystem::path& path) {
  h5::validate_in_worker(path, probe_tracks_h5, "grainflow track");
  H5::H5File file = h5::open_read(path);
  TrackTable t;
  try {
    if (!file.nameExists("tracks"))
      throw InputError("'" + path.string() + "' has no group /tracks; is it a grainflow tracks.h5 file?");
    H5::Group g = file.openGroup("/tracks");
    t.frame = h5::read_vector_int64(g, "frame");
    t.particle = h5::read_vector_int64(g, "particle");
    for (const auto& [name, member] : track_double_columns()) t.*member = h5::read_vector_double(g, name);
    t.pixel_size_mm = h5::read_double_attribute(file, "pixel_size_mm");
    t.fps = h5::read_double_attribute(file, "fps");
    t.punch_speed_mm_s = h5::read_double_attribute(file, "punch_speed_mm_s");
    if (h5::has_attribute(file, "config")) t.config = h5::read_string_attribute(file, "config");
  } catch (const H5::Exception& e) {
    throw InputError("cannot read '" + path.string() + "': " + e.getDetailMsg());
  }
  try {
    t.check_consistent();
  } catch (const std::logic_error&) {
    throw InputError("'" + path.string() + "': datasets under /tracks have different lengths");
  }
  validate_attributes(t, path.string());
  validate(t, path.string());
  return t;
}

void write_tracks_csv(const TrackTable& table, const std::filesystem::path& path) {
  table.check_consistent();
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    if (!f) throw InputError("cannot write '" + path.string() + "'");
    f << join(track_columns(), ",") << "\n";
    f.precision(10);
    const auto& cols = track_double_columns();
    for (std::size_t i = 0; i < table.rows(); ++i) {
      f << table.frame[i] << ',' << table.particle[i];
      for (const auto& [name, member] : cols) {
        double v = (table.*member)[i];
        f << ',';
        if (!std::isnan(v)) f << v;
      }
      f << '\n';
    }
    if (!f) throw InputError("error while writing '" + path.string() + "' (disk full?)");
  }
  out.commit();
}

TrackTable read_tracks_csv(const std::filesystem::path& path) {
  std::ifstream f(path);
  if (!f) throw InputError("cannot read CSV file '" + path.string() + "'");
  std::string line;
  if (!std::getline(f, line)) throw InputError("CSV file '" + path.string() + "' is empty; expected a header line");
  auto header = split(line, ',');
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < header.size(); ++i) {
    std::string name = trim(header[i]);
    if (name.size() >= 2 && name.front() == '"' && name.back() == '"') name = name.substr(1, name.size() - 2);
    index[name] = i;
  }
  for (const char* required : {"frame", "x", "y"})
    if (!index.count(required))
      throw InputError("CSV file '" + path.string() + "' has no column '" + required +
                       "'; a trackpy CSV needs columns frame, particle, x, y (found: " + join(header) + ")");
  TrackTable t;
  const auto& cols = track_double_columns();
  std::size_t line_no = 1;
  while (std::getline(f, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    auto fields = split(line, ',');
    if (fields.size() != header.size())
      throw InputError("CSV file '" + path.string() + "', line " + std::to_string(line_no) + ": " +
                       std::to_string(fields.size()) + " fields, header has " + std::to_string(header.size()));
    auto number = [&](const std::string& col) {
      double v;
      if (!parse_double(fields[index[col]], v))
        throw InputError("CSV file '" + path.string() + "', line " + std::to_string(line_no) + ", column '" + col +
                         "': '" + fields[index[col]] + "' is not a number");
      return v;
    };
    const std::string at = "CSV file '" + path.string() + "', line " + std::to_string(line_no);
    double fr = number("frame");
    if (std::isnan(fr)) throw InputError(at + ": frame is empty");
    double pid = index.count("particle") ? number("particle") : -1.0;
    t.frame.push_back(whole_number(fr, 0, kMaxFrame, at + ", column 'frame'"));
    t.particle.push_back(std::isnan(pid) ? -1 : whole_number(pid, -1, kMaxParticle, at + ", column 'particle'"));
    for (const auto& [name, member] : cols) (t.*member).push_back(index.count(name) ? number(name) : kNaN);
  }
  validate(t, path.string());
  t.sort();
  return t;
}

}  // namespace grainflow
