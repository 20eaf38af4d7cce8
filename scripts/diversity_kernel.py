#!/usr/bin/env python3
"""How much DLow's diversity term can push: the value of its kernel exp(-|Y_i - Y_j|^2 / scale)
over the sample pairs of futures written by `mojo sample` (futures [K, F, M, 3] or [K, F, D];
|.| over the whole flattened future, as in model/dlow.cpp). Prints, over the files given, the mean
APD, the mean distance of each sample to its nearest other sample and the mean kernel value at
each scale; a kernel value near 0 means the term's gradient vanishes for those pairs.

Usage: /usr/bin/python3 scripts/diversity_kernel.py FUTURES.npz... [--scales 100,1000]
Example (every 6th validation window of data/mocap_mh_mirror.npz; the splits interleave, so the
validation windows are the indices whose window_split is 1):
  W=$(/usr/bin/python3 -c "import numpy as np; d = np.load('data/mocap_mh_mirror.npz'); \
    print(*np.nonzero(d['window_split'] == 1)[0][::6])")
  for w in $W; do build/app/cli/mojo sample assets/models/dlow_makehuman_cmu41.pt \
    --dataset data/mocap_mh_mirror.npz --window $w --out /tmp/ds/w$w.npz --force; done
  /usr/bin/python3 scripts/diversity_kernel.py /tmp/ds/*.npz
"""
import sys

import numpy as np


def main(argv):
    scales = [100.0, 1000.0]
    files = []
    i = 0
    while i < len(argv):
        if argv[i] == "--scales" and i + 1 < len(argv):
            scales = [float(s) for s in argv[i + 1].split(",")]
            i += 2
            continue
        files.append(argv[i])
        i += 1
    if not files:
        sys.exit(__doc__)
    apd, nearest, kernel = [], [], {s: [] for s in scales}
    for f in files:
        try:
            y = np.load(f)["futures"]
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"{f}: not a mojo sample output with 'futures' ({e})")
        k = y.shape[0]
        if k < 2:
            sys.exit(f"{f}: {k} sample(s); at least 2 are needed for pairs")
        y = y.reshape(k, -1).astype(np.float64)
        d2 = ((y[:, None, :] - y[None, :, :]) ** 2).sum(-1)
        pairs = d2[np.triu_indices(k, 1)]
        apd.append(np.sqrt(pairs).mean())
        for s in scales:
            kernel[s].append(np.exp(-pairs / s).mean())
        np.fill_diagonal(d2, np.inf)
        nearest.append(np.sqrt(d2.min(1)).mean())
    print(f"files {len(files)}  APD {np.mean(apd):.1f}  nearest other sample {np.mean(nearest):.1f}")
    for s in scales:
        print(f"scale {s:g}: mean exp(-d^2 / scale) {np.mean(kernel[s]):.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
