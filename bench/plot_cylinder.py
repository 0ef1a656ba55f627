#!/usr/bin/env python3
"""|Ez| of the DFT at f0 and its error against the Mie series, as PNG maps.

    sph-op step data/scenes/cylinder_tmz_dielectric.toml -o out/cylinder_tmz
    /usr/bin/python3 bench/plot_cylinder.py out/cylinder_tmz bench/results/cylinder_tmz

writes <prefix>_abs.png and <prefix>_error.png (needs numpy and matplotlib).
"""
import os, sys
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from mie_cylinder import MieCylinder  # noqa: E402


def main(run, prefix, comp="Ez", eps=4.0, radius=1.0, wavelength=2.0):
    x = np.load(os.path.join(run, f"coords_{comp}.npy"))
    f = np.load(os.path.join(run, "dft", f"{comp}_0.npy"))
    keep = (np.abs(x[:, 0]) <= 3.5) & (np.abs(x[:, 1]) <= 3.5)
    x, f = x[keep], f[keep]
    mie = MieCylinder(2 * np.pi / wavelength, radius, "tm" if comp == "Ez" else "te", eps=eps)
    exact = np.array([mie.field(a, b) for a, b in x])
    xs, ys = np.unique(np.round(x[:, 0], 9)), np.unique(np.round(x[:, 1], 9))
    grid = lambda v: v.reshape(len(xs), len(ys)).T if len(v) == len(xs) * len(ys) else None
    order = np.lexsort((x[:, 1], x[:, 0]))
    for name, values, label in [("abs", np.abs(f), f"|{comp}| (sph-op, DFT at f0)"),
                                ("error", np.abs(f - exact), f"|{comp} - Mie|")]:
        img = grid(values[order])
        fig, ax = plt.subplots(figsize=(5.2, 4.4), dpi=120)
        im = ax.imshow(img, origin="lower", extent=[xs[0], xs[-1], ys[0], ys[-1]], cmap="viridis")
        ax.add_patch(plt.Circle((0, 0), radius, fill=False, color="w", lw=1))
        ax.add_patch(plt.Circle((0, 0), radius + wavelength, fill=False, color="w", lw=0.6, ls="--"))
        ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)"); ax.set_title(label)
        fig.colorbar(im, ax=ax)
        fig.tight_layout()
        fig.savefig(f"{prefix}_{name}.png")
        plt.close(fig)
        print(f"{prefix}_{name}.png")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
