# SPDX-License-Identifier: MIT
"""Columns from grainflow._core into pandas DataFrames, with the unit conversions the files leave to the user.

The compiled module returns dicts of numpy arrays that own the C++ buffers; DataFrames are built on them with
``copy=False``, so a table is not copied on its way from C++ to pandas.
"""
import os
import warnings

import numpy as np
import pandas as pd


class GrainflowWarning(UserWarning):
    """A result the caller should check (the CLI prints these as ``warning:`` lines)."""


def frame_of(columns, order):
    """A DataFrame of ``columns`` (name -> 1D array), in ``order`` then any other columns, without copying."""
    names = [c for c in order if c in columns] + [c for c in columns if c not in order]
    return pd.DataFrame({c: columns[c] for c in names}, copy=False)


def warn_all(messages):
    for m in messages:
        warnings.warn(m, GrainflowWarning, stacklevel=3)


def is_path(value):
    return isinstance(value, (str, os.PathLike))


def block_config(block, keys, config=None):
    """The config document for one block's keys: ``{block: keys}``, merged over ``config``'s block when
    ``config`` is a dict. A YAML path cannot take extra keys (they would have to be merged into the file)."""
    if config is None:
        return {block: dict(keys)} if keys else None
    if isinstance(config, dict):
        merged = {k: (dict(v) if isinstance(v, dict) else v) for k, v in config.items()}
        if keys:
            merged[block] = {**merged.get(block, {}), **keys}
        return merged
    if keys:
        raise ValueError(f"give the {block} keys {sorted(keys)} in the config file {os.fspath(config)!r}, or pass "
                         "config as a dict: keyword keys are not merged into a file")
    return config


def add_camera_mm(df, pixel_size_mm, fps, origin_px=None):
    """Add x_mm, y_mm (y up) and u_mm_s, v_mm_s to a table in image coordinates (x, y in px, y down; u, v in
    px/frame). ``origin_px`` = (x, y) of the physical origin in the image (e.g. the punch's bottom-face
    midpoint); default the centre of pixel (0, 0)."""
    x0, y0 = (0.0, 0.0) if origin_px is None else (float(origin_px[0]), float(origin_px[1]))
    df["x_mm"] = (df["x"].to_numpy() - x0) * pixel_size_mm
    df["y_mm"] = (y0 - df["y"].to_numpy()) * pixel_size_mm
    if "u" in df:
        df["u_mm_s"] = df["u"].to_numpy() * (pixel_size_mm * fps)
        df["v_mm_s"] = df["v"].to_numpy() * (-pixel_size_mm * fps)
    return df


TRACK_ORDER = ["frame", "particle", "x", "y", "mass", "size", "ecc", "signal", "raw_mass", "ep", "u", "v"]


def tracks_frame(result, origin_px=None):
    """A track table from _core (track, read_tracks): trackpy's columns in px and px/frame, the same in mm and
    mm/s (add_camera_mm), the file's attributes in ``.attrs``."""
    attrs = result.pop("attrs")
    df = frame_of(result, TRACK_ORDER)
    add_camera_mm(df, attrs["pixel_size_mm"], attrs["fps"], origin_px)
    df.attrs.update(attrs)
    return df


def columns_for_core(df):
    """The numeric columns of a DataFrame (or dict of columns) as a dict of numpy arrays for _core."""
    if isinstance(df, pd.DataFrame):
        return {c: df[c].to_numpy() for c in df.columns if isinstance(c, str) and df[c].dtype.kind in "biuf"}
    return {k: np.asarray(v) for k, v in dict(df).items()}
