#!/usr/bin/env python3
"""Smallest singular values of the global correction's constraint matrix C in 1-D.

The E-row and H-row conditions of degree p (README, "Degree 3 with quadrature
volumes") have near-null combinations: for every polynomial Phi(x, y) of degree <= p,
alpha_i(d) = V_i Phi(x_i, x_i + d) and beta_k(d) = -W_k Phi(y_k - d, y_k) cancel on
every entry whose two rows are constrained, and only the free edge rows (support
reaching the box) keep them from being exact null vectors. This script builds C for a
1-D staggered set (cubic B-spline, Voronoi volumes, rows within 2b of the box free,
exactly as src/maxwell/global_correction.rs) and prints its smallest singular values
and the extreme eigenvalues of S = C Omega C^T per degree.

Usage: python3 bench/global_correction_null_vectors.py [--cells 60] [--b 2.0] [--jitter 0]
"""
import argparse

import numpy as np


def cubic(r, b):
    q = np.abs(r) / b
    return np.where(q < 1, 1 - 1.5 * q**2 + 0.75 * q**3, np.where(q < 2, 0.25 * (2 - q) ** 3, 0.0))


def voronoi(z):
    order = np.argsort(z)
    s = z[order]
    v = np.empty(len(z))
    v[1:-1] = (s[2:] - s[:-2]) / 2
    v[0] = s[1] - s[0]
    v[-1] = s[-1] - s[-2]
    out = np.empty(len(z))
    out[order] = v
    return out


def constraint_matrix(cells, b, p, jitter, seed):
    rng = np.random.default_rng(seed)
    x = np.arange(cells + 1) + jitter * 2 * (rng.random(cells + 1) - 0.5)
    y = np.arange(cells) + 0.5 + jitter * 2 * (rng.random(cells) - 0.5)
    v, w = voronoi(x), voronoi(y)
    radius = 2 * b
    lo, hi = min(x.min(), y.min()), max(x.max(), y.max())
    e_free = (x - lo < radius) | (hi - x < radius)
    h_free = (y - lo < radius) | (hi - y < radius)
    entries = [(i, k) for i in range(len(x)) for k in range(len(y)) if abs(y[k] - x[i]) < radius]
    q = p + 1
    e_id = np.cumsum(~e_free) - 1
    h_id = np.cumsum(~h_free) - 1
    n_e = int((~e_free).sum())
    n_h = int((~h_free).sum())
    c = np.zeros((q * (n_e + n_h), len(entries)))
    omega = np.zeros(len(entries))
    for n, (i, k) in enumerate(entries):
        d = y[k] - x[i]
        omega[n] = cubic(d, b) / cubic(0.0, b)
        m = d ** np.arange(q)
        if not e_free[i]:
            c[e_id[i] * q:(e_id[i] + 1) * q, n] = m
        if not h_free[k]:
            r = (n_e + h_id[k]) * q
            c[r:r + q, n] = v[i] / w[k] * m
    return c, omega


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=60)
    ap.add_argument("--b", type=float, default=2.0)
    ap.add_argument("--jitter", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    print(f"{a.cells} cells, cubic b = {a.b} dx, jitter {a.jitter}")
    print("| degree | constraints | unknowns | smallest singular values of C | eig S min / max |")
    print("|---|---|---|---|---|")
    for p in (1, 2, 3):
        c, omega = constraint_matrix(a.cells, a.b, p, a.jitter, a.seed)
        sv = np.linalg.svd(c, compute_uv=False)
        ev = np.linalg.eigvalsh(c @ np.diag(omega) @ c.T)
        small = ", ".join(f"{s:.2e}" for s in sv[-3:])
        print(f"| {p} | {c.shape[0]} | {c.shape[1]} | {small} | {ev[0]:.2e} / {ev[-1]:.2e} |")


if __name__ == "__main__":
    main()
