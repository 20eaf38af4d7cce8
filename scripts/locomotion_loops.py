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

With --png OUT it also draws, for the clips whose paths contain the --clips names (comma
separated; default: the three that match best), a side view of every third frame along the
direction of travel: the recording in blue up to the cycle's end, 3 s of the loop in red, the
22 joints as a stick figure (SMPL joint order), 1 m = up to 120 pixels.

Usage: /usr/bin/python3 scripts/locomotion_loops.py DATASET.npz [--split train] [--mismatch 0.03]
           [--png OUT.png [--clips NAME,NAME]]
Examples (the numbers and the picture in docs/training.md):
  /usr/bin/python3 scripts/locomotion_loops.py data/mocap_mh_mirror.npz
  /usr/bin/python3 scripts/locomotion_loops.py data/mocap_mh_mirror.npz \
    --png docs/images/locomotion_loops.png --clips walking_28,12_03,06_03
"""
import json
import math
import sys

import numpy as np

from png_file import write_png

# The parent of each of the 22 SMPL body joints (the dataset's joint order).
PARENTS = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]


def draw_strips(strips, path, fps):
    """strips: (name, frames [T, 22, 3], cycle end) per row; see the docstring."""
    width, row_height = 1500, 300
    image = np.full((row_height * len(strips), width, 3), 255, np.uint8)
    for row, (_name, seq, end) in enumerate(strips):
        travel = seq[-1, 0, :2] - seq[0, 0, :2]
        travel = travel / max(np.linalg.norm(travel), 1e-9)
        ahead, up = seq[:, :, :2] @ travel, seq[:, :, 2]
        scale = min((width - 40) / max(ahead.max() - ahead.min(), 1e-9), 120.0)
        for f in range(0, len(seq), 3):
            colour = (0, 0, 200) if f <= end else (200, 0, 0)
            for j in range(1, len(PARENTS)):
                q = PARENTS[j]
                x0, y0 = 20 + (ahead[f, q] - ahead.min()) * scale, row_height - 10 - up[f, q] * scale
                x1, y1 = 20 + (ahead[f, j] - ahead.min()) * scale, row_height - 10 - up[f, j] * scale
                for t in np.linspace(0, 1, int(max(abs(x1 - x0), abs(y1 - y0))) + 1):
                    x, y = int(x0 + (x1 - x0) * t), int(y0 + (y1 - y0) * t)
                    if 0 <= x < width and 0 <= y < row_height:
                        image[row * row_height + y, x] = colour
    write_png(image, path)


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
    path, split_name, bound, png, wanted = argv[1], "train", 0.03, None, None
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
        elif flag == "--png" and args:
            png = args.pop(0)
        elif flag == "--clips" and args:
            wanted = [c for c in args.pop(0).split(",") if c]
        else:
            print(f"{flag}: expected --split NAME, --mismatch M, --png OUT or --clips NAMES")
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
    rows, strips = [], []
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
        if png and mismatch <= bound:
            seq = list(x[:to + 1])
            for f in range(to + 1, to + 1 + int(round(3 * fps))):
                frame = seq[f - (to - start)].copy()
                frame[:, :2] = frame[:, :2] @ rot.T + shift
                seq.append(frame)
            strips.append((mismatch, name, np.array(seq), to))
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
    if png:
        strips.sort(key=lambda r: r[0])
        if wanted:
            chosen = [r for w in wanted for r in strips if w in r[1]][:len(wanted)]
            missing = [w for w in wanted if not any(w in r[1] for r in strips)]
            if missing:
                print(f"--clips: no looped clip matches {', '.join(missing)}")
                return 1
        else:
            chosen = strips[:3]
        if not chosen:
            print("--png: no clip loops")
            return 1
        draw_strips([(r[1], r[2], r[3]) for r in chosen], png, fps)
        print(f"wrote {png} ({', '.join(r[1] for r in chosen)})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
