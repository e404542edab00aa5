# SPDX-License-Identifier: MIT
"""Open grainflow's XDMF 3 sidecar two ways: as ParaView's XDMF reader does (parse the XML, resolve every
DataItem, HDF datasets referenced relative to the .xdmf file, with h5py) and with meshio's XDMF time-series
reader, and print what each temporal grid holds.

Usage: python3 read_xdmf_h5py.py sim.xdmf i1 i2 ...
Output: frames F / particles N / frame k time sum_x sum_y sum_z / pos k i x y z / vel k i vx vy vz
  radius k i r / meshio ok F | meshio missing | meshio fail <reason> / meshio_frame k time /
  meshio_pos k i x y z / meshio_vel k i vx vy vz / error <text> (any inconsistency)
"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

path = sys.argv[1]
sample = [int(a) for a in sys.argv[2:]]
base = os.path.dirname(os.path.abspath(path))
files = {}


def dims(item):
    return tuple(int(d) for d in item.get("Dimensions").split())


def resolve(item):
    """The array a DataItem stands for, checked against its declared Dimensions."""
    kind = item.get("ItemType", "Uniform")
    fmt = item.get("Format", "XML")
    if kind == "HyperSlab":
        sel, source = list(item)
        data = resolve(source)
        start, stride, count = np.array(resolve(sel), dtype=np.int64).reshape(3, data.ndim)
        index = tuple(slice(b, b + s * c, s) for b, s, c in zip(start, stride, count))
        out = data[index].reshape(dims(item))
    elif fmt == "XML":
        out = np.array(item.text.split(), dtype=np.float64).reshape(dims(item))
    elif fmt == "HDF":
        name, dataset = item.text.strip().split(":", 1)
        fn = os.path.join(base, name)
        if fn not in files:
            files[fn] = h5py.File(fn, "r")
        ds = files[fn][dataset]
        if ds.shape != dims(item):
            print("error", dataset, "has shape", ds.shape, "but the XDMF says", dims(item))
        if ds.dtype.itemsize != int(item.get("Precision", "4")):
            print("error", dataset, "has", ds.dtype, "but Precision", item.get("Precision"))
        out = ds[()]
    else:
        raise ValueError("unknown DataItem Format " + fmt)
    return out


root = ET.parse(path).getroot()
if root.tag != "Xdmf" or root.get("Version") != "3.0":
    print("error root", root.tag, root.get("Version"))
collection = root.find("Domain/Grid")
if collection.get("GridType") != "Collection" or collection.get("CollectionType") != "Temporal":
    print("error the top grid is not a temporal collection")
grids = collection.findall("Grid")
print("frames", len(grids))
for k, grid in enumerate(grids):
    n = int(grid.find("Topology").get("NumberOfElements"))
    if grid.find("Topology").get("TopologyType") != "Polyvertex":
        print("error frame", k, "topology", grid.find("Topology").get("TopologyType"))
    if k == 0:
        print("particles", n)
    pos = resolve(grid.find("Geometry/DataItem"))
    attrs = {a.get("Name"): resolve(a.find("DataItem")) for a in grid.findall("Attribute")}
    if pos.shape != (n, 3):
        print("error frame", k, "geometry shape", pos.shape)
    s = pos.sum(axis=0)
    print("frame", k, repr(float(grid.find("Time").get("Value"))), *(repr(float(v)) for v in s))
    for i in sample:
        print("pos", k, i, *(repr(float(v)) for v in pos[i]))
        print("vel", k, i, *(repr(float(v)) for v in attrs["velocity_mm_s"][i]))
        print("radius", k, i, repr(float(attrs["radius_mm"][i])))

try:
    import meshio
except ImportError:
    meshio = None
    print("meshio missing")
if meshio is not None:
    try:
        with meshio.xdmf.TimeSeriesReader(path) as reader:
            points, cells = reader.read_points_cells()
            print("meshio ok", reader.num_steps)
            if points.shape != (int(grids[0].find("Topology").get("NumberOfElements")), 3):
                print("error meshio points have shape", points.shape)
            for k in range(reader.num_steps):
                t, point_data, _ = reader.read_data(k)
                print("meshio_frame", k, repr(float(t)))
                for i in sample:
                    print("meshio_pos", k, i, *(repr(float(v)) for v in point_data["position_mm"][i]))
                    print("meshio_vel", k, i, *(repr(float(v)) for v in point_data["velocity_mm_s"][i]))
    except Exception as e:  # the C++ test fails on this line: meshio must read the sidecar
        print("meshio fail", type(e).__name__, str(e).replace("\n", " ")[:200])
