# SPDX-License-Identifier: MIT
"""A running `grainflow simulate` watched from Python (issue 13, point 6): h5py with swmr=True and grainflow.read_sim
read sim.h5 while it is written, see the frame count grow and every frame as in the finished file; after a kill -9
both read every flushed frame. The known answer is a complete run of the same scenario (one thread: deterministic)."""
import os
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

import grainflow
from conftest import SOURCE, cli_path, run_cli

WATCH_YAML = SOURCE / "data_samples" / "scenarios" / "watch.yaml"  # about 300 frames in a few seconds
POSITION = "particles/grains/position/value"


@pytest.fixture(scope="module")
def watch_run(tmp_path_factory):
    """The scenario file and its complete run (the reference frames)."""
    d = tmp_path_factory.mktemp("watch")
    run_cli("simulate", WATCH_YAML, "-o", d / "reference.h5", "--quiet", "--threads", "1")
    with h5py.File(d / "reference.h5", "r") as f:
        reference = f[POSITION][()]
    assert len(reference) > 100
    return WATCH_YAML, reference


def start(yaml, sim):
    return subprocess.Popen([str(cli_path()), "simulate", str(yaml), "-o", str(sim), "--overwrite", "--quiet",
                             "--threads", "1"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def swmr_positions(sim):
    """Every frame h5py sees now as a SWMR reader; None before the file holds one."""
    try:
        with h5py.File(sim, "r", swmr=True) as f:
            return f[POSITION][()] if POSITION in f and len(f[POSITION]) else None
    except (OSError, KeyError):  # not created yet, or its header not yet complete
        return None


def test_h5py_and_read_sim_watch_a_running_simulation(watch_run, tmp_path):
    yaml, reference = watch_run
    sim = tmp_path / "sim.h5"
    proc = start(yaml, sim)
    counts, read_sim_counts = [], []
    while proc.poll() is None:
        seen = swmr_positions(sim)
        if seen is not None:
            # A plain open is refused while the writer runs (libhdf5's "file is already open for write").
            np.testing.assert_array_equal(seen, reference[: len(seen)])
            if not counts or len(seen) > counts[-1]:
                counts.append(len(seen))
            if len(read_sim_counts) < 3:  # grainflow's own reader (core's SimReader) on the running file
                try:
                    ours = grainflow.read_sim(sim)
                except ValueError:
                    ours = None
                if ours is not None and len(ours.frame):
                    np.testing.assert_array_equal(ours.position_mm, reference[: len(ours.frame)])
                    read_sim_counts.append(len(ours.frame))
        time.sleep(0.02)
    assert proc.returncode == 0
    assert len(counts) >= 3 and counts[0] < len(reference), counts
    assert len(read_sim_counts) >= 2 and read_sim_counts[0] < len(reference), read_sim_counts
    with h5py.File(sim, "r") as f:  # closed cleanly: a plain open works again
        np.testing.assert_array_equal(f[POSITION][()], reference)


def test_after_kill_9_every_flushed_frame_reads(watch_run, tmp_path):
    yaml, reference = watch_run
    sim = tmp_path / "sim.h5"
    proc = start(yaml, sim)
    seen = 0
    while proc.poll() is None and seen < len(reference) // 3:
        frames = swmr_positions(sim)
        seen = 0 if frames is None else len(frames)
        time.sleep(0.005)
    assert proc.poll() is None, "the run ended before a third of its frames were seen"
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    with h5py.File(sim, "r", swmr=True) as f:
        kept = f[POSITION][()]
    assert seen <= len(kept) < len(reference)
    np.testing.assert_array_equal(kept, reference[: len(kept)])
    ours = grainflow.read_sim(sim)
    np.testing.assert_array_equal(ours.position_mm, kept)
    # The file still says "open for writing": libhdf5 refuses a plain open (h5clear -s, or --restart, clears it).
    with pytest.raises(OSError, match="already open for write"):
        h5py.File(sim, "r")
