# SPDX-License-Identifier: MIT
"""A foreign simulation (the committed LIGGGHTS dump, data_samples/liggghts) through grainflow.kinematics: the
mapping given as a dict of the `foreign` block, the result equal to `grainflow kinematics` on the same file."""
import numpy as np

import grainflow
from conftest import SOURCE, run_cli

LIGGGHTS = SOURCE / "data_samples" / "liggghts"
MAPPING = {"foreign": {"length_unit": "m", "timestep": 1.0e-5, "punch": "type", "punch_type": 2},
           "stagnation": {"window_mm": 1.0}}  # as foreign.yaml: the punch travels 0.5 mm per dump


def test_kinematics_of_a_liggghts_dump_equals_the_cli(tmp_path):
    run_cli("kinematics", LIGGGHTS / "punch.dump", "-c", LIGGGHTS / "foreign.yaml", "-o", tmp_path / "f.h5", "--quiet")
    cli = grainflow.read_fields(tmp_path / "f.h5")
    ours = grainflow.kinematics(str(LIGGGHTS / "punch.dump"), config=MAPPING, quiet=True, threads=1)
    particles, _, _ = ours
    assert len(particles) == len(cli.particles) > 0
    for column in ("x", "y", "u", "v", "dudx", "dudy", "dvdx", "dvdy", "vorticity"):
        np.testing.assert_array_equal(particles[column].to_numpy(), cli.particles[column].to_numpy())
    # mm and mm/s: the box is 16 mm wide (x within ±8 mm), the punch moves at 50 mm/s (its mean over the frames).
    assert particles["x"].abs().max() <= 8.0
    assert abs(ours.meta["punch_speed_mm_s"] - 50.0) < 1e-4
