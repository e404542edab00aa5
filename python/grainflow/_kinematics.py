# SPDX-License-Identifier: MIT
"""Kinematics: tracks -> velocity gradients, vorticity, strain, stagnation zone and theta, vortices, layers."""
import pandas as pd

from . import _core
from ._tables import add_camera_mm, columns_for_core, frame_of, is_path, warn_all

PARTICLE_ORDER = ["frame", "particle", "x", "y", "u", "v", "dudx", "dudy", "dvdx", "dvdy", "vorticity", "exx",
                  "eyy", "exy", "strain_rate_invariant", "eta", "d2min", "gradient_valid", "strain_valid", "flags"]


class Fields:
    """What fields.h5 holds, as DataFrames.

    Unpacks as ``particles, theta, vortices = grainflow.kinematics(...)``.

    Attributes
    ----------
    particles : DataFrame
        Per particle and frame: ``x``, ``y`` and ``u``, ``v`` in ``meta["position_unit"]`` and
        ``meta["velocity_unit"]`` (camera data: px, image coordinates, px/frame, plus ``x_mm``, ``y_mm`` in mm
        with y up and ``u_mm_s``, ``v_mm_s`` in mm/s; simulations: mm, y up, mm/s), ``dudx`` ... ``dvdy``,
        ``vorticity``, ``exx``, ``eyy``, ``exy``, ``strain_rate_invariant`` (1/s), ``eta`` (dimensionless),
        ``d2min`` (in d^2), ``gradient_valid``, ``strain_valid``, ``flags`` (docs/kinematics.md).
    theta : DataFrame
        The stagnation zone's angle: ``penetration_mm`` (punch travel Y, mm), ``theta_deg``, ``theta_std_deg``
        (degrees), ``windows`` (windows averaged).
    vortices : DataFrame
        Per window: ``start_frame``, ``end_frame``, ``penetration_mm``, the two circulation centres ``left_X``,
        ``left_Y``, ``right_X``, ``right_Y`` (punch-frame coordinates in units of D = punch width / 2), their
        peak ``left_vorticity``, ``right_vorticity`` (1/s), ``left_valid``, ``right_valid``.
    stagnation : DataFrame
        Per window: frames, ``penetration_mm``, ``travel_mm``, ``threshold`` (data units), counts, the zone's
        extreme particles and apex (data units), ``area_D2`` (D^2), theta by each method (degrees), ``valid``.
    layers : DataFrame
        Mean ``vorticity_mean``, ``strain_rate_mean`` (1/s) per ``layer`` under the punch and ``x_over_D`` bin.
    slab3d : dict or None
        Simulations only: ``vz_profile``, ``tilted_plane``, ``strain3d`` (DataFrames), ``surface_layer`` and
        ``column`` (dicts of ``particle`` and (n, 3) ``first_position_mm``, ``last_position_mm``).
    meta : dict
        ``source``, ``position_unit``, ``velocity_unit``, ``y_down``, ``diameter`` (position unit),
        ``pixel_size_mm``, ``fps``, ``punch_speed_mm_s``, ``punch_width_mm``, ``config`` (YAML used).
    warnings : list of str
        What makes part of the result empty or doubtful, with the key to change.
    """

    def __init__(self, r):
        self.meta = r["meta"]
        self.particles = frame_of(r["particles"], PARTICLE_ORDER)
        if self.meta["position_unit"] == "px":
            add_camera_mm(self.particles, self.meta["pixel_size_mm"], self.meta["fps"])
        self.particles.attrs.update(self.meta)
        self.theta = frame_of(r["theta"], [])
        self.vortices = frame_of(r["vortices"], [])
        self.stagnation = frame_of(r["stagnation"], [])
        self.layers = frame_of(r["layers"], [])
        self.slab3d = None
        if r["slab3d"] is not None:
            s = r["slab3d"]
            self.slab3d = {"vz_profile": frame_of(s["vz_profile"], []), "tilted_plane": frame_of(s["tilted_plane"], []),
                           "strain3d": frame_of(s["strain3d"], []), "surface_layer": s["surface_layer"],
                           "column": s["column"]}
        self.warnings = list(r["warnings"])

    def __iter__(self):
        return iter((self.particles, self.theta, self.vortices))

    def __repr__(self):
        return (f"<grainflow.Fields {len(self.particles)} rows, {len(self.stagnation)} windows, "
                f"{len(self.theta)} theta points, source {self.meta['source']!r}>")


def kinematics(tracks, config=None, *, quiet=False, threads=0):
    """Velocity gradients, vorticity, strain rates, accumulated strain, stagnation zone and vortices
    (``grainflow kinematics``).

    Parameters
    ----------
    tracks : DataFrame or path
        A DataFrame with ``frame``, ``particle``, ``x``, ``y`` (px, image coordinates) and optionally ``u``,
        ``v`` (px/frame; computed over ``velocity.frame_span`` frames when absent), e.g. from track,
        read_tracks or trackpy; its ``.attrs`` ``pixel_size_mm``, ``fps``, ``punch_speed_mm_s`` are used when
        present, else the config's camera and punch blocks. Or a path: tracks.h5, a trackpy CSV, a sim.h5, or a
        LAMMPS/LIGGGHTS dump or H5MD file (with the `foreign` block, docs/kinematics.md).
    config : dict or path, optional
        The kinematics config (YAML file or dict of blocks: camera, punch, velocity, gradients, strain,
        geometry, stagnation, vortices, layers, grid, slab3d, foreign). The stagnation zone, theta and vortices of camera
        data need ``geometry.punch_bottom_px``.
    quiet : bool
        No progress bar.
    threads : int
        Worker threads; 0 = all cores.

    Returns
    -------
    Fields
        Unpacks as ``(particles, theta, vortices)``; also holds stagnation, layers, slab3d, meta, warnings.
        The warnings are also issued as GrainflowWarning.
    """
    if is_path(tracks):
        r = _core.kinematics(tracks, {}, config, quiet, threads)
    else:
        attrs = dict(tracks.attrs) if isinstance(tracks, pd.DataFrame) else {}
        attrs = {k: v for k, v in attrs.items() if k in ("pixel_size_mm", "fps", "punch_speed_mm_s")}
        r = _core.kinematics(columns_for_core(tracks), attrs, config, quiet, threads)
    fields = Fields(r)
    warn_all(fields.warnings)
    return fields


def read_fields(path):
    """Read fields.h5 (written by ``grainflow kinematics``) into a Fields (see there for columns and units)."""
    return Fields(_core.read_fields(path))
