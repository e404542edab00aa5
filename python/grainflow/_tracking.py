# SPDX-License-Identifier: MIT
"""Tracking: frames -> features (locate, batch) -> trajectories (link), or the whole stage (track)."""
import typing

from . import _core
from ._tables import (block_config, columns_for_core, frame_of, is_path, tracks_frame, warn_all)

FEATURE_ORDER = ["x", "y", "mass", "size", "ecc", "signal", "raw_mass", "ep", "frame"]


class Frames(typing.NamedTuple):
    """Frames as read_frames returns them."""
    images: "numpy.ndarray"  #: (frames, rows, columns) float32 intensities in [0, 1]
    index: "numpy.ndarray"   #: int64 index of each frame in the sequence (0-based, before ``step``)
    names: list              #: where each frame came from: its file's path, "<stack.tif> page 3", "<video> frame 12"


def read_frames(path, **input_keys):
    """Read an image sequence as the tracker reads it.

    Parameters
    ----------
    path : str or os.PathLike
        A folder of images (natural sort order), a multi-page TIFF or a video.
    **input_keys
        Keys of the config block ``input``: ``first``, ``last`` (inclusive, -1 = to the end), ``step``
        (frame indices, 0-based), ``roi`` = [x, y, width, height] in px, ``bit_depth`` ("auto", "12", ...).

    Returns
    -------
    Frames
        ``images`` float32 (frames, rows, columns) with intensities in [0, 1] (8-bit values / 255, 16-bit values
        / (2^bit_depth - 1)), exactly the pixels ``grainflow track`` detects on; ``index``; ``names``.
        Every frame is held in memory (frames x rows x columns x 4 bytes): select with first/last/step/roi.
    """
    r = _core.read_frames(path, block_config("input", input_keys))
    return Frames(r["images"], r["index"], r["names"])


def _features_frame(r, frame=None):
    per_frame = r.pop("per_frame")
    df = frame_of(r, FEATURE_ORDER)
    if frame is not None:
        df["frame"] = frame
    df.attrs["noise_sigma"] = per_frame["noise_sigma"]
    df.attrs["mass_threshold"] = per_frame["mass_threshold"]
    return df


def locate(image, diameter_px, *, frame=0, bit_depth=16, **tracking_keys):
    """Locate the particles of one image (Crocker-Grier detection with grainflow's refinement).

    Parameters
    ----------
    image : 2D array (rows, columns)
        uint8 (values / 255), uint16 (values / (2^bit_depth - 1)) or float intensities in [0, 1]. Converted as
        ``grainflow track`` converts a file's pixels, so the same pixels give the same positions bit for bit.
    diameter_px : int
        Feature diameter in px: odd, >= 3, about the ball's diameter. When in doubt, round up.
    frame : int
        Value of the ``frame`` column.
    bit_depth : int
        Significant bits of uint16 images (16, or 12 for a 12-bit camera); ignored for other types.
    **tracking_keys
        Any key of the config block ``tracking`` (docs/tracking.md): ``minmass`` (band-passed integrated
        brightness, intensities in [0, 1]), ``min_snr``, ``separation_px`` (px), ``invert``, ``shape``
        ("peak" | "disc"), ``refine`` ("radial_symmetry" | "centroid"), ``noise_size_px`` (px), ...
        An unknown key or a value out of range raises ValueError naming the key.

    Returns
    -------
    pandas.DataFrame
        One row per feature, trackpy's columns: ``x``, ``y`` (px, image coordinates: x = column, y = row
        downwards, origin at the centre of pixel (0, 0)), ``mass``, ``size`` (px), ``ecc``, ``signal``,
        ``raw_mass``, ``ep`` (px), ``frame``. ``.attrs``: ``noise_sigma`` and ``mass_threshold`` of the frame.
    """
    keys = {"diameter_px": diameter_px, **tracking_keys}
    return _features_frame(_core.locate(image, {"tracking": keys}, bit_depth), frame)


