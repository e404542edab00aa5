# SPDX-License-Identifier: MIT
"""Open grainflow's --xyz trajectory with ASE's standard extended-XYZ reader (the format OVITO reads).

Usage: python3 read_extxyz_ase.py sim.xyz i1 i2 ...
Output: frames F / particles N / cell k Lx Ly Lz / frame k time sum_x sum_y sum_z / pos k i x y z
  vel k i vx vy vz / radius k i r / step k s
"""
import sys

import ase.io

path = sys.argv[1]
sample = [int(a) for a in sys.argv[2:]]
frames = ase.io.read(path, index=":", format="extxyz")
print("frames", len(frames))
print("particles", len(frames[0]) if frames else 0)
for k, atoms in enumerate(frames):
    if len(atoms) != len(frames[0]):
        print("error frame", k, "has", len(atoms), "particles")
    cell = atoms.cell.lengths()
    print("cell", k, *(repr(float(v)) for v in cell))
    pos = atoms.get_positions()
    s = pos.sum(axis=0)
    print("frame", k, repr(float(atoms.info["Time"])), *(repr(float(v)) for v in s))
    print("step", k, int(atoms.info["Step"]))
    # ASE keeps unknown Properties columns in atoms.arrays under their own names.
    for i in sample:
        print("pos", k, i, *(repr(float(v)) for v in pos[i]))
        print("vel", k, i, *(repr(float(v)) for v in atoms.arrays["velo"][i]))
        print("radius", k, i, repr(float(atoms.arrays["radius"][i])))
        print("id", k, i, int(atoms.arrays["id"][i]))
