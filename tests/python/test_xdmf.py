# SPDX-License-Identifier: MIT
"""The --xdmf sidecar is XDMF 3 (issue 14, point 5): meshio's XDMF time-series reader, the reader ParaView's
users script with, opens it and gets every frame's time, positions and velocities as grainflow's own reader
gives them."""
import numpy as np
import pytest

import grainflow
from conftest import MICRO_YAML, run_cli


def test_meshio_reads_every_frame_of_the_sidecar(tmp_path):
    meshio = pytest.importorskip("meshio", reason="meshio is not installed (Debian: python3-meshio)")
    sim_h5 = tmp_path / "sim.h5"
    run_cli("simulate", MICRO_YAML, "-o", sim_h5, "--xdmf", "--quiet")
    ours = grainflow.read_sim(sim_h5)
    with meshio.xdmf.TimeSeriesReader(str(tmp_path / "sim.xdmf")) as reader:
        points, _ = reader.read_points_cells()
        assert reader.num_steps == len(ours.frame) >= 5
        np.testing.assert_array_equal(points, ours.position_mm[0])  # the grid's geometry: frame 0
        for k in range(reader.num_steps):
            t, point_data, _ = reader.read_data(k)
            assert t == pytest.approx(ours.time_s[k], rel=0, abs=1e-12)
            # meshio has no time-varying geometry: the frame's positions come as point data
            position = next(v for name, v in point_data.items() if "position" in name.lower())
            velocity = next(v for name, v in point_data.items() if "velocity" in name.lower())
            np.testing.assert_array_equal(position, ours.position_mm[k])
            np.testing.assert_array_equal(velocity, ours.velocity_mm_s[k])
