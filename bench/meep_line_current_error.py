#!/usr/bin/python3
"""MEEP's error on sph-op's validation problem: a TMz line current in vacuum.

Interpreter: /usr/bin/python3 (Debian's python3-meep, meep 1.25.0; needs python3-numpy
and python3-scipy from Debian too). The pyenv `python3` on PATH has no meep; it can run
`--selftest` only.

    /usr/bin/python3 bench/meep_line_current_error.py --ppw 20
    /usr/bin/python3 bench/meep_line_current_error.py --selftest

Problem (MEEP units: length unit a = 1 = one wavelength λ, c = 1, ε0 = μ0 = 1, so the
peak frequency f = 1). A line current I(t) along +z at the centre of a `--size` λ square
cell, Ricker time profile as sph-op's `kind = "ricker"`:

    I(t) = (1 − 2a²) exp(−a²),  a = π f (t − t0),  t0 = a_c/(π f),  I = 0 for t < 0,

a_c ≈ 5.87 solving (2a² + 4a³) e^{−a²} = 1e-12 (sph-op's default delay). No PML (sph-op's
domain has none): MEEP's default metallic cell edge, and the run stops at
T = `--duration` (default 0.9 · size/2, in periods 1/f) before the front, which has
travelled c·T, reaches the edge, so the edge never acts. Ez at the final time is
compared with the exact 2-D Green's-function solution

    Ez(r, t) = −(μ0/2π) ∫_0^{acosh(ct/r)} I'(t − (r/c) cosh u) du,

at every Ez grid point with r ≥ `--min-radius` (default λ/2, as `min_radius = 1.0 m`
with λ = 2 m in data/scenes/default_tmz.toml), and the relative L2 error
‖Ez_meep − Ez_exact‖ / ‖Ez_exact‖ over those points is printed as "rel_l2".

MEEP conventions used (checked, see README): MEEP steps dD/dt = ∇×H − J; a
`CustomSource(src_func, is_integrated=False)` makes src_func(t) the current itself
(custom_src_time::current returns func(t)); MEEP evaluates electric sources at
(n + 1/2)·dt when it advances D from step n to n + 1, and E is at integer steps, so
after K steps Ez is at t = K·dt = sim.meep_time(). A point source (zero-size volume) at a
grid point puts J = amplitude · I(t) / Δx² on that one Ez point (measured by every run
on a small cell: one step with I = 1 gives Ez = −dt/Δx² there, "point_source_norm" =
1.0), i.e. it is a line current of strength I: the
scale factor between MEEP's `amplitude` and the line current I of the formula is 1 in
these units. The script measures it as well ("scale_fit_l2": least-squares factor over
the compared points; "scale_probe": peak-to-peak ratio of the Ez(t) trace at r = 2 λ
against the exact trace).

Ez at MEEP's own Yee points: in 2-D MEEP puts Ez on the integer grid points, but
`get_array` returns values interpolated to pixel centres (the average of four Ez
points), so the script reads each Ez grid point with `sim.get_field_point` (exact at a
grid point; ~4 µs each).

Output: one JSON line; "wall_s" is the time of the K MEEP steps (with the one probe read
per step and MEEP's per-step call of the Python source function), "steps" is K.

Exact solution: the integral by scipy.integrate.quad in u (breakpoints at the retarded
images of the Ricker's start, peak and end), once per distinct radius, checked against a
second, independent quadrature: composite Gauss–Legendre in s with τ = r/c + s²
(τ = (r/c) cosh u, which removes the 1/√(τ − r/c) singularity a different way). The
largest difference, relative to max |Ez|, is printed as "exact_check". `--selftest` also
checks the formula itself against the frequency-domain solution
Ez(ω) = −(ωμ0/4) Î(ω) H0^(2)(ωr/c) (FFT of I, e^{+iωt} convention).
"""
import argparse
import json
import math
import platform
import sys
import time
import warnings

import numpy as np
from scipy import integrate

from ricker_cutoff import ricker_cutoff  # noqa: E402  (bench/ is the script's folder)