def batch(frames_or_path, diameter_px=None, *, config=None, bit_depth=16, **tracking_keys):
    """Locate the particles of every frame (detection only: no punch alignment, no linking).

    Parameters
    ----------
    frames_or_path : str, os.PathLike, 3D array or sequence of 2D arrays
        A folder, multi-page TIFF or video (read as read_frames reads it; the config's ``input`` block selects
        frames and the region of interest), or images as locate takes them.
    diameter_px : int, optional
        Feature diameter in px (odd, >= 3); default the config's ``tracking.diameter_px`` (15).
    config : dict or path, optional
        A tracking config (YAML file or dict of blocks, as ``grainflow track -c``); its ``tracking`` and
        ``input`` blocks are used. ``diameter_px`` and ``**tracking_keys`` override ``tracking`` keys.
    bit_depth : int
        Significant bits of uint16 arrays (files: the ``input.bit_depth`` key).

    Returns
    -------
    pandas.DataFrame
        locate's columns for all frames; ``frame`` is the frame's index in the sequence (or in the list).
    """
    keys = dict(tracking_keys)
    if diameter_px is not None:
        keys["diameter_px"] = diameter_px
    cfg = block_config("tracking", keys, config)
    if not is_path(frames_or_path) and hasattr(frames_or_path, "ndim") and frames_or_path.ndim == 2:
        raise ValueError("batch: got one 2D image; pass a sequence of images (or use locate)")
    return _features_frame(_core.batch(frames_or_path, cfg, bit_depth))


def link(features, search_range_px, *, memory=3, predictor="neighbours", **linking_keys):
    """Link features of successive frames into trajectories (grainflow's linker, as ``grainflow track``).

    Parameters
    ----------
    features : pandas.DataFrame
        Columns ``frame`` (whole numbers), ``x``, ``y`` (px); other columns are kept.
    search_range_px : float
        Largest distance between a particle's predicted and found position from one frame to the next, px.
    memory : int
        Frames a particle may be missing and keep its id.
    predictor : str
        "neighbours" (predict each particle's motion from its neighbours': dense, sheared flows) or "none".
    **linking_keys
        Other keys of the config block ``linking``: ``max_subnet_size``, ``adaptive_stop_px`` (px),
        ``predictor_radius_px`` (px).

    Returns
    -------
    pandas.DataFrame
        A copy of ``features`` (same row order) with an int64 ``particle`` column: ids 0, 1, 2, ... in order
        of first appearance.
    """
    keys = {"search_range_px": search_range_px, "memory": memory, "predictor": predictor, **linking_keys}
    ids = _core.link(columns_for_core(features), {"linking": keys})
    out = features.copy()
    out["particle"] = ids
    return out


def track(path, config=None, *, origin_px=None, quiet=False, threads=0):
    """Track a sequence: frames -> punch alignment -> detection -> linking -> velocities (``grainflow track``).

    Parameters
    ----------
    path : str or os.PathLike
        A folder of images, a multi-page TIFF or a video.
    config : dict or path, optional
        The tracking config (a YAML file, or a dict of the same blocks: camera, punch, tracking, linking,
        velocity, input); None = every default.
    origin_px : (float, float), optional
        Image position (px) of the physical origin for the mm columns; default pixel (0, 0).
    quiet : bool
        No progress bar (it is drawn only when stderr is a terminal).
    threads : int
        Worker threads; 0 = all cores. The result does not depend on it.

    Returns
    -------
    pandas.DataFrame
        Rows sorted by (frame, particle): ``frame``, ``particle``, ``x``, ``y`` (px, image coordinates),
        ``mass``, ``size``, ``ecc``, ``signal``, ``raw_mass``, ``ep``, ``u``, ``v`` (px/frame, NaN where
        undefined), and ``x_mm``, ``y_mm`` (mm, y up), ``u_mm_s``, ``v_mm_s`` (mm/s, v up). ``.attrs``:
        ``pixel_size_mm``, ``fps``, ``punch_speed_mm_s``, ``config`` (the YAML used), ``summary``.
        The tracker's warnings are issued as GrainflowWarning.
    """
    r = _core.track(path, config, quiet, threads)
    summary, notes, warnings = r.pop("summary"), r.pop("notes"), r.pop("warnings")
    warn_all(warnings)
    df = tracks_frame(r, origin_px)
    df.attrs["summary"] = summary
    df.attrs["notes"] = notes
    return df


def read_tracks(path, config=None, *, origin_px=None):
    """Read tracks.h5 (written by ``grainflow track``) or a trackpy CSV.

    Parameters
    ----------
    path : str or os.PathLike
    config : dict or path, optional
        For a CSV, which has no attributes: its ``camera`` block (pixel_size_mm, fps) and ``punch.speed_mm_s``.
    origin_px : (float, float), optional
        Image position (px) of the origin of the mm columns; default pixel (0, 0).

    Returns
    -------
    pandas.DataFrame
        track's columns (px, px/frame and mm, mm/s) and attributes.
    """
    r = _core.read_tracks(path, config)
    warn_all(r.pop("warnings"))
    return tracks_frame(r, origin_px)
