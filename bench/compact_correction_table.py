"""The table of the global correction's compact objective in README.md ("Irregular
particles", "The compact objective"): rel L2 against the exact line-current solution
of data/scenes/irregular_2d_line_current_compact.toml at 10 / 20 / 40 particles per
wavelength (dx 0.2 / 0.1 / 0.05 m), jitter 0 / 10 / 20 / 30 % and volumes "hats" /
"moments", next to Yee (data/scenes/validation_2d_line_current_tmz.toml at the same dx),
with c*dt_max/dx and the correction's solve time.

    cargo build --release && python3 bench/compact_correction_table.py [--ppw 10 20 40]

Results: bench/results/compact_correction_table.json. Each 40-ppw case takes about a
minute (the correction's sparse Cholesky). The graded set's table (README, "Graded
sets"):

    python3 bench/compact_correction_table.py --scene graded_2d_line_current_compact \
        --volumes nominal --jitter 0
    python3 bench/compact_correction_table.py --scene graded_2d_line_current_compact \
        --volumes nominal --jitter 0 0.1 0.2 --ppw 10 20 \
        --out bench/results/graded_2d_volumes_jitter.json

(the first writes bench/results/graded_2d_line_current_compact_table.json; "hats" and
"moments" volumes are refused on a graded set).
"""
import argparse
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sph_step import ROOT, step_json  # noqa: E402

SCENES = os.path.join(ROOT, "data", "scenes")
DX = {10: 0.2, 20: 0.1, 40: 0.05}


def variant(text, dx, jitter=None, volumes=None):
    text = re.sub(r"^dx = .*$", f"dx = {dx}", text, flags=re.M)
    if jitter is not None:
        text = re.sub(r"^jitter = .*$", f"jitter = {jitter}", text, flags=re.M)
    if volumes is not None:
        text = re.sub(r"^volumes = .*$", f'volumes = "{volumes}"', text, flags=re.M)
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ppw", nargs="+", type=int, default=[10, 20, 40], choices=sorted(DX))
    ap.add_argument("--jitter", nargs="+", type=float, default=[0.0, 0.1, 0.2, 0.3])
    ap.add_argument("--volumes", nargs="+", default=["hats", "moments"])
    ap.add_argument("--scene", default="irregular_2d_line_current_compact",
                    help="the compact-objective scene of data/scenes (without .toml)")
    ap.add_argument("--out", help="results file (default: bench/results/<table>.json)")
    args = ap.parse_args()
    compact = open(os.path.join(SCENES, args.scene + ".toml")).read()
    yee = open(os.path.join(SCENES, "validation_2d_line_current_tmz.toml")).read()
    rows = []
    for ppw in args.ppw:
        dx = DX[ppw]
        cases = [("yee", None, None, variant(yee, dx))]
        cases += [("compact", v, j, variant(compact, dx, j, v))
                  for v in args.volumes for j in args.jitter]
        for name, vol, jit, text in cases:
            summary, refused, wall = step_json(text)
            row = {"case": name, "volumes": vol, "jitter": jit, "ppw": ppw, "dx": dx,
                   "wall_s": round(wall, 2)}
            if summary is None:
                row["refused"] = refused
            else:
                g = summary.get("global_correction") or {}
                row.update(rel_l2=summary["error"]["rel_l2"],
                           c_dt_max_over_dx=2.99792458e8 * summary["dt_max"] / dx,
                           solve_s=g.get("seconds"), build_s=summary["build_s"])
            rows.append(row)
            print(json.dumps(row), flush=True)
    name = ("compact_correction_table" if args.scene == "irregular_2d_line_current_compact"
            else args.scene + "_table")
    out = args.out or os.path.join(ROOT, "bench", "results", name + ".json")
    with open(out, "w") as f:
        json.dump(rows, f, indent=1)
    # Ratios to Yee and observed orders.
    yee_err = {r["ppw"]: r.get("rel_l2") for r in rows if r["case"] == "yee"}
    print("\nvolumes jitter " + " ".join(f"{p}ppw(ratio)" for p in args.ppw) + " orders")
    for vol in args.volumes:
        for jit in args.jitter:
            errs = [next((r.get("rel_l2") for r in rows if r["case"] == "compact"
                          and r["volumes"] == vol and r["jitter"] == jit and r["ppw"] == p), None)
                    for p in args.ppw]
            cells = [f"{e:.4g}({e / yee_err[p]:.2f})" if e else "refused"
                     for e, p in zip(errs, args.ppw)]
            orders = [f"{math.log2(a / b):.2f}" if a and b else "-"
                      for a, b in zip(errs, errs[1:])]
            print(vol, jit, " ".join(cells), " ".join(orders))


if __name__ == "__main__":
    main()
