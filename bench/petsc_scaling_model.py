"""Scaling model of the PETSc stepper to 1e9 unknowns, from one measured 2-rank run.

Usage: petsc_scaling_model.py EXPORT_DIR RANKS_JSON [--mem GB/s] [--net GB/s] [--latency us]

EXPORT_DIR is ``sph-op export --format petsc`` output (meta.json: sizes, nonzeros);
RANKS_JSON is ``ranks.json`` of ``mpiexec -n 2 ... step.py`` on it (halo entries per
rank). Prints the model's inputs and a Markdown table: per node the unknowns, bytes per
step, halo entries and bytes per step, and the predicted time per step for 16, 64 and
256 nodes, 2-D (TMz, coefficients measured here) and 3-D (Yee stencil, estimated), and
the subdomain size below which communication costs more than the memory traffic.

Model of one step on a node owning n unknowns as a square (cube) subdomain of side L:

    t = bytes(n) / B_mem + 2 * k * alpha + 8 * halo(L) / B_net

bytes: PETSc AIJ with 32-bit indices, per operator 12 B per nonzero (value + column),
4 B per row pointer, 16 B per output row (y read, z written), 8 B per input entry
(src/perf/throughput.rs, with PETSc's 4-byte row pointers). k neighbours (4 in 2-D,
6 in 3-D), one message each per MatMultAdd, two products per step. The halo is the
measured number of entries a rank receives per step per cell of subdomain edge
(2-D) times 4 L; in 3-D the Yee stencil's 2 tangential components per face cell and
side, times the same excess over the ideal straight cut that the Z-order blocks
show in 2-D, times 6 L^2. No overlap of communication and computation is assumed.
"""
import argparse
import json
import math
from pathlib import Path


def solve_crossover(bytes_per_unknown, halo_of_n, k, a):
    """Smallest n with compute time >= communication time (bisection on log n)."""
    comm = lambda n: 2 * k * a.latency * 1e-6 + 8 * halo_of_n(n) / (a.net * 1e9)
    comp = lambda n: bytes_per_unknown * n / (a.mem * 1e9)
    lo, hi = 1.0, 1e12
    for _ in range(200):
        mid = math.sqrt(lo * hi)
        if comp(mid) >= comm(mid):
            hi = mid
        else:
            lo = mid
    return hi


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("export_dir")
    ap.add_argument("ranks_json")
    ap.add_argument("--mem", type=float, default=100.0, help="node memory bandwidth, GB/s")
    ap.add_argument("--net", type=float, default=12.5, help="network bandwidth per node, GB/s")
    ap.add_argument("--latency", type=float, default=2.0, help="network latency, microseconds")
    ap.add_argument("--unknowns", type=float, default=1e9)
    a = ap.parse_args()
    meta = json.loads((Path(a.export_dir) / "meta.json").read_text())
    ranks = json.loads(Path(a.ranks_json).read_text())
    ne, nh = meta["e_len"], meta["h_len"]
    nnz = meta["nnz_C_EH"] + meta["nnz_C_HE"]
    unknowns = ne + nh
    step_bytes = 12 * nnz + 4 * unknowns + 16 * unknowns + 8 * unknowns
    b2 = step_bytes / unknowns
    cells = ne  # TMz Yee: one Ez node per cell (plus one row and column)
    edge = math.sqrt(cells)
    halos = [r["halo_entries_per_step"] for r in ranks["per_rank"]]
    assert len(halos) == 2, "needs the ranks.json of a 2-rank run"
    per_edge_cell = sum(halos) / 2 / edge  # received per rank per cell of the cut
    excess = per_edge_cell / 1.0  # the ideal straight Yee cut: 1 entry per cell and side
    upc2 = unknowns / cells
    # 3-D Yee, nearest neighbours: 6 unknowns per cell, 4 nonzeros per row.
    b3 = 12 * 4 + 4 + 16 + 8
    halo2 = lambda n: 4 * per_edge_cell * math.sqrt(n / upc2)
    halo3 = lambda n: 6 * 2 * excess * (n / 6) ** (2 / 3)
    print(f"inputs: {unknowns} unknowns, {nnz} nonzeros; {b2:.1f} B per unknown-step (2-D, measured operators), "
          f"{b3:.1f} (3-D Yee estimate); halo {per_edge_cell:.3f} entries per edge cell per rank and step "
          f"(ranks {halos}, cut of {edge:.0f} cells); B_mem {a.mem} GB/s, B_net {a.net} GB/s, latency {a.latency} us")
    print()
    print("| case | nodes | unknowns per node | bytes per step per node | halo entries per step | halo bytes | t memory | t network | predicted ms/step | communication share |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for label, bpu, halo, k in (("2-D TMz", b2, halo2, 4), ("3-D Yee (est.)", b3, halo3, 6)):
        for nodes in (16, 64, 256):
            n = a.unknowns / nodes
            t_mem = bpu * n / (a.mem * 1e9)
            h = halo(n)
            t_net = 2 * k * a.latency * 1e-6 + 8 * h / (a.net * 1e9)
            t = t_mem + t_net
            print(f"| {label} | {nodes} | {n:.3g} | {bpu * n / 1e9:.2f} GB | {h:,.0f} | {8 * h / 1e6:.2f} MB | "
                  f"{1e3 * t_mem:.2f} ms | {1e3 * t_net:.3f} ms | {1e3 * t:.2f} | {100 * t_net / t:.2f} % |")
    for label, bpu, halo, k in (("2-D TMz", b2, halo2, 4), ("3-D Yee (est.)", b3, halo3, 6)):
        n = solve_crossover(bpu, halo, k, a)
        side = lambda n: math.sqrt(n / upc2) if k == 4 else (n / 6) ** (1 / 3)
        print(f"\ncrossover {label}: communication = memory traffic at n = {n:,.0f} unknowns per node "
              f"(side {side(n):.0f} cells), {a.unknowns / n:,.0f} nodes for {a.unknowns:.0e} unknowns")
        bw = solve_crossover(bpu, halo, 0, a)
        print(f"  halo bytes alone (no latency) = memory traffic at n = {bw:,.0f} unknowns (side {side(bw):.1f} cells)")


if __name__ == "__main__":
    main()
