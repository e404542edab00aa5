# SPDX-License-Identifier: MIT
"""The rules of H5MD 1.1 (and its units module) that sim.h5 must follow, written as checks over an h5py file.

`violations(path)` returns one sentence per broken rule (empty: the file conforms). The rules are those of the
specification's sections "H5MD root group", "particles group", "Simulation box", "Time-dependent data",
"observables" and the units module; grainflow's own groups (/parameters attributes, /solver, /restart, /xdmf)
are outside H5MD's structure and only their names are checked to be left alone.
"""
import h5py
import numpy as np


def _is_fixed_string(attr_id):
    t = attr_id.get_type()
    return isinstance(t, h5py.h5t.TypeStringID) and not t.is_variable_str()


def _check_fixed_string_attr(obj, name, out, shape=()):
    """A present attribute `name` of `obj` that is a fixed-length string of `shape` (() = scalar)."""
    where = f"{obj.name}@{name}"
    if name not in obj.attrs:
        out.append(f"{where} is missing")
        return None
    aid = h5py.h5a.open(obj.id, name.encode())
    if not _is_fixed_string(aid):
        out.append(f"{where} must be a fixed-length string (H5MD 1.1), it is {aid.get_type().__class__.__name__}"
                   f"{' variable-length' if isinstance(aid.get_type(), h5py.h5t.TypeStringID) else ''}")
    if aid.shape != shape:
        out.append(f"{where} must have shape {shape}, it has {aid.shape}")
    value = obj.attrs[name]
    return value


def _check_int_attr(obj, name, out, shape):
    where = f"{obj.name}@{name}"
    if name not in obj.attrs:
        out.append(f"{where} is missing")
        return None
    aid = h5py.h5a.open(obj.id, name.encode())
    if not isinstance(aid.get_type(), h5py.h5t.TypeIntegerID):
        out.append(f"{where} must be an integer")
    if aid.shape != shape:
        out.append(f"{where} must have shape {shape} ({'a scalar' if shape == () else 'an array'}), it has {aid.shape}")
    return obj.attrs[name]


def _check_unit(ds, out):
    """Units module: a `unit` attribute, a fixed-length string, on a dataset that holds a quantity."""
    _check_fixed_string_attr(ds, "unit", out)


def _check_element(group, name, out, value_unit=True, n_frames=None):
    """A time-dependent element: step (integer, 1-D), time (float, 1-D, with a unit), value (frames first)."""
    if name not in group or not isinstance(group[name], h5py.Group):
        out.append(f"{group.name}/{name} must be a time-dependent group (step, time, value)")
        return None
    g = group[name]
    for d in ("step", "time", "value"):
        if d not in g or not isinstance(g[d], h5py.Dataset):
            out.append(f"{g.name}/{d} is missing")
            return None
    step, time, value = g["step"], g["time"], g["value"]
    if step.dtype.kind not in "iu" or step.ndim != 1:
        out.append(f"{step.name} must be a 1-D integer dataset")
    if time.dtype.kind != "f" or time.ndim != 1:
        out.append(f"{time.name} must be a 1-D float dataset")
    if not (step.shape[0] == time.shape[0] == value.shape[0]):
        out.append(f"{g.name}: step, time and value must have as many rows ({step.shape[0]}, {time.shape[0]}, "
                   f"{value.shape[0]})")
    if n_frames is not None and value.shape[0] != n_frames:
        out.append(f"{value.name} has {value.shape[0]} frames, position has {n_frames}")
    if step.shape[0] > 1 and np.any(np.diff(step[()]) <= 0):
        out.append(f"{step.name} must increase strictly")
    _check_unit(time, out)
    if value_unit:
        _check_unit(value, out)
    if value.maxshape[0] is not None:
        out.append(f"{value.name} should be extendable along its first (time) axis")
    return g


def _check_root(f, out):
    if "h5md" not in f:
        out.append("/h5md is missing")
        return
    h5md = f["h5md"]
    version = _check_int_attr(h5md, "version", out, (2,))
    if version is not None and list(version) != [1, 1]:
        out.append(f"/h5md@version must be [1, 1], it is {list(version)}")
    for sub, attrs in (("author", ("name",)), ("creator", ("name", "version"))):
        if sub not in h5md:
            out.append(f"/h5md/{sub} is missing")
            continue
        for a in attrs:
            _check_fixed_string_attr(h5md[sub], a, out)
    if "author" in h5md and "email" in h5md["author"].attrs:
        _check_fixed_string_attr(h5md["author"], "email", out)
    if "modules/units" not in h5md:
        out.append("/h5md/modules/units is missing (the units module, since every dataset states a unit)")
    else:
        v = _check_int_attr(h5md["modules/units"], "version", out, (2,))
        if v is not None and list(v)[0] != 1:
            out.append(f"/h5md/modules/units@version must be [1, x], it is {list(v)}")


def _check_box(group, out, n_frames):
    if "box" not in group:
        out.append(f"{group.name}/box is missing (every particles group has one)")
        return
    box = group["box"]
    dim = _check_int_attr(box, "dimension", out, ())
    boundary = _check_fixed_string_attr(box, "boundary", out, shape=(int(dim),) if dim is not None else (3,))
    if boundary is not None:
        values = [b.decode() if isinstance(b, bytes) else str(b) for b in np.atleast_1d(boundary)]
        if any(b not in ("periodic", "none") for b in values):
            out.append(f"{box.name}@boundary must hold 'periodic' or 'none', it holds {values}")
        periodic = "periodic" in values
    else:
        periodic = False
    if "edges" not in box:
        if periodic:
            out.append(f"{box.name}/edges is required with a periodic boundary")
        return
    edges = box["edges"]
    if isinstance(edges, h5py.Group):
        g = _check_element(box, "edges", out, n_frames=n_frames)
        if g is not None and g["value"].shape[1:] not in ((dim,), (dim, dim)):
            out.append(f"{g['value'].name} must be (frames, D) or (frames, D, D), it is {g['value'].shape}")
    else:
        _check_unit(edges, out)
        if edges.shape not in ((dim,), (dim, dim)):
            out.append(f"{edges.name} must be (D) or (D, D), it is {edges.shape}")


def _check_particles(f, out):
    if "particles" not in f or not len(f["particles"]):
        out.append("/particles must hold at least one particles group")
        return
    for name, group in f["particles"].items():
        n_frames = None
        if "position" in group:
            pos = _check_element(group, "position", out)
            if pos is not None:
                n_frames = pos["value"].shape[0]
                if pos["value"].ndim != 3 or pos["value"].shape[2] != 3:
                    out.append(f"{pos['value'].name} must be (frames, N, D)")
        if "velocity" in group:
            vel = _check_element(group, "velocity", out, n_frames=n_frames)
            if vel is not None and n_frames is not None and vel["value"].shape[1:] != group["position/value"].shape[1:]:
                out.append(f"{vel['value'].name} must have the shape of position/value")
        _check_box(group, out, n_frames)
        for other, item in group.items():
            if isinstance(item, h5py.Dataset) and other not in ("box",) and item.dtype.kind == "f":
                _check_unit(item, out)  # a time-independent element (e.g. radius) holds a quantity


def _check_observables(f, out):
    if "observables" not in f:
        return
    for name, item in f["observables"].items():
        if isinstance(item, h5py.Group):
            _check_element(f["observables"], name, out)
        else:
            _check_unit(item, out)


def violations(path):
    """Every H5MD 1.1 rule `path` breaks, one sentence each; [] if it conforms."""
    out = []
    with h5py.File(path, "r") as f:
        _check_root(f, out)
        _check_particles(f, out)
        _check_observables(f, out)
    return out
