#!/usr/bin/env python3
"""sph-op on the cylinder (eps_r = 4 or PEC, a = lambda0/2) against the Mie series.

Runs `sph-op step --json` on data/scenes/cylinder_{tmz,tez}_dielectric.toml (cases
`tmz`, `tez`) and data/scenes/cylinder_{tmz,tez}_pec.toml (cases `tmz_pec`, `tez_pec`)
at 10, 20 and 40 particles per wavelength in the eps_r = 4 dielectric (dx = 0.1, 0.05,
0.025 m, i.e. 20/40/80 per vacuum wavelength; the PML stays 1 m thick; case
`tmz_body_fitted` is data/scenes/cylinder_tmz_dielectric_body_fitted.toml, the TMz
cylinder on body-fitted rings with the global correction; `tmz_body_fitted_compact` the
same with the compact objective and moment-fitted volumes, `tez_body_fitted_compact` its TEz
counterpart; `tmz_pec_body_fitted_compact` the PEC cylinder on rings whose Ez ring lies
on the surface, data/scenes/cylinder_tmz_pec_body_fitted_compact.toml) with the
cylinder centre shifted by 0, 1/4 and 1/2 dx along x and y, and prints the rel L2 of
the DFT field at f0 (annulus r in [a, a + lambda0] and inside; for a PEC cylinder the
annulus alone) next to MEEP's from bench/results/meep_cylinder_mie.json (same cell
sizes: MEEP resolution 20/40/80 per lambda0). Results:
bench/results/sph_cylinder_mie.json (--merge keeps the rows of other cases, resolutions
and shifts already there).

    cargo build --release && python3 bench/sph_cylinder_mie.py [--ppw 10 20 40] [--cases tmz tez tmz_pec tez_pec]
        [--b 0.8] [--correction global] [--rings 4]
        (another kernel.b / kernel.correction / domain.body_fitted.rings: variants file)
"""
import argparse, json, os, re, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
from sph_step import step_json  # noqa: E402

SCENES = {
    "tmz": "cylinder_tmz_dielectric.toml",
    "tez": "cylinder_tez_dielectric.toml",
    "tmz_pec": "cylinder_tmz_pec.toml",
    "tez_pec": "cylinder_tez_pec.toml",
    "tmz_body_fitted": "cylinder_tmz_dielectric_body_fitted.toml",
    "tmz_body_fitted_compact": "cylinder_tmz_dielectric_body_fitted_compact.toml",
    "tez_body_fitted_compact": "cylinder_tez_dielectric_body_fitted_compact.toml",
    "tmz_pec_body_fitted_compact": "cylinder_tmz_pec_body_fitted_compact.toml",
    "tez_pec_body_fitted_compact": "cylinder_tez_pec_body_fitted_compact.toml",
}
MEEP_CASE = {"tmz": "tm_dielectric", "tez": "te_dielectric", "tmz_pec": "tm_pec", "tez_pec": "te_pec",
             "tmz_body_fitted": "tm_dielectric", "tmz_body_fitted_compact": "tm_dielectric",
             "tez_body_fitted_compact": "te_dielectric", "tmz_pec_body_fitted_compact": "tm_pec",
             "tez_pec_body_fitted_compact": "te_pec"}


