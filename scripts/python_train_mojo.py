#!/usr/bin/env python3
"""An independent cross-check of `mojo train`: the MOJO CVAE (mojo-method.md section 3, the
network of scripts/python_train_step.py) trained in Python with Debian's python3-torch on the
fixed training windows of a `mojo prepare` dataset, with the paper's loss and optimiser, then the
same diagnosis as `mojo model-info --diagnose`: best of K prior samples on the validation windows
and the speed of the futures of zero latents (do the futures keep moving?). If this network moves
where ours stops, ours has a bug; if it stops too, the cause is the method on this data.

Needs: apt-get install python3-torch python3-numpy.
Usage: /usr/bin/python3 scripts/python_train_mojo.py DATA.npz OUT_DIR [--epochs 200]
         [--fixed 40] [--threads 1] [--seed 1]
OUT_DIR/checkpoint.pt is written every 5 epochs and resumed from; OUT_DIR/log.csv per epoch."""
import argparse
import csv
import json
import math
import os
import sys
import time

import numpy as np
import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from python_train_step import Mojo  # noqa: E402


def windows(data, layout, split, mirrored):
    meta = json.loads(str(data["meta"]))
    s = meta["splits"].index(split)
    keep = (data["window_split"] == s) & (mirrored | (data["window_mirrored"] == 0))
    w = data["markers_" + layout][keep]  # [N, T, M, 3]
    return torch.from_numpy(w.reshape(w.shape[0], w.shape[1], -1).astype(np.float32))


def loss_of(m, x, y):
    yr, mu, logvar = m(x, y)
    rec = (y - yr).abs().mean()
    vel = ((y[1:] - y[:-1]) - (yr[1:] - yr[:-1])).abs().mean()
    kld = 0.5 * (-1 - logvar + mu.pow(2) + logvar.exp()).mean()
    return rec + 3 * vel + torch.sqrt(1 + kld**2) - 1


def decode(m, x, z):
    """Futures of the history x for given latents z [45, B, 16] (the network's own decoder)."""
    _, hx = m.past(x)
    return m.decode(x, hx[0], z)


def speeds(y, last, fps=15.0):
    """Mean horizontal centroid speed (m/s) per future second: y [F, B, D], last [B, D]."""
    c = torch.cat([last[None], y]).view(y.shape[0] + 1, y.shape[1], -1, 3).mean(2)[..., :2]
    step = (c[1:] - c[:-1]).norm(dim=-1) * fps
    return [float(step[i : i + 15].mean()) for i in range(0, step.shape[0], 15)]


def diagnose(m, val, K=50, seed=0):
    torch.manual_seed(seed)
    with torch.no_grad():
        x, y = val[:, :15].transpose(0, 1), val[:, 15:].transpose(0, 1)
        B = x.shape[1]
        xk = x.repeat_interleave(K, 1)
        pred = decode(m, xk, torch.randn(45, B * K, 16)).view(45, B, K, -1)
        err = (pred - y[:, :, None]).norm(dim=-1)  # [F, B, K]
        ade = err.mean(0).min(1).values.mean().item()
        fde = err[-1].min(1).values.mean().item()
        zero = decode(m, x, torch.zeros(45, B, 16))
        return {
            "prior_ade": ade,
            "prior_fde": fde,
            "recorded_speed": speeds(y, x[-1]),
            "zero_latent_speed": speeds(zero, x[-1]),
            "prior_speed": speeds(pred.view(45, B * K, -1), xk[-1]),
        }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset")
    ap.add_argument("out")
    ap.add_argument("--epochs", type=int, default=200)
    ap.add_argument("--fixed", type=int, default=40)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--layout", default="CMU41")
    a = ap.parse_args()
    torch.set_num_threads(a.threads)
    data = np.load(a.dataset)
    train = windows(data, a.layout, "train", True)
    val = windows(data, a.layout, "validation", False)
    os.makedirs(a.out, exist_ok=True)
    torch.manual_seed(a.seed)
    m = Mojo(D=train.shape[2])
    opt = torch.optim.Adam(m.parameters(), lr=1e-3)
    ckpt, start, log = os.path.join(a.out, "checkpoint.pt"), 0, []
    if os.path.exists(ckpt):
        c = torch.load(ckpt)
        m.load_state_dict(c["model"])
        opt.load_state_dict(c["opt"])
        start, log = c["epoch"], c["log"]
    for epoch in range(start, a.epochs):
        decay = max(0, epoch - a.fixed) / (a.epochs - a.fixed + 1)
        for g in opt.param_groups:
            g["lr"] = 1e-3 * (1 - decay)
        gen = torch.Generator().manual_seed(a.seed * 1000003 + epoch)
        order = torch.randperm(train.shape[0], generator=gen)
        t0, total, n = time.time(), 0.0, 0
        m.train()
        for lo in range(0, train.shape[0], 64):
            w = train[order[lo : lo + 64]]
            x, y = w[:, :15].transpose(0, 1), w[:, 15:].transpose(0, 1)
            opt.zero_grad()
            loss = loss_of(m, x, y)
            if math.isfinite(loss.item()):
                loss.backward()
                opt.step()
                total, n = total + loss.item(), n + 1
        row = {"epoch": epoch + 1, "train_loss": total / max(1, n),
               "windows_per_second": train.shape[0] / (time.time() - t0)}
        if (epoch + 1) % 10 == 0 or epoch + 1 == a.epochs:
            m.eval()
            d = diagnose(m, val)
            row.update({"val_prior_ade": d["prior_ade"], "val_prior_fde": d["prior_fde"]})
            print(json.dumps({"epoch": epoch + 1, **d}))
        log.append(row)
        print(json.dumps(row), flush=True)
        if (epoch + 1) % 5 == 0 or epoch + 1 == a.epochs:
            tmp = ckpt + ".tmp"
            torch.save({"model": m.state_dict(), "opt": opt.state_dict(), "epoch": epoch + 1,
                        "log": log}, tmp)
            os.replace(tmp, ckpt)
            with open(os.path.join(a.out, "log.csv"), "w", newline="") as f:
                keys = sorted({k for r in log for k in r}, key=lambda k: (k != "epoch", k))
                wr = csv.DictWriter(f, fieldnames=keys)
                wr.writeheader()
                wr.writerows(log)


if __name__ == "__main__":
    main()
