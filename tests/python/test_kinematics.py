# SPDX-License-Identifier: MIT
"""grainflow.kinematics and read_fields against `grainflow kinematics` and the committed golden fields."""
import numpy as np
import pandas as pd
import pytest

import grainflow
from conftest import GOLDEN, run_cli

CONFIG = {
    "camera": {"pixel_size_mm": 0.1, "fps": 2},
    "punch": {"speed_mm_s": 0.2, "width_mm": 15},
    "geometry": {"punch_bottom_px": [99.5, 19.5], "frame": "punch"},
    "stagnation": {"window_mm": 0.5, "windows": 2},
    "velocity": {"frame_span": 3},
}
NUMERIC = ["x", "y", "u", "v", "dudx", "dudy", "dvdx", "dvdy", "vorticity", "exx", "eyy", "exy",
           "strain_rate_invariant", "eta", "d2min"]


@pytest.fixture(scope="module")
def cli_fields(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli_kin") / "fields.h5"
    run_cli("kinematics", GOLDEN / "tracks.csv", "-c", GOLDEN / "kinematics.yaml", "-o", out, "--threads", "1",
            "--quiet")
    return grainflow.read_fields(out)


def same_fields(a, b):
    pd.testing.assert_frame_equal(a.particles, b.particles, check_exact=True)
    for name in ("theta", "vortices", "stagnation", "layers"):
        pd.testing.assert_frame_equal(getattr(a, name), getattr(b, name), check_exact=True, obj=name)


def test_kinematics_of_a_path_equals_the_cli(cli_fields):
    for config in (CONFIG, GOLDEN / "kinematics.yaml"):
        fields = grainflow.kinematics(GOLDEN / "tracks.csv", config, quiet=True, threads=1)
        same_fields(fields, cli_fields)


def test_kinematics_of_a_dataframe_equals_the_path(cli_fields):
    tracks = grainflow.read_tracks(GOLDEN / "tracks.csv", CONFIG)
    shuffled = tracks.sample(frac=1.0, random_state=3)  # row order must not matter
    particles, theta, vortices = grainflow.kinematics(shuffled, CONFIG, quiet=True, threads=1)
    pd.testing.assert_frame_equal(particles, cli_fields.particles, check_exact=True)
    pd.testing.assert_frame_equal(theta, cli_fields.theta, check_exact=True)
    pd.testing.assert_frame_equal(vortices, cli_fields.vortices, check_exact=True)


def test_read_fields_known_answers(cli_fields):
    """The CLI's fields.h5 read back against data_samples/golden/fields.csv and kinematics_summary.txt."""
    golden = pd.read_csv(GOLDEN / "fields.csv")
    p = cli_fields.particles
    assert len(p) == len(golden) == 1752
    np.testing.assert_array_equal(p.frame, golden.frame)
    np.testing.assert_array_equal(p.particle, golden.particle)
    np.testing.assert_array_equal(p.flags, golden.flags)
    np.testing.assert_array_equal(p.gradient_valid, golden.gradient_valid.astype(bool))
    assert p.gradient_valid.sum() == 1695  # "1695 with gradients" (kinematics_summary.txt)
    for c in NUMERIC:
        np.testing.assert_allclose(p[c], golden[c], rtol=1e-8, atol=1e-12, equal_nan=True, err_msg=c)
    # "stagnation zone in 2 of 2 windows, θ 20.2–21.3°": the windows' θ, and the one θ point averaging both.
    w = cli_fields.stagnation
    assert len(w) == 2 and w.valid.all()
    assert sorted(np.round(w.theta_deg, 1)) == [20.2, 21.3]
    assert len(cli_fields.theta) == 1 and cli_fields.theta.windows[0] == 2
    assert cli_fields.theta.theta_deg[0] == pytest.approx(w.theta_deg.mean())
    m = cli_fields.meta
    assert (m["position_unit"], m["velocity_unit"], m["pixel_size_mm"], m["fps"]) == ("px", "px/frame", 0.1, 2)
    row = p.dropna(subset=["u"]).iloc[0]
    assert row.u_mm_s == pytest.approx(row.u * 0.2) and row.y_mm == pytest.approx(-row.y * 0.1)


def test_kinematics_of_a_dataframe_without_attributes_warns():
    tracks = grainflow.read_tracks(GOLDEN / "tracks.csv", CONFIG)
    bare = pd.DataFrame({c: tracks[c] for c in ("frame", "particle", "x", "y")})
    with pytest.warns(grainflow.GrainflowWarning, match="pixel size"):
        grainflow.kinematics(bare, {k: v for k, v in CONFIG.items() if k != "camera"}, quiet=True)


def test_bad_kinematics_input_is_a_value_error():
    with pytest.raises(ValueError, match="window_mmm"):
        grainflow.kinematics(GOLDEN / "tracks.csv", {"stagnation": {"window_mmm": 1}})
    with pytest.raises(ValueError, match="row 1"):
        grainflow.kinematics(pd.DataFrame({"frame": [0, 0], "particle": [0, 1], "x": [1.0, np.nan],
                                           "y": [1.0, 2.0]}), CONFIG)
