#!/usr/bin/env python3
"""1-D slab: sph-op's reflection and transmission against Fresnel, from the committed scene.

Runs `sph-op step data/scenes/fresnel_slab_1d.toml` (or reads an existing run folder
with --run DIR), loads the running DFTs dft/Ex_<k>.npy (normalised by sph-op to the
incident wave at the phase origin, the slab's front face) and coords_Ex.npy, and
compares at the Ex particles nearest z = 0.8 m (scattered field: the reflected wave
r e^{-i k0 (z - front)}) and z = 4.0 m (total field behind the slab: t e^{i k0 (z - back)})
against the Airy sum of the slab (Born & Wolf §1.6.4, e^{-i omega t}; the formulas of
src/reference/fresnel_slab.rs):

    r12 = (Z - 1)/(Z + 1), Z = sqrt(mu_r/eps_r), delta = k0 sqrt(eps_r mu_r) d
    r = r12 (1 - e^{2i delta}) / (1 - r12^2 e^{2i delta})
    t = (1 - r12^2) e^{i delta} / (1 - r12^2 e^{2i delta})

and prints |r|, |t| and the complex errors. Results: bench/results/fresnel_slab.json.

    cargo build --release && python3 bench/fresnel_slab.py [--run DIR]
"""
import argparse, json, os, subprocess, sys, tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BIN = os.environ.get("SPH_OP", os.path.join(ROOT, "target", "release", "sph-op"))
SCENE = os.path.join(ROOT, "data", "scenes", "fresnel_slab_1d.toml")
C0 = 299_792_458.0
EPS, MU, FRONT, THICKNESS = 4.0, 1.0, 2.5025, 0.5
Z_R, Z_T = 0.8, 4.0


def fresnel(k0):
    z = np.sqrt(MU / EPS)
    r12 = (z - 1) / (z + 1)
    delta = k0 * np.sqrt(EPS * MU) * THICKNESS
    e1, e2 = np.exp(1j * delta), np.exp(2j * delta)
    return r12 * (1 - e2) / (1 - r12**2 * e2), (1 - r12**2) * e1 / (1 - r12**2 * e2)


def compare(run):
    index = json.load(open(os.path.join(run, "dft", "index.json")))
    z = np.load(os.path.join(run, "coords_Ex.npy"))[:, 0]
    il, ir = int(np.argmin(abs(z - Z_R))), int(np.argmin(abs(z - Z_T)))
    zl, zr = z[il], z[ir]
    rows = []
    for entry in index:
        f = entry["frequency"]
        u = np.load(os.path.join(run, entry["file"]))
        k0 = 2 * np.pi * f / C0
        r, t = fresnel(k0)
        r_run = u[il] * np.exp(1j * k0 * (zl - FRONT))  # back to the front face
        t_run = u[ir] * np.exp(-1j * k0 * (zr - FRONT - THICKNESS))  # back to the back face
        rows.append({"frequency": f, "abs_r": abs(r_run), "abs_r_fresnel": abs(r), "abs_t": abs(t_run),
                     "abs_t_fresnel": abs(t), "r_error": abs(r_run - r), "t_error": abs(t_run - t)})
        print(f"{f / 1e6:5.0f} MHz: |r| {abs(r_run):.6f} (Fresnel {abs(r):.6f}), |t| {abs(t_run):.6f}"
              f" (Fresnel {abs(t):.6f}); complex error r {abs(r_run - r):.2e}, t {abs(t_run - t):.2e}")
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--run", help="an existing output folder of the scene (no new run)")
    args = ap.parse_args()
    if args.run:
        rows = compare(args.run)
    else:
        with tempfile.TemporaryDirectory() as d:
            subprocess.run([BIN, "step", SCENE, "-o", os.path.join(d, "out"), "-q"], check=True)
            rows = compare(os.path.join(d, "out"))
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    with open(os.path.join(HERE, "results", "fresnel_slab.json"), "w") as fh:
        json.dump({"scene": "data/scenes/fresnel_slab_1d.toml", "z_r": Z_R, "z_t": Z_T, "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    sys.exit(main())
