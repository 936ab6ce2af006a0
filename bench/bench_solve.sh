#!/usr/bin/env bash
# bench_solve.sh: L-BFGS against the exact Hessian (core/ocp_hessian.c) on the study's baseline,
# on the default grid and on twice as many nodes, side by side, in one run.
#
#   bench/bench_solve.sh [--build DIR] [--nodes N] [--max-iter K] [--max-wall S] [--solver JSON]
#                        [--hessians "limited-memory exact"] [--out DIR] [--report-only]
#                        [--trace] [--single]
#
# Each solve is the baseline of the default study (`landopt study`: the bundled reference landing
# with data/reference_landing_sigma.json, tracking + effort, the job format's default grid or
# --nodes N) from a cold start (the guess from the data), at the job-default tolerances (tol,
# constr_viol_tol and the ordering: the solver option table's defaults), and
# hessian_approximation limited-memory or exact. --solver adds or overrides solver options for
# all four solves (e.g. '{"mu_strategy": "monotone"}'); --hessians exact runs the exact Hessian
# only (N and 2N: the issue's "iterations change < 30 %, time per iteration linear in N").
# Printed per solve: status, iterations, wall and CPU seconds, CPU seconds per iteration, and the
# split of the wall time: our evaluations (model, Jacobian, objective; the Hessian separately),
# MUMPS (IPOPT's StdAugSystemSolverMultiSolve user + system CPU from print_timing_statistics: the augmented
# system's assembly and MUMPS's analysis, factorisations and solves)
# and the rest of IPOPT. The machine may be shared: the run prints the load average, and CPU
# seconds are the figure to compare.
# Results land in --out (default /tmp/landopt-bench-solve): jobs, results, IPOPT logs, bench.tsv;
# --report-only prints the table again from the files of an earlier run in --out.
# --trace runs each solve under bench/mumps_trace.c (LD_PRELOAD build/bench/libmumps_trace.so,
# IPOPT print_level 5) and prints a second table: MUMPS factorisations per iteration (one plus
# IPOPT's inertia corrections), the iterations whose step needed a Hessian regularisation
# delta_w > 0 (IPOPT's lg(rg) column) and its median, restoration iterations, the ordering MUMPS
# chose, entries in the factors (estimated by the analysis / actual), delayed pivots, flops and
# CPU per factorisation, the factorisation rate, and the CPU of all factorisations and of all
# solves (back-substitutions).
# --single solves the given grid only (not twice the nodes): one setting's figure, e.g.
# `bench/bench_solve.sh --trace --hessians exact --single --solver '{"perturb_dec_fact": 0.25}'`.
# The working directory's ipopt.opt, if any, is read by IPOPT (options the job cannot set).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
nodes=""
max_iter=3000
max_wall=1500
extra='{}'
report_only=0
hessians="limited-memory exact"
out=/tmp/landopt-bench-solve
trace=0
single=0
while [[ $# -gt 0 ]]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --nodes) nodes="$2"; shift 2 ;;
    --max-iter) max_iter="$2"; shift 2 ;;
    --max-wall) max_wall="$2"; shift 2 ;;
    --solver) extra="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --report-only) report_only=1; shift ;;
    --hessians) hessians="$2"; shift 2 ;;
    --trace) trace=1; shift ;;
    --single) single=1; shift ;;
    -h | --help) sed -n '2,37p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_solve.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
landopt="$build/clients/cli/landopt"
[[ -x "$landopt" ]] || { echo "bench_solve.sh: build landopt first ($landopt)" >&2; exit 2; }
mkdir -p "$out"
export LANDOPT_DATA_DIR="$here/data"
# the default grid: the job format's settings table (api/job.c, row grid.nodes), as printed by
# landopt-doc-tables (tools/doc_tables.c)
if [[ -z "$nodes" ]]; then
    nodes=$("$build/tools/landopt-doc-tables" job 2>/dev/null | awk -F' *[|] *' '$2 == "grid.nodes" {print $3}')
    [[ -n "$nodes" ]] || { echo "bench_solve.sh: cannot read the default grid; pass --nodes" >&2; exit 2; }
fi
echo "load: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores; $(date -u +%FT%TZ); commit $(git -C "$here" rev-parse --short HEAD)" | tee "$out/bench.tsv"

