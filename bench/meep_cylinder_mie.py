#!/usr/bin/python3
"""MEEP's error on plane-wave scattering by a circular cylinder, against the Mie series.

What it measures: the relative L2 error of MEEP's frequency-domain total field (Ez for
TMz, Hz for TEz) at f0 = 1/λ0 against bench/mie_cylinder.py, for a cylinder of radius
a = λ0/2 that is either dielectric (ε_r = 4, μ_r = 1) or PEC, at resolutions
--res (pixels per λ0; 20/40/80 = 10/20/40 points per wavelength in the ε_r = 4
dielectric) and with the cylinder centre shifted by s ∈ --shifts grid cells along both
x and y, plus the wall time of each MEEP run (init and stepping separately).

How to run (MEEP 1.25 with MPI from Debian 12, system interpreter /usr/bin/python3):

    apt-get install -y python3-meep-mpi-default openmpi-bin python3-mpi4py python3-scipy
    /usr/bin/python3 bench/meep_cylinder_mie.py --res 20 40            # 1 process
    /usr/bin/python3 bench/meep_cylinder_mie.py --res 80 --merge       # adds res 80
    mpirun --allow-run-as-root -np 2 /usr/bin/python3 bench/meep_cylinder_mie.py ...
    /usr/bin/python3 bench/meep_cylinder_mie.py --summary-only         # table from the JSON

(the serial python3-meep works too). Results go to results/meep_cylinder_mie.json next
to this script (--merge keeps the entries of other resolutions / cases / shifts already
in that file and recomputes the summary); a table is printed. The errors do not depend
on the number of MPI processes; the wall times do.

Set-up (MEEP units: λ0 = 1, c = 1): a 2-D cell of interior [−L, L]² (L = 2.5) with PML
of thickness --dpml (default 1) on all four sides. The plane wave comes from a line
source Ez (or Hz) at x = −2 spanning the full cell height through the PML
(is_integrated=True, as MEEP requires for sources that extend into PML), Gaussian time
profile centred on f0 = 1, fwidth 0.5. The run lasts until --after time units after the
source has switched off. `add_dft_fields` records the field at f0 on the square
[−1.6, 1.6]² (the cylinder plus the annulus r ∈ [a, a + λ0] around any shifted centre,
≥ 0.4 λ0 from the source and ≥ 0.9 λ0 from the PML). Subpixel averaging is MEEP's
default (eps_averaging=True); the PEC is mp.metal.

Grid positions: the DFT arrays are taken with yee_grid=True, i.e. at the component's own
Yee points, no interpolation. In 2-D MEEP puts Ez on the integer points (i, j)/res and Hz
on the pixel centres (i + ½, j + ½)/res (origin at the cell centre; checked by the
script: the Ez array has an odd, the Hz array an even number of points per side, and
index k of an n-point array is at (k − (n − 1)/2)/res for both). get_array_metadata does
not report these positions for yee_grid=True arrays (it returns the pixel centres for
both), so the script does not use it.

Normalisation: an empty run (same cell and source, no cylinder) per resolution and
polarisation gives the incident field at f0; its columns are uniform in y to
`inc_y_spread` and are fitted by A e^{iκx}; every field is divided by A e^{iκ x_c} at
the cylinder centre x_c, so that the incident wave has amplitude 1 and phase 0 there, as
in the Mie series. κ/k0 (MEEP's numerical dispersion) is recorded. The sign of κ fixes
the time convention of MEEP's DFT: a wave travelling along +x must give κ > 0 in the
e^{−iωt} convention of mie_cylinder.py; the script checks this (and would conjugate).

Errors (sums over the Yee points of the component):
    annulus:  Σ_{a ≤ r ≤ a+1} |u − u_mie|² / Σ |u_mie|²   (square root of it)
    inside:   the same over r < a (dielectric only; for the PEC `inside_rms` = rms |u|,
              the incident amplitude being 1)
    combined: the same over r ≤ a + 1.
Summary: convergence order log(e_coarse/e_fine)/log(res_fine/res_coarse) per case and
shift between consecutive resolutions (and for the error averaged over shifts), and the
spread over shifts at each resolution, max/min − 1 of the combined error.
"""
import argparse
import json
import math
import os
import platform
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from mie_cylinder import MieCylinder  # noqa: E402

