# SPDX-License-Identifier: MIT
# %% [markdown]
# # grainflow from Python
# Notebook-style (each `# %%` is a cell; Jupyter, VS Code and Spyder run them as such). It tracks the bundled
# experiment-like frames, computes their kinematics, plots the stagnation-zone angle θ against the punch's
# penetration Y, then simulates a tiny punch test, opens the simulation and renders it as a camera would see it.
#
#     PYTHONPATH=build/python /usr/bin/python3 docs/examples/python_example.py [OUT_DIR]
#
# writes OUT_DIR/theta.png and OUT_DIR/simulation.png (default: ./python_example_out). CI runs it (ctest
# python_example).

# %%
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import grainflow  # noqa: E402

source = pathlib.Path(__file__).resolve().parents[2]
samples = source / "data_samples"
out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "python_example_out")
out.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Track the frames
# The same config the CLI takes (`grainflow track FRAMES -c track.yaml`), here as a dict: 30 frames of
# 540 × 240 px at 0.1 mm/px and 2 fps, balls of 10 px, a 15 mm punch at 0.2 mm/s.

# %%
track_config = {
    "camera": {"pixel_size_mm": 0.1, "fps": 2},
    "punch": {"speed_mm_s": 0.2, "width_mm": 15, "align": "none"},
    "tracking": {"diameter_px": 9},
}
tracks = grainflow.track(samples / "experiment" / "frames", track_config, quiet=True)
print(tracks.attrs["summary"])
print(tracks[["frame", "particle", "x", "y", "u", "v", "x_mm", "y_mm", "v_mm_s"]].dropna().head())

# %% [markdown]
# ## Kinematics and θ(Y)
# Where the punch is in these images comes from data_samples/experiment/run.yaml: the midpoint of its bottom
# face at (269.5, 19.5) px. One θ point per 0.5 mm of punch travel.

# %%
kinematics_config = {
    **track_config,
    "geometry": {"punch_bottom_px": [269.5, 19.5], "frame": "punch"},
    "stagnation": {"window_mm": 0.5},
    "velocity": {"frame_span": 3},
}
particles, theta, vortices = grainflow.kinematics(tracks, kinematics_config, quiet=True)
print(theta)
fig, ax = plt.subplots(figsize=(5, 3.5))
ax.errorbar(theta.penetration_mm, theta.theta_deg, yerr=theta.theta_std_deg, marker="o", capsize=3)
ax.set_xlabel("punch penetration Y (mm)")
ax.set_ylabel("stagnation-zone angle θ (°)")
ax.set_title("experiment sample")
fig.tight_layout()
fig.savefig(out / "theta.png", dpi=100)
print("wrote", out / "theta.png")

# %% [markdown]
# ## Simulate, open and render
# A micro punch test (data_samples/scenarios/micro.yaml: 150 spheres of 1 mm in a 12 × 10 × 2 mm box, 0.5 mm of
# travel; a few seconds). A scenario can also be a dict of the same blocks. The progress callback gets
# (frames written, frames expected).

# %%
summary = grainflow.simulate(samples / "scenarios" / "micro.yaml", out / "sim.h5",
                             lambda done, total: print(f"frame {done}/{total}"), overwrite=True, quiet=True)
sim = grainflow.read_sim(out / "sim.h5")
print(sim, f"packing fraction {summary['packing_fraction']:.3f}")
last = sim.table(-1)
print(last.describe().loc[["min", "max"], ["x_mm", "y_mm", "z_mm"]])

frames = grainflow.render(out / "sim.h5", pixel_size_mm=0.05, field_of_view_mm=[12, 8], center_mm=[0, -4],
                          frames=[0], quiet=True)
fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5))
front = last[last.z_mm < 1.0]
a.scatter(front.x_mm, front.y_mm, s=8, c=np.hypot(front.vx_mm_s, front.vy_mm_s), cmap="viridis")
half_width = 0.5 * sim.info["punch_width_mm"]
a.fill_between([-half_width, half_width], sim.punch_bottom_y_mm[-1], 0.5, color="0.6", label="punch")
a.legend(loc="lower right")
a.set_aspect("equal")
a.set_xlabel("x (mm)")
a.set_ylabel("y (mm)")
a.set_title("spheres at the glass, last frame (colour: |v|)")
b.imshow(frames.images[0], cmap="gray", vmin=0, vmax=1)
b.set_title("rendered camera frame 0")
fig.tight_layout()
fig.savefig(out / "simulation.png", dpi=100)
print("wrote", out / "simulation.png")
