# SPDX-License-Identifier: MIT
"""trackpy's side of tools/bench_vs_trackpy.sh: the whole job a trackpy user runs on one of the
`bench_track_job --make` inputs (decode every frame, `tp.batch`, `tp.link`), with numba, timed by part.

    bench_vs_trackpy.py INPUT PROCESSES OUT.npz   (INPUT: a folder of PNG/TIFF frames or a video file)
    bench_vs_trackpy.py --summary DIR             (the tables of a tools/bench_vs_trackpy.sh run in DIR)

trackpy comes from the user's installation (PYTHONPATH or pip); no trackpy code is in this repository.
Prints one JSON line on stdout: CPU seconds (this process + its pool workers) of import, numba warm-up,
decode, locate (tp.batch) and link (tp.link), wall seconds of the same, and the feature/track counts.
Writes frame, x, y, particle of the linked features to OUT.npz, for the comparison with grainflow's tracks.
Exit 2 with a message when trackpy cannot be imported or the input cannot be decoded.

Parameters (the mapping of grainflow's job.yaml, `tracking: {diameter_px: 17}` with the linking defaults;
docs/BENCHMARKS.md): diameter 17, separation 12 (grainflow's default 0.7 x 17 = 11.9 px), minmass 1.5 x the
full scale of the file (grainflow's mass is trackpy's / full scale; 1.5 lies between the phantoms' <= 0.2 and
the balls' >= 4, as in /work/shared/peers.md), search_range 6 px and memory 3 (grainflow's linking defaults;
trackpy has no equivalent of grainflow's neighbour predictor, so none is used).
"""
import json
import os
import resource
import sys
import time

DIAMETER_PX = 17
SEPARATION_PX = 12
MINMASS_FULL_SCALES = 1.5
SEARCH_RANGE_PX = 6
MEMORY_FRAMES = 3


def fail(message):
    print(f"bench_vs_trackpy.py: {message}", file=sys.stderr)
    sys.exit(2)


