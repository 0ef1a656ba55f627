#!/usr/bin/env python3
"""Cylinder figures (needs numpy and matplotlib: /usr/bin/python3 on this machine).

Maps of |Ez| of the DFT at f0 and of its error against the Mie series:

    sph-op step data/scenes/cylinder_tmz_dielectric.toml -o out/cylinder_tmz
    /usr/bin/python3 bench/plot_cylinder.py out/cylinder_tmz bench/results/cylinder_tmz

writes <prefix>_abs.png and <prefix>_error.png (a map of dots, one per particle, for a set
that is not a lattice, such as data/scenes/cylinder_tmz_dielectric_body_fitted.toml).

Error against particles per wavelength, sph-op and MEEP, one line per centre shift,
TMz and TEz dielectric cylinder, from the committed results of
bench/sph_cylinder_mie.py and bench/meep_cylinder_mie.py:

    /usr/bin/python3 bench/plot_cylinder.py --convergence bench/results/cylinder_convergence.png
    /usr/bin/python3 bench/plot_cylinder.py --convergence-pec bench/results/cylinder_pec_convergence.png

(combined rel L2 over the annulus r in [a, a + lambda0] and the inside; MEEP's
resolution res per lambda0 is res/2 particles per wavelength in the eps_r = 4
dielectric).
"""
import json, os, sys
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
        if img is not None:
            im = ax.imshow(img, origin="lower", extent=[xs[0], xs[-1], ys[0], ys[-1]], cmap="viridis")
        else:  # not a lattice (body-fitted rings): one dot per particle
            im = ax.scatter(x[:, 0], x[:, 1], c=values, s=(300.0 / np.sqrt(len(x))) ** 2,
                            marker="s", cmap="viridis", linewidths=0)
            ax.set_aspect("equal")
        ax.add_patch(plt.Circle((0, 0), radius, fill=False, color="w", lw=1))
        ax.add_patch(plt.Circle((0, 0), radius + wavelength, fill=False, color="w", lw=0.6, ls="--"))
        ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)"); ax.set_title(label)
        fig.colorbar(im, ax=ax)
        fig.tight_layout()
        fig.savefig(f"{prefix}_{name}.png")
        plt.close(fig)
        print(f"{prefix}_{name}.png")


def finish_axes(ax, ticks, xlabel, title):
    """Ticks at the resolutions run, labels and grid of one convergence panel."""
    ax.set_xticks(ticks, [str(t) for t in ticks])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.set_xlabel(xlabel)
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)


def save(fig, png):
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)
    print(png)


def convergence(png, results=os.path.join(HERE, "results")):
    sph = json.load(open(os.path.join(results, "sph_cylinder_mie.json")))
    meep = json.load(open(os.path.join(results, "meep_cylinder_mie.json")))["runs"]
    cases = [("tmz", "tm_dielectric", "TMz (Ez), eps_r = 4"), ("tez", "te_dielectric", "TEz (Hz), eps_r = 4")]
    colours = {0.0: "C0", 0.25: "C1", 0.5: "C2"}
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2), dpi=120, sharey=True)
    for ax, (case, meep_case, title) in zip(axes, cases):
        for shift, colour in colours.items():
            rows = sorted((r["ppw"], r["combined"]) for r in sph if r["case"] == case and r["shift"] == shift)
            if rows:
                ax.loglog(*zip(*rows), "o-", color=colour, label=f"sph-op, shift {shift:g} dx")
            rows = sorted((r["res"] / 2, r["err"]["combined"]) for r in meep
                          if r["case"] == meep_case and r["shift"] == shift)
            if rows:
                ax.loglog(*zip(*rows), "s--", color=colour, mfc="none", label=f"MEEP, shift {shift:g} dx")
        ppw = np.array([10.0, 40.0])
        ax.loglog(ppw, 0.1 * (ppw / 10.0) ** -2, ":", color="grey", label="slope -2")
        finish_axes(ax, [10, 20, 40], "particles per wavelength in the dielectric", title)
    axes[0].set_ylabel("rel L2 of the total field vs Mie")
    axes[1].legend(fontsize=7)
    save(fig, png)


def convergence_pec(png, results=os.path.join(HERE, "results")):
    """The PEC cylinder: annulus rel L2 against particles per vacuum wavelength, the
    staircase (cases tmz_pec, tez_pec), the body-fitted rings (*_pec_body_fitted_compact)
    and MEEP, each shift."""
    sph = json.load(open(os.path.join(results, "sph_cylinder_mie.json")))
    meep = json.load(open(os.path.join(results, "meep_cylinder_mie.json")))["runs"]
    panels = [("tmz", "tm_pec", "TMz (Ez), PEC"), ("tez", "te_pec", "TEz (Hz), PEC")]
    colours = {0.0: "C0", 0.25: "C1", 0.5: "C2"}
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.4), dpi=120, sharey=True)
    for ax, (pol, meep_case, title) in zip(axes, panels):
        for shift, colour in colours.items():
            for case, style, name in [(f"{pol}_pec_body_fitted_compact", "o-", "sph-op rings"),
                                      (f"{pol}_pec", "^:", "sph-op staircase")]:
                rows = sorted((2 * r["ppw"], r["annulus"]) for r in sph
                              if r["case"] == case and r["shift"] == shift)
                if rows:
                    ax.loglog(*zip(*rows), style, color=colour, label=f"{name}, shift {shift:g} dx")
            rows = sorted((r["res"], r["err"]["annulus"]) for r in meep
                          if r["case"] == meep_case and r["shift"] == shift)
            if rows:
                ax.loglog(*zip(*rows), "s--", color=colour, mfc="none", label=f"MEEP, shift {shift:g} dx")
        ppw = np.array([20.0, 80.0])
        ax.loglog(ppw, 0.05 * (ppw / 20.0) ** -2, ":", color="grey", label="slope -2")
        ax.loglog(ppw, 0.1 * (ppw / 20.0) ** -1, "-.", color="grey", label="slope -1")
        finish_axes(ax, [20, 40, 80], "particles per vacuum wavelength", title)
    axes[0].set_ylabel("rel L2 of the total field vs Mie (annulus)")
    axes[1].legend(fontsize=6, ncol=2)
    save(fig, png)


if __name__ == "__main__":
    if sys.argv[1] == "--convergence":
        convergence(sys.argv[2])
    elif sys.argv[1] == "--convergence-pec":
        convergence_pec(sys.argv[2])
    else:
        main(sys.argv[1], sys.argv[2])
