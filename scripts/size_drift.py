#!/usr/bin/env python3
"""Do a model's futures keep the body's height? For `mojo sample` outputs (FUTURES.npz of
CMU-41 markers) of windows whose recording keeps its pelvis height (within 5 cm over the 3 s),
the mean change of the pelvis height (the 4 waist markers' mean z) from the last observed frame
to the last future second, of the samples and of the recordings (docs/training.md, "Body size").

usage: size_drift.py FOLDER...   (each holding w*.npz from `mojo sample`; numpy only)
"""
import glob
import sys

import numpy as np

WAIST = ("LFWT", "RFWT", "LBWT", "RBWT")


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    for folder in argv[1:]:
        drift, truth = [], []
        files = sorted(glob.glob(folder + "/w*.npz"))
        if not files:
            sys.exit(f"size_drift.py: {folder}: no w*.npz")
        for f in files:
            z = np.load(f)
            names = [str(n) for n in z["marker_names"]]
            if not all(w in names for w in WAIST):
                sys.exit(f"size_drift.py: {f}: not CMU-41 markers (no {WAIST})")
            idx = [names.index(w) for w in WAIST]
            last = z["history"][-1][idx, 2].mean()
            gt = z["ground_truth"][:, idx, 2].mean(-1)
            samples = z["futures"][:, :, idx, 2].mean(-1)
            if np.abs(gt - last).max() < 0.05:
                drift.append(samples[:, -15:].mean() - last)
                truth.append(gt[-15:].mean() - last)
        print(f"{folder}: {len(drift)} of {len(files)} windows keep their height; pelvis height "
              f"change to the last future second: samples {100 * np.mean(drift):+.1f} cm, "
              f"recordings {100 * np.mean(truth):+.1f} cm")


if __name__ == "__main__":
    main(sys.argv)
