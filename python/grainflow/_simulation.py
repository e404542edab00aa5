# SPDX-License-Identifier: MIT
"""Simulation: scenario -> NSCD run -> sim.h5, read back as arrays, and rendered into camera images."""
import typing

import pandas as pd

from . import _core
from ._tables import block_config


def simulate(scenario, out, progress=None, *, restart=False, overwrite=False, threads=0, quiet=False):
    """Run an NSCD punch-indentation simulation into sim.h5 (``grainflow simulate``).

    Parameters
    ----------
    scenario : dict or path
        A scenario (YAML file, e.g. data_samples/scenarios/quick.yaml, or a dict of its blocks: box, punch,
        particles, materials, gravity, units, time, solver, packing, output, camera, run; docs/nscd.md). Lengths
        in mm, speeds in mm/s, times in s.
    out : str or os.PathLike
        sim.h5 to write (H5MD; positions mm, velocities mm/s, time s). Frames are flushed as the run goes.
    progress : callable, optional
        Called as ``progress(frames_written, frames_expected)`` after each frame is on disk (the first at the
        start of indentation, after packing and settling). An exception it raises stops the run (the frames
        written are kept) and is raised again.
    restart : bool
        Continue the run recorded in ``out`` from its last frame (same scenario); the result equals an
        uninterrupted run bit for bit.
    overwrite : bool
        Replace an existing ``out`` (without it, an existing file is refused before any work).
    threads : int
        Worker threads; 0 = the scenario's run.threads.
    quiet : bool
        No progress bar (drawn only when stderr is a terminal).

    Returns
    -------
    dict
        ``particles``, ``steps``, ``frames``, ``packing_fraction``, ``coordination``, ``q6``,
        ``settled_coordination``, ``mean_iterations`` (solver sweeps per step), ``max_overlap_mm`` (mm),
        ``wall_s`` (s). Ctrl-C raises KeyboardInterrupt; ``out`` keeps its complete frames (restart=True
        continues).
    """
    return _core.simulate(scenario, out, progress, restart, overwrite, threads, quiet)


class Simulation:
    """A sim.h5 read into arrays (read_sim).

    Attributes
    ----------
    info : dict
        ``particle_count``, ``frame_count`` (frames in the file), box and punch sizes (``box_length_mm``, ...,
        ``punch_width_mm``, mm), ``punch_speed_mm_s``, ``friction`` (ball-ball mu), ``scenario`` (YAML used).
    radius_mm : ndarray (particles,)
    frame : ndarray (frames,)
        Indices in the file of the frames read.
    step, time_s, punch_bottom_y_mm : ndarray (frames,)
        Solver step, time (s) and the punch's bottom face y (mm) of each frame.
    position_mm : ndarray (frames, particles, 3)
        Sphere centres, mm: x along the punch width (0 on its centre line), y up (0 at the initial free surface),
        z from the glass into the material.
    velocity_mm_s : ndarray (frames, particles, 3)
        mm/s.
    """

    def __init__(self, r):
        self.info = r["info"]
        self.radius_mm = r["radius_mm"]
        self.frame = r["frame"]
        self.step = r["step"]
        self.time_s = r["time_s"]
        self.punch_bottom_y_mm = r["punch_bottom_y_mm"]
        self.position_mm = r["position_mm"]
        self.velocity_mm_s = r["velocity_mm_s"]

    def table(self, i):
        """Frame ``i`` of those read as a DataFrame: ``particle``, ``x_mm``, ``y_mm``, ``z_mm``, ``vx_mm_s``,
        ``vy_mm_s``, ``vz_mm_s``, ``radius_mm`` (views of the arrays, no copy)."""
        p, v = self.position_mm[i], self.velocity_mm_s[i]
        return pd.DataFrame({"particle": range(p.shape[0]), "x_mm": p[:, 0], "y_mm": p[:, 1], "z_mm": p[:, 2],
                             "vx_mm_s": v[:, 0], "vy_mm_s": v[:, 1], "vz_mm_s": v[:, 2],
                             "radius_mm": self.radius_mm}, copy=False)

    def __repr__(self):
        return (f"<grainflow.Simulation {self.info['particle_count']} spheres, {len(self.frame)} of "
                f"{self.info['frame_count']} frames>")


def read_sim(path, frames=None):
    """Read sim.h5 (written by ``grainflow simulate``).

    Parameters
    ----------
    path : str or os.PathLike
    frames : None, int, slice or sequence of int
        Frames to read (negative counts from the end); None = all. A long run's positions take
        frames x particles x 48 bytes: read the frames you need.

    Returns
    -------
    Simulation
        ``info``, ``radius_mm`` and per frame ``step``, ``time_s``, ``punch_bottom_y_mm``, ``position_mm``,
        ``velocity_mm_s`` (mm, mm/s).
    """
    return Simulation(_core.read_sim(path, frames))


class Rendering(typing.NamedTuple):
    """Frames render returns."""
    images: "numpy.ndarray"  #: (frames, rows, columns) float32 intensities in [0, 1]
    frame: "numpy.ndarray"   #: index of each image in the rendered sequence
    time_s: "numpy.ndarray"  #: simulation time of each image, s
    info: dict               #: geometry for tracking them (see render)


# Keys of the camera block (the scenario's, docs/nscd.md); every other keyword key belongs to the render block.
_CAMERA_KEYS = frozenset({"pixel_size_mm", "fps", "field_of_view_mm", "center_mm", "frame", "view", "slab_center_mm",
                          "slab_thickness_mm"})


def render(sim_path, config=None, frames=None, *, quiet=False, **keys):
    """Render the frames a camera would record of a simulation (``grainflow render``, in memory).

    Parameters
    ----------
    sim_path : str or os.PathLike
        sim.h5.
    config : dict or path, optional
        A render config (docs/compare.md). The camera is the scenario's ``camera`` block stored in sim.h5; the
        config's ``camera`` block sets keys over it: ``pixel_size_mm`` (mm), ``field_of_view_mm`` ([width,
        height], mm), ``center_mm`` ([x, y], mm), ``fps`` (0 = one image per sim.h5 frame), ``frame``
        ("lab" | "punch"), ``view`` ("glass" | "slab"), ``slab_center_mm``, ``slab_thickness_mm``. Its
        ``render`` block: ``format``, ``seed``, ``look``: {...}.
    frames : None, int or sequence of int
        Images of the sequence to draw (the others are skipped); None = all.
    quiet : bool
        No progress bar.
    **keys
        Keys of the ``camera`` block (the names above) and of the ``render`` block (the others), merged over
        ``config``'s.

    Returns
    -------
    Rendering
        ``images`` float32 (frames, rows, columns) in [0, 1] (``grainflow render`` writes these, quantised to
        ``look.bit_depth``), ``frame``, ``time_s``, and ``info``: ``frames`` (length of the sequence), ``fps``,
        ``origin_x_px``, ``origin_y_px`` (the punch's bottom-face midpoint, px), ``start_penetration_mm``,
        ``ball_diameter_px``, ``tracking_diameter_px`` (the tracker's diameter_px for them),
        ``pixel_size_mm``, ``punch_speed_mm_s``, ``punch_width_mm``, ``friction``, ``mean_visible_spheres``.
    """
    camera = {k: v for k, v in keys.items() if k in _CAMERA_KEYS}
    look = {k: v for k, v in keys.items() if k not in _CAMERA_KEYS}
    r = _core.render(sim_path, block_config("camera", camera, block_config("render", look, config)), frames, quiet)
    return Rendering(r["images"], r["frame"], r["time_s"], r["summary"])
