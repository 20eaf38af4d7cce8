#!/usr/bin/env python3
"""The MOJO CVAE (D = 123, H = 256, latent DCT; mojo-method.md section 3) in Python with Debian's
python3-torch, timing one Adam step at batch 64 on random windows: the reference point for
benchmarks/train_bench.cpp's BM_TrainStep (same LibTorch version, same machine).
Usage: /usr/bin/python3 scripts/python_train_step.py [threads] [steps]"""
import math
import sys
import time

import torch
import torch.nn as nn


def tanh_mlp(inp, widths):
    layers = []
    for w in widths:
        layers += [nn.Linear(inp, w), nn.Tanh()]
        inp = w
    return nn.Sequential(*layers)


def dct(n):
    d = torch.empty(n, n, dtype=torch.float64)
    for k in range(n):
        c = math.sqrt(1.0 / n) if k == 0 else math.sqrt(2.0 / n)
        for t in range(n):
            d[k, t] = c * math.cos(math.pi * (2 * t + 1) * k / (2.0 * n))
    return d.float()


class Mojo(nn.Module):
    def __init__(self, D=123, H=256, L=16, F=45):
        super().__init__()
        self.F = F
        self.past = nn.GRU(D, H)
        self.future = nn.GRU(D, H)
        self.enc = tanh_mlp(2 * H, [300, 200])
        self.mu = nn.Linear(200, L)
        self.logvar = nn.Linear(200, L)
        self.init = tanh_mlp(H, [300, 200, H])
        self.cell = nn.GRUCell(D + H + L, H)
        self.dec = tanh_mlp(H, [300, 200])
        self.out = nn.Linear(200, D)
        self.register_buffer("dct", dct(F))

    def forward(self, x, y):
        _, hx = self.past(x)
        hx = hx[0]
        hy, _ = self.future(y)
        f = torch.cat([hx.unsqueeze(0).expand(hy.shape[0], -1, -1), hy], -1)
        f = torch.einsum("wt,tbc->wbc", self.dct, f)
        h = self.enc(f)
        mu, logvar = self.mu(h), self.logvar(h)
        z = mu + torch.exp(0.5 * logvar) * torch.randn_like(mu)
        return self.decode(x, hx, z), mu, logvar

    def decode(self, x, hx, z):
        """The residual GRU decoder: latents z [45 bands, B, 16] -> futures [45, B, D]."""
        zf = torch.einsum("wt,wbc->tbc", self.dct, z)
        state = self.init(hx)
        prev = x[-1]
        ys = []
        for i in range(self.F):
            state = self.cell(torch.cat([hx, zf[i], prev], -1), state)
            prev = prev + self.out(self.dec(state))
            ys.append(prev)
        return torch.stack(ys)


def train_step(m, opt, x, y):
    """One Adam step of the MOJO loss (L1 + 3 x velocity L1 + robust KLD) on windows x, y."""
    opt.zero_grad()
    yr, mu, logvar = m(x, y)
    rec = (y - yr).abs().mean()
    vel = ((y[1:] - y[:-1]) - (yr[1:] - yr[:-1])).abs().mean()
    kld = 0.5 * (-1 - logvar + mu.pow(2) + logvar.exp()).mean()
    loss = rec + 3 * vel + torch.sqrt(1 + kld ** 2) - 1
    loss.backward()
    opt.step()


def main():
    threads = int(sys.argv[1]) if len(sys.argv) > 1 else 1
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 6
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    m = Mojo()
    print("parameters", sum(p.numel() for p in m.parameters()))
    opt = torch.optim.Adam(m.parameters(), lr=1e-3)
    x, y = 0.3 * torch.randn(15, 64, 123), 0.3 * torch.randn(45, 64, 123)
    times = []
    for s in range(steps + 1):
        t0 = time.perf_counter()
        train_step(m, opt, x, y)
        if s > 0:
            times.append(time.perf_counter() - t0)
    times.sort()
    med = times[len(times) // 2]
    print(f"threads {threads}: median {1e3 * med:.0f} ms per step, {64 / med:.1f} windows/s")


if __name__ == "__main__":
    main()
