# SPDX-License-Identifier: MIT
"""Open a grainflow sim.h5 with MDAnalysis's H5MD reader, as a user would, and print what it reads.

Usage: python3 read_h5md_mdanalysis.py sim.h5 i1 i2 ...
Output (one record a line, parsed by tests/nscd/test_interop.cpp):
  default_open accepted|refused <message> / units <time> <length> <velocity> / frames F / dt dt
  particles N / frame k time sum_x sum_y sum_z / box k lx ly lz alpha beta gamma /
  punch k y_p f_x f_y f_z / pos k i x y z / vel k i vx vy vz
"""
import sys
import warnings

warnings.simplefilter("ignore")  # e.g. "no dimensions" for boundary = none, deprecations; not errors

import MDAnalysis as mda  # noqa: E402
from MDAnalysis.coordinates.H5MD import H5MDReader  # noqa: E402

path = sys.argv[1]
sample = [int(a) for a in sys.argv[2:]]

# sim.h5 states its units (H5MD units module): mm, mm s-1, s, as fixed-length strings (H5MD 1.1), which h5py
# hands MDAnalysis as bytes. MDAnalysis 2.4 refuses a unit it does not know by name (it knows no mm, and no
# bytes); the recipe of docs/nscd.md registers the three names as the file holds them, keeping its units.
try:
    H5MDReader(path, convert_units=False).close()
    print("default_open accepted")
except (RuntimeError, ValueError) as e:
    print("default_open refused", str(e).split(".")[0].replace("\n", " "))
H5MDReader._unit_translation["time"][b"s"] = "s"
H5MDReader._unit_translation["length"][b"mm"] = "mm"
H5MDReader._unit_translation["velocity"][b"mm s-1"] = "mm/s"

with H5MDReader(path, convert_units=False) as reader:
    u = reader.units
    print("units", u.get("time"), u.get("length"), u.get("velocity"))
    n_atoms = reader.n_atoms

# A Universe without topology, the way MDAnalysis's docs open a bare H5MD trajectory.
universe = mda.Universe.empty(n_atoms, trajectory=False)
universe.load_new(path, format="H5MD", convert_units=False)
traj = universe.trajectory
print("frames", traj.n_frames)
print("dt", repr(float(traj.dt)))
print("particles", universe.atoms.n_atoms)
for ts in traj:
    pos = ts.positions.astype("float64")  # MDAnalysis keeps float32 in memory
    s = pos.sum(axis=0)
    print("frame", ts.frame, repr(float(ts.time)), repr(float(s[0])), repr(float(s[1])), repr(float(s[2])))
    print("box", ts.frame, *(repr(float(v)) for v in ts.dimensions))
    # /observables elements arrive per frame in ts.data.
    print("punch", ts.frame, repr(float(ts.data["punch_bottom_y"])), *(repr(float(v)) for v in ts.data["punch_force"]))
    for i in sample:
        print("pos", ts.frame, i, *(repr(float(v)) for v in pos[i]))
    if ts.has_velocities:
        for i in sample:
            print("vel", ts.frame, i, *(repr(float(v)) for v in ts.velocities[i].astype("float64")))
