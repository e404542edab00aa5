// SPDX-License-Identifier: MIT
#pragma once
// Gridded punch-frame velocity fields and the rate measures of the paper (Sec. 2.3) computed from them, for the
// side-by-side comparison. The per-particle Delaunay fields are the kinematics stage's job; the comparison needs
// both sides on one common grid, which is what this file provides (used for the RMS velocity difference and the
// field correlations only; θ, the stagnation zone and the vortex centres come from grainflow::kinematics).
#include <vector>

#include "grainflow/core/run_view.hpp"
#include "grainflow/core/tracks.hpp"

namespace grainflow::compare {

using grainflow::ViewGeometry;  // core/view_geometry.hpp: run.yaml's view, written by render

/// A regular grid in physical punch-frame coordinates (mm; x along the punch width, y upwards, origin at the
/// midpoint of the punch's bottom face). Cell (i, j) has its centre at (x0_mm + (i + ½)·cell_mm,
/// y0_mm + (j + ½)·cell_mm); values are row-major with j (y) the slow index. NaN marks cells without data.
struct GridField {
  double x0_mm = 0.0, y0_mm = 0.0, cell_mm = 1.0;
  int nx = 0, ny = 0;
  std::vector<double> u_mm_s, v_mm_s;  ///< mean punch-frame velocity per cell (y upwards)
  std::vector<int> samples;            ///< particle-frame samples per cell
  /// ω (1/s) of the kinematics stage (its Delaunay gradients of the tracked particles, averaged onto this grid
  /// by the report; NaN from grid_fields): counter-clockwise rotation as seen on the image is positive.
  std::vector<double> vorticity;
  std::vector<double> strain_rate;  ///< ε̇S (paper Sec. 2.3) of the kinematics stage, 1/s; NaN from grid_fields

  std::size_t index(int i, int j) const { return std::size_t(j) * std::size_t(nx) + std::size_t(i); }
  double x_mm(int i) const { return x0_mm + (i + 0.5) * cell_mm; }
  double y_mm(int j) const { return y0_mm + (j + 0.5) * cell_mm; }
};

/// The grid's extent: [x0, x0 + nx·cell] × [y0, y0 + ny·cell] in mm.
struct GridSpec {
  double x0_mm = 0.0, y0_mm = 0.0, cell_mm = 1.0;
  int nx = 0, ny = 0;
};

using grainflow::image_to_mm;

/// Bin the velocities (columns u, v in px/frame) of the rows with frame in [first_frame, last_frame] onto
/// `grid` and differentiate. A cell carries a value only where there is material: on average at least
/// `min_particles_per_frame` particles per frame with a velocity (a 1 mm cell of touching 1 mm balls holds
/// about one), so that sparse spurious features in empty regions never make a cell. Rows with NaN velocity
/// are skipped. `parity` 0 or 1 keeps only the even or odd frames (a split-half of one run), −1 all. The rate
/// fields are left NaN: they are the kinematics stage's, not finite differences of this grid.
GridField grid_fields(const TrackTable& tracks, const ViewGeometry& view, const GridSpec& grid, long long first_frame,
                      long long last_frame, double min_particles_per_frame, int parity = -1);

/// A vortex centre (mm, punch frame); `found` false when no swirling cell exists on that side.
struct VortexCentre {
  bool found = false;
  double x_mm = 0.0, y_mm = 0.0;
};
/// The vortex centre on each side of the punch (left: x < 0, right: x > 0), as the report takes it from the
/// kinematics stage (kinematics::find_vortex_centres).
struct VortexCentres {
  VortexCentre left, right;
};

}  // namespace grainflow::compare
