#!/usr/bin/env python3
"""Exact time-domain field of a Hertzian (point current) dipole, vectorised in numpy.

The same formulas as src/reference/hertzian_dipole.rs (sph-op's `HertzianDipole`), for
bench scripts (bench/dipole_3d_meep.py). Any consistent units: SI, or MEEP's c = ε = μ = 1
(pass eps=1, mu=1).

Electric element J = I(t) δ(x − x0) â (I in A·m), driving ∂E/∂t = (1/ε)(∇×H − J),
∂H/∂t = −(1/μ)∇×E. With p(t) = ∫_0^t I dt' (ṗ = I, p̈ = İ), c = 1/√(εμ), r = |x − x0|,
r̂ = (x − x0)/r, τ = t − r/c (Jackson, Classical Electrodynamics, 3rd ed., §9.2;
Griffiths, Introduction to Electrodynamics, 4th ed., §11.1):

    E = 1/(4πε) { [3 r̂(r̂·â) − â] (p(τ)/r³ + ṗ(τ)/(c r²)) + [r̂(r̂·â) − â] p̈(τ)/(c² r) }
    H = 1/(4π) [ṗ(τ)/r² + p̈(τ)/(c r)] (â × r̂)

Magnetic element M(t) δ(x − x0) â (V·m; ∂H/∂t = −(1/μ)(∇×E + M), ∂E/∂t = (1/ε)∇×H), by
duality E → H, H → −E, ε ↔ μ: H_m = E_e with ε → μ, E_m = −H_e.

The field is singular at r = 0; zeros are returned there.

Moments (objects with p(t), pd(t) = ṗ, pdd(t) = p̈, vectorised, 0 for t < 0):
- `Ricker`: I = A (1 − 2a²) e^{−a²}, a = π f (t − t0), with the closed form
  p = A τ' e^{−a²} + A t0 e^{−(π f t0)²} (τ' = t − t0; the constant makes p(0) = 0).
- `TabulatedMoment`: any I(t), İ(t) given as callables; p by the cumulative trapezoid
  rule on a fine uniform grid over [0, t_end] (error h² max|İ| t_end/12), constant after.

Run as a script: a self-check (Maxwell residuals ∇×H − ε∂E/∂t, ∇×E + μ∂H/∂t by central
differences for both kinds, and the trapezoid moment against the Ricker closed form);
prints OK and exits 0, or prints the failures and exits 1.
"""
import math
import sys

import numpy as np

from ricker_cutoff import ricker_cutoff  # noqa: E402  (bench/ is the script's folder)


class Ricker:
    """Ricker current I = A (1 − 2a²) e^{−a²}, a = π f (t − t0), 0 for t < 0, with its
    exact integral p and derivative p̈. Default t0 = a_c/(π f) (sph-op's default)."""

    def __init__(self, frequency, amplitude=1.0, delay=None):
        self.f = float(frequency)
        self.amp = float(amplitude)
        self.t0 = ricker_cutoff() / (math.pi * self.f) if delay is None else float(delay)
        self.t_end = self.t0 + ricker_cutoff() / (math.pi * self.f)
        a0 = math.pi * self.f * self.t0
        self._p_offset = self.amp * self.t0 * math.exp(-a0 * a0)

    def pd(self, t):
        """ṗ = I(t)."""
        t = np.asarray(t, dtype=float)
        a = math.pi * self.f * (t - self.t0)
        return np.where(t < 0, 0.0, self.amp * (1 - 2 * a * a) * np.exp(-a * a))

    def pdd(self, t):
        """p̈ = I'(t) = π f A (4a³ − 6a) e^{−a²}."""
        t = np.asarray(t, dtype=float)
        a = math.pi * self.f * (t - self.t0)
        return np.where(t < 0, 0.0, self.amp * math.pi * self.f * (4 * a**3 - 6 * a) * np.exp(-a * a))

    def p(self, t):
        """p = ∫_0^t I = A τ' e^{−a²} + A t0 e^{−(π f t0)²} (closed form)."""
        t = np.asarray(t, dtype=float)
        tau = t - self.t0
        a = math.pi * self.f * tau
        return np.where(t < 0, 0.0, self.amp * tau * np.exp(-a * a) + self._p_offset)


class TabulatedMoment:
    """A moment from callables I(t), İ(t) (vectorised, causal); p by the cumulative
    trapezoid rule on `n` uniform steps over [0, t_end], constant after t_end."""

    def __init__(self, current, current_derivative, t_end, n=1 << 18):
        self._i = current
        self._di = current_derivative
        self.t_end = float(t_end)
        self._grid = np.linspace(0.0, self.t_end, n + 1)
        vals = np.asarray(current(self._grid), dtype=float)
        h = self.t_end / n
        self._p = np.concatenate(([0.0], np.cumsum(0.5 * h * (vals[1:] + vals[:-1]))))

    def pd(self, t):
        t = np.asarray(t, dtype=float)
        return np.where(t < 0, 0.0, self._i(np.maximum(t, 0.0)))

    def pdd(self, t):
        t = np.asarray(t, dtype=float)
        return np.where(t < 0, 0.0, self._di(np.maximum(t, 0.0)))

    def p(self, t):
        t = np.asarray(t, dtype=float)
        return np.where(t < 0, 0.0, np.interp(t, self._grid, self._p))


