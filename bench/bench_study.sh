#!/usr/bin/env bash
# bench_study.sh: what the paper's study costs, and what each speed lever buys.
#
#   bench/bench_study.sh [--build DIR] [--nodes N] [--levers] [--out DIR]
#
# Solves, with `landopt solve` on the reference landing (data/reference_landing.csv, sigma from
# data/reference_landing_sigma.json), each job once, in this order:
#   baseline     track (J1 + J2) from the data guess on the default grid (or --nodes N)
#   acl_warm     minimize_acl (w = 1) warm-started from the baseline's solution, holding its
#                first-node posture (what `landopt study` does)
#   acl_cold     the same ACL job from the data guess (no warm start), same posture held
# and prints per job: status, IPOPT iterations, wall time, the split of the wall time inside
# IPOPT (factorisations, line search, ...) vs our evaluations (model, Jacobian, objective), and
# the time per iteration per node. With --levers it then re-solves the baseline with one change
# each: the grid (0.5x, 2x nodes), MUMPS ordering (AMD 0, METIS 5 vs automatic 7), tolerance
# (1e-3, 1e-6 vs 1e-4), NLP scaling (none vs gradient-based), barrier strategy (monotone vs
# adaptive), and the warm ACL job with IPOPT's warm-start options (warm_start 1, mu_init 1e-4).
# Figures are measured on this machine at the time of the run; nothing is cached.
# Results land in --out (default /tmp/landopt-bench-study): one JSON result per job and
# bench.tsv with the table. Needs python3 (to read the results).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
nodes=""
levers=0
out=/tmp/landopt-bench-study
while [[ $# -gt 0 ]]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --nodes) nodes="$2"; shift 2 ;;
    --levers) levers=1; shift ;;
    --out) out="$2"; shift 2 ;;
    -h | --help) sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_study.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
landopt="$build/clients/cli/landopt"
[[ -x "$landopt" ]] || { echo "bench_study.sh: build landopt first ($landopt)" >&2; exit 2; }
mkdir -p "$out"
export LANDOPT_DATA_DIR="$here/data"
sigma="$(cat "$here/data/reference_landing_sigma.json")"
grid_nodes="${nodes:-60}"

# job PROCESS NODES SOLVER_JSON EXTRA_INPUTS_JSON -> job document on stdout
job() {
    python3 - "$1" "$2" "$3" "$4" "$sigma" <<'PY'
import json, sys
proc, nodes, solver, extra, sigma = sys.argv[1:6]
inputs = {"tracking": {"reference": "reference_landing"}, "sigma": json.loads(sigma),
          "grid": {"nodes": int(nodes)}, "solver": dict({"max_iter": 3000, "max_wall_s": 1800},
                                                        **json.loads(solver))}
inputs.update(json.loads(extra))
print(json.dumps({"process": proc, "inputs": inputs}))
PY
}

printf "%-26s %-14s %6s %9s %9s %9s %12s %s\n" job status iter wall_s ipopt_s eval_s "ms/it/node" notes | tee "$out/bench.tsv"
# run NAME PROCESS NODES SOLVER EXTRA
run() {
    local name="$1"
    job "$2" "$3" "$4" "$5" >"$out/$name.job.json"
    set +e
    "$landopt" solve "$out/$name.job.json" -o "$out/$name.json" --quiet 2>"$out/$name.err"
    set -e
    python3 - "$out/$name.json" "$name" "$3" <<'PY' | tee -a "$out/bench.tsv"
import json, sys
path, name, nodes = sys.argv[1], sys.argv[2], int(sys.argv[3])
try:
    r = json.load(open(path))
except Exception as e:
    print("%-26s %-14s (no result: %s)" % (name, "error", e)); sys.exit(0)
s = r.get("solver", {})
it = s.get("iterations", 0) or 0
wall, ip, ev = s.get("wall_s", float("nan")), s.get("ipopt_s", float("nan")), s.get("eval_s", float("nan"))
per = 1000.0 * wall / max(it, 1) / nodes
sm = r.get("summary", {})
pk = sm.get("peak_acl_bw", {})
print("%-26s %-14s %6d %9.1f %9.1f %9.1f %12.2f peakACL r %.3f l %.3f BW, GRF %.2f BW" % (
    name, r.get("status"), it, wall, ip, ev, per, pk.get("r", float("nan")),
    pk.get("l", float("nan")), sm.get("peak_grf_bw", float("nan"))))
PY
}

n="$grid_nodes"
run baseline track "$n" '{}' '{}'
base_res="$out/baseline.json"
# the ACL jobs hold the baseline's first-node posture and (warm) start from its solution
posture="$(python3 - "$base_res" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
names = [k for k in r["series"] if k.startswith("q/")]
print(json.dumps([r["series"][k][0] for k in names]))
PY
)"
warm_extra="{\"warm_start\": {\"result\": $(cat "$base_res")}, \"constraints\": {\"initial_posture\": {\"q\": $posture}}}"
cold_extra="{\"constraints\": {\"initial_posture\": {\"q\": $posture}}}"
printf '%s' "$warm_extra" >"$out/warm_extra.json"
run acl_warm minimize_acl "$n" '{}' "$(cat "$out/warm_extra.json")"
run acl_cold minimize_acl "$n" '{}' "$cold_extra"

if [[ $levers -eq 1 ]]; then
    run "baseline_nodes_$((n / 2))" track "$((n / 2))" '{}' '{}'
    run "baseline_nodes_$((2 * n))" track "$((2 * n))" '{}' '{}'
    run baseline_mumps_amd track "$n" '{"mumps_pivot_order": 0}' '{}'
    run baseline_mumps_metis track "$n" '{"mumps_pivot_order": 5}' '{}'
    run baseline_tol_1e-3 track "$n" '{"tol": 1e-3}' '{}'
    run baseline_tol_1e-6 track "$n" '{"tol": 1e-6}' '{}'
    run baseline_noscaling track "$n" '{"nlp_scaling_method": "none"}' '{}'
    run baseline_monotone track "$n" '{"mu_strategy": "monotone"}' '{}'
    run acl_warm_ipoptwarm minimize_acl "$n" '{"warm_start": 1, "mu_init": 1e-4}' "$(cat "$out/warm_extra.json")"
fi
echo "results and jobs: $out"
