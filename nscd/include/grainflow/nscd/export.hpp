// SPDX-License-Identifier: MIT
#pragma once
// Viewers for sim.h5: an extended-XYZ trajectory for OVITO (which has no H5MD reader) and an XDMF2 sidecar
// with which ParaView opens sim.h5 directly.
#include <filesystem>

namespace grainflow::nscd {

/// Write every frame of `sim_h5` as extended XYZ (one block per frame):
///   N
///   Lattice="Lx 0 0 0 Ly 0 0 0 Lz" Origin="x0 y0 z0" Properties=id:I:1:pos:R:3:velo:R:3:radius:R:1 Time=t_s
///       Step=k PunchBottomY=y_p pbc="F F F"
///   id x y z vx vy vz r          (mm, mm/s)
/// The cell is the box (x ∈ [−L/2, L/2], y from the floor up, z ∈ [0, T]). Written atomically.
void write_extended_xyz(const std::filesystem::path& sim_h5, const std::filesystem::path& xyz);

/// Write an XDMF2 file next to `sim_h5` (or at `xdmf`): a temporal collection of Polyvertex grids whose
/// geometry and attributes (velocity, radius) are hyperslabs of sim.h5's datasets, referenced by the file's
/// name relative to the XDMF file. Written atomically.
void write_xdmf(const std::filesystem::path& sim_h5, const std::filesystem::path& xdmf);

}  // namespace grainflow::nscd
