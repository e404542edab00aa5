#!/usr/bin/python3
# SPDX-License-Identifier: MIT
# face_slip_from_sim.py sim.h5 (a factor-study tool): at the last restart record, the spheres pressed by the
# punch's bottom face: their friction ratio |r_t| / r_n (the "share at the cone" uses /parameters/friction, the
# ball–ball μ), the slip speed at the contact point and the centre's speed relative to the punch (both / v_p),
# to tell rolling (the centre moves, the contact point does not slip) from sliding.
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
R = f["/restart"]
par = f["/parameters"].attrs
p = R["position"][:].reshape(-1, 3); v = R["velocity"][:].reshape(-1, 3); w = R["angular_velocity"][:].reshape(-1, 3)
pc = R["punch_centre"][:]; pv = R["punch_velocity"][:]
key = R["cache_key"][:].astype(np.uint64); imp = R["cache_impulse"][:].reshape(-1, 3)
kind = key >> np.uint64(62)
b = (key & np.uint64((1 << 31) - 1)).astype(np.int64)
L = float(par["length_per_mm"])
hw = 0.5 * float(par["punch_width_mm"]) * L; hh = 0.5 * float(par["punch_height_mm"]) * L
r = 0.5 * L
face_y = pc[1] - hh
sel = (kind == 2) & (imp[:, 1] < 0)
ids = b[sel]; J = imp[sel]
under = (np.abs(p[ids, 0]) < hw) & (p[ids, 1] < face_y)
ids, J = ids[under], J[under]
vp = abs(pv[1])
rt = np.hypot(J[:, 0], J[:, 2]); rn = -J[:, 1]
cp_vel = v[ids] + np.cross(w[ids], np.array([0, r, 0])) - pv
centre_rel = v[ids] - pv
sx = np.sign(p[ids, 0])
print("face contacts pressed: %d; |r_t|/r_n: mean %.3f, share at the cone (>0.99 μ=%.2f): %.2f" % (
    len(ids), np.mean(rt / rn), float(par["friction"]), np.mean(rt / rn > 0.99 * float(par["friction"]))))
print("outward centre speed / v_p: %.3f; outward slip speed at the contact / v_p: %.3f; |slip|/v_p median %.3f" % (
    np.mean(sx * centre_rel[:, 0]) / vp, np.mean(sx * cp_vel[:, 0]) / vp, np.median(np.hypot(cp_vel[:, 0], cp_vel[:, 2])) / vp))
print("outward friction on spheres (sign: + = outward): mean r_t,x sign %.2f" % np.mean(sx * J[:, 0] / rn))
