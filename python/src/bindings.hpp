// SPDX-License-Identifier: MIT
#pragma once
// The binding of each stage, one file each; convert.hpp holds what they share.
#include <pybind11/pybind11.h>

namespace grainflow::python {

void bind_tracking(pybind11::module_& m);  ///< bind_tracking.cpp: read_frames, locate, batch, link, track, read_tracks
void bind_kinematics(pybind11::module_& m);  ///< bind_kinematics.cpp: kinematics, read_fields
void bind_simulation(pybind11::module_& m);  ///< bind_simulation.cpp: simulate, read_sim, render

}  // namespace grainflow::python
