#!/usr/bin/env python3
"""CPML reflection of sph-op under a TMz line-current pulse, from the committed scenes.

Runs `sph-op step` on data/scenes/pml_reflection_tmz_reference.toml (a box large
enough that nothing returns within the 40 ns window) and on
data/scenes/pml_reflection_tmz.toml with --layers (default 5, 10, 20) CPML layers (the
interior [0, 6] x [0, 13] m stays; origin and size grow with the layer), reads the
probes "normal" (0.5 m before the face, normal incidence) and "oblique" (where the
reflected ray met the face at 60 degrees) from probes.csv, and prints

    R = 20 log10( max_t |E_pml(t) - E_ref(t)| / max_t |E_ref(t)| )   (dB)

per probe, the measure of tests/boundaries.rs. Results: bench/results/pml_reflection.json.

    cargo build --release && python3 bench/pml_reflection.py [--layers 5 10 20]
"""
import argparse, csv, json, math, os, re, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BIN = os.environ.get("SPH_OP", os.path.join(ROOT, "target", "release", "sph-op"))
SCENES = os.path.join(ROOT, "data", "scenes")
PROBES = ("normal", "oblique")


def with_layers(text, n, dx=0.1, interior=(6.0, 13.0)):
    d = n * dx
    text = re.sub(r"^layers = .*$", f"layers = {n}", text, flags=re.M)
    text = re.sub(r"^origin = .*$", f"origin = [{-d}, {-d}]", text, flags=re.M)
    text = re.sub(r"^size = .*$", f"size = [{interior[0] + 2 * d}, {interior[1] + 2 * d}]", text, flags=re.M)
    return text


def probe_traces(scene_text, workdir, label):
    scene = os.path.join(workdir, f"{label}.toml")
    with open(scene, "w") as fh:
        fh.write(scene_text)
    out = os.path.join(workdir, label)
    subprocess.run([BIN, "step", scene, "-o", out, "-q"], check=True)
    with open(os.path.join(out, "probes.csv")) as fh:
        rows = list(csv.DictReader(fh))
    return {p: [float(r[p]) for r in rows] for p in PROBES}


def reflection_db(trace, reference):
    diff = max(abs(a - b) for a, b in zip(trace, reference))
    peak = max(abs(v) for v in reference)
    return 20.0 * math.log10(diff / peak)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--layers", type=int, nargs="+", default=[5, 10, 20])
    args = ap.parse_args()
    base = open(os.path.join(SCENES, "pml_reflection_tmz.toml")).read()
    ref_text = open(os.path.join(SCENES, "pml_reflection_tmz_reference.toml")).read()
    rows = []
    with tempfile.TemporaryDirectory() as d:
        ref = probe_traces(ref_text, d, "reference")
        for n in args.layers:
            t = probe_traces(with_layers(base, n), d, f"pml{n}")
            if len(t["normal"]) != len(ref["normal"]):
                raise SystemExit("the PML and reference runs have different step counts")
            row = {"layers": n, **{f"{p}_db": reflection_db(t[p], ref[p]) for p in PROBES}}
            rows.append(row)
            print(f"{n:3d} layers: normal {row['normal_db']:.1f} dB, 60 degrees {row['oblique_db']:.1f} dB", flush=True)
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    with open(os.path.join(HERE, "results", "pml_reflection.json"), "w") as fh:
        json.dump({"scene": "data/scenes/pml_reflection_tmz.toml",
                   "reference": "data/scenes/pml_reflection_tmz_reference.toml", "rows": rows}, fh, indent=1)


if __name__ == "__main__":
    sys.exit(main())
