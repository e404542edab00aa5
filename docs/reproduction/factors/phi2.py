# SPDX-License-Identifier: MIT
# phi2.py sim.h5: solid fraction under the face (depth 0–D and D–2D) and in the far field at travel 0, mid and end
# (Monte-Carlo over the region, the outer half-diameter next to flat z walls left out).
import h5py, numpy as np, sys
f=h5py.File(sys.argv[1],'r'); P=f['/particles/grains/position/value']; yp=f['/observables/punch_bottom_y/value'][:]
T=float(f['/parameters'].attrs['box_thickness_mm']); D=0.5*float(f['/parameters'].attrs['punch_width_mm'])
scen=f['/parameters'].attrs['scenario']; per='periodic_z: true' in str(scen)
rng=np.random.default_rng(0)
def phi(p,x0,x1,y0,y1,z0,z1,n=60000):
    pts=np.c_[rng.uniform(x0,x1,n),rng.uniform(y0,y1,n),rng.uniform(z0,z1,n)]
    q=p[(p[:,0]>x0-1)&(p[:,0]<x1+1)&(p[:,1]>y0-1)&(p[:,1]<y1+1)]
    inside=np.zeros(n,bool)
    for c in q:
        dd=pts-c
        if per: dd[:,2]-=T*np.round(dd[:,2]/T)
        inside|=(dd**2).sum(1)<0.25
    return inside.mean()
z0,z1=(0,T) if per else (0.5,T-0.5)
for k in [0,len(yp)//2,len(yp)-1]:
    p=P[k]; y=yp[k]
    print('travel %.2f: phi under face [0,-D] %.3f, [-D,-2D] %.3f, far field %.3f'%(yp[0]-y, phi(p,-D+1,D-1,y-D,y-0.5,z0,z1), phi(p,-D+1,D-1,y-2*D,y-D,z0,z1), phi(p,-2*D-6,-2*D,y-2*D,y-3,z0,z1)))