job() { # NAME NODES HESSIAN
    python3 - "$here" "$out/$1.job.json" "$2" "$3" "$max_iter" "$max_wall" "$extra" "$trace" <<'PY'
import json, sys
here, path, nodes, hess, max_iter, max_wall, extra, trace = sys.argv[1:9]
solver = {"hessian_approximation": hess, "max_iter": int(max_iter), "max_wall_s": float(max_wall),
          "print_level": 5 if trace == "1" else 3, "print_timing_statistics": "yes"}
solver.update(json.loads(extra))
inputs = {"tracking": {"reference": "reference_landing"},
          "sigma": json.load(open(here + "/data/reference_landing_sigma.json")),
          "grid": {"nodes": int(nodes)}, "solver": solver}
json.dump({"process": "track", "inputs": inputs}, open(path, "w"), indent=1)
PY
}

report() { # NAME: one line from the result, the IPOPT log and the process times
    python3 - "$out" "$1" <<'PY' | tee -a "$out/bench.tsv"
import json, re, sys
out, name = sys.argv[1:3]
try:
    r = json.load(open(f"{out}/{name}.json"))
except Exception as e:
    print(f"{name:22s} no result ({e})"); sys.exit(0)
s = r.get("solver", {})
log = open(f"{out}/{name}.ipopt.log").read()
def cpu(key):  # IPOPT's timer: user CPU, then "(sys: S wall: W)"; user + system
    m = re.search(key + r"[ .]*:\s*([0-9.]+)\s*\(sys:\s*([0-9.]+)", log)
    return float(m.group(1)) + float(m.group(2)) if m else float("nan")
# IPOPT 3.11 does not time MUMPS's numerical factorisation under LinearSystemFactorization;
# StdAugSystemSolverMultiSolve covers all of it (assembly of the augmented system, MUMPS's
# analysis, factorisation and solves, inertia corrections included)
fact, back = cpu("StdAugSystemSolverMultiSolve"), 0.0
u, sy = (float(x) for x in open(f"{out}/{name}.time").read().split("\n")[-2].split()[:2])
cpu_s = u + sy
wall, ev, hs = s.get("wall_s", float("nan")), s.get("eval_s", float("nan")), s.get("hessian_s", 0.0)
it = max(1, s.get("iterations", 0))
# shares of the process's CPU time (wall includes waiting for a core on a loaded machine):
# our evaluations are wall-clocked inside the process, scaled by cpu/wall
k = cpu_s / wall if wall > 0 else float("nan")
ours, hess = 100 * ev * k / cpu_s, 100 * hs * k / cpu_s
mumps = 100 * (fact + back) / cpu_s
print(f"{name:22s} {r.get('status','?'):14s} {s.get('iterations',0):5d} {wall:8.1f} {cpu_s:8.1f} "
      f"{cpu_s/it:9.3f} {ours:7.1f} {hess:7.1f} {mumps:7.1f} {100-ours-mumps:7.1f}")
PY
}

printf "%-22s %-14s %5s %8s %8s %9s %7s %7s %7s %7s\n" solve status iter wall_s cpu_s cpu_s/it \
    ours% hess% mumps% ipopt% | tee -a "$out/bench.tsv"
grids="$nodes"
[[ $single == 1 ]] || grids="$nodes $((2 * nodes))"
for n in $grids; do
    for h in $hessians; do
        name="N${n}_$h"
        if [[ $report_only == 0 ]]; then
            job "$name" "$n" "$h"
            pre=""
            [[ $trace == 1 ]] && pre="$build/bench/libmumps_trace.so"
            LD_PRELOAD="$pre" /usr/bin/time -f "%U %S" -o "$out/$name.time" "$landopt" solve \
                "$out/$name.job.json" -o "$out/$name.json" --quiet >"$out/$name.ipopt.log" 2>&1 || true
        fi
        report "$name"
    done
done
if grep -qs "^mumps_trace" "$out"/N*.ipopt.log; then
    echo
    printf "%-22s %5s %7s %6s %6s %5s %4s %9s %9s %7s %9s %8s %6s %8s %8s\n" solve iter fact/it \
        reg_it lg_rg resto ord est_fill fill delayed flops/f cpu_s/f GF/s fact_s solve_s |
        tee -a "$out/bench.tsv"
    grids="$nodes"
[[ $single == 1 ]] || grids="$nodes $((2 * nodes))"
for n in $grids; do
        for h in $hessians; do
            python3 "$here/bench/mumps_trace_report.py" "$out/N${n}_$h.ipopt.log" "N${n}_$h" |
                tee -a "$out/bench.tsv"
        done
    done
    python3 "$here/bench/mumps_trace_report.py" --legend
fi
echo "columns: ours% = our evaluations incl. the Hessian, hess% = the Hessian alone, mumps% = IPOPT's"
echo "StdAugSystemSolverMultiSolve (MUMPS), ipopt% = the rest; shares of the process CPU."
