#!/usr/bin/env python3
"""The global correction with each kernel and smoothing length, on the committed
irregular scenes: rel L2 against the exact solution, c*dt_max/dx and wall time.

Each case copies a committed scene with `kernel.name`, `kernel.b` (and, for the 1-D
pulse, `domain.dx`) replaced, runs `sph-op step --json` on it and prints one markdown
row. Build first: `cargo build --release`.

    python3 bench/global_correction_kernels.py --case 1d   # 1-D pulse, 20 % jitter, dx = w/10, w/20, w/40
    python3 bench/global_correction_kernels.py --case 2d   # TMz line current, 20 % jitter, 20 ppw
"""
import argparse
import os
import re
import sys

from sph_step import BIN, ROOT, step_json

C0 = 299792458.0

CASES = {
    "1d": {
        "scene": "data/scenes/irregular_1d_pulse_global.toml",
        "kernels": [("cubic", 1.6), ("wendland-c2", 1.2), ("wendland-c2", 1.6),
                    ("wendland-c4", 1.6), ("quintic", 1.1), ("gaussian", 1.2)],
        "dx": [0.1, 0.05, 0.025],
    },
    "2d": {
        "scene": "data/scenes/irregular_2d_line_current_global.toml",
        "kernels": [("cubic", 0.8), ("wendland-c2", 0.8), ("wendland-c4", 0.8),
                    ("quintic", 0.55), ("cubic", 1.2), ("quintic", 1.0), ("gaussian", 0.8)],
        "dx": [None],
    },
}


def variant(text, kernel, b, dx):
    text = re.sub(r'(?m)^name = "cubic"', f'name = "{kernel}"', text)
    text = re.sub(r"(?m)^b = [0-9.]+", f"b = {b}", text)
    if dx is not None:
        text = re.sub(r"(?m)^dx = [0-9.e-]+", f"dx = {dx}", text)
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", choices=sorted(CASES), default="1d")
    args = ap.parse_args()
    case = CASES[args.case]
    if not os.path.exists(BIN):
        sys.exit(f"error: {BIN} not found (run `cargo build --release` first)")
    base = open(os.path.join(ROOT, case["scene"])).read()
    print(f"scene {case['scene']}")
    print("| kernel | b/dx | dx (m) | rel L2 | c*dt_max/dx | wall (s) |")
    print("|---|---|---|---|---|---|")
    for kernel, b in case["kernels"]:
        for dx in case["dx"]:
            summary, refused, wall = step_json(variant(base, kernel, b, dx))
            if summary is None:
                print(f"| {kernel} | {b} | {dx or ''} | refused: {refused} | | {wall:.1f} |")
                continue
            h = dx if dx is not None else float(re.search(r"(?m)^dx = ([0-9.e-]+)", base).group(1))
            print(f"| {kernel} | {b} | {h} | {summary['error']['rel_l2']:.4g} | "
                  f"{summary['dt_max'] * C0 / h:.3f} | {wall:.1f} |", flush=True)

if __name__ == "__main__":
    main()
