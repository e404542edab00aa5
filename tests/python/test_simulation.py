# SPDX-License-Identifier: MIT
"""grainflow.simulate, read_sim and render against `grainflow simulate` / `grainflow render` on a micro run."""
import os
import signal

import h5py
import numpy as np
import pytest

import grainflow
from conftest import MICRO_SCENARIO, run_cli

# A small camera over the micro box (12 x 10 mm): 120 x 80 px at 0.1 mm/px.
# Camera keys over the micro scenario's camera block: one image per sim.h5 frame, in the punch frame.
RENDER = {"pixel_size_mm": 0.1, "field_of_view_mm": [12, 8], "center_mm": [0, -4], "fps": 0, "frame": "punch"}


def test_simulate_equals_the_cli_and_reports_progress(micro_sim, tmp_path):
    calls = []
    summary = grainflow.simulate(MICRO_SCENARIO, tmp_path / "sim.h5", lambda done, total: calls.append((done, total)))
    ours, cli = grainflow.read_sim(tmp_path / "sim.h5"), grainflow.read_sim(micro_sim)
    assert summary["frames"] == len(ours.frame) == len(cli.frame) >= 5
    assert [done for done, _ in calls] == list(range(1, summary["frames"] + 1))
    assert all(total == summary["frames"] for _, total in calls)  # the expected count was right
    np.testing.assert_array_equal(ours.position_mm, cli.position_mm)
    np.testing.assert_array_equal(ours.velocity_mm_s, cli.velocity_mm_s)
    assert ours.info["scenario"] == cli.info["scenario"]


def test_read_sim_known_answers(micro_sim):
    """The arrays against the H5MD datasets read with h5py, and the geometry against the scenario."""
    sim = grainflow.read_sim(micro_sim)
    assert sim.info["particle_count"] == 150 and sim.position_mm.shape == (len(sim.frame), 150, 3)
    assert sim.info["punch_width_mm"] == 4 and sim.info["punch_speed_mm_s"] == 15
    np.testing.assert_array_equal(sim.radius_mm, np.full(150, 0.5))
    with h5py.File(micro_sim, "r") as f:
        np.testing.assert_array_equal(sim.position_mm, f["particles/grains/position/value"][()])
        np.testing.assert_array_equal(sim.time_s, f["particles/grains/position/time"][()])
        np.testing.assert_array_equal(sim.punch_bottom_y_mm, f["observables/punch_bottom_y/value"][()])
    # The punch moves down at 15 mm/s from y = 0 and travels 0.5 mm.
    assert sim.punch_bottom_y_mm[0] == 0
    assert sim.punch_bottom_y_mm[-1] == pytest.approx(-0.5, abs=0.03)
    slope = np.polyfit(sim.time_s, sim.punch_bottom_y_mm, 1)[0]
    assert slope == pytest.approx(-15, rel=1e-6)
    # Selections read only the frames asked for.
    last = grainflow.read_sim(micro_sim, frames=-1)
    np.testing.assert_array_equal(last.position_mm[0], sim.position_mm[-1])
    assert list(grainflow.read_sim(micro_sim, frames=slice(0, None, 2)).frame) == list(range(0, len(sim.frame), 2))
    t = sim.table(0)
    assert list(t.columns[:4]) == ["particle", "x_mm", "y_mm", "z_mm"] and np.shares_memory(t.x_mm, sim.position_mm)
    with pytest.raises(ValueError, match="outside"):
        grainflow.read_sim(micro_sim, frames=[999])


def test_a_failing_progress_callback_stops_the_run_and_restart_finishes_it(micro_sim, tmp_path):
    out = tmp_path / "stopped.h5"

    def stop_at_three(done, total):
        if done == 3:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        grainflow.simulate(MICRO_SCENARIO, out, stop_at_three)
    assert len(grainflow.read_sim(out).frame) == 3
    grainflow.simulate(MICRO_SCENARIO, out, restart=True)
    np.testing.assert_array_equal(grainflow.read_sim(out).position_mm, grainflow.read_sim(micro_sim).position_mm)


def test_ctrl_c_is_a_keyboard_interrupt_and_keeps_the_frames(tmp_path):
    out = tmp_path / "interrupted.h5"
    previous = signal.getsignal(signal.SIGINT)

    def interrupt_after_two(done, total):
        if done == 2:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        grainflow.simulate(MICRO_SCENARIO, out, interrupt_after_two)
    assert signal.getsignal(signal.SIGINT) is previous  # Python's handler is back
    assert len(grainflow.read_sim(out).frame) == 2


def test_bad_scenarios_are_value_errors_naming_the_key(tmp_path):
    bad = {**MICRO_SCENARIO, "particles": {"diameter_mm": -1, "count": 100}}
    with pytest.raises(ValueError, match="particles.diameter_mm: must be > 0"):
        grainflow.simulate(bad, tmp_path / "bad.h5")
    with pytest.raises(ValueError, match="colour"):
        grainflow.simulate({**MICRO_SCENARIO, "box": {"colour": 1}}, tmp_path / "bad.h5")
    (tmp_path / "x.h5").write_bytes(b"a finished run")
    with pytest.raises(ValueError, match="overwrite"):
        grainflow.simulate(MICRO_SCENARIO, tmp_path / "x.h5")
    assert (tmp_path / "x.h5").read_bytes() == b"a finished run"


def test_render_equals_the_cli_frames(micro_sim, tmp_path):
    r = grainflow.render(micro_sim, quiet=True, **RENDER)
    assert r.images.dtype == np.float32 and r.images.shape == (r.info["frames"], 80, 120)
    assert 0 <= r.images.min() and r.images.max() <= 1
    (tmp_path / "render.yaml").write_text("camera: { pixel_size_mm: 0.1, field_of_view_mm: [12, 8], "
                                          "center_mm: [0, -4], fps: 0, frame: punch }\n")
    run_cli("render", micro_sim, "-c", tmp_path / "render.yaml", "-o", tmp_path / "run", "--quiet")
    files = grainflow.read_frames(tmp_path / "run" / "frames").images
    assert files.shape == r.images.shape
    # The files are the images quantised to 8 bits (round to nearest).
    assert np.abs(files - r.images).max() <= 0.5 / 255 + 1e-6
    # One frame alone renders as in the sequence (its noise follows its index).
    one = grainflow.render(micro_sim, frames=[2], quiet=True, **RENDER)
    np.testing.assert_array_equal(one.images[0], r.images[2])
    assert list(one.frame) == [2]
    with pytest.raises(ValueError, match="outside"):
        grainflow.render(micro_sim, frames=[10_000], quiet=True, **RENDER)
