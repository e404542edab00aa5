# SPDX-License-Identifier: MIT
"""grainflow: particle tracking, kinematics and NSCD simulation of slow, dense granular flow.

The functions run the same C++ code as the ``grainflow`` CLI, with the same config keys (as dicts or YAML
files) and the same messages: bad input raises ValueError, Ctrl-C in a long call raises KeyboardInterrupt.
Tables are pandas DataFrames with trackpy's column names; docs/python.md lists every function with its units.
"""
from ._core import __version__, source_revision
from ._kinematics import Fields, kinematics, read_fields
from ._simulation import Rendering, Simulation, read_sim, render, simulate
from ._tables import GrainflowWarning
from ._tracking import Frames, batch, link, locate, read_frames, read_tracks, track

__all__ = [
    "__version__", "source_revision", "GrainflowWarning",
    "read_frames", "locate", "batch", "link", "track", "read_tracks",
    "kinematics", "read_fields", "Fields",
    "simulate", "read_sim", "render", "Simulation", "Rendering", "Frames",
]
