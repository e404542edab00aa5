// SPDX-License-Identifier: MIT
#pragma once
// Viewers for sim.h5: an extended-XYZ trajectory for OVITO (which has no H5MD reader) and an XDMF 3 sidecar
// with which ParaView and meshio open sim.h5.
#include <filesystem>

namespace grainflow::nscd {

/// Write every frame of `sim_h5` as extended XYZ (one block per frame):
///   N
///   Lattice="Lx 0 0 0 Ly 0 0 0 Lz" Origin="x0 y0 z0" Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1 Time=t_s
///       Step=k PunchBottomY=y_p pbc="F F F"
///   id x y z vx vy vz r          (mm, mm/s)
/// The cell is the box (x ∈ [−L/2, L/2], y from the floor up, z ∈ [0, T]). Written atomically.
void write_extended_xyz(const std::filesystem::path& sim_h5, const std::filesystem::path& xyz);

/// Write an XDMF 3 file next to `sim_h5` (or at `xdmf`) for ParaView and meshio: a temporal collection of
/// Polyvertex grids whose geometry and attributes (position_mm, velocity_mm_s, radius_mm) are whole HDF5
/// datasets of sim.h5, referenced by its name relative to the XDMF file. Per-frame positions and velocities are
/// virtual datasets that `write_xdmf` adds to sim.h5 under /xdmf (views of frame k, no copy; replaced on a new
/// call). Written atomically.
void write_xdmf(const std::filesystem::path& sim_h5, const std::filesystem::path& xdmf);

}  // namespace grainflow::nscd
