# SPDX-License-Identifier: MIT
"""grainflow's tracking functions against the CLI on the bundled frames: same frame and keys, same bits."""
import pathlib

import numpy as np
import pandas as pd
import pytest

import grainflow
from conftest import FRAMES, GOLDEN, run_cli

# data_samples/golden/track.yaml as a dict: the same keys the CLI reads from the file.
GOLDEN_CONFIG = {
    "camera": {"pixel_size_mm": 0.1, "fps": 2},
    "punch": {"speed_mm_s": 0.2, "width_mm": 15, "align": "none"},
    "tracking": {"diameter_px": 9},
    "input": {"last": 9, "roi": [170, 0, 200, 120]},
    "velocity": {"frame_span": 3},
}
ROI = GOLDEN_CONFIG["input"]["roi"]
DETECTION = ["x", "y", "mass", "size", "ecc", "signal", "raw_mass", "ep"]


def by_position(df):
    return df.sort_values(["x", "y"]).reset_index(drop=True)


@pytest.fixture(scope="module")
def cli_table(cli_tracks):
    return grainflow.read_tracks(cli_tracks)


@pytest.mark.parametrize("frame", [0, 4, 9])
def test_locate_is_bit_identical_to_the_cli(cli_table, frame):
    image = grainflow.read_frames(FRAMES, first=frame, last=frame, roi=ROI).images[0]
    assert image.dtype == np.float32 and image.shape == (120, 200)
    ours = by_position(grainflow.locate(image, 9, frame=frame))
    cli = by_position(cli_table[cli_table.frame == frame])
    assert len(ours) == len(cli) > 100
    for c in DETECTION:
        np.testing.assert_array_equal(ours[c].to_numpy(), cli[c].to_numpy(), err_msg=c)
    assert (ours.frame == frame).all()


def test_locate_on_uint8_pixels_decoded_elsewhere_matches_the_cli(cli_table):
    """The PNG decoded by matplotlib (not grainflow) and passed as uint8 converts as grainflow's reader does."""
    import matplotlib.image
    rgba = matplotlib.image.imread(FRAMES / "frame_0000.png")
    grey = rgba if rgba.ndim == 2 else rgba[..., 0]
    pixels = np.round(grey * 255).astype(np.uint8)[ROI[1]:ROI[1] + ROI[3], ROI[0]:ROI[0] + ROI[2]]
    ours = by_position(grainflow.locate(pixels, 9))
    cli = by_position(cli_table[cli_table.frame == 0])
    np.testing.assert_array_equal(ours[["x", "y"]].to_numpy(), cli[["x", "y"]].to_numpy())


def test_locate_takes_a_non_contiguous_view_and_float64():
    image = grainflow.read_frames(FRAMES, first=2, last=2).images[0]
    view = image[ROI[1]:ROI[1] + ROI[3], ROI[0]:ROI[0] + ROI[2]]  # rows with a stride of the full frame
    a = grainflow.locate(view, 9)
    b = grainflow.locate(np.ascontiguousarray(view).astype(np.float64), 9)
    np.testing.assert_array_equal(a[["x", "y", "mass"]].to_numpy(), b[["x", "y", "mass"]].to_numpy())


def test_batch_and_link_rebuild_the_cli_tracks(cli_table):
    features = grainflow.batch(FRAMES, config=GOLDEN_CONFIG)
    assert sorted(features.frame.unique()) == list(range(10))
    linked = grainflow.link(features, 6, memory=3)
    assert "particle" not in features and linked.particle.dtype == np.int64
    cols = ["frame", "particle", "x", "y"]
    ours = linked[cols].sort_values(["frame", "particle"]).reset_index(drop=True)
    cli = cli_table[cols].reset_index(drop=True)
    pd.testing.assert_frame_equal(ours, cli, check_exact=True)


def test_batch_of_arrays_equals_batch_of_the_path():
    frames = grainflow.read_frames(FRAMES, last=2, roi=ROI)
    from_arrays = grainflow.batch(frames.images, 9)
    from_path = grainflow.batch(FRAMES, 9, config={"input": {"last": 2, "roi": ROI}})
    pd.testing.assert_frame_equal(from_arrays, from_path, check_exact=True)


def test_track_equals_the_cli_file(cli_tracks, cli_table):
    for config in (GOLDEN_CONFIG, GOLDEN / "track.yaml"):
        ours = grainflow.track(FRAMES, config, quiet=True, threads=1)
        pd.testing.assert_frame_equal(ours, cli_table, check_exact=True)
    assert ours.attrs["pixel_size_mm"] == 0.1 and ours.attrs["fps"] == 2
    assert ours.attrs["summary"].startswith("10 frames")


