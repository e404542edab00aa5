// SPDX-License-Identifier: MIT
// Kinematics: tracks in, fields (gradients, strain, stagnation zone, vortices, layers) out, as fields.h5 holds them.
#include <cstdio>

#include "bindings.hpp"
#include "convert.hpp"
#include "grainflow/core/errors.hpp"
#include "grainflow/kinematics/kinematics.hpp"

namespace grainflow::python {

namespace {

using namespace kinematics;

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// One member of every row of a table of structs, as a numpy column.
template <class Row, class T>
py::array column_of(const std::vector<Row>& rows, T Row::*member) {
  using Out = std::conditional_t<std::is_same_v<T, bool>, std::uint8_t,
                                 std::conditional_t<std::is_same_v<T, std::size_t>, long long, T>>;
  std::vector<Out> out;
  out.reserve(rows.size());
  for (const Row& r : rows) out.push_back(Out(r.*member));
  py::array a = to_numpy(std::move(out));
  return std::is_same_v<T, bool> ? py::array(a.attr("astype")("bool")) : a;
}

py::dict particles_dict(FieldsTable&& t) {
  t.check_consistent();
  std::vector<std::uint8_t> gradient_valid(t.rows()), strain_valid(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i) {
    gradient_valid[i] = (t.flags[i] & kGradientInvalidMask) == 0;
    strain_valid[i] = (t.flags[i] & kStrainInvalidMask) == 0;
  }
  py::dict d;
  d["frame"] = to_numpy(std::move(t.frame));
  d["particle"] = to_numpy(std::move(t.particle));
  for (auto [name, col] : std::initializer_list<std::pair<const char*, std::vector<double>*>>{
           {"x", &t.x},
           {"y", &t.y},
           {"u", &t.u},
           {"v", &t.v},
           {"dudx", &t.dudx},
           {"dudy", &t.dudy},
           {"dvdx", &t.dvdx},
           {"dvdy", &t.dvdy},
           {"vorticity", &t.vorticity},
           {"exx", &t.exx},
           {"eyy", &t.eyy},
           {"exy", &t.exy},
           {"strain_rate_invariant", &t.strain_rate_invariant},
           {"eta", &t.eta},
           {"d2min", &t.d2min}})
    d[name] = to_numpy(std::move(*col));
  d["gradient_valid"] = to_numpy(std::move(gradient_valid)).attr("astype")("bool");
  d["strain_valid"] = to_numpy(std::move(strain_valid)).attr("astype")("bool");
  d["flags"] = to_numpy(std::move(t.flags));
  return d;
}

py::dict stagnation_dict(const std::vector<StagnationWindow>& w) {
  using S = StagnationWindow;
  py::dict d;
  d["start_frame"] = column_of(w, &S::start_frame), d["end_frame"] = column_of(w, &S::end_frame);
  d["penetration_mm"] = column_of(w, &S::penetration_mm), d["travel_mm"] = column_of(w, &S::travel_mm);
  d["threshold"] = column_of(w, &S::threshold);
  d["stationary"] = column_of(w, &S::stationary), d["candidates"] = column_of(w, &S::candidates);
  d["left_x"] = column_of(w, &S::left_x), d["left_y"] = column_of(w, &S::left_y);
  d["right_x"] = column_of(w, &S::right_x), d["right_y"] = column_of(w, &S::right_y);
  d["bottom_x"] = column_of(w, &S::bottom_x), d["bottom_y"] = column_of(w, &S::bottom_y);
  d["area_D2"] = column_of(w, &S::area_D2);
  d["theta_area_deg"] = column_of(w, &S::theta_area_deg), d["theta_corners_deg"] = column_of(w, &S::theta_corners_deg);
  d["theta_left_deg"] = column_of(w, &S::theta_left_deg), d["theta_right_deg"] = column_of(w, &S::theta_right_deg);
  d["theta_flank_deg"] = column_of(w, &S::theta_flank_deg), d["theta_deg"] = column_of(w, &S::theta_deg);
  d["apex_x"] = column_of(w, &S::apex_x), d["apex_y"] = column_of(w, &S::apex_y);
  d["theta_sd_deg"] = column_of(w, &S::theta_sd_deg), d["valid"] = column_of(w, &S::valid);
  return d;
}

py::dict theta_dict(const std::vector<ThetaAverage>& t) {
  py::dict d;
  d["penetration_mm"] = column_of(t, &ThetaAverage::penetration_mm);
  d["theta_deg"] = column_of(t, &ThetaAverage::theta_deg);
  d["theta_std_deg"] = column_of(t, &ThetaAverage::theta_std_deg);
  d["windows"] = column_of(t, &ThetaAverage::windows);
  return d;
}

py::dict vortex_dict(const std::vector<VortexWindow>& v) {
  using V = VortexWindow;
  py::dict d;
  d["start_frame"] = column_of(v, &V::start_frame), d["end_frame"] = column_of(v, &V::end_frame);
  d["penetration_mm"] = column_of(v, &V::penetration_mm);
  d["left_X"] = column_of(v, &V::left_X), d["left_Y"] = column_of(v, &V::left_Y);
  d["left_vorticity"] = column_of(v, &V::left_vorticity);
  d["right_X"] = column_of(v, &V::right_X), d["right_Y"] = column_of(v, &V::right_Y);
  d["right_vorticity"] = column_of(v, &V::right_vorticity);
  d["left_valid"] = column_of(v, &V::left_valid), d["right_valid"] = column_of(v, &V::right_valid);
  return d;
}

py::dict layers_dict(LayerProfiles&& l) {
  py::dict d;
  d["layer"] = to_numpy(std::move(l.layer));
  d["x_over_D"] = to_numpy(std::move(l.x_over_D));
  d["vorticity_mean"] = to_numpy(std::move(l.vorticity_mean));
  d["strain_rate_mean"] = to_numpy(std::move(l.strain_rate_mean));
  d["count"] = to_numpy(std::move(l.count));
  return d;
}

py::dict followed_dict(FollowedParticles&& f) {
  const py::ssize_t n = py::ssize_t(f.particle.size());
  py::dict d;
  d["particle"] = to_numpy(std::move(f.particle));
  d["first_position_mm"] = to_numpy(std::move(f.first_position_mm), {n, 3});
  d["last_position_mm"] = to_numpy(std::move(f.last_position_mm), {n, 3});
  return d;
}

// The 3D analyses of a simulation's fields (`/slab3d` of fields.h5).
py::dict slab3d_dict(Fields& f) {
  py::dict vz, plane, strain;
  vz["z_mm"] = to_numpy(std::move(f.vz.z_mm));
  vz["mean_abs_vz_over_vp"] = to_numpy(std::move(f.vz.mean_abs_vz_over_vp));
  vz["count"] = to_numpy(std::move(f.vz.count));
  plane["particle"] = to_numpy(std::move(f.plane.particle));
  plane["s_mm"] = to_numpy(std::move(f.plane.s_mm));
  plane["z_mm"] = to_numpy(std::move(f.plane.z_mm));
  plane["v_parallel_mm_s"] = to_numpy(std::move(f.plane.v_parallel_mm_s));
  strain["particle"] = to_numpy(std::move(f.strain3d.particle));
  strain["eta"] = to_numpy(std::move(f.strain3d.eta));
  strain["d2min"] = to_numpy(std::move(f.strain3d.d2min));
  strain["flags"] = to_numpy(std::move(f.strain3d.flags));
  py::dict d;
  d["vz_profile"] = vz;
  d["surface_layer"] = followed_dict(std::move(f.surface_layer));
  d["column"] = followed_dict(std::move(f.column));
  d["tilted_plane"] = plane;
  d["strain3d"] = strain;
  return d;
}

py::dict meta_dict(const FieldsMeta& m) {
  using namespace py::literals;
  return py::dict("source"_a = m.source, "position_unit"_a = m.position_unit, "velocity_unit"_a = m.velocity_unit,
                  "y_down"_a = m.y_down, "diameter"_a = m.diameter, "pixel_size_mm"_a = m.pixel_size_mm,
                  "fps"_a = m.fps, "punch_speed_mm_s"_a = m.punch_speed_mm_s, "punch_width_mm"_a = m.punch_width_mm,
                  "config"_a = m.config);
}

py::dict fields_dict(Fields&& f) {
  py::dict d;
  d["meta"] = meta_dict(f.meta);
  d["particles"] = particles_dict(std::move(f.particles));
  d["stagnation"] = stagnation_dict(f.stagnation);
  d["theta"] = theta_dict(f.theta);
  d["vortices"] = vortex_dict(f.vortices);
  d["layers"] = layers_dict(std::move(f.layers));
  d["slab3d"] = f.has_3d ? py::object(slab3d_dict(f)) : py::object(py::none());
  d["warnings"] = f.warnings;
  return d;
}

// Tracks given as columns: the attributes (pixel size, frame rate, punch speed) are the table's when it has them
// (a DataFrame from track() or read_tracks()), else the config's, as for a trackpy CSV.
TrackTable tracks_from_columns(const py::dict& columns, const py::dict& attrs, const KinematicsParams& params,
                               std::vector<std::string>& warnings) {
  TrackTable t = track_table_from_columns(columns, "kinematics: tracks");
  const bool has_camera = attrs.contains("pixel_size_mm") && attrs.contains("fps");
  t.pixel_size_mm = has_camera ? attrs["pixel_size_mm"].cast<double>() : params.camera.pixel_size_mm;
  t.fps = has_camera ? attrs["fps"].cast<double>() : params.camera.fps;
  t.punch_speed_mm_s =
      attrs.contains("punch_speed_mm_s") ? attrs["punch_speed_mm_s"].cast<double>() : params.punch.speed_mm_s;
  if (!has_camera && !params.camera_given)
    warnings.push_back(
        "the tracks carry no pixel size or frame rate (DataFrame.attrs pixel_size_mm, fps): using "
        "camera.pixel_size_mm = " +
        number_text(params.camera.pixel_size_mm) + " and camera.fps = " + number_text(params.camera.fps) +
        " (the paper's); give a camera block in config for your camera");
  validate_tracks(t, "kinematics: tracks", "fix the DataFrame");
  t.sort();  // compute_fields wants rows by (frame, particle), as the files hold them
  return t;
}

py::dict kinematics_of(const py::handle& tracks, const py::dict& attrs, const py::handle& config, bool quiet,
                       int threads) {
  const KinematicsParams params = read_kinematics_params(config_document(config, "<kinematics config>"));
  const RunOptions run{quiet, threads};
  Fields fields;
  if (py::isinstance<py::dict>(tracks)) {
    std::vector<std::string> warnings;
    TrackTable table = tracks_from_columns(tracks.cast<py::dict>(), attrs, params, warnings);
    LongCall call;
    fields = compute_fields(table, params, run);
    fields.warnings.insert(fields.warnings.begin(), warnings.begin(), warnings.end());
    fields.meta.source = "<DataFrame>";
  } else {
    const std::filesystem::path path = to_path(tracks);
    LongCall call;
    fields = compute_fields_file(path, params, run);
  }
  return fields_dict(std::move(fields));
}

py::dict read_fields(const py::handle& path) {
  const std::filesystem::path p = to_path(path);
  Fields fields;
  {
    LongCall call;
    fields = read_fields_h5(p);
  }
  return fields_dict(std::move(fields));
}

}  // namespace

void bind_kinematics(py::module_& m) {
  m.def("kinematics", &kinematics_of, py::arg("tracks"), py::arg("attrs"), py::arg("config"), py::arg("quiet"),
        py::arg("threads"));
  m.def("read_fields", &read_fields, py::arg("path"));
}

}  // namespace grainflow::python
