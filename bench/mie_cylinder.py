#!/usr/bin/python3
"""Mie series for an infinite circular cylinder under a plane wave (2-D, TMz and TEz).

Reference solution for bench/meep_cylinder_mie.py; independent of MEEP and of sph-op.
Needs numpy and scipy only (any python3):

    python3 bench/mie_cylinder.py          # self-test: boundary conditions at r = a etc.

Convention: time factor e^{−iωt}; the incident wave travels along +x with amplitude 1 and
phase 0 at the cylinder centre, u_inc = e^{i k0 x} = Σ_n i^n J_n(k0 r) e^{inθ}; the scattered
wave is outgoing, H_n = H_n^(1). u is Ez for TMz and Hz for TEz. Total field

    outside (r > a):  u = Σ_n i^n [J_n(k0 r) + a_n H_n(k0 r)] e^{inθ}
                        (evaluated as e^{i k0 x} + Σ_n i^n a_n H_n(k0 r) e^{inθ})
    inside  (r < a):  u = Σ_n i^n c_n J_n(k1 r) e^{inθ},   k1 = k0 √(ε_r μ_r)

(c_n = 0 and u = 0 inside a PEC). Boundary conditions at r = a:

    TMz dielectric:  Ez and (1/μ) ∂Ez/∂r continuous          (Ez, Hθ)
    TEz dielectric:  Hz and (1/ε) ∂Hz/∂r continuous          (Hz, Eθ)
    TMz PEC:         Ez = 0                 →  a_n = −J_n(k0a)/H_n(k0a)
    TEz PEC:         ∂Hz/∂r = 0 (Eθ = 0)    →  a_n = −J_n'(k0a)/H_n'(k0a)

For the dielectric the 2×2 system for (a_n, c_n) is solved per n. Use from another script:

    from mie_cylinder import MieCylinder
    m = MieCylinder(k0=2*pi, radius=0.5, pol="tm", eps=4.0)   # or pec=True
    u = m.field(x, y)       # total field at points (x, y) relative to the centre

The self-test evaluates the series on both sides of r = a at many θ and checks that the
field and the normal-derivative jump condition hold (relative to max |u|), that the
truncated incident series equals e^{i k0 x}, energy conservation for the lossless
dielectric (Re a_n = −|a_n|², i.e. σ_ext = σ_sca) and that adding terms changes the
field by less than 1e-12.
"""
import math
import sys

import numpy as np
from scipy.special import h1vp, hankel1, jv, jvp


def n_terms(x):
    """Wiscombe-like truncation |n| ≤ N for argument x (with a generous margin)."""
    return int(math.ceil(x + 4.05 * x ** (1.0 / 3.0) + 10))


class MieCylinder:
    def __init__(self, k0, radius, pol, eps=1.0, mu=1.0, pec=False, nmax=None):
        if pol not in ("tm", "te"):
            raise ValueError("pol must be 'tm' (Ez) or 'te' (Hz)")
        self.k0 = float(k0)
        self.a = float(radius)
        self.pol = pol
        self.eps = float(eps)
        self.mu = float(mu)
        self.pec = bool(pec)
        self.k1 = self.k0 * math.sqrt(self.eps * self.mu)
        x0 = self.k0 * self.a
        x1 = self.k1 * self.a
        self.nmax = nmax if nmax is not None else n_terms(max(x0, 0.0 if pec else x1))
        n = np.arange(-self.nmax, self.nmax + 1)
        self.n = n
        j0, dj0 = jv(n, x0), jvp(n, x0)
        h0, dh0 = hankel1(n, x0), h1vp(n, x0)
        if pec:
            self.an = -j0 / h0 if pol == "tm" else -dj0 / dh0
            self.cn = np.zeros_like(self.an)
        else:
            j1, dj1 = jv(n, x1), jvp(n, x1)
            # (1/p) ∂u/∂r continuous, p = μ for TM, ε for TE (outside p = 1).
            p = self.mu if pol == "tm" else self.eps
            an = np.empty(n.size, complex)
            cn = np.empty(n.size, complex)
            for i in range(n.size):
                mat = np.array([[h0[i], -j1[i]], [self.k0 * dh0[i], -(self.k1 / p) * dj1[i]]], complex)
                rhs = -np.array([j0[i], self.k0 * dj0[i]], complex)
                an[i], cn[i] = np.linalg.solve(mat, rhs)
            self.an, self.cn = an, cn

    def field_polar(self, r, theta, side=None):
        """Total field at (r, θ); side 'out'/'in' forces the series used (else by r vs a)."""
        r = np.asarray(r, float)
        theta = np.asarray(theta, float)
        r, theta = np.broadcast_arrays(r, theta)
        out = np.zeros(r.shape, complex)
        if side is None:
            inside = r < self.a
        else:
            inside = np.full(r.shape, side == "in")
        ro, to = r[~inside], theta[~inside]
        ri, ti = r[inside], theta[inside]
        # Outside: the incident wave in closed form (its series needs |n| up to ~k0 r), the
        # scattered series converges fast for |n| > k0 a since a_n H_n(k0 r) ~ (a/r)^{2|n|}.
        acc_o = np.exp(1j * self.k0 * ro * np.cos(to))
        acc_i = np.zeros(ri.shape, complex)
        for k, n in enumerate(self.n):
            ph = 1j ** int(n % 4)
            if ro.size:
                acc_o += ph * self.an[k] * hankel1(n, self.k0 * ro) * np.exp(1j * n * to)
            if ri.size and not self.pec:
                acc_i += ph * self.cn[k] * jv(n, self.k1 * ri) * np.exp(1j * n * ti)
        out[~inside] = acc_o
        out[inside] = acc_i
        return out

    def dfield_dr(self, r, theta, side):
        """∂u/∂r at (r, θ) from the outside or inside series."""
        r, theta = np.broadcast_arrays(np.asarray(r, float), np.asarray(theta, float))
        acc = np.zeros(r.shape, complex)
        for k, n in enumerate(self.n):
            ph = 1j ** int(n % 4)
            e = np.exp(1j * n * theta)
            if side == "out":
                acc += ph * self.k0 * (jvp(n, self.k0 * r) + self.an[k] * h1vp(n, self.k0 * r)) * e
            elif not self.pec:
                acc += ph * self.k1 * self.cn[k] * jvp(n, self.k1 * r) * e
        return acc

    def field(self, x, y):
        """Total field at Cartesian points (x, y) relative to the cylinder centre."""
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        return self.field_polar(np.hypot(x, y), np.arctan2(y, x))