def dipole_fields(x, t, x0, axis, moment, kind="electric", eps=1.0, mu=1.0):
    """(E, H) of a point current element, arrays of shape x.shape (…, 3).

    x: points (…, 3); t: time (scalar); x0: source position (3,); axis: 0, 1, 2;
    moment: an object with p, pd, pdd; kind: "electric" (I in A·m) or "magnetic"
    (M in V·m). Zeros at r = 0.
    """
    if axis not in (0, 1, 2):
        raise ValueError(f"axis: must be 0, 1 or 2, got {axis}")
    if kind not in ("electric", "magnetic"):
        raise ValueError(f"kind: must be 'electric' or 'magnetic', got {kind!r}")
    if not (eps > 0 and mu > 0 and math.isfinite(eps) and math.isfinite(mu)):
        raise ValueError(f"eps, mu: must be positive and finite, got {eps}, {mu}")
    x = np.asarray(x, dtype=float)
    d = x - np.asarray(x0, dtype=float)
    r = np.sqrt(np.sum(d * d, axis=-1))
    at_source = r == 0.0
    r_safe = np.where(at_source, 1.0, r)
    n = d / r_safe[..., None]
    c = 1.0 / math.sqrt(eps * mu)
    tau = t - r_safe / c
    p, pd, pdd = moment.p(tau), moment.pd(tau), moment.pdd(tau)
    na = n[..., axis]
    near = (p / r_safe + pd / c) / (r_safe * r_safe)
    far = pdd / (c * c * r_safe)
    unit = np.zeros(3)
    unit[axis] = 1.0
    material = eps if kind == "electric" else mu
    along = (
        (3.0 * n * na[..., None] - unit) * near[..., None] + (n * na[..., None] - unit) * far[..., None]
    ) / (4.0 * math.pi * material)
    swirl = (pd / r_safe + pdd / c) / (4.0 * math.pi * r_safe)
    around = np.cross(unit, n) * swirl[..., None]
    along[at_source] = 0.0
    around[at_source] = 0.0
    if kind == "electric":
        return along, around
    return -around, along


def _curl(field, x, h):
    """∇×F at points x (m, 3) by central differences of step h."""
    jac = np.empty(x.shape[:-1] + (3, 3))
    for j in range(3):
        step = np.zeros(3)
        step[j] = h
        jac[..., :, j] = (field(x + step) - field(x - step)) / (2 * h)
    return np.stack(
        [jac[..., 2, 1] - jac[..., 1, 2], jac[..., 0, 2] - jac[..., 2, 0], jac[..., 1, 0] - jac[..., 0, 1]], axis=-1
    )


def selfcheck():
    """Maxwell residuals for both kinds (two media), trapezoid vs closed-form moment."""
    failures = []
    rng = np.random.default_rng(7)
    dirs = rng.normal(size=(40, 3))
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    radii = rng.uniform(0.3, 3.0, size=40)
    x0 = np.array([0.2, -0.1, 0.4])
    pts = x0 + dirs * radii[:, None]
    for eps, mu in ((1.0, 1.0), (2.25, 1.3)):
        c = 1.0 / math.sqrt(eps * mu)
        src = Ricker(frequency=0.5 * c)  # λ = 2 in the medium
        for kind in ("electric", "magnetic"):
            for axis in range(3):
                worst_a, worst_f, scale_a, scale_f = 0.0, 0.0, 0.0, 0.0
                for offset in (-0.6, 0.0, 0.5):
                    t = src.t0 + radii.max() / c + offset / src.f
                    h = 1e-4
                    dt = h / c
                    def e_at(y, tt=t):
                        return dipole_fields(y, tt, x0, axis, src, kind, eps, mu)[0]
                    def h_at(y, tt=t):
                        return dipole_fields(y, tt, x0, axis, src, kind, eps, mu)[1]
                    curl_h, curl_e = _curl(h_at, pts, h), _curl(e_at, pts, h)
                    de = (e_at(pts, t + dt) - e_at(pts, t - dt)) / (2 * dt)
                    dh = (h_at(pts, t + dt) - h_at(pts, t - dt)) / (2 * dt)
                    worst_a = max(worst_a, np.abs(curl_h - eps * de).max())
                    worst_f = max(worst_f, np.abs(curl_e + mu * dh).max())
                    scale_a = max(scale_a, np.abs(curl_h).max())
                    scale_f = max(scale_f, np.abs(curl_e).max())
                ra, rf = worst_a / scale_a, worst_f / scale_f
                if not (ra < 1e-6 and rf < 1e-6):
                    failures.append(f"{kind} axis {axis} eps {eps} mu {mu}: Ampère {ra:.2e}, Faraday {rf:.2e}")
    src = Ricker(frequency=0.5)
    tab = TabulatedMoment(src.pd, src.pdd, src.t_end)
    tt = np.linspace(0.0, 1.2 * src.t_end, 5001)
    err = np.abs(tab.p(tt) - src.p(tt)).max() / np.abs(src.p(tt)).max()
    if not err < 1e-8:
        failures.append(f"trapezoid moment vs Ricker closed form: {err:.2e} of max|p|")
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    print(f"OK (Maxwell residuals < 1e-6 for both kinds, 3 axes, 2 media; trapezoid p error {err:.1e})")
    return 0


if __name__ == "__main__":
    sys.exit(selfcheck())
