#!/usr/bin/env python3
"""Which training clips would `loop_locomotion_seconds` carry on, and how well do their seams
fit? An independent numpy version of engine/motion/locomotion_loop.cpp's search (the same
rules, written again), for checking the C++ and for the figures in docs/training.md
("Locomotion loops").

For each unmirrored, own-body sequence of the split: the gait cycle (frames `from`, `to`) with
the smallest mismatch among those 0.5-1.6 s long whose `to` is followed by 1 to
floor(0.5 fps) + 1 recorded frames, whose pelvis travels at least 0.5 m/s, with no glitch on
frames from .. to + 1; mismatch = RMS 3D joint distance over frames from - 1 .. from + 1 turned
about +z and moved across the ground (2D Procrustes) onto to - 1 .. to + 1. Printed for the
cycles under --mismatch (default 0.03 m, the C++ bound) and the next few above it: the period,
the pelvis speed, the turn per cycle, the mismatch, the largest joint step across the seam
(frame to -> the moved frame from + 1) and the median and largest joint steps of the clip.

Usage: /usr/bin/python3 scripts/locomotion_loops.py DATASET.npz [--split train] [--mismatch 0.03]
Example (the numbers in docs/training.md):
  /usr/bin/python3 scripts/locomotion_loops.py data/mocap_mh_mirror.npz
"""
import json
import math
import sys

import numpy as np


def align(x, a, b):
    """Turn (radians), shift and RMS mismatch carrying frames a-1..a+1 of x onto b-1..b+1."""
    p = x[a - 1:a + 2].reshape(-1, 3)
    q = x[b - 1:b + 2].reshape(-1, 3)
    cp, cq = p[:, :2].mean(0), q[:, :2].mean(0)
    u, v = p[:, :2] - cp, q[:, :2] - cq
    yaw = math.atan2((u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]).sum(), (u * v).sum())
    rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    shift = cq - rot @ cp
    moved = p.copy()
    moved[:, :2] = p[:, :2] @ rot.T + shift
    return yaw, rot, shift, float(np.sqrt(((moved - q) ** 2).sum(1).mean()))


def find_cycle(x, glitch, fps):
    frames = len(x)
    shortest = max(2, math.ceil(0.5 * fps - 1e-9))
    longest = math.floor(1.6 * fps + 1e-9)
    trim = math.floor(0.5 * fps + 1e-9)
    best = None
    for to in range(frames - 2, max(2, frames - 2 - trim) - 1, -1):
        for period in range(shortest, longest + 1):
            start = to - period
            if start < 1:
                break
            if glitch[start:to + 2].any() or not np.isfinite(x[start - 1:to + 2]).all():
                continue
            speed = np.linalg.norm(x[to, 0, :2] - x[start, 0, :2]) * fps / period
            if not speed >= 0.5:
                continue
            yaw, rot, shift, mismatch = align(x, start, to)
            if best is None or mismatch < best[0]:
                best = (mismatch, start, to, yaw, rot, shift, speed)
    return best


def main(argv):
    if len(argv) < 2 or argv[1].startswith("-"):
        print(__doc__)
        return 2
    path, split_name, bound = argv[1], "train", 0.03
    args = argv[2:]
    while args:
        flag = args.pop(0)
        if flag == "--split" and args:
            split_name = args.pop(0)
        elif flag == "--mismatch" and args:
            try:
                bound = float(args.pop(0))
            except ValueError:
                print("--mismatch: expected metres")
                return 2
        else:
            print(f"{flag}: expected --split NAME or --mismatch M")
            return 2
    try:
        d = np.load(path)
        meta = json.loads(str(d["meta"]))
        info, joints, glitches = d["sequence_info"], d["sequence_joints"], d["sequence_glitch"]
    except (OSError, KeyError, ValueError) as e:
        print(f"{path}: not a mojo prepare dataset with sequences ({e})")
        return 1
    if split_name not in meta["splits"]:
        print(f"{path}: no split '{split_name}' (it has {', '.join(meta['splits'])})")
        return 1
    split, fps = meta["splits"].index(split_name), float(meta["fps"])
    rows = []
    for first, frames, clip, s, mirrored, shape in info:
        if s != split or mirrored or shape:
            continue
        x = joints[first:first + frames].astype(np.float64)
        best = find_cycle(x, glitches[first:first + frames], fps)
        if best is None:
            continue
        mismatch, start, to, yaw, rot, shift, speed = best
        nxt = x[start + 1].copy()
        nxt[:, :2] = x[start + 1][:, :2] @ rot.T + shift
        seam = float(np.linalg.norm(nxt - x[to], axis=1).max())
        steps = np.linalg.norm(np.diff(x[:to + 1], axis=0), axis=2).max(1)
        name = meta["clips"][clip]["path"].split("/mocap/")[-1]
        rows.append((mismatch, name, (to - start) / fps, speed, math.degrees(yaw), seam,
                     float(np.median(steps)), float(steps.max())))
    rows.sort()
    print(f"{path}, split {split_name}: {sum(r[0] <= bound for r in rows)} clips loop "
          f"(mismatch <= {bound} m); the next 5 above the bound follow")
    print("| clip | loops | period (s) | pelvis speed (m/s) | turn per cycle (deg) | mismatch (m) | "
          "seam step (m) | clip's steps, median / largest (m) |")
    print("|---|---|---|---|---|---|---|---|")
    above = 0
    for mismatch, name, period, speed, turn, seam, med, big in rows:
        loops = mismatch <= bound
        above += not loops
        if above > 5:
            break
        print(f"| {name} | {'yes' if loops else 'no'} | {period:.2f} | {speed:.2f} | {turn:.1f} | "
              f"{mismatch:.3f} | {seam:.3f} | {med:.3f} / {big:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
