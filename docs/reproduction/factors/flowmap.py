#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# flowmap.py sim.h5 out.png [travel0 travel1] [--front]: displacement relative to the punch over a travel window,
# spheres coloured by |Δ|/W, arrows; the punch face drawn.
import sys
import h5py, numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

f = h5py.File(sys.argv[1], "r")
pos = f["/particles/grains/position/value"]
yp = f["/observables/punch_bottom_y/value"][:]
D = 0.5 * float(f["/parameters"].attrs["punch_width_mm"])
travel = yp[0] - yp
t0 = float(sys.argv[3]) if len(sys.argv) > 4 else travel[-1] - 1.0
t1 = float(sys.argv[4]) if len(sys.argv) > 4 else travel[-1]
k0 = int(np.argmin(np.abs(travel - t0)))
k1 = int(np.argmin(np.abs(travel - t1)))
W = travel[k1] - travel[k0]
p0, p1 = pos[k0], pos[k1]
rel = p1 - p0
rel[:, 1] -= yp[k1] - yp[k0]
front = "--front" in sys.argv
sel = p0[:, 2] < 1.0 if front else np.ones(len(p0), bool)
x, y = p0[sel, 0], p0[sel, 1] - yp[k0]
s = np.linalg.norm(rel[sel], axis=1) / W
fig, ax = plt.subplots(figsize=(12, 7))
sc = ax.scatter(x, y, c=np.minimum(s, 1.2), s=12, cmap="viridis_r", vmin=0, vmax=1.2)
q = np.abs(x) < 3 * D
ax.quiver(x[q], y[q], rel[sel][q, 0] / W, rel[sel][q, 1] / W, angles="xy", scale_units="xy", scale=1.0, width=0.0015)
ax.plot([-D, D], [0, 0], "r-", lw=3)
ax.set_aspect("equal")
ax.set_xlim(-3 * D, 3 * D)
ax.set_ylim(-3 * D, 1)
plt.colorbar(sc, label="|Δ rel. punch| / W")
ax.set_title("%s travel %.2f–%.2f mm (y relative to the face)" % (sys.argv[1], travel[k0], travel[k1]))
fig.savefig(sys.argv[2], dpi=55)
