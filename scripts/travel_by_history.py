#!/usr/bin/env python3
"""Do the recordings keep moving after a moving history, and do the samples? Issue 13's data
diagnosis (docs/training.md, "The training recordings slow down").

Windows are chosen by their *history* (the speed of the horizontal marker centroid over the last
1/3 s observed, frames 9 -> 14 at 15 fps), not by their future, so the comparison is fair to a
model that is calibrated on its data. For each split, over the unmirrored windows whose history
moves at least --speed m/s, it prints the recordings' median travel in the 3 s future (horizontal
centroid distance, last observed frame to the last future frame) and its median ratio to
"carrying on at the history's speed" (3 s x speed). With --sequences it does the same over every
start frame of the stored clips (the random windows training draws); --weight SOURCE=W (with
--sequences, repeatable) adds a row "train / weighted" for the draws of a training config whose
source_weights weigh that source's clips (the folder under mocap/, e.g. cmu_daz_dance) by W:
the same statistics with each start frame weighted. Given `mojo eval`
results.json files, it adds per run the median over the same windows of the recorded travel and
of the samples' median travel (both as `mojo eval` measures them).

Usage: /usr/bin/python3 scripts/travel_by_history.py DATASET.npz [--speed 0.6] [--sequences]
           [--weight SOURCE=W]... [--results RESULTS.json]...
Example (the numbers in docs/training.md):
  /usr/bin/python3 scripts/travel_by_history.py data/mocap_mh_mirror.npz --sequences \
    --results docs/results/makehuman_train_travel_cmu41/results.json \
    --results docs/results/makehuman_dlow_cmu41/results.json \
    --results docs/results/makehuman_test_cmu41/results.json
"""
import json
import sys

import numpy as np

SPLITS = ["train", "validation", "test"]
PAST = 15  # observed frames; the last observed frame is PAST - 1
WINDOW = 60  # PAST + 45 future frames at 15 fps
LAG = 5  # frames over which the history's speed is measured (1/3 s)


def history_speed(centroid):
    """centroid [..., WINDOW, 2] (m) -> speed over the last LAG observed frames (m/s)."""
    step = centroid[..., PAST - 1, :] - centroid[..., PAST - 1 - LAG, :]
    return np.linalg.norm(step, axis=-1) * 15.0 / LAG


def future_travel(centroid):
    step = centroid[..., WINDOW - 1, :] - centroid[..., PAST - 1, :]
    return np.linalg.norm(step, axis=-1)


def source_of(path):
    return path.split("/mocap/")[1].split("/")[0] if "/mocap/" in path else path


def weighted_percentile(x, w, q):
    """The q-th percentiles (0-100) of x with weights w: the smallest x whose weight below and at
    it reaches q % of the total."""
    order = np.argsort(x)
    cum = np.cumsum(w[order])
    return [x[order][min(len(x) - 1, np.searchsorted(cum, p / 100.0 * cum[-1]))] for p in q]


def summary(label, speed, travel, weight=None):
    ratio = travel / (3.0 * speed)
    w = np.ones_like(ratio) if weight is None else weight
    q = weighted_percentile(ratio, w, [25, 50, 75])
    count = f"{len(speed):6d} windows" if weight is None else f"{w.sum():8.0f} weighted"
    print(f"  {label:<34} {count}, history {np.average(speed, weights=w):.2f} m/s, "
          f"travel median {weighted_percentile(travel, w, [50])[0]:.2f} m, travel / (3 s x speed) "
          f"median {q[1]:.2f} (quartiles {q[0]:.2f}-{q[2]:.2f})")


def main(argv):
    if not argv or argv[0].startswith("-"):
        print(__doc__)
        return 2
    dataset, min_speed, sequences, results, weights = argv[0], 0.6, False, [], {}
    i = 1
    while i < len(argv):
        if argv[i] == "--speed" and i + 1 < len(argv):
            min_speed = float(argv[i + 1])
            i += 2
        elif argv[i] == "--sequences":
            sequences = True
            i += 1
        elif argv[i] == "--weight" and i + 1 < len(argv) and "=" in argv[i + 1]:
            source, w = argv[i + 1].rsplit("=", 1)
            try:
                weights[source] = float(w)
            except ValueError:
                print(f"travel_by_history.py: --weight {argv[i + 1]!r}: expected SOURCE=NUMBER")
                return 2
            if not weights[source] >= 0:
                print(f"travel_by_history.py: --weight {argv[i + 1]!r}: the weight must be >= 0")
                return 2
            i += 2
        elif argv[i] == "--results" and i + 1 < len(argv):
            results.append(argv[i + 1])
            i += 2
        else:
            print(f"travel_by_history.py: unknown argument {argv[i]!r}\n{__doc__}")
            return 2
    d = np.load(dataset)
    centroid = d["markers_CMU41"].mean(axis=2)[:, :, :2]  # [N, 60, 2], z is up
    split, mirrored = d["window_split"], d["window_mirrored"]
    speed = history_speed(centroid)
    moving = speed >= min_speed
    print(f"{dataset}: histories moving at least {min_speed} m/s (last 1/3 s observed)")
    print("fixed windows:")
    for s, name in enumerate(SPLITS):
        sel = moving & (split == s) & (mirrored == 0)
        if sel.any():
            summary(name, speed[sel], future_travel(centroid[sel]))
    if sequences:
        meta = json.loads(str(d["meta"]))
        clips = meta["clips"]
        markers = d["sequence_markers_CMU41"]
        groups = {}
        for start, length, clip, s, mir, shape in d["sequence_info"]:
            if mir or shape or length < WINDOW:
                continue
            c = markers[start:start + length].mean(axis=1)[:, :2]
            starts = np.arange(length - WINDOW + 1)
            windows = c[starts[:, None] + np.arange(WINDOW)[None, :]]  # [W, 60, 2]
            v = history_speed(windows)
            keep = v >= min_speed
            t = future_travel(windows)
            source = source_of(clips[clip]["path"])
            w = np.full(int(keep.sum()), weights.get(source, 1.0))
            keys = [(SPLITS[s], "all"), (SPLITS[s], source)]
            if weights and SPLITS[s] == "train":
                keys.append((SPLITS[s], "weighted"))
            for key in keys:
                groups.setdefault(key, ([], [], []))
                groups[key][0].append(v[keep])
                groups[key][1].append(t[keep])
                groups[key][2].append(w if key[1] == "weighted" else np.ones_like(w))
        print("every start frame of the stored clips (random windows), by split and source:")
        unknown = set(weights) - {key[1] for key in groups}
        if unknown:
            print(f"travel_by_history.py: --weight: no clip of the dataset is from {sorted(unknown)}")
            return 2
        for key in sorted(groups):
            v, t, w = (np.concatenate(g) for g in groups[key])
            if w.sum() > 0:
                summary(f"{key[0]} / {key[1]}", v, t, w if key[1] == "weighted" else None)
    for path in results:
        r = json.load(open(path))
        print(f"{path} (split {r['config'].get('split', '?')}): median over the windows above")
        for run in r["runs"]:
            rows = [w for w in run.get("travel", []) if moving[w["window"]]]
            if not rows:
                continue
            rec = np.median([w["recorded"] for w in rows])
            med = np.median([w["median"] for w in rows])
            print(f"  {run['name']:<40} {len(rows):4d} windows: recorded {rec:.2f} m, "
                  f"samples' median {med:.2f} m ({med / rec:.2f} of the recorded)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
