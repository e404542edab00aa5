# SPDX-License-Identifier: MIT
"""trackpy's own functions on grainflow's DataFrames. trackpy is not packaged in Debian 12, so this module is
skipped there (with the reason in the report); with trackpy installed it checks the results, not only that the
calls run."""
import numpy as np
import pytest

tp = pytest.importorskip("trackpy", reason="trackpy is not installed (Debian 12 has no python3-trackpy); "
                         "`pip install trackpy` runs these tests")

import grainflow  # noqa: E402  (after the skip: the module needs trackpy first)
from conftest import FRAMES, GOLDEN, SOURCE  # noqa: E402


@pytest.fixture(scope="module")
def tracks():
    return grainflow.track(FRAMES, GOLDEN / "track.yaml", quiet=True)


def test_filter_stubs_keeps_the_long_tracks(tracks):
    kept = tp.filter_stubs(tracks, threshold=8)
    lengths = tracks.groupby("particle").size()
    assert set(kept.particle.unique()) == set(lengths[lengths >= 8].index)


def test_compute_drift_is_the_mean_frame_to_frame_displacement(tracks):
    drift = tp.compute_drift(tracks)
    steps = []
    for t in range(1, 10):
        a = tracks[tracks.frame == t - 1].set_index("particle")[["x", "y"]]
        b = tracks[tracks.frame == t].set_index("particle")[["x", "y"]]
        common = a.index.intersection(b.index)
        steps.append((b.loc[common] - a.loc[common]).mean().to_numpy())
    np.testing.assert_allclose(drift[["x", "y"]].to_numpy(), np.cumsum(steps, axis=0)[-len(drift):], rtol=1e-9)


def test_emsd_of_brownian_particles_grows_with_the_lag():
    water = SOURCE / "data_samples" / "real" / "bulk_water"
    features = grainflow.batch(water, 11, invert=True, minmass=0.3)
    linked = grainflow.link(features, 5, memory=3, predictor="none")
    msd = tp.emsd(linked, mpp=1 / 2.85, fps=24)  # 2.85 px per µm, 24 fps (data_samples/real/README.md)
    assert len(msd) >= 5 and np.all(np.isfinite(msd)) and np.all(np.diff(msd.to_numpy()[:5]) > 0)


def test_annotate_draws_grainflow_features():
    import matplotlib
    matplotlib.use("Agg")
    image = grainflow.read_frames(FRAMES, first=0, last=0).images[0]
    features = grainflow.locate(image, 9)
    ax = tp.annotate(features, image)
    assert len(ax.lines) + len(ax.collections) >= 1
