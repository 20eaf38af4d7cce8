#!/usr/bin/env python3
"""Renders OBJ meshes (as written by `mojo body export`) to a PNG with a small z-buffer rasteriser:
front, side and back views side by side, Lambert shading, object 2 (markers) in blue.

Usage: python3 scripts/render_obj_preview.py [--front] OUT.png MESH.obj [MESH.obj ...]
(one row of three views per mesh; --front: one front view per mesh, side by side).
Needs numpy (Debian python3-numpy).
"""
import sys, numpy as np
from png_file import write_png
def load(p):
    V=[];F=[];obj=0;FO=[]
    for l in open(p):
        if l.startswith('o '): obj+=1
        elif l.startswith('v '): V.append([float(x) for x in l.split()[1:4]])
        elif l.startswith('f '): F.append([int(x)-1 for x in l.split()[1:4]]); FO.append(obj)
    return np.array(V),np.array(F),np.array(FO)
def render(V,F,FO,yaw,W=360,H=480):
    c,s=np.cos(yaw),np.sin(yaw)
    R=np.array([[c,0,s],[0,1,0],[-s,0,c]])
    P=V@R.T
    sc=H/2.2; ox=W/2; oy=H*0.97
    X=P[:,0]*sc+ox; Y=oy-P[:,1]*sc; Z=P[:,2]
    img=np.ones((H,W,3))*0.95; zb=np.full((H,W),-1e9)
    L=np.array([0.3,0.5,0.8]); L/=np.linalg.norm(L)
    for (a,b,cc),o in zip(F,FO):
        n=np.cross(P[b]-P[a],P[cc]-P[a]); nn=np.linalg.norm(n)
        if nn==0: continue
        n/=nn
        if n[2]<=0: continue
        shade=0.25+0.75*max(0,n@L)
        col=np.array([0.85,0.7,0.6]) if o<=1 else np.array([0.1,0.3,0.9])
        xs=[X[a],X[b],X[cc]]; ys=[Y[a],Y[b],Y[cc]]
        x0,x1=int(max(0,min(xs))),int(min(W-1,max(xs)+1)); y0,y1=int(max(0,min(ys))),int(min(H-1,max(ys)+1))
        if x1<x0 or y1<y0: continue
        gx,gy=np.meshgrid(np.arange(x0,x1+1)+0.5,np.arange(y0,y1+1)+0.5)
        d=(ys[1]-ys[2])*(xs[0]-xs[2])+(xs[2]-xs[1])*(ys[0]-ys[2])
        if abs(d)<1e-12: continue
        l1=((ys[1]-ys[2])*(gx-xs[2])+(xs[2]-xs[1])*(gy-ys[2]))/d
        l2=((ys[2]-ys[0])*(gx-xs[2])+(xs[0]-xs[2])*(gy-ys[2]))/d
        l3=1-l1-l2
        m=(l1>=0)&(l2>=0)&(l3>=0)
        z=l1*Z[a]+l2*Z[b]+l3*Z[cc]
        sub=zb[y0:y1+1,x0:x1+1]; upd=m&(z>sub)
        sub[upd]=z[upd]; img[y0:y1+1,x0:x1+1][upd]=col*shade
    return img
def png(img,path): write_png((np.clip(img,0,1)*255).astype(np.uint8),path)
args=sys.argv[1:]
front=args[0]=='--front'
if front: args=args[1:]
rows=[]
for path in args[1:]:
    V,F,FO=load(path)
    rows.append(np.concatenate([render(V,F,FO,y,W=300 if front else 360) for y in ([0] if front else [0,np.pi/2,np.pi])],1))
png(np.concatenate(rows,1 if front else 0),args[0])
