# SPDX-License-Identifier: MIT
"""Shared fixtures of the Python tests: the source tree, the CLI they compare against, and its outputs on the
bundled samples (made once per session in a temporary folder)."""
import os
import pathlib
import subprocess

import pytest

import grainflow

SOURCE = pathlib.Path(os.environ.get("GRAINFLOW_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
FRAMES = SOURCE / "data_samples" / "experiment" / "frames"
GOLDEN = SOURCE / "data_samples" / "golden"

# data_samples/scenarios/micro.yaml as a dict (150 spheres, a few seconds): the CLI runs the file, Python the dict.
MICRO_YAML = SOURCE / "data_samples" / "scenarios" / "micro.yaml"
MICRO_SCENARIO = {
    "box": {"length_mm": 12, "height_mm": 10, "thickness_mm": 2},
    "punch": {"width_mm": 4, "height_mm": 6, "thickness_mm": 2, "speed_mm_s": 15, "travel_mm": 0.5},
    "particles": {"diameter_mm": 1, "count": 150},
    "time": {"step": 2.0e-3, "settle_time": 0.1},
    "solver": {"tolerance": 1.0e-3, "max_iterations": 100},
    "packing": {"target_fraction": 0.45},
    "output": {"every_steps": 50},
    "run": {"seed": 5, "threads": 1},
}


def cli_path():
    """The grainflow CLI of this build: $GRAINFLOW_CLI (set by ctest), else build/bin beside build/python."""
    if "GRAINFLOW_CLI" in os.environ:
        return pathlib.Path(os.environ["GRAINFLOW_CLI"])
    return pathlib.Path(grainflow.__file__).resolve().parents[2] / "bin" / "grainflow"


def run_cli(*args, check=True):
    """Run the CLI; returns the CompletedProcess (stdout and stderr as text)."""
    r = subprocess.run([str(cli_path()), *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"grainflow {' '.join(map(str, args))} exited {r.returncode}:\n{r.stderr}")
    return r


@pytest.fixture(scope="session")
def cli_tracks(tmp_path_factory):
    """`grainflow track` of the experiment sample with the golden config (10 frames, a 200 x 120 px ROI)."""
    out = tmp_path_factory.mktemp("cli_track") / "tracks.h5"
    run_cli("track", FRAMES, "-c", GOLDEN / "track.yaml", "-o", out, "--threads", "1", "--quiet")
    return out


@pytest.fixture(scope="session")
def micro_sim(tmp_path_factory):
    """data_samples/scenarios/micro.yaml simulated by `grainflow simulate` (the reference for the Python side)."""
    out = tmp_path_factory.mktemp("cli_sim") / "sim.h5"
    run_cli("simulate", MICRO_YAML, "-o", out, "--quiet")
    return out