A = 0.5  # cylinder radius (λ0)
F0 = 1.0
EPS = 4.0
L_INT = 2.5  # interior half-width
X_SRC = -2.0
DFT_HALF = 1.6
CASES = {
    "tm_dielectric": ("tm", False),
    "te_dielectric": ("te", False),
    "tm_pec": ("tm", True),
    "te_pec": ("te", True),
}


def build(mp, res, pol, dpml, centre, pec, with_cylinder):
    comp = mp.Ez if pol == "tm" else mp.Hz
    size = 2 * (L_INT + dpml)
    src = mp.Source(
        mp.GaussianSource(frequency=F0, fwidth=0.5 * F0, is_integrated=True),
        component=comp,
        center=mp.Vector3(X_SRC, 0),
        size=mp.Vector3(0, size, 0),
    )
    geometry = []
    if with_cylinder:
        mat = mp.metal if pec else mp.Medium(epsilon=EPS)
        geometry = [mp.Cylinder(radius=A, height=mp.inf, center=mp.Vector3(*centre), material=mat)]
    sim = mp.Simulation(
        cell_size=mp.Vector3(size, size, 0),
        resolution=res,
        sources=[src],
        geometry=geometry,
        boundary_layers=[mp.PML(dpml)],
        dimensions=2,
        eps_averaging=True,
    )
    dft = sim.add_dft_fields(
        [comp], [F0], where=mp.Volume(center=mp.Vector3(), size=mp.Vector3(2 * DFT_HALF, 2 * DFT_HALF)), yee_grid=True
    )
    return sim, dft, comp


def run_one(mp, res, pol, dpml, after, centre, pec, with_cylinder):
    sim, dft, comp = build(mp, res, pol, dpml, centre, pec, with_cylinder)
    t0 = time.perf_counter()
    sim.init_sim()
    t_init = time.perf_counter() - t0
    t0 = time.perf_counter()
    sim.run(until_after_sources=after)
    t_step = time.perf_counter() - t0
    u = np.array(sim.get_dft_array(dft, comp, 0))
    n = u.shape[0]
    parity = 1 if pol == "tm" else 0  # Ez: odd count (integer points); Hz: even (centres)
    if u.shape[0] != u.shape[1] or n % 2 != parity:
        raise SystemExit(f"unexpected DFT array shape {u.shape} for {pol}")
    coord = (np.arange(n) - (n - 1) / 2) / res
    steps = int(round(sim.meep_time() / sim.fields.dt))
    t_meep = sim.meep_time()
    sim.reset_meep()
    return u, coord, {"init_s": t_init, "step_s": t_step, "steps": steps, "t_end": t_meep}


def fit_incident(u, coord, res):
    """Columns averaged over y, fitted by A e^{iκx} near x = 0."""
    col = u.mean(axis=1)
    y_spread = float(np.max(np.abs(u - col[:, None])) / np.max(np.abs(col)))
    sel = np.abs(coord) <= 1.0 + 1e-9
    x = coord[sel]
    c = col[sel]
    kappa = float(np.mean(np.angle(c[1:] / c[:-1])) * res)
    basis = np.exp(1j * kappa * x)
    amp = complex(np.vdot(basis, c) / np.vdot(basis, basis))
    resid = float(np.max(np.abs(c - amp * basis)) / abs(amp))
    mag_var = float(np.ptp(np.abs(c)) / np.mean(np.abs(c)))
    return amp, kappa, {"inc_y_spread": y_spread, "inc_fit_resid": resid, "inc_abs_variation": mag_var}


def errors(u, coord, centre, mie, pec):
    xx, yy = np.meshgrid(coord - centre[0], coord - centre[1], indexing="ij")
    r = np.hypot(xx, yy)
    ann = (r >= A) & (r <= A + 1.0)
    ins = r < A
    allm = ann | ins
    ref = np.zeros(u.shape, complex)
    ref[allm] = mie.field(xx[allm], yy[allm])
    d2 = np.abs(u - ref) ** 2
    e2 = np.abs(ref) ** 2
    out = {
        "annulus": float(math.sqrt(d2[ann].sum() / e2[ann].sum())),
        "combined": float(math.sqrt(d2[allm].sum() / e2[allm].sum())),
        "n_annulus": int(ann.sum()),
        "n_inside": int(ins.sum()),
        "annulus_max_abs": float(np.max(np.abs(u - ref)[ann])),
    }
    if pec:
        out["inside"] = None
        out["inside_rms"] = float(math.sqrt(np.mean(np.abs(u[ins]) ** 2)))
    else:
        out["inside"] = float(math.sqrt(d2[ins].sum() / e2[ins].sum()))
    return out


