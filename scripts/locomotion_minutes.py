#!/usr/bin/env python3
"""How much of each split walks or runs, and for how long at a stretch? Issue 13's data
argument (docs/training.md, "Locomotion loops").

Over the stored clips of a `mojo prepare` dataset (its sequences at the dataset's frame rate;
mirrored and shape copies left out), the pelvis's horizontal speed is smoothed over 1 s (a
centred moving mean of 15 frames at 15 fps); a frame is locomotion where that speed is at
least --speed m/s. Per split it prints the clips' minutes, the locomotion minutes, the number of
stretches of consecutive locomotion frames and their median length, and how many stretches
(and minutes) last at least --stretch s: a stretch shorter than one training window (1 s seen,
3 s predicted) never shows a model a walk that carries on to the window's end.

Usage: /usr/bin/python3 scripts/locomotion_minutes.py DATASET.npz [--speed 0.7] [--stretch 4]
Example (the numbers in docs/training.md):
  /usr/bin/python3 scripts/locomotion_minutes.py data/mocap_mh_mirror.npz
"""
import json
import sys

import numpy as np


def main(argv):
    if len(argv) < 2 or argv[1].startswith("-"):
        print(__doc__)
        return 2
    path = argv[1]
    speed_min, stretch_min = 0.7, 4.0
    args = argv[2:]
    while args:
        flag = args.pop(0)
        if flag not in ("--speed", "--stretch") or not args:
            print(f"{flag}: expected --speed M_PER_S or --stretch SECONDS")
            return 2
        try:
            value = float(args.pop(0))
        except ValueError:
            print(f"{flag}: expected a number")
            return 2
        if flag == "--speed":
            speed_min = value
        else:
            stretch_min = value
    try:
        d = np.load(path)
        meta = json.loads(str(d["meta"]))
        info, joints = d["sequence_info"], d["sequence_joints"]
    except (OSError, KeyError, ValueError) as e:
        print(f"{path}: not a mojo prepare dataset with sequences ({e})")
        return 1
    fps = float(meta["fps"])
    window = max(1, int(round(fps)))
    print(f"{path}: locomotion = pelvis speed >= {speed_min} m/s (1 s mean), stretches >= {stretch_min} s")
    print("| split | minutes | locomotion minutes | stretches | median stretch (s) | "
          f"stretches >= {stretch_min:g} s | their minutes |")
    print("|---|---|---|---|---|---|---|")
    # sequence_info rows: first frame, frames, clip, split, mirrored, shape copy.
    for s, name in enumerate(meta["splits"]):
        frames_total, loco_total, stretches = 0, 0, []
        for first, frames, _clip, split, mirrored, shape in info:
            if split != s or mirrored or shape:
                continue
            pelvis = joints[first:first + frames, 0, :2].astype(np.float64)
            speed = np.linalg.norm(np.diff(pelvis, axis=0), axis=1) * fps
            if len(speed) > window:
                speed = np.convolve(speed, np.ones(window) / window, mode="same")
            moving = speed >= speed_min
            frames_total += frames
            loco_total += int(moving.sum())
            run = 0
            for m in list(moving) + [False]:
                if m:
                    run += 1
                elif run:
                    stretches.append(run / fps)
                    run = 0
        stretches = np.array(stretches)
        long_ones = stretches[stretches >= stretch_min]
        median = float(np.median(stretches)) if len(stretches) else 0.0
        print(f"| {name} | {frames_total / fps / 60:.1f} | {loco_total / fps / 60:.2f} | "
              f"{len(stretches)} | {median:.2f} | {len(long_ones)} | {long_ones.sum() / 60:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