def variant(text, dx, shift, b=None, correction=None, rings=None):
    c = shift * dx
    if rings is not None:
        text = re.sub(r"rings = \d+", f"rings = {rings}", text)
    if b is not None:
        text = re.sub(r"^b = .*$", f"b = {b}", text, flags=re.M)
    if correction is not None:
        if re.search(r"^correction = ", text, flags=re.M):
            text = re.sub(r"^correction = .*$", f'correction = "{correction}"', text, flags=re.M)
        else:
            text = re.sub(r"^(b = .*)$", f'\\1\ncorrection = "{correction}"', text, flags=re.M)
    text = re.sub(r"^dx = .*$", f"dx = {dx}", text, flags=re.M)
    text = re.sub(r"^layers = .*$", f"layers = {round(1.0 / dx)}", text, flags=re.M)
    text = text.replace("center = [0.0, 0.0]", f"center = [{c}, {c}]")
    text = text.replace("position = [0.0, 0.0]", f"position = [{c}, {c}]")
    return text


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ppw", type=int, nargs="+", default=[10, 20, 40])
    ap.add_argument("--shifts", type=float, nargs="+", default=[0.0, 0.25, 0.5])
    ap.add_argument("--cases", nargs="+", default=list(SCENES), choices=list(SCENES))
    ap.add_argument("--merge", action="store_true",
                    help="keep the rows of other (case, ppw, shift) already in the results file")
    ap.add_argument("--b", type=float,
                    help="kernel.b (b/dx) instead of the scene's; results then go to sph_cylinder_mie_variants.json")
    ap.add_argument("--correction", choices=["none", "linear", "global"],
                    help="kernel.correction instead of the scene's; results as for --b")
    ap.add_argument("--rings", type=int,
                    help="domain.body_fitted.rings instead of the scene's; results as for --b")
    args = ap.parse_args()
    overridden = args.b is not None or args.correction is not None or args.rings is not None
    variant_key = (args.b, args.correction, args.rings)
    name = "sph_cylinder_mie_variants.json" if overridden else "sph_cylinder_mie.json"
    results = os.path.join(HERE, "results", name)
    rows = []
    if args.merge and os.path.exists(results):
        runs = {(c, p, sh) + variant_key
                for c in args.cases for p in args.ppw for sh in args.shifts}
        rows = [r for r in json.load(open(results))
                if (r["case"], r["ppw"], r["shift"], r.get("b"), r.get("correction"), r.get("rings"))
                not in runs]
    for case in args.cases:
        base = open(os.path.join(ROOT, "data", "scenes", SCENES[case])).read()
        for ppw in args.ppw:
            dx = 1.0 / ppw
            for s in args.shifts:
                summary, refused, _ = step_json(variant(base, dx, s, args.b, args.correction, args.rings))
                if summary is None:
                    sys.exit(f"{case} ppw {ppw} shift {s}: {refused}")
                e = summary["scattering_error"]
                row = dict(case=case, ppw=ppw, dx=dx, shift=s, annulus=e["annulus_rel_l2"],
                           inside=e["inside_rel_l2"], combined=e["combined_rel_l2"],
                           steps=summary["steps"], build_s=summary["build_s"], step_s=summary["step_s"])
                if overridden:
                    row.update(b=args.b, correction=args.correction)
                    if args.rings is not None:
                        row.update(rings=args.rings)
                rows.append(row)
                print(json.dumps(row), flush=True)
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    with open(results, "w") as f:
        json.dump(rows, f, indent=1)
    meep = {}
    try:
        for r in json.load(open(os.path.join(HERE, "results", "meep_cylinder_mie.json")))["runs"]:
            meep.setdefault((r["case"], r["res"]), []).append(r)
    except (OSError, KeyError, TypeError):
        pass
    print("\ncase     ppw(diel)  sph-op (min-max over shifts)           MEEP (combined; PEC: annulus)")
    for case in args.cases:
        key = "annulus" if "_pec" in case else "combined"
        for ppw in args.ppw:
            c = [r[key] for r in rows if r["case"] == case and r["ppw"] == ppw
                 and (r.get("b"), r.get("correction"), r.get("rings")) == variant_key]
            m = meep.get((MEEP_CASE[case], 2 * ppw), [])
            mc = [r["err"][key] for r in m]
            ms = f"{min(mc):.4f}-{max(mc):.4f}" if mc else "n/a"
            print(f"{case:8s} {ppw:3d}        {min(c):.4f}-{max(c):.4f} (spread {max(c)/min(c)-1:.3f})      {ms}")


if __name__ == "__main__":
    sys.exit(main())