def summarise(entries):
    """Orders between consecutive resolutions and spreads over shifts.

    The order uses, per shift, the two runs with that shift, and for "mean" the errors
    averaged over the shifts present at both resolutions. The spread needs ≥ 2 shifts.
    """
    summary = {}
    for case in CASES:
        rows = [e for e in entries if e["case"] == case]
        if not rows:
            continue
        ress = sorted({e["res"] for e in rows})
        shifts = sorted({e["shift"] for e in rows})
        s = {"shifts_per_res": {}, "spread_combined": {}, "spread_annulus": {}, "mean_over_shifts": {}, "order": {}}

        def pick(r, sh):
            a = [e for e in rows if e["res"] == r and e["shift"] == sh]
            return a[0]["err"] if a else None

        def mean_err(r, shs):
            sub = [pick(r, sh) for sh in shs]
            m = {k: float(np.mean([e[k] for e in sub])) for k in ("combined", "annulus")}
            if sub[0]["inside"] is not None:
                m["inside"] = float(np.mean([e["inside"] for e in sub]))
            return m

        for r in ress:
            shs = [sh for sh in shifts if pick(r, sh) is not None]
            s["shifts_per_res"][str(r)] = shs
            comb = [pick(r, sh)["combined"] for sh in shs]
            ann = [pick(r, sh)["annulus"] for sh in shs]
            s["spread_combined"][str(r)] = max(comb) / min(comb) - 1 if len(shs) > 1 else None
            s["spread_annulus"][str(r)] = max(ann) / min(ann) - 1 if len(shs) > 1 else None
            s["mean_over_shifts"][str(r)] = mean_err(r, shs)
        for r1, r2 in zip(ress[:-1], ress[1:]):
            common = [sh for sh in shifts if pick(r1, sh) is not None and pick(r2, sh) is not None]
            od = {}
            for sh in common + ["mean"]:
                if sh == "mean":
                    if not common:
                        continue
                    e1, e2 = mean_err(r1, common), mean_err(r2, common)
                else:
                    e1, e2 = pick(r1, sh), pick(r2, sh)
                od[str(sh)] = {
                    k: math.log(e1[k] / e2[k]) / math.log(r2 / r1)
                    for k in ("combined", "annulus", "inside")
                    if e1.get(k) is not None and e2.get(k) is not None
                }
            s["order"][f"{r1}->{r2}"] = {"shifts": common, **od}
        summary[case] = s
    return summary


def print_table(meta, entries, summary):
    print(f"MEEP {meta['meep_version']}, {meta['mpi_processes']} MPI process(es)")
    print(f"{'case':14s} {'res':>4s} {'shift':>5s} {'annulus':>10s} {'inside':>10s} {'combined':>10s}"
          f" {'init s':>7s} {'step s':>7s}")
    for e in entries:
        ins = e["err"]["inside"]
        ins_s = f"{ins:10.4e}" if ins is not None else f"{'rms ' + format(e['err']['inside_rms'], '.1e'):>10s}"
        print(f"{e['case']:14s} {e['res']:4d} {e['shift']:5.2f} {e['err']['annulus']:10.4e} {ins_s}"
              f" {e['err']['combined']:10.4e} {e['init_s']:7.2f} {e['step_s']:7.1f}")
    print()
    for case, s in summary.items():
        for key, od in s["order"].items():
            m = od.get("mean", {})
            print(f"{case:14s} order {key:8s} (mean over shifts {od['shifts']}) "
                  + "  ".join(f"{k} {v:.2f}" for k, v in m.items()))
        print(f"{case:14s} spread over shifts (combined): "
              + "  ".join(f"res {r}: {v:.3f}" for r, v in s["spread_combined"].items() if v is not None))