class Ricker:
    """I(t) = A (1 − 2a²) e^{−a²}, a = π f (t − t0); zero for t < 0."""

    def __init__(self, f=1.0, amplitude=1.0, delay=None):
        self.f = f
        self.amp = amplitude
        self.t0 = ricker_cutoff() / (math.pi * f) if delay is None else delay
        # The profile (and slope) are below 1e-12 of A outside [0, 2 t0].
        self.t_end = 2.0 * self.t0

    def value(self, t):
        t = np.asarray(t, dtype=float)
        a = math.pi * self.f * (t - self.t0)
        return np.where(t < 0, 0.0, self.amp * (1 - 2 * a * a) * np.exp(-a * a))

    def derivative(self, t):
        t = np.asarray(t, dtype=float)
        a = math.pi * self.f * (t - self.t0)
        return np.where(t < 0, 0.0, self.amp * math.pi * self.f * (4 * a**3 - 6 * a) * np.exp(-a * a))

    def derivative_scalar(self, t):
        if t < 0:
            return 0.0
        a = math.pi * self.f * (t - self.t0)
        return self.amp * math.pi * self.f * (4 * a**3 - 6 * a) * math.exp(-a * a)


def ez_exact_quad(src, r, t, c=1.0, mu=1.0, rel_tol=1e-10):
    """−(μ/2π) ∫_0^{acosh(ct/r)} I'(t − (r/c) cosh u) du by scipy.integrate.quad."""
    if r <= 0:
        return math.nan
    tr = r / c
    if t <= tr:
        return 0.0
    u_hi = math.acosh(t / tr)
    # I' is negligible for retarded times τ = t − tr cosh u outside [0, t_end].
    lo_arg = (t - src.t_end) / tr
    u_lo = math.acosh(lo_arg) if lo_arg > 1.0 else 0.0
    if u_hi <= u_lo:
        return 0.0
    pts = []
    for tau in (src.t0 - 1.0 / src.f, src.t0, src.t0 + 1.0 / src.f):  # wavelet's lobes
        arg = (t - tau) / tr
        if arg > 1.0:
            u = math.acosh(arg)
            if u_lo < u < u_hi:
                pts.append(u)
    # epsabs: |Ez| is O(0.1 .. 1) here; at zero crossings of Ez(r) the integral cancels
    # to ~0 and a purely relative tolerance cannot be met.
    val, _err = integrate.quad(
        lambda u: src.derivative_scalar(t - tr * math.cosh(u)),
        u_lo,
        u_hi,
        points=sorted(pts) or None,
        epsabs=1e-12,
        epsrel=rel_tol,
        limit=400,
    )
    return -mu / (2 * math.pi) * val


_GL_X, _GL_W = np.polynomial.legendre.leggauss(12)


def ez_exact_gl(src, r, t, c=1.0, mu=1.0, panels=100):
    """Second quadrature: τ = r/c + s², Ez = −(μ/2π) ∫ I'(t − τ) 2/√(2r/c + s²) ds.

    Vectorised over the array r (composite Gauss–Legendre, `panels` × 12 nodes on the s
    interval where I' is not negligible).
    """
    r = np.atleast_1d(np.asarray(r, dtype=float))
    tr = r / c
    out = np.zeros_like(r)
    live = t > tr
    if not live.any():
        return out
    trl = tr[live]
    s_hi = np.sqrt(t - trl)
    s_lo = np.sqrt(np.maximum(0.0, t - src.t_end - trl))
    edges = np.linspace(0.0, 1.0, panels + 1)
    acc = np.zeros_like(trl)
    for k in range(panels):
        a = s_lo + (s_hi - s_lo) * edges[k]
        b = s_lo + (s_hi - s_lo) * edges[k + 1]
        half = 0.5 * (b - a)
        mid = 0.5 * (a + b)
        s = mid[:, None] + half[:, None] * _GL_X[None, :]
        f = src.derivative(t - trl[:, None] - s * s) * 2.0 / np.sqrt(2.0 * trl[:, None] + s * s)
        acc += half * (f @ _GL_W)
    out[live] = -mu / (2 * math.pi) * acc
    return out


