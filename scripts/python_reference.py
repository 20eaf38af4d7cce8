#!/usr/bin/env python3
"""The reference timings `mojo bench` prints beside its own: the MOJO CVAE of
scripts/python_train_step.py (the same architecture, 1,658,031 parameters) in Python with Debian's
python3-torch on one thread: K = 50 futures of 45 frames for one history without projection
(the history encoded once, the GRU decoder step by step, as the reference implementation samples)
and one Adam step at batch 64. Prints "name: milliseconds" lines (medians).
Usage: /usr/bin/python3 scripts/python_reference.py [repeats]"""
import os
import sys
import time

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from python_train_step import Mojo, train_step  # noqa: E402


def median_ms(fn, repeats):
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    times.sort()
    return 1e3 * times[len(times) // 2]


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    torch.set_num_threads(1)
    torch.manual_seed(0)
    m = Mojo()
    m.eval()
    x1 = 0.3 * torch.randn(15, 1, 123)

    def sample():
        with torch.no_grad():
            _, hx = m.past(x1)
            hx = hx[0].expand(50, -1)
            z = torch.randn(45, 50, 16)
            return m.decode(x1.expand(15, 50, 123), hx, z)

    print(f"sampling_k50_ms: {median_ms(sample, repeats):.1f}")
    m.train()
    opt = torch.optim.Adam(m.parameters(), lr=1e-3)
    x, y = 0.3 * torch.randn(15, 64, 123), 0.3 * torch.randn(45, 64, 123)

    print(f"train_step_b64_ms: {median_ms(lambda: train_step(m, opt, x, y), max(1, repeats // 2)):.0f}")


if __name__ == "__main__":
    main()