def test_read_tracks_known_answers(cli_tracks, cli_table):
    """tracks.h5 from the CLI against the committed golden CSV, and the unit columns against the definitions."""
    golden = grainflow.read_tracks(GOLDEN / "tracks.csv", {"camera": {"pixel_size_mm": 0.1, "fps": 2}})
    assert len(golden) == len(cli_table) == 1752
    np.testing.assert_array_equal(golden.frame, cli_table.frame)
    np.testing.assert_array_equal(golden.particle, cli_table.particle)
    np.testing.assert_allclose(golden[["x", "y"]], cli_table[["x", "y"]], rtol=0, atol=1e-5)
    row = cli_table.dropna(subset=["u"]).iloc[0]
    assert row.x_mm == pytest.approx(row.x * 0.1) and row.y_mm == pytest.approx(-row.y * 0.1)
    assert row.u_mm_s == pytest.approx(row.u * 0.1 * 2) and row.v_mm_s == pytest.approx(-row.v * 0.1 * 2)
    shifted = grainflow.read_tracks(cli_tracks, origin_px=(99.5, 19.5))
    assert shifted.x_mm.iloc[0] == pytest.approx((cli_table.x.iloc[0] - 99.5) * 0.1)
    assert shifted.y_mm.iloc[0] == pytest.approx((19.5 - cli_table.y.iloc[0]) * 0.1)


def test_a_csv_without_camera_warns_as_the_cli_does():
    with pytest.warns(grainflow.GrainflowWarning, match="camera.pixel_size_mm = 0.06"):
        grainflow.read_tracks(GOLDEN / "tracks.csv")


def test_tables_come_from_cpp_without_a_copy():
    image = grainflow.read_frames(FRAMES, first=0, last=0, roi=ROI).images[0]
    raw = grainflow._core.locate(image, {"tracking": {"diameter_px": 9}}, 16)
    df = grainflow._tables.frame_of({k: v for k, v in raw.items() if k != "per_frame"}, [])
    assert np.shares_memory(df["x"].to_numpy(), raw["x"])
    assert not raw["x"].flags.owndata  # the array's memory is the C++ vector's


def test_a_bad_key_is_a_value_error_naming_it_with_the_cli_message(tmp_path):
    image = np.zeros((40, 40), np.float32)
    with pytest.raises(ValueError, match="diameterr"):
        grainflow.locate(image, 9, diameterr=3)
    with pytest.raises(ValueError, match="diameter_px"):
        grainflow.locate(image, 8)  # even
    with pytest.raises(ValueError) as err:
        grainflow.track(FRAMES, {"tracking": {"minmas": 1}}, quiet=True)
    (tmp_path / "bad.yaml").write_text("tracking: { minmas: 1 }\n")
    cli = run_cli("track", FRAMES, "-c", tmp_path / "bad.yaml", "-o", tmp_path / "t.h5", check=False)
    assert cli.returncode == 2
    # Same text after the location (file:line for the CLI, the dict's JSON line for Python).
    ours = str(err.value).split(": ", 1)[1]
    assert "minmas" in ours and ours in cli.stderr


def test_bad_input_is_a_value_error_naming_the_file(tmp_path):
    with pytest.raises(ValueError, match="no_such_folder"):
        grainflow.track(tmp_path / "no_such_folder", quiet=True)
    with pytest.raises(ValueError, match="'x'"):
        grainflow.link(pd.DataFrame({"frame": [0], "y": [1.0]}), 5)
    with pytest.raises(ValueError, match="2D"):
        grainflow.locate(np.zeros((3, 4, 4)), 9)


def test_read_frames_selects_as_the_input_block_does():
    f = grainflow.read_frames(FRAMES, first=3, last=9, step=3, roi=ROI)
    assert f.images.shape == (3, 120, 200) and list(f.index) == [3, 6, 9]
    assert [pathlib.Path(n).name for n in f.names] == ["frame_0003.png", "frame_0006.png", "frame_0009.png"]
    whole = grainflow.read_frames(FRAMES, first=6, last=6).images[0]
    np.testing.assert_array_equal(f.images[1], whole[ROI[1]:ROI[1] + ROI[3], ROI[0]:ROI[0] + ROI[2]])
    with pytest.raises(ValueError, match="input.step"):
        grainflow.read_frames(FRAMES, step=0)


def test_keyword_keys_merge_into_a_dict_config_but_not_into_a_file():
    a = grainflow.batch(FRAMES, config={"tracking": {"diameter_px": 7}, "input": {"last": 0}}, diameter_px=9)
    b = grainflow.batch(FRAMES, 9, config={"input": {"last": 0}})
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    with pytest.raises(ValueError, match="keyword keys are not merged"):
        grainflow.batch(FRAMES, 9, config=GOLDEN / "track.yaml")