def ez_exact_fft(src, r, times, c=1.0, mu=1.0, t_total=400.0, dt=1e-3):
    """Formula check: Ez(r, t) from Ez(ω) = −(ωμ/4) Î(ω) H0^(2)(ωr/c), e^{+iωt}."""
    from scipy.special import hankel2

    n = int(round(t_total / dt))
    tt = np.arange(n) * dt
    spec = np.fft.rfft(src.value(tt)) * dt
    w = 2 * math.pi * np.fft.rfftfreq(n, dt)
    e_w = np.zeros_like(spec)
    e_w[1:] = -(w[1:] * mu / 4.0) * spec[1:] * hankel2(0, w[1:] * r / c)
    ez = np.fft.irfft(e_w, n) / dt
    return np.interp(times, tt, ez)


def selftest():
    src = Ricker()
    worst_q, worst_f = 0.0, 0.0
    rows = []
    for r in (0.5, 1.0, 2.0, 4.0):
        times = np.linspace(r, r + 6.0, 61)
        q = np.array([ez_exact_quad(src, r, t) for t in times])
        g = np.array([ez_exact_gl(src, r, t)[0] for t in times])
        f = ez_exact_fft(src, r, times)
        scale = np.max(np.abs(q))
        worst_q = max(worst_q, np.max(np.abs(q - g)) / scale)
        worst_f = max(worst_f, np.max(np.abs(q - f)) / scale)
        rows.append({"r": r, "max_abs_ez": scale, "quad_vs_gl": float(np.max(np.abs(q - g)) / scale),
                     "quad_vs_fft": float(np.max(np.abs(q - f)) / scale)})
    print(json.dumps({"selftest": rows, "quad_vs_gl_max": worst_q, "quad_vs_fft_max": worst_f}))
    return 0 if (worst_q < 1e-8 and worst_f < 1e-4) else 1


def meep_point_source_norm(mp, res):
    """−Ez(0)·Δx²/(dt·I) after one step with a constant current I = 1 at a grid point.

    1.0 means MEEP's point source is J = amplitude · I(t) δ(x) δ(y) (a line current I),
    discretised as I/Δx² on one Ez point, entering dD/dt = ∇×H − J.
    """
    size = 20.0 / res
    sim = mp.Simulation(
        cell_size=mp.Vector3(size, size, 0),
        resolution=res,
        sources=[mp.Source(src=mp.CustomSource(src_func=lambda t: 1.0), component=mp.Ez, center=mp.Vector3())],
        boundary_layers=[],
        dimensions=2,
    )
    sim.init_sim()
    sim.fields.step()
    val = -sim.get_field_point(mp.Ez, mp.Vector3()).real / (sim.fields.dt * res * res)
    sim.reset_meep()
    return val


