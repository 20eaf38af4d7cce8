#!/usr/bin/env python3
"""A copy of a `mojo prepare` dataset whose bodies are S times as large: the fixed windows'
markers and joints scaled by S about their canonical origin (the pelvis at the window's first
frame, on the floor; z up), so the floor stays at z = 0. For `mojo eval` (which reads the fixed
windows), not for training: the sequences, poses and translations are left as they are.

A probe of how a model handles bodies of another size than its training performers'
(docs/training.md, "Body size"): `mojo eval` the same runs on the copy and compare with S times
the errors on the original. Nothing else of the dataset changes (splits, clips, poses).

usage: scale_dataset.py IN.npz S OUT.npz   (numpy only; OUT written to a temporary file and renamed)
"""
import os
import sys

import numpy as np

SCALED = ("markers_", "joints")  # window arrays; "sequence_*" do not start with these


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    src, scale, out = argv[1], float(argv[2]), argv[3]
    if not 0.25 <= scale <= 4:
        sys.exit(f"scale_dataset.py: S = {scale}: expected 0.25 to 4")
    if os.path.abspath(src) == os.path.abspath(out):
        sys.exit("scale_dataset.py: OUT must not be IN")
    d = np.load(src)
    if "meta" not in d.files or "mojo-dataset" not in str(d["meta"]):
        sys.exit(f"scale_dataset.py: {src}: not a mojo prepare dataset")
    arrays = {}
    for k in d.files:
        a = d[k]
        arrays[k] = (a * np.float32(scale)).astype(a.dtype) if k.startswith(SCALED) else a
    tmp = out + ".tmp.npz"
    np.savez(tmp, **arrays)
    os.replace(tmp, out)
    print(f"{out}: {src} with bodies x {scale}")


if __name__ == "__main__":
    main(sys.argv)