def selftest():
    k0 = 2 * math.pi
    a = 0.5
    th = np.linspace(0, 2 * math.pi, 181)
    ra = np.full(th.shape, a)
    report = []
    ok = True
    for pol in ("tm", "te"):
        for pec in (False, True):
            m = MieCylinder(k0, a, pol, eps=4.0, pec=pec)
            uo = m.field_polar(ra, th, side="out")
            scale = np.max(np.abs(m.field(np.linspace(-1.5, 1.5, 61), 0 * np.linspace(0, 1, 61))))
            row = {"pol": pol, "pec": pec, "nmax": m.nmax, "max_abs_u_on_axis": float(scale)}
            if pec:
                if pol == "tm":
                    row["max_abs_Ez_at_a"] = float(np.max(np.abs(uo)) / scale)
                    good = row["max_abs_Ez_at_a"] < 1e-12
                else:
                    du = m.dfield_dr(ra, th, "out")
                    row["max_abs_dHz_dr_at_a"] = float(np.max(np.abs(du)) / (k0 * scale))
                    good = row["max_abs_dHz_dr_at_a"] < 1e-12
            else:
                ui = m.field_polar(ra, th, side="in")
                p = m.mu if pol == "tm" else m.eps
                do = m.dfield_dr(ra, th, "out")
                di = m.dfield_dr(ra, th, "in") / p
                row["jump_u"] = float(np.max(np.abs(uo - ui)) / scale)
                row["jump_flux"] = float(np.max(np.abs(do - di)) / (k0 * scale))
                # Lossless: Re a_n = −|a_n|² for every n (optical theorem term by term).
                row["energy"] = float(np.max(np.abs(m.an.real + np.abs(m.an) ** 2)))
                good = row["jump_u"] < 1e-12 and row["jump_flux"] < 1e-12 and row["energy"] < 1e-12
            # Truncation: N + 10 terms vs N terms on r ∈ [0, 2a] and the incident series.
            m2 = MieCylinder(k0, a, pol, eps=4.0, pec=pec, nmax=m.nmax + 10)
            xx, yy = np.meshgrid(np.linspace(-3 * a, 3 * a, 41), np.linspace(-3 * a, 3 * a, 41))
            row["truncation"] = float(np.max(np.abs(m.field(xx, yy) - m2.field(xx, yy))) / scale)
            good = good and row["truncation"] < 1e-12
            row["ok"] = bool(good)
            ok = ok and good
            report.append(row)
    # Incident series alone (a_n = 0): Σ i^n J_n(k0 r) e^{inθ} = e^{i k0 x} for r ≤ 3a.
    n = np.arange(-n_terms(3 * math.sqrt(2) * k0 * a) - 10, n_terms(3 * math.sqrt(2) * k0 * a) + 11)
    xx, yy = np.meshgrid(np.linspace(-3 * a, 3 * a, 41), np.linspace(-3 * a, 3 * a, 41))
    r, t = np.hypot(xx, yy), np.arctan2(yy, xx)
    inc = sum((1j ** int(k % 4)) * jv(k, k0 * r) * np.exp(1j * k * t) for k in n)
    inc_err = float(np.max(np.abs(inc - np.exp(1j * k0 * xx))))
    ok = ok and inc_err < 1e-12
    for row in report:
        print(row)
    print({"incident_series_vs_exp_ikx": inc_err})
    print("selftest", "OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(selftest())