def main():
    ap = argparse.ArgumentParser(description="MEEP vs Mie series: circular cylinder, plane wave.")
    ap.add_argument("--res", type=int, nargs="+", default=[20, 40], help="pixels per λ0 (default 20 40)")
    ap.add_argument("--shifts", type=float, nargs="+", default=[0.0, 0.25, 0.5],
                    help="centre shift in grid cells along x and y (default 0 0.25 0.5)")
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--dpml", type=float, default=1.0, help="PML thickness in λ0 (default 1)")
    ap.add_argument("--after", type=float, default=40.0,
                    help="run time after the source has switched off (default 40 periods)")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "meep_cylinder_mie.json"))
    ap.add_argument("--merge", action="store_true", help="keep other entries already in --out")
    ap.add_argument("--summary-only", action="store_true",
                    help="no MEEP runs: recompute the summary of --out and print the table")
    args = ap.parse_args()
    if args.summary_only:
        with open(args.out) as fh:
            old = json.load(fh)
        old["summary"] = summarise(old["runs"])
        with open(args.out, "w") as fh:
            json.dump(old, fh, indent=1)
        print_table(old["meta"], old["runs"], old["summary"])
        return

    import meep as mp

    mp.verbosity(0)
    master = mp.am_master()
    k0 = 2 * math.pi * F0
    entries, incident = [], []
    t_all = time.perf_counter()
    for res in args.res:
        for pol in ("tm", "te"):
            cases = [c for c in args.cases if CASES[c][0] == pol]
            if not cases:
                continue
            u0, coord, tim = run_one(mp, res, pol, args.dpml, args.after, (0, 0), False, False)
            amp, kappa, q = fit_incident(u0, coord, res)
            conj = kappa < 0  # MEEP DFT in the e^{+iωt} convention: conjugate
            if conj:
                amp, kappa = amp.conjugate(), -kappa
            inc = {"res": res, "pol": pol, "kappa_over_k0": kappa / k0, "amp_abs": abs(amp),
                   "conjugated": conj, **q, **tim}
            incident.append(inc)
            if master:
                print(f"empty  res={res:3d} {pol}  κ/k0={kappa / k0:.6f}  y-spread={q['inc_y_spread']:.2e}"
                      f"  fit-resid={q['inc_fit_resid']:.2e}  init {tim['init_s']:.2f}s step {tim['step_s']:.1f}s",
                      flush=True)
            for case in cases:
                pec = CASES[case][1]
                mie = MieCylinder(k0, A, pol, eps=EPS, pec=pec)
                for sh in args.shifts:
                    centre = (sh / res, sh / res)
                    u, coord_c, tim = run_one(mp, res, pol, args.dpml, args.after, centre, pec, True)
                    if conj:
                        u = u.conjugate()
                    u = u / (amp * np.exp(1j * kappa * centre[0]))
                    err = errors(u, coord_c, centre, mie, pec)
                    e = {"case": case, "pol": pol, "pec": pec, "res": res, "shift": sh,
                         "ppw_in_dielectric": res / math.sqrt(EPS), "centre": list(centre), "err": err, **tim}
                    entries.append(e)
                    if master:
                        ins = err["inside"] if err["inside"] is not None else float("nan")
                        print(f"{case:14s} res={res:3d} shift={sh:4.2f}  annulus {err['annulus']:.4e}"
                              f"  inside {ins:.4e}  combined {err['combined']:.4e}"
                              f"  init {tim['init_s']:.2f}s step {tim['step_s']:.1f}s", flush=True)

    if not master:
        return
    meta = {
        "meep_version": mp.__version__,
        "mpi_processes": mp.count_processors(),
        "python_version": platform.python_version(),
        "a": A, "f0": F0, "eps_r": EPS, "interior_half_width": L_INT, "dpml": args.dpml,
        "source_x": X_SRC, "dft_half_width": DFT_HALF, "after_sources": args.after,
        "source": "GaussianSource(f0, fwidth 0.5 f0, is_integrated=True), line through the PML",
        "grid": "yee_grid=True; Ez at integer points, Hz at pixel centres",
    }
    if args.merge and os.path.exists(args.out):
        with open(args.out) as fh:
            old = json.load(fh)
        keys = {(e["case"], e["res"], e["shift"]) for e in entries}
        entries = [e for e in old.get("runs", []) if (e["case"], e["res"], e["shift"]) not in keys] + entries
        ikeys = {(i["res"], i["pol"]) for i in incident}
        incident = [i for i in old.get("incident", []) if (i["res"], i["pol"]) not in ikeys] + incident
        meta["merged_from_previous"] = old.get("meta", {})
    entries.sort(key=lambda e: (list(CASES).index(e["case"]), e["res"], e["shift"]))
    summary = summarise(entries)
    out = {"meta": meta, "incident": incident, "runs": entries, "summary": summary,
           "script_s_this_invocation": time.perf_counter() - t_all}
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)

    print()
    print_table(meta, entries, summary)
    print(f"wrote {os.path.relpath(args.out, HERE)} (relative to bench/)")


if __name__ == "__main__":
    main()
