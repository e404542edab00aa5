// SPDX-License-Identifier: MIT
// fields.h5 / fields.csv writer and reader.
#include <cmath>
#include <fstream>
#include <limits>

#include "grainflow/core/atomic_file.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/core/internal/h5.hpp"
#include "grainflow/core/numeric.hpp"
#include "grainflow/core/text.hpp"
#include "grainflow/kinematics/fields_io.hpp"
#include "grainflow/kinematics/gradients.hpp"

namespace grainflow::kinematics {
namespace {

using DoubleColumn = std::vector<double> FieldsTable::*;
const std::vector<std::pair<std::string, DoubleColumn>>& double_columns() {
  static const std::vector<std::pair<std::string, DoubleColumn>> cols = {
      {"x", &FieldsTable::x},
      {"y", &FieldsTable::y},
      {"u", &FieldsTable::u},
      {"v", &FieldsTable::v},
      {"dudx", &FieldsTable::dudx},
      {"dudy", &FieldsTable::dudy},
      {"dvdx", &FieldsTable::dvdx},
      {"dvdy", &FieldsTable::dvdy},
      {"vorticity", &FieldsTable::vorticity},
      {"exx", &FieldsTable::exx},
      {"eyy", &FieldsTable::eyy},
      {"exy", &FieldsTable::exy},
      {"strain_rate_invariant", &FieldsTable::strain_rate_invariant},
      {"eta", &FieldsTable::eta},
      {"d2min", &FieldsTable::d2min}};
  return cols;
}

// Column-wise writing and reading of a vector of plain structs, one dataset per member.
template <class S>
struct Member {
  const char* name;
  double S::*d = nullptr;
  long long S::*i = nullptr;
  bool S::*b = nullptr;
  std::size_t S::*z = nullptr;
};

template <class S>
void write_structs(H5::Group group, const std::vector<S>& rows, std::initializer_list<Member<S>> members) {
  for (const auto& m : members) {
    if (m.d) {
      std::vector<double> col;
      for (const auto& r : rows) col.push_back(r.*m.d);
      h5::write_vector(group, m.name, col);
    } else {
      std::vector<long long> col;
      for (const auto& r : rows)
        col.push_back(m.i ? r.*m.i : m.b ? static_cast<long long>(r.*m.b) : static_cast<long long>(r.*m.z));
      h5::write_vector(group, m.name, col);
    }
  }
  group.close();
}

template <class S>
std::vector<S> read_structs(const H5::Group& group, std::initializer_list<Member<S>> members) {
  std::vector<S> rows;
  bool sized = false;
  for (const auto& m : members) {
    if (m.d) {
      const auto col = h5::read_vector_double(group, m.name);
      if (!sized) rows.resize(col.size()), sized = true;
      if (col.size() != rows.size())
        throw InputError("dataset '" + group.getObjName() + "/" + m.name + "' has a different length");
      for (std::size_t k = 0; k < col.size(); ++k) rows[k].*m.d = col[k];
    } else {
      const auto col = h5::read_vector_int64(group, m.name);
      if (!sized) rows.resize(col.size()), sized = true;
      if (col.size() != rows.size())
        throw InputError("dataset '" + group.getObjName() + "/" + m.name + "' has a different length");
      for (std::size_t k = 0; k < col.size(); ++k) {
        if (m.i)
          rows[k].*m.i = col[k];
        else if (m.b)
          rows[k].*m.b = col[k] != 0;
        else
          rows[k].*m.z = static_cast<std::size_t>(col[k]);
      }
    }
  }
  return rows;
}

using SW = StagnationWindow;
const std::initializer_list<Member<SW>>& stagnation_members() {
  static const std::initializer_list<Member<SW>> m = {{"start_frame", nullptr, &SW::start_frame},
                                                      {"end_frame", nullptr, &SW::end_frame},
                                                      {"penetration_mm", &SW::penetration_mm},
                                                      {"stationary", nullptr, nullptr, nullptr, &SW::stationary},
                                                      {"candidates", nullptr, nullptr, nullptr, &SW::candidates},
                                                      {"left_x", &SW::left_x},
                                                      {"left_y", &SW::left_y},
                                                      {"right_x", &SW::right_x},
                                                      {"right_y", &SW::right_y},
                                                      {"bottom_x", &SW::bottom_x},
                                                      {"bottom_y", &SW::bottom_y},
                                                      {"area_D2", &SW::area_D2},
                                                      {"theta_area_deg", &SW::theta_area_deg},
                                                      {"theta_corners_deg", &SW::theta_corners_deg},
                                                      {"theta_left_deg", &SW::theta_left_deg},
                                                      {"theta_right_deg", &SW::theta_right_deg},
                                                      {"theta_flank_deg", &SW::theta_flank_deg},
                                                      {"theta_deg", &SW::theta_deg},
                                                      {"theta_sd_deg", &SW::theta_sd_deg},
                                                      {"apex_x", &SW::apex_x},
                                                      {"apex_y", &SW::apex_y},
                                                      {"travel_mm", &SW::travel_mm},
                                                      {"threshold", &SW::threshold},
                                                      {"valid", nullptr, nullptr, &SW::valid}};
  return m;
}
using TA = ThetaAverage;
const std::initializer_list<Member<TA>>& theta_members() {
  static const std::initializer_list<Member<TA>> m = {{"penetration_mm", &TA::penetration_mm},
                                                      {"theta_deg", &TA::theta_deg},
                                                      {"theta_std_deg", &TA::theta_std_deg},
                                                      {"windows", nullptr, nullptr, nullptr, &TA::windows}};
  return m;
}
using VW = VortexWindow;
const std::initializer_list<Member<VW>>& vortex_members() {
  static const std::initializer_list<Member<VW>> m = {{"start_frame", nullptr, &VW::start_frame},
                                                      {"end_frame", nullptr, &VW::end_frame},
                                                      {"penetration_mm", &VW::penetration_mm},
                                                      {"left_x_over_D", &VW::left_X},
                                                      {"left_y_over_D", &VW::left_Y},
                                                      {"left_vorticity", &VW::left_vorticity},
                                                      {"right_x_over_D", &VW::right_X},
                                                      {"right_y_over_D", &VW::right_Y},
                                                      {"right_vorticity", &VW::right_vorticity},
                                                      {"left_valid", nullptr, nullptr, &VW::left_valid},
                                                      {"right_valid", nullptr, nullptr, &VW::right_valid}};
  return m;
}

void write_followed(H5::Group g, const FollowedParticles& f) {
  h5::write_vector(g, "particle", f.particle);
  h5::write_vector(g, "first_position_mm", f.first_position_mm);
  h5::write_vector(g, "last_position_mm", f.last_position_mm);
  g.close();
}
FollowedParticles read_followed(const H5::Group& g) {
  return {h5::read_vector_int64(g, "particle"), h5::read_vector_double(g, "first_position_mm"),
          h5::read_vector_double(g, "last_position_mm")};
}
}  // namespace

void FieldsTable::push_back(long long frame_index, long long particle_id, double x_pos, double y_pos, double u_vel,
                            double v_vel) {
  frame.push_back(frame_index);
  particle.push_back(particle_id);
  x.push_back(x_pos);
  y.push_back(y_pos);
  u.push_back(u_vel);
  v.push_back(v_vel);
  for (const auto& [name, member] : double_columns())
    if ((this->*member).size() < x.size()) (this->*member).push_back(kNaN);
  flags.push_back(0);
}

void FieldsTable::check_consistent() const {
  const std::size_t n = x.size();
  bool ok = frame.size() == n && particle.size() == n && flags.size() == n;
  for (const auto& [name, member] : double_columns()) ok = ok && (this->*member).size() == n;
  if (!ok) throw std::logic_error("internal error: FieldsTable columns have different lengths");
}

const std::vector<std::string>& field_columns() {
  static const std::vector<std::string> cols = [] {
    std::vector<std::string> c{"frame", "particle"};
    for (const auto& [name, member] : double_columns()) c.push_back(name);
    c.insert(c.end(), {"gradient_valid", "strain_valid", "flags"});
    return c;
  }();
  return cols;
}

void write_fields_h5(const Fields& fields, const std::filesystem::path& path) {
  const FieldsTable& t = fields.particles;
  t.check_consistent();
  AtomicOutput out(path);
  h5::silence_errors();
  try {
    h5::MemoryFile mem(path.string());
    H5::H5File& file = mem.file();
    H5::Group g = file.createGroup("/fields");
    h5::write_vector(g, "frame", t.frame);
    h5::write_vector(g, "particle", t.particle);
    for (const auto& [name, member] : double_columns()) h5::write_vector(g, name, t.*member);
    std::vector<int> flags(t.rows()), gvalid(t.rows()), svalid(t.rows());
    for (std::size_t i = 0; i < t.rows(); ++i) {
      flags[i] = static_cast<int>(t.flags[i]);
      gvalid[i] = (t.flags[i] & kGradientInvalidMask) == 0;
      svalid[i] = (t.flags[i] & kStrainInvalidMask) == 0;
    }
    h5::write_vector(g, "gradient_valid", gvalid);
    h5::write_vector(g, "strain_valid", svalid);
    h5::write_vector(g, "flags", flags);
    g.close();
    const FieldsMeta& m = fields.meta;
    h5::write_string_attribute(file, "source", m.source);
    h5::write_string_attribute(file, "position_unit", m.position_unit);
    h5::write_string_attribute(file, "velocity_unit", m.velocity_unit);
    h5::write_string_attribute(file, "rate_unit", "1/s");
    h5::write_string_attribute(file, "y_axis", m.y_down ? "down" : "up");
    h5::write_double_attribute(file, "diameter", m.diameter);
    h5::write_double_attribute(file, "pixel_size_mm", m.pixel_size_mm);
    h5::write_double_attribute(file, "fps", m.fps);
    h5::write_double_attribute(file, "punch_speed_mm_s", m.punch_speed_mm_s);
    h5::write_double_attribute(file, "punch_width_mm", m.punch_width_mm);
    h5::write_string_attribute(file, "grainflow_version", GRAINFLOW_VERSION);
    h5::write_string_attribute(file, "config", m.config);

    H5::Group st = file.createGroup("/stagnation");
    write_structs(st.createGroup("windows"), fields.stagnation, stagnation_members());
    write_structs(st.createGroup("theta"), fields.theta, theta_members());
    st.close();
    write_structs(file.createGroup("/vortices"), fields.vortices, vortex_members());
    H5::Group lg = file.createGroup("/layers");
    std::vector<long long> layer(fields.layers.layer.begin(), fields.layers.layer.end());
    h5::write_vector(lg, "layer", layer);
    h5::write_vector(lg, "x_over_D", fields.layers.x_over_D);
    h5::write_vector(lg, "vorticity_mean", fields.layers.vorticity_mean);
    h5::write_vector(lg, "strain_rate_mean", fields.layers.strain_rate_mean);
    h5::write_vector(lg, "count", fields.layers.count);
    lg.close();
    if (fields.has_3d) {
      H5::Group s3 = file.createGroup("/slab3d");
      H5::Group vz = s3.createGroup("vz_profile");
      h5::write_vector(vz, "z_mm", fields.vz.z_mm);
      h5::write_vector(vz, "mean_abs_vz_over_vp", fields.vz.mean_abs_vz_over_vp);
      h5::write_vector(vz, "count", fields.vz.count);
      vz.close();
      write_followed(s3.createGroup("surface_layer"), fields.surface_layer);
      write_followed(s3.createGroup("column"), fields.column);
      H5::Group tp = s3.createGroup("tilted_plane");
      h5::write_vector(tp, "particle", fields.plane.particle);
      h5::write_vector(tp, "s_mm", fields.plane.s_mm);
      h5::write_vector(tp, "z_mm", fields.plane.z_mm);
      h5::write_vector(tp, "v_parallel_mm_s", fields.plane.v_parallel_mm_s);
      tp.close();
      H5::Group s3d = s3.createGroup("strain3d");
      h5::write_vector(s3d, "particle", fields.strain3d.particle);
      h5::write_vector(s3d, "eta", fields.strain3d.eta);
      h5::write_vector(s3d, "d2min", fields.strain3d.d2min);
      std::vector<int> fl(fields.strain3d.flags.begin(), fields.strain3d.flags.end());
      h5::write_vector(s3d, "flags", fl);
      s3d.close();
      s3.close();
    }
    mem.save(out.temp_path());
  } catch (const H5::Exception& e) {
    throw InputError("cannot write '" + path.string() + "': " + e.getDetailMsg());
  }
  out.commit();
}

namespace {
/// The validation worker's probe: the whole read (every group, dataset and attribute the reader opens).
void probe_fields_h5(const std::string& path) { (void)read_fields_h5(path); }
}  // namespace

Fields read_fields_h5(const std::filesystem::path& path) {
  h5::validate_in_worker(path, probe_fields_h5, "grainflow kinematics");
  H5::H5File file = h5::open_read(path);
  Fields f;
  try {
    if (!file.nameExists("/fields"))
      throw InputError("'" + path.string() + "' has no group /fields: not a grainflow fields.h5");
    H5::Group g = file.openGroup("/fields");
    FieldsTable& t = f.particles;
    t.frame = h5::read_vector_int64(g, "frame");
    t.particle = h5::read_vector_int64(g, "particle");
    for (const auto& [name, member] : double_columns()) t.*member = h5::read_vector_double(g, name);
    for (long long v : h5::read_vector_int64(g, "flags")) t.flags.push_back(static_cast<std::uint32_t>(v));
    try {
      t.check_consistent();
    } catch (const std::logic_error&) {
      throw InputError("'" + path.string() + "': the datasets of /fields have different lengths");
    }
    FieldsMeta& m = f.meta;
    m.source = h5::read_string_attribute(file, "source");
    m.position_unit = h5::read_string_attribute(file, "position_unit");
    m.velocity_unit = h5::read_string_attribute(file, "velocity_unit");
    m.y_down = h5::read_string_attribute(file, "y_axis") == "down";
    m.diameter = h5::read_double_attribute(file, "diameter");
    m.pixel_size_mm = h5::read_double_attribute(file, "pixel_size_mm");
    m.fps = h5::read_double_attribute(file, "fps");
    m.punch_speed_mm_s = h5::read_double_attribute(file, "punch_speed_mm_s");
    m.punch_width_mm = h5::read_double_attribute(file, "punch_width_mm");
    m.config = h5::read_string_attribute(file, "config");
    f.stagnation = read_structs(file.openGroup("/stagnation/windows"), stagnation_members());
    f.theta = read_structs(file.openGroup("/stagnation/theta"), theta_members());
    f.vortices = read_structs(file.openGroup("/vortices"), vortex_members());
    H5::Group lg = file.openGroup("/layers");
    for (long long v : h5::read_vector_int64(lg, "layer")) f.layers.layer.push_back(static_cast<int>(v));
    f.layers.x_over_D = h5::read_vector_double(lg, "x_over_D");
    f.layers.vorticity_mean = h5::read_vector_double(lg, "vorticity_mean");
    f.layers.strain_rate_mean = h5::read_vector_double(lg, "strain_rate_mean");
    f.layers.count = h5::read_vector_int64(lg, "count");
    f.has_3d = file.nameExists("/slab3d");
    if (f.has_3d) {
      H5::Group vz = file.openGroup("/slab3d/vz_profile");
      f.vz = {h5::read_vector_double(vz, "z_mm"), h5::read_vector_double(vz, "mean_abs_vz_over_vp"),
              h5::read_vector_int64(vz, "count")};
      f.surface_layer = read_followed(file.openGroup("/slab3d/surface_layer"));
      f.column = read_followed(file.openGroup("/slab3d/column"));
      H5::Group tp = file.openGroup("/slab3d/tilted_plane");
      f.plane = {h5::read_vector_int64(tp, "particle"), h5::read_vector_double(tp, "s_mm"),
                 h5::read_vector_double(tp, "z_mm"), h5::read_vector_double(tp, "v_parallel_mm_s")};
      H5::Group s3d = file.openGroup("/slab3d/strain3d");
      f.strain3d.particle = h5::read_vector_int64(s3d, "particle");
      f.strain3d.eta = h5::read_vector_double(s3d, "eta");
      f.strain3d.d2min = h5::read_vector_double(s3d, "d2min");
      for (long long v : h5::read_vector_int64(s3d, "flags")) f.strain3d.flags.push_back(static_cast<std::uint32_t>(v));
    }
  } catch (const H5::Exception& e) {
    throw InputError("cannot read '" + path.string() + "': " + e.getDetailMsg());
  }
  return f;
}

void write_fields_csv(const FieldsTable& t, const std::filesystem::path& path) {
  t.check_consistent();
  AtomicOutput out(path);
  {
    std::ofstream f(out.temp_path());
    if (!f) throw InputError("cannot write '" + path.string() + "'");
    f << join(field_columns(), ",") << "\n";
    f.precision(10);
    for (std::size_t i = 0; i < t.rows(); ++i) {
      f << t.frame[i] << ',' << t.particle[i];
      for (const auto& [name, member] : double_columns()) {
        const double v = (t.*member)[i];
        f << ',';
        if (!std::isnan(v)) f << v;
      }
      f << ',' << ((t.flags[i] & kGradientInvalidMask) == 0) << ',' << ((t.flags[i] & kStrainInvalidMask) == 0) << ','
        << t.flags[i] << '\n';
    }
    if (!f) throw InputError("error while writing '" + path.string() + "' (disk full?)");
  }
  out.commit();
}

}  // namespace grainflow::kinematics