def main():
    ap = argparse.ArgumentParser(description="MEEP error on a TMz line current (Ricker), no PML.")
    ap.add_argument("--ppw", type=int, help="points per wavelength at the peak frequency (MEEP resolution)")
    ap.add_argument("--size", type=float, default=10.0, help="cell side in wavelengths (default 10)")
    ap.add_argument("--duration", type=float, default=None,
                    help="simulated time in periods 1/f (default 0.9 * size/2: the front stays inside)")
    ap.add_argument("--courant", type=float, default=0.5, help="MEEP Courant number c dt/dx (default 0.5)")
    ap.add_argument("--min-radius", type=float, default=0.5, help="leave out r < this (wavelengths, default 0.5)")
    ap.add_argument("--probe-radius", type=float, default=2.0, help="probe for the scale check (wavelengths)")
    ap.add_argument("--selftest", action="store_true", help="check the exact solution (quad vs GL vs FFT) and exit")
    args = ap.parse_args()
    if args.selftest:
        sys.exit(selftest())
    if args.ppw is None:
        ap.error("--ppw is required (or --selftest)")

    import atexit

    import meep as mp

    atexit.unregister(mp.report_elapsed_time)  # keep stdout to the one JSON line
    mp.verbosity(0)
    f = 1.0  # λ = 1 MEEP length unit, c = 1
    src = Ricker(f=f)
    res = args.ppw  # pixels per unit length = per wavelength
    size = args.size
    if abs(size * res - round(size * res)) > 1e-9 or round(size * res) % 2:
        raise SystemExit("size * ppw must be an even integer so the source sits on an Ez grid point")
    npx = int(round(size * res))
    duration = 0.9 * size / 2 if args.duration is None else args.duration
    if duration >= size / 2:
        print(f"warning: duration {duration} >= size/2: the front reaches the metal edge", file=sys.stderr)

    point_source_norm = meep_point_source_norm(mp, res)
    source = mp.Source(
        src=mp.CustomSource(src_func=lambda t: complex(src.value(t)), end_time=src.t_end + 1.0),
        component=mp.Ez,
        center=mp.Vector3(),
        amplitude=1.0,
    )
    sim = mp.Simulation(
        cell_size=mp.Vector3(size, size, 0),
        resolution=res,
        sources=[source],
        boundary_layers=[],
        Courant=args.courant,
        dimensions=2,
    )
    sim.init_sim()
    dt = sim.fields.dt
    steps = int(round(duration / dt))
    probe = mp.Vector3(round(args.probe_radius * res) / res, 0)
    probe_t, probe_v = [], []
    t_all = time.perf_counter()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.fields.step()
        probe_t.append(sim.meep_time())
        probe_v.append(sim.get_field_point(mp.Ez, probe).real)
    wall = time.perf_counter() - t0
    t_final = sim.meep_time()

    # Ez at every Ez grid point (integer points i/res, i = -npx/2 .. npx/2).
    half = npx // 2
    idx = np.arange(-half, half + 1)
    ez = np.empty((idx.size, idx.size))
    gfp = sim.get_field_point
    ezc = mp.Ez
    for a, i in enumerate(idx):
        x = i / res
        ez[a, :] = [gfp(ezc, mp.Vector3(x, j / res)).real for j in idx]

    # Exact field at each distinct radius (integer key i² + j²).
    ii, jj = np.meshgrid(idx, idx, indexing="ij")
    key = ii * ii + jj * jj
    mask = key >= (args.min_radius * res) ** 2 - 1e-9
    keys, inverse = np.unique(key[mask], return_inverse=True)
    radii = np.sqrt(keys) / res
    t1 = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", integrate.IntegrationWarning)
        ex_q = np.array([ez_exact_quad(src, r, t_final) for r in radii])
    quad_warnings = sum(issubclass(w.category, integrate.IntegrationWarning) for w in caught)
    quad_s = time.perf_counter() - t1
    ex_g = ez_exact_gl(src, radii, t_final)
    exact_check = float(np.max(np.abs(ex_q - ex_g)) / np.max(np.abs(ex_q)))
    exact = ex_q[inverse]
    num = ez[mask]
    rel_l2 = float(np.linalg.norm(num - exact) / np.linalg.norm(exact))
    s_fit = float(num @ exact / (exact @ exact))
    rel_l2_fit = float(np.linalg.norm(num - s_fit * exact) / np.linalg.norm(s_fit * exact))
    max_abs = float(np.max(np.abs(num - exact)) / np.max(np.abs(exact)))

    pr = math.hypot(probe.x, probe.y)
    pt = np.array(probe_t)
    pe = np.array([ez_exact_quad(src, pr, t) for t in pt])
    pv = np.array(probe_v)
    scale_probe = float(np.ptp(pv) / np.ptp(pe))
    probe_rel_l2 = float(np.linalg.norm(pv - pe) / np.linalg.norm(pe))

    print(json.dumps({
        "ppw": args.ppw,
        "rel_l2": rel_l2,
        "wall_s": wall,
        "steps": steps,
        "max_abs_rel": max_abs,
        "scale_fit_l2": s_fit,
        "rel_l2_after_scale_fit": rel_l2_fit,
        "scale_probe": scale_probe,
        "point_source_norm": point_source_norm,
        "probe_radius": pr,
        "probe_rel_l2": probe_rel_l2,
        "script_s": time.perf_counter() - t_all,
        "t_final": t_final,
        "dt": dt,
        "courant": args.courant,
        "size": size,
        "grid": [idx.size, idx.size],
        "points_compared": int(mask.sum()),
        "min_radius": args.min_radius,
        "front_radius": t_final,
        "exact_check": exact_check,
        "quad_warnings": quad_warnings,
        "exact_quad_s": quad_s,
        "ricker_delay": src.t0,
        "meep_version": mp.__version__,
        "python": sys.executable,
        "python_version": platform.python_version(),
    }))


if __name__ == "__main__":
    main()
