#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Stagnation-zone angle θ straight from a grainflow sim.h5 (a factor-study tool, not the product's θ).

Windows of punch travel W (mm). In a window, a sphere is *stationary* when its displacement relative to the
punch is below f·W (f = 0.1, 0.2, 0.3 by default: the threshold scales with the punch's travel, fixed a priori).
Candidates: the spheres under the face at the window start, |x| <= D and -2D <= y - y_p <= 0 (D = half the punch
width), optionally only the front layer z < d (what the camera sees through the glass).

θ per window, two readings:
  area   tan θ = A / D², A = (stationary / candidates) × 4 D² (the region's area): a wedge of base 2D and base
         angle θ has area D² tan θ;
  flank  per column of width d across the face, the depth below the face down to which the column is stationary
         (the deepest stationary sphere reached from the face without a gap of more than 1.5 d); a fit
         depth = a − b |x| over the columns with |x| <= D gives tan θ = b.
Also per window: n_stationary, n_candidates, and the kinematics of the spheres touching the face (centre within
0.6 d of it): mean outward slip |Δx|/W (sideways displacement per punch travel) and the rise relative to the
punch Δy_rel/W.

usage: theta_from_sim.py sim.h5 [--window 0.5] [--f 0.1,0.2,0.3] [--front] [--csv out.csv] [--json out.json]
The summary (stdout, and --json) gives θ steady = the mean over the windows in the last third of the travel and
θ initial = the mean over the windows that end within the first mm.
"""
import argparse
import json
import math
import sys

import h5py
import numpy as np


def load(path):
    f = h5py.File(path, "r")
    pos = f["/particles/grains/position/value"]
    yp = f["/observables/punch_bottom_y/value"][:]
    par = f["/parameters"].attrs
    D = 0.5 * float(par["punch_width_mm"])
    scen = par["scenario"]
    scen = scen.decode() if isinstance(scen, bytes) else str(scen)
    period = float(par["box_thickness_mm"]) if "periodic_z: true" in scen else 0.0
    r = f["/particles/grains/radius"][:]
    return f, pos, yp, D, 2.0 * float(np.mean(r)), period


def windows(yp, W):
    """Frame pairs (k0, k1) whose punch travel is W (consecutive, non-overlapping)."""
    travel = yp[0] - yp  # >= 0, increasing
    out = []
    k0 = 0
    while True:
        target = travel[k0] + W
        ks = np.nonzero(travel >= target - 0.05 * W)[0]  # the last frame may end a few µm short
        if len(ks) == 0:
            break
        k1 = int(ks[0])
        out.append((k0, k1))
        k0 = k1
    return out


def flank_theta(x, depth_stat, D, d):
    """Fit depth = a - b|x| of the stationary columns; returns θ in degrees or nan."""
    edges = np.arange(-D, D + 1e-9, d)
    xs, hs = [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (x >= lo) & (x < hi)
        dep = np.sort(depth_stat[sel])  # depths below the face (>= 0) of the stationary spheres in the column
        reach = 0.0
        for v in dep:
            if v - reach > 1.5 * d:
                break
            reach = max(reach, v)
        has = len(dep) > 0 and dep[0] <= 1.5 * d
        xs.append(abs(0.5 * (lo + hi)))
        hs.append(reach if has else 0.0)
    xs, hs = np.array(xs), np.array(hs)
    if np.all(hs == 0):
        return 0.0
    b = -np.polyfit(xs, hs, 1)[0]
    return math.degrees(math.atan(max(b, 0.0)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sim")
    ap.add_argument("--window", type=float, default=0.5, help="punch travel per window, mm (default 0.5)")
    ap.add_argument("--f", default="0.1,0.2,0.3", help="stationary thresholds as fractions of the window's travel")
    ap.add_argument("--front", action="store_true", help="only the front layer (z < d)")
    ap.add_argument("--csv")
    ap.add_argument("--json")
    a = ap.parse_args()
    fs = [float(v) for v in a.f.split(",")]
    f, pos, yp, D, d, period = load(a.sim)
    rows = []
    for k0, k1 in windows(yp, a.window):
        p0 = pos[k0]
        p1 = pos[k1]
        W = yp[k0] - yp[k1]
        rel = p1 - p0
        rel[:, 1] -= yp[k1] - yp[k0]  # displacement relative to the punch
        if period > 0:  # box.periodic_z: the nearest image
            rel[:, 2] -= period * np.round(rel[:, 2] / period)
        ydep = yp[k0] - p0[:, 1]  # depth of the centre below the face, >= 0 under it
        cand = (np.abs(p0[:, 0]) <= D) & (ydep >= 0) & (ydep <= 2 * D)
        if a.front:
            cand &= p0[:, 2] < d
        nc = int(np.count_nonzero(cand))
        disp = np.linalg.norm(rel, axis=1)
        face = cand & (ydep <= 0.6 * d)
        sx = np.sign(p0[:, 0])
        row = {"k0": k0, "k1": k1, "travel_start_mm": float(yp[0] - yp[k0]), "travel_end_mm": float(yp[0] - yp[k1]),
               "window_mm": float(W), "candidates": nc, "face_spheres": int(np.count_nonzero(face)),
               "face_outward_slip_per_travel": float(np.mean(sx[face] * rel[face, 0]) / W) if np.any(face) else float("nan"),
               "face_abs_slip_per_travel": float(np.mean(np.abs(rel[face, 0])) / W) if np.any(face) else float("nan"),
               "face_rise_per_travel": float(np.mean(rel[face, 1]) / W) if np.any(face) else float("nan")}
        for fr in fs:
            st = cand & (disp < fr * W)
            ns = int(np.count_nonzero(st))
            area = (ns / nc) * 4 * D * D if nc else 0.0
            row["n_stat_f%g" % fr] = ns
            row["theta_area_f%g" % fr] = math.degrees(math.atan(area / (D * D)))
            row["theta_flank_f%g" % fr] = flank_theta(p0[st, 0], ydep[st], D, d)
        rows.append(row)
    if not rows:
        sys.exit("no window: the run's travel is shorter than --window")
    total = rows[-1]["travel_end_mm"]
    summary = {"sim": a.sim, "window_mm": a.window, "front_only": a.front, "half_width_mm": D, "travel_mm": total,
               "windows": len(rows)}
    last = [r for r in rows if r["travel_start_mm"] >= total * 2 / 3 - 1e-9] or rows[-1:]
    first = [r for r in rows if r["travel_end_mm"] <= 1.0 + 1e-9] or rows[:1]
    for key in [k for k in rows[0] if k.startswith(("theta", "n_stat", "face_"))]:
        summary[key + "_steady"] = float(np.mean([r[key] for r in last]))
        summary[key + "_initial"] = float(np.mean([r[key] for r in first]))
    if a.csv:
        with open(a.csv, "w") as out:
            keys = list(rows[0])
            out.write(",".join(keys) + "\n")
            for r in rows:
                out.write(",".join(("%.4g" % r[k]) if isinstance(r[k], float) else str(r[k]) for k in keys) + "\n")
    if a.json:
        with open(a.json, "w") as out:
            json.dump({"summary": summary, "windows": rows}, out, indent=1)
    hdr = "travel  cand  face  slip_out  rise  " + "  ".join("nst%.1f thA thF" % fr for fr in fs)
    print(hdr)
    for r in rows:
        print("%5.2f %5d %5d %8.2f %6.2f  " % (r["travel_end_mm"], r["candidates"], r["face_spheres"],
                                             r["face_outward_slip_per_travel"], r["face_rise_per_travel"]) +
              "  ".join("%4d %4.1f %4.1f" % (r["n_stat_f%g" % fr], r["theta_area_f%g" % fr], r["theta_flank_f%g" % fr])
                        for fr in fs))
    print("steady (last third): " + "  ".join("f=%g: n %.1f θarea %.1f θflank %.1f" % (
        fr, summary["n_stat_f%g_steady" % fr], summary["theta_area_f%g_steady" % fr],
        summary["theta_flank_f%g_steady" % fr]) for fr in fs) +
          "  face slip %.2f" % summary["face_outward_slip_per_travel_steady"])


if __name__ == "__main__":
    main()
