// SPDX-License-Identifier: MIT
#pragma once
// The paper's set-up (Viswanathan et al., "Kinematic flow patterns in slow deformation of a dense granular
// material", Granular Matter 2015): the defaults of every parameter block that describes the experiment, in one
// table. A struct that describes the camera, the punch or the view takes its default from here, never from a
// literal of its own.

namespace grainflow::paper {

inline constexpr double kPixelSizeMm = 0.06;    ///< camera: object-space size of one pixel (60 µm/px)
inline constexpr double kFps = 50.0;            ///< camera: frames per second of the recording
inline constexpr double kFieldWidthMm = 120.0;  ///< camera: field of view along x (2000 px at 60 µm)
inline constexpr double kFieldHeightMm = 50.0;  ///< camera: field of view along y (≈ 833 px at 60 µm)
inline constexpr double kPunchWidthMm = 35.0;   ///< punch: width of the flat punch (2D), D = width / 2 on plots
inline constexpr double kPunchSpeedMmS = 0.2;   ///< punch: speed v_p (the paper's 0.02, 0.2, 0.5, 2.0 mm/s)

}  // namespace grainflow::paper
