#!/usr/bin/env bash
# Strong scaling of the PETSc stepper (python/sph_op_petsc/step.py) from 1 to 2 MPI
# ranks against sph-op's own stepper on 1 and 2 threads, on the same operators
# (data/scenes/petsc_scaling_tmz_1000.toml). The four runs are interleaved in every
# repeat so that they share the machine's load; the summary gives medians.
#
# Usage: bench/petsc_scaling.sh WORK_DIR [REPEATS=5] [STEPS=100] > results.json
# Needs target/release/sph-op, mpiexec and petsc4py for /usr/bin/python3
# (SPH_OP_PETSC_PYTHON overrides the interpreter).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=$1
repeats=${2:-5}
steps=${3:-100}
bin=$root/target/release/sph-op
py=${SPH_OP_PETSC_PYTHON:-/usr/bin/python3}
scene=$root/data/scenes/petsc_scaling_tmz_1000.toml
mkdir -p "$work"
[ -f "$work/ops.sphop" ] || "$bin" build "$scene" -o "$work/ops.sphop" >&2
[ -d "$work/petsc" ] || "$bin" export "$work/ops.sphop" --format petsc -o "$work/petsc" >&2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
lines=$work/runs.jsonl
: >"$lines"
for r in $(seq "$repeats"); do
    for t in 1 2; do
        RAYON_NUM_THREADS=$t "$bin" step --ops "$work/ops.sphop" --steps "$steps" --json \
            -o "$work/run_sphop" |
            "$py" -c "import json,sys; s=json.load(sys.stdin); print(json.dumps({'run': 'sph-op', 'workers': $t, 'ms_per_step': 1e3*s['step_s']/s['steps'], 'load': open('/proc/loadavg').read().split()[0]}))" >>"$lines"
    done
    for n in 1 2; do
        mpiexec -n "$n" "$py" "$root/python/sph_op_petsc/step.py" "$work/petsc" \
            -o "$work/run_petsc$n" --steps "$steps" --json |
            "$py" -c "import json,sys; s=json.load(sys.stdin); print(json.dumps({'run': 'petsc', 'workers': $n, 'ms_per_step': s['ms_per_step_mean'], 'ms_per_step_median': s['ms_per_step'], 'per_rank': s['per_rank'], 'load': open('/proc/loadavg').read().split()[0]}))" >>"$lines"
    done
    echo "repeat $r done" >&2
done
"$py" - "$lines" <<'PY'
import json, statistics, sys
runs = [json.loads(l) for l in open(sys.argv[1])]
out = {"runs": runs, "median_ms_per_step": {}}
for key in sorted({(r["run"], r["workers"]) for r in runs}):
    v = [r["ms_per_step"] for r in runs if (r["run"], r["workers"]) == key]
    out["median_ms_per_step"][f"{key[0]}-{key[1]}"] = statistics.median(v)
print(json.dumps(out, indent=1))
PY