def cpu_s():
    """CPU seconds (user + sys) of this process and of its reaped children (the tp.batch pool)."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def decode_folder(folder):
    """Every frame of a folder, name order, as uint8/uint16 arrays (PIL: what imageio, and so pims, uses
    for PNG; pims is not packaged in Debian 12)."""
    import numpy as np
    from PIL import Image
    names = sorted(n for n in os.listdir(folder) if n.lower().endswith((".png", ".tif", ".tiff")))
    if not names:
        fail(f"{folder}: no .png/.tif frames in it; make them with build/bin/bench_track_job --make DIR")
    return [np.asarray(Image.open(os.path.join(folder, n))) for n in names]


def decode_video(path):
    """Every frame of a video as uint8 grey (OpenCV's VideoCapture; pims' PyAV reader is not in Debian)."""
    import cv2
    cap = cv2.VideoCapture(path)
    if not cap.isOpened():
        fail(f"{path}: OpenCV cannot open it (python3-opencv installed?)")
    frames = []
    while True:
        ok, bgr = cap.read()
        if not ok:
            break
        frames.append(cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY))
    if not frames:
        fail(f"{path}: no frame decoded")
    return frames


def warm_up(tp, frame, minmass):
    """Compiles trackpy's numba kernels for this dtype before the pool forks (the workers inherit them),
    and links a small crowded set so that the numba subnet linker is compiled too."""
    import numpy as np
    tp.locate(frame[:200, :200], DIAMETER_PX, minmass=minmass, separation=SEPARATION_PX, engine="numba")
    import pandas as pd
    # Squares of 4 points 2 px apart, 20 px from each other, moved by 0.5 px: 4 x 4 subnets.
    g = np.array([[y + dy, x + dx] for y in range(0, 60, 20) for x in range(0, 60, 20)
                  for dy in (0, 2) for dx in (0, 2)], float)
    df = pd.DataFrame({"y": np.r_[g[:, 0], g[:, 0] + 0.5], "x": np.r_[g[:, 1], g[:, 1] + 0.5],
                       "frame": np.r_[np.zeros(len(g)), np.ones(len(g))]})
    tp.link(df, 3.0, memory=MEMORY_FRAMES)


def summary(out):
    """The tables of a tools/bench_vs_trackpy.sh run in OUT: medians over the rounds of OUT/times."""
    import statistics as st

    rows = {}
    for line in open(f"{out}/times"):
        who, inp, thr, wall, user, sysc, extra = line.split()
        rec = {"wall": float(wall), "cpu": float(user) + float(sysc)}
        if who == "trackpy":
            j = json.loads(extra)
            rec["steady"] = j["cpu"]["decode"] + j["cpu"]["locate"] + j["cpu"]["link"]
            rec["json"] = j
        rows.setdefault((who, inp, thr), []).append(rec)

    def med(who, inp, thr, key):
        return st.median(r[key] for r in rows[(who, inp, thr)])

    names = {"png8": "8-bit PNG", "tif16": "16-bit TIFF", "mjpeg.avi": "MJPEG .avi"}
    print("| input | threads / processes | grainflow CPU s | trackpy CPU s | CPU ratio | trackpy steady CPU s | "
          "ratio to steady | grainflow wall s | trackpy wall s | grainflow frames/s | trackpy frames/s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for inp in names:
        for thr in ("1", "2"):
            gc, tc, ts = med("grainflow", inp, thr, "cpu"), med("trackpy", inp, thr, "cpu"), med("trackpy", inp, thr, "steady")
            gw, tw = med("grainflow", inp, thr, "wall"), med("trackpy", inp, thr, "wall")
            print(f"| {names[inp]} | {thr} | {gc:.2f} | {tc:.2f} | {tc / gc:.1f}x | {ts:.2f} | {ts / gc:.1f}x | "
                  f"{gw:.2f} | {tw:.2f} | {20 / gw:.1f} | {20 / tw:.1f} |")

    print("\ntrackpy's CPU by part (medians, s; 1 process): import, numba warm-up, decode, tp.batch, tp.link")
    for inp in names:
        parts = {k: st.median(r["json"]["cpu"][k] for r in rows[("trackpy", inp, "1")])
                 for k in ("import", "warm_up", "decode", "locate", "link")}
        print(f"  {names[inp]}: " + ", ".join(f"{k} {v:.2f}" for k, v in parts.items()))

    agreement(out)


def agreement(out):
    """How far the two agree on the last round's 1-thread outputs: each side's features that have one of the
    other's within 1.5 px in the same frame (the generator's truth is not written by bench_track_job)."""
    import numpy as np
    from scipy.spatial import cKDTree
    import grainflow
    names = {"png8": "8-bit PNG", "tif16": "16-bit TIFF", "mjpeg.avi": "MJPEG .avi"}
    print("\nAgreement (last round, 1 thread / 1 process): features, tracks, and the share of each side's "
          "features with one of the other's within 1.5 px in the same frame")
    for inp in names:
        g = grainflow.read_tracks(f"{out}/gf-{inp}-1.h5")
        t = np.load(f"{out}/tp-{inp}-1.npz")
        matched_g = matched_t = 0
        for f in np.unique(g["frame"]):
            gp = g.loc[g["frame"] == f, ["x", "y"]].to_numpy()
            sel = t["frame"] == f
            tpp = np.c_[t["x"][sel], t["y"][sel]]
            if len(gp) and len(tpp):
                matched_g += int((cKDTree(tpp).query(gp)[0] <= 1.5).sum())
                matched_t += int((cKDTree(gp).query(tpp)[0] <= 1.5).sum())
        print(f"  {names[inp]}: grainflow {len(g)} features, {g['particle'].nunique()} tracks; trackpy "
              f"{len(t['x'])} features, {len(np.unique(t['particle']))} tracks; grainflow's found by trackpy "
              f"{matched_g / len(g):.5f} ({len(g) - matched_g} not), trackpy's found by grainflow "
              f"{matched_t / len(t['x']):.5f} ({len(t['x']) - matched_t} not)")


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "--summary":
        return summary(sys.argv[2])
    if len(sys.argv) != 4:
        fail("usage: bench_vs_trackpy.py INPUT PROCESSES OUT.npz | --summary DIR")
    src, processes, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    t0, c0 = time.perf_counter(), cpu_s()
    try:
        import trackpy as tp
        import trackpy.try_numba
    except ImportError as e:
        fail(f"cannot import trackpy ({e}): install it (`pip install trackpy`, with numba) or put a trackpy "
             "source tree on PYTHONPATH")
    import numpy as np
    tp.quiet()
    t1, c1 = time.perf_counter(), cpu_s()
    frames = decode_folder(src) if os.path.isdir(src) else decode_video(src)
    t2, c2 = time.perf_counter(), cpu_s()
    minmass = MINMASS_FULL_SCALES * np.iinfo(frames[0].dtype).max
    warm_up(tp, frames[0], minmass)
    t3, c3 = time.perf_counter(), cpu_s()
    features = tp.batch(frames, DIAMETER_PX, minmass=minmass, separation=SEPARATION_PX, engine="numba",
                        processes=processes)
    t4, c4 = time.perf_counter(), cpu_s()
    tracks = tp.link(features, SEARCH_RANGE_PX, memory=MEMORY_FRAMES)
    t5, c5 = time.perf_counter(), cpu_s()
    np.savez(out, frame=tracks["frame"].to_numpy(), x=tracks["x"].to_numpy(), y=tracks["y"].to_numpy(),
             particle=tracks["particle"].to_numpy())
    print(json.dumps({
        "trackpy": tp.__version__, "numba": trackpy.try_numba.NUMBA_AVAILABLE, "frames": len(frames),
        "dtype": str(frames[0].dtype), "minmass": minmass,
        "cpu": {"import": c1 - c0, "decode": c2 - c1, "warm_up": c3 - c2, "locate": c4 - c3, "link": c5 - c4},
        "wall": {"import": t1 - t0, "decode": t2 - t1, "warm_up": t3 - t2, "locate": t4 - t3, "link": t5 - t4},
        "features": int(len(tracks)), "tracks": int(tracks["particle"].nunique()),
    }))


if __name__ == "__main__":
    main()
