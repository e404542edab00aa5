// SPDX-License-Identifier: MIT
// Readers of the YAML blocks the kinematics stage understands (one per parameter struct).
#include <cmath>

#include "grainflow/core/errors.hpp"
#include "grainflow/core/velocity.hpp"
#include "grainflow/kinematics/kinematics.hpp"

namespace grainflow::kinematics {

GradientParams read_gradient_params(const ConfigDocument& doc) {
  GradientParams p;
  auto b = doc.block("gradients");
  b.get_enum("method", p.method,
             {{"delaunay", GradientMethod::delaunay}, {"least_squares", GradientMethod::least_squares}})
      .get("diameter_px", p.diameter_px, 1e-3, 1e4)
      .get("max_edge_d", p.max_edge_d, 1, 1000)
      .get("max_circumradius_d", p.max_circumradius_d, 0.6, 1000);
  if (!(p.diameter_px > 0)) b.fail("diameter_px", "must be > 0 (particle diameter in px, e.g. 15)");
  if (!(p.max_edge_d >= 1)) b.fail("max_edge_d", "must be >= 1 (longest material-triangle edge in d, e.g. 2)");
  if (!(p.max_circumradius_d >= 0.6))
    b.fail("max_circumradius_d", "must be >= 0.6 (an equilateral triangle of touching balls has 0.58; e.g. 1)");
  b.finish();
  return p;
}

StrainParams read_strain_params(const ConfigDocument& doc) {
  StrainParams p;
  auto b = doc.block("strain");
  b.get("cutoff_d", p.cutoff_d, 1, 100)
      .get_enum("reference", p.reference, {{"first", StrainReference::first}, {"lag", StrainReference::lag}})
      .get("lag_frames", p.lag_frames, 1, 1e6)
      .get("min_neighbours", p.min_neighbours, 2, 1000);
  if (!(p.cutoff_d > 1)) b.fail("cutoff_d", "must be > 1 (neighbour cutoff in d; Falk & Langer: 1.5)");
  if (p.lag_frames < 1) b.fail("lag_frames", "must be >= 1");
  if (p.min_neighbours < 2) b.fail("min_neighbours", "must be >= 2 (2D needs 2, 3D 3 independent neighbours)");
  b.finish();
  return p;
}

GeometryParams read_geometry_params(const ConfigDocument& doc) {
  GeometryParams p;
  auto b = doc.block("geometry");
  long start = static_cast<long>(p.start_frame);
  b.get("punch_bottom_px", p.punch_bottom_px, -1e7, 1e7)
      .get_enum("frame", p.frame, {{"punch", ReferenceFrame::punch}, {"lab", ReferenceFrame::lab}})
      .get("start_frame", start, 0, 1e9);
  p.start_frame = start;
  if (!p.punch_bottom_px.empty() && p.punch_bottom_px.size() != 2)
    b.fail("punch_bottom_px", "must be [x, y]: the midpoint of the punch's bottom face in the image, px");
  for (double c : p.punch_bottom_px)
    if (!std::isfinite(c)) b.fail("punch_bottom_px", "must be finite numbers");
  b.finish();
  return p;
}

StagnationParams read_stagnation_params(const ConfigDocument& doc) {
  StagnationParams p;
  auto b = doc.block("stagnation");
  b.get("window_mm", p.window_mm, 1e-6, 1e3)
      .get("windows", p.windows, 1, 100000)
      .get("stationary_fraction", p.stationary_fraction, 1e-6, 0.5)
      .get("depth_D", p.depth_D, 1e-6, 100)
      .get_enum("method", p.method,
                {{"flank", ThetaMethod::flank}, {"area", ThetaMethod::area}, {"corners", ThetaMethod::corners}});
  if (!(p.window_mm > 0 && p.window_mm <= 1e3))
    b.fail("window_mm", "must be in (0, 1000] mm of punch travel per window (paper: 0.4)");
  if (p.windows < 1 || p.windows > 100000) b.fail("windows", "must be in 1..100000 (paper: 10)");
  if (!(p.stationary_fraction > 0 && p.stationary_fraction <= 0.5))
    b.fail("stationary_fraction",
           "must be in (0, 0.5]: the far field moves by the whole punch travel relative to the punch, so a larger "
           "fraction cannot tell the zone from it (default 0.05, docs/kinematics.md)");
  if (!(p.depth_D > 0 && p.depth_D <= 100))
    b.fail("depth_D", "must be in (0, 100] (search depth under the punch in D)");
  b.finish();
  return p;
}

VortexParams read_vortex_params(const ConfigDocument& doc) {
  VortexParams p;
  auto b = doc.block("vortices");
  b.get("search_radius_D", p.search_radius_D, 1e-6, 100)
      .get("smoothing_d", p.smoothing_d, 0, 1000)
      .get("grid_spacing_d", p.grid_spacing_d, 1e-3, 1000);
  if (!(p.search_radius_D > 0)) b.fail("search_radius_D", "must be > 0 (in D)");
  if (!(p.smoothing_d >= 0)) b.fail("smoothing_d", "must be >= 0 (in d)");
  if (!(p.grid_spacing_d > 0)) b.fail("grid_spacing_d", "must be > 0 (in d)");
  b.finish();
  return p;
}

LayerParams read_layer_params(const ConfigDocument& doc) {
  LayerParams p;
  auto b = doc.block("layers");
  b.get("count", p.count, 1, 100)
      .get("width_d", p.width_d, 1e-3, 1000)
      .get("bin_D", p.bin_D, 1e-4, 100)
      .get("half_range_D", p.half_range_D, 1e-3, 1000);
  if (p.count < 1) b.fail("count", "must be >= 1 (paper: 3)");
  if (!(p.width_d > 0)) b.fail("width_d", "must be > 0 (layer thickness in d)");
  if (!(p.bin_D > 0)) b.fail("bin_D", "must be > 0 (bin width in x/D)");
  if (!(p.half_range_D > 0)) b.fail("half_range_D", "must be > 0");
  b.finish();
  return p;
}

GridParams read_grid_params(const ConfigDocument& doc) {
  GridParams p;
  auto b = doc.block("grid");
  b.get("spacing_d", p.spacing_d, 1e-2, 1000);
  if (!(p.spacing_d > 0)) b.fail("spacing_d", "must be > 0 (node spacing in d)");
  b.finish();
  return p;
}

Slab3dParams read_slab3d_params(const ConfigDocument& doc) {
  Slab3dParams p;
  auto b = doc.block("slab3d");
  b.get("slab_width_d", p.slab_width_d, 1e-3, 1000)
      .get("z_bin_d", p.z_bin_d, 1e-3, 1000)
      .get("surface_layer_d", p.surface_layer_d, 1e-3, 1000)
      .get("column_half_width_d", p.column_half_width_d, 1e-3, 1000)
      .get("plane_angle_deg", p.plane_angle_deg, -360, 360)
      .get("plane_point_mm", p.plane_point_mm, -1e6, 1e6)
      .get("plane_width_d", p.plane_width_d, 1e-3, 1000);
  for (auto [key, val] : {std::pair{"slab_width_d", p.slab_width_d},
                          {"z_bin_d", p.z_bin_d},
                          {"surface_layer_d", p.surface_layer_d},
                          {"column_half_width_d", p.column_half_width_d},
                          {"plane_width_d", p.plane_width_d}})
    if (!(val > 0)) b.fail(key, "must be > 0 (in d)");
  if (!p.plane_point_mm.empty() && p.plane_point_mm.size() != 2)
    b.fail("plane_point_mm", "must be [x, y] in mm (or absent: the punch's bottom corner (D, 0))");
  b.finish();
  return p;
}

KinematicsParams read_kinematics_params(const ConfigDocument& doc) {
  doc.allow_blocks(pipeline_config_blocks());
  KinematicsParams p;
  p.camera = read_camera(doc);
  p.camera_given = doc.has_block("camera");
  p.punch = read_punch(doc);
  p.velocity = read_velocity_params(doc);
  p.gradients = read_gradient_params(doc);
  p.strain = read_strain_params(doc);
  p.geometry = read_geometry_params(doc);
  p.stagnation = read_stagnation_params(doc);
  p.vortices = read_vortex_params(doc);
  p.layers = read_layer_params(doc);
  p.grid = read_grid_params(doc);
  p.slab3d = read_slab3d_params(doc);
  // Read only when given: its punch keys are required then, and other runs' effective YAML stays as it was.
  p.foreign_given = doc.has_block("foreign");
  if (p.foreign_given) p.foreign = read_foreign_sim_params(doc);
  p.effective_yaml = doc.effective_yaml();
  return p;
}

}  // namespace grainflow::kinematics
