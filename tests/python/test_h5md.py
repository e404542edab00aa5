# SPDX-License-Identifier: MIT
"""sim.h5 against H5MD 1.1 (h5md_rules.py), its author, and MDAnalysis's H5MD reader on it (dt, box, units)."""
import os
import pwd
import shutil

import h5py
import numpy as np
import pytest

import h5md_rules
from conftest import MICRO_YAML, run_cli


def test_sim_h5_follows_h5md_1_1(micro_sim):
    assert h5md_rules.violations(micro_sim) == []
    with h5py.File(micro_sim, "r") as f:
        box = f["particles/grains/box"]
        assert box.attrs["dimension"] == 3 and np.ndim(box.attrs["dimension"]) == 0
        assert [b.decode() for b in box.attrs["boundary"]] == ["none", "none", "none"]
        # The micro box is 12 x 10 x 2 mm, in every frame.
        edges = box["edges/value"][()]
        assert edges.shape == (f["particles/grains/position/value"].shape[0], 3, 3)
        np.testing.assert_array_equal(edges, np.tile(np.diag([12.0, 10.0, 2.0]), (edges.shape[0], 1, 1)))
        units = {p: f[p].attrs["unit"].decode() for p in ("particles/grains/position/value",
                                                          "particles/grains/velocity/value",
                                                          "particles/grains/position/time",
                                                          "particles/grains/radius",
                                                          "observables/punch_bottom_y/value",
                                                          "observables/punch_force/value")}
        assert units == {"particles/grains/position/value": "mm", "particles/grains/velocity/value": "mm s-1",
                         "particles/grains/position/time": "s", "particles/grains/radius": "mm",
                         "observables/punch_bottom_y/value": "mm", "observables/punch_force/value": "N"}
        # output.every_steps = 50 steps of 2 ms (micro.yaml, rescale paper: the physical step is what is stored).
        params = f["parameters"].attrs
        interval = params["output_every_steps"] * params["dt_sim"] / params["time_per_s"]
        np.testing.assert_array_equal(f["observables/dt/value"][()], interval)


def test_the_rules_catch_the_old_layout(micro_sim, tmp_path):
    """The checks fail on what the issue listed: a (1,)-shaped dimension, variable-length strings, no units."""
    old = tmp_path / "old.h5"
    shutil.copy(micro_sim, old)
    with h5py.File(old, "r+") as f:
        box = f["particles/grains/box"]
        del box.attrs["dimension"]
        box.attrs.create("dimension", [3], dtype="i4")
        del box.attrs["boundary"]
        box.attrs["boundary"] = ["none", "none", "none"]  # h5py writes variable-length strings
        del f["particles/grains/position/value"].attrs["unit"]
        del f["h5md/author"].attrs["name"]
        f["h5md/author"].attrs["name"] = "grainflow"
    found = "\n".join(h5md_rules.violations(old))
    assert "/particles/grains/box@dimension must have shape () (a scalar), it has (1,)" in found
    assert "/particles/grains/box@boundary must be a fixed-length string" in found
    assert "/particles/grains/position/value@unit is missing" in found
    assert "/h5md/author@name must be a fixed-length string" in found
    # grainflow still reads the old layout (variable-length strings, no units).
    import grainflow

    assert grainflow.read_sim(old).position_mm.shape[1] == 150


def _user_name():
    entry = pwd.getpwuid(os.getuid())
    return entry.pw_gecos.split(",")[0] or entry.pw_name


def test_author_is_the_user_or_the_scenario_key(micro_sim, tmp_path):
    with h5py.File(micro_sim, "r") as f:
        name = f["h5md/author"].attrs["name"].decode()
    assert name == _user_name() and name != "grainflow"
    yaml = MICRO_YAML.read_text().replace("every_steps: 50", "every_steps: 50, author: Ada Lovelace", 1)
    assert "author: Ada Lovelace" in yaml
    (tmp_path / "s.yaml").write_text(yaml)
    run_cli("simulate", tmp_path / "s.yaml", "-o", tmp_path / "sim.h5", "--quiet")
    with h5py.File(tmp_path / "sim.h5", "r") as f:
        assert f["h5md/author"].attrs["name"].decode() == "Ada Lovelace"


def mdanalysis_universe(path):
    """The shortest recipe MDAnalysis 2.4's H5MD reader allows (docs/nscd.md, "sim.h5 in MDAnalysis")."""
    import MDAnalysis as mda
    from MDAnalysis.coordinates.H5MD import H5MDReader

    # MDAnalysis knows no mm, and h5py gives it H5MD's fixed-length strings as bytes: register the names as the
    # file holds them, and keep the file's units.
    H5MDReader._unit_translation["time"][b"s"] = "s"
    H5MDReader._unit_translation["length"][b"mm"] = "mm"
    H5MDReader._unit_translation["velocity"][b"mm s-1"] = "mm/s"
    with h5py.File(path, "r") as f:
        n = f["particles/grains/position/value"].shape[1]
    u = mda.Universe.empty(n, trajectory=False)
    u.load_new(str(path), format="H5MD", convert_units=False)
    return u


def test_mdanalysis_reads_dt_box_and_positions(micro_sim):
    mda = pytest.importorskip("MDAnalysis", reason="MDAnalysis is not installed (Debian: python3-mdanalysis)")
    import warnings

    warnings.simplefilter("ignore", DeprecationWarning)
    u = mdanalysis_universe(micro_sim)
    traj = u.trajectory
    with h5py.File(micro_sim, "r") as f:
        times = f["particles/grains/position/time"][()]
        pos = f["particles/grains/position/value"][()]
    assert traj.n_frames == len(times) >= 5
    assert traj.units["length"] == "mm" and traj.units["time"] == "s"
    # dt: the frame interval in seconds, 50 steps of the micro scenario (not MDAnalysis's 1 ps default).
    assert traj.dt == pytest.approx(times[2] - times[1], rel=1e-9)
    for ts in traj:
        np.testing.assert_array_equal(ts.dimensions, [12, 10, 2, 90, 90, 90])
        assert ts.time == times[ts.frame]
        np.testing.assert_array_equal(ts.positions, pos[ts.frame].astype(np.float32))
    # Without the recipe, MDAnalysis refuses the units by name: the reason the recipe exists.
    for kind, name in (("time", b"s"), ("length", b"mm"), ("velocity", b"mm s-1")):
        del mda.coordinates.H5MD.H5MDReader._unit_translation[kind][name]
    with pytest.raises(RuntimeError, match="time unit 'b's'' is not recognized"):
        mda.coordinates.H5MD.H5MDReader(str(micro_sim), convert_units=False)
