#!/usr/bin/env bash
# bench_coldstart.sh: the spread of the study's cold baseline over seeded perturbations of its
# initial guess (issue 12: five cold starts end within 2 % on the objective and the peak ACL
# force). Each solve is the baseline of the default study (bundled reference landing,
# data/reference_landing_sigma.json, the job format's default grid or --nodes N, job-default
# solver options) started from the guess from the data moved by the solver option
# guess_perturbation (every free variable by up to AMP of its nominal size: 1 m, 1 rad,
# 10 m/s or rad/s, 1 for activations, fibre lengths and excitations; api/FORMATS.md) in the
# shape --shape (guess_perturbation_shape: modes, the same smooth function of time on every
# grid, the default; nodes, independent noise per node, rounds 3-6) with guess_seed 1..K.
#
#   bench/bench_coldstart.sh [--build DIR] [--out DIR] [--nodes N] [--starts K] [--amp AMP]
#                            [--shape modes|nodes] [--solver JSON] [--compare] [--first S]
#                            [--report-only]
#
# Prints per start: status, iterations, CPU seconds, objective, peak ACL force right / left
# [BW]; then the spread (max - min) / mean of each in per cent, and the median and range of the
# iterations and CPU seconds. Defaults: 5 starts, AMP 0.02. Run it under `nice -n 10`.
# --compare runs the same starts on N (--nodes, default 60) and on 2N nodes (in --out/N<n>) and
# prints the two side by side with the ratios 2N / N of the median iterations and of the CPU
# seconds per iteration (issue 12: iterations change by < 30 %, CPU per iteration linear in N,
# i.e. a ratio of about 2); with --amp 0 it is one unperturbed start per grid.
# --first S solves seeds S..K only and reports 1..K from the files in --out (more starts later).
# Results land in --out (default /tmp/landopt-bench-coldstart).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
out=/tmp/landopt-bench-coldstart
nodes=""
starts=5
amp=0.02
shape=modes
extra='{}'
report_only=0
compare=0
first=1
while [[ $# -gt 0 ]]; do
    case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --nodes) nodes="$2"; shift 2 ;;
    --starts) starts="$2"; shift 2 ;;
    --amp) amp="$2"; shift 2 ;;
    --shape) shape="$2"; shift 2 ;;
    --solver) extra="$2"; shift 2 ;;
    --compare) compare=1; shift ;;
    --first) first="$2"; shift 2 ;;
    --report-only) report_only=1; shift ;;
    -h | --help) sed -n '2,24p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_coldstart.sh: unknown option $1" >&2; exit 2 ;;
    esac
done
landopt="$build/clients/cli/landopt"
[[ -x "$landopt" ]] || { echo "bench_coldstart.sh: build landopt first ($landopt)" >&2; exit 2; }
export LANDOPT_DATA_DIR="$here/data"
[[ "$amp" == 0 || "$amp" == 0.0 ]] && starts=1
run_grid() { # DIR NODES ("" = the job format's default grid): the starts, then the table
    local dir="$1" n="$2" k="$starts"
    mkdir -p "$dir"
    echo "load: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores; $(date -u +%FT%TZ); commit $(git -C "$here" rev-parse --short HEAD); amp $amp, shape $shape, nodes ${n:-default}" | tee "$dir/bench.tsv"
    printf "%-8s %-14s %5s %8s %10s %7s %7s\n" seed status iter cpu_s objective acl_r acl_l | tee -a "$dir/bench.tsv"
    for seed in $(seq 1 "$k"); do
        name="seed$seed"
        if [[ $report_only == 0 && $seed -ge $first ]]; then
            python3 - "$here" "$dir/$name.job.json" "$seed" "$amp" "$n" "$extra" "$shape" <<'PY'
import json, sys
here, path, seed, amp, nodes, extra, shape = sys.argv[1:8]
solver = {"guess_perturbation": float(amp), "guess_seed": int(seed), "max_wall_s": 3000,
          "guess_perturbation_shape": shape}
solver.update(json.loads(extra))
inputs = {"tracking": {"reference": "reference_landing"},
          "sigma": json.load(open(here + "/data/reference_landing_sigma.json")), "solver": solver}
if nodes:
    inputs["grid"] = {"nodes": int(nodes)}
json.dump({"process": "track", "inputs": inputs}, open(path, "w"), indent=1)
PY
            /usr/bin/time -f "%U %S %e" -o "$dir/$name.time" "$landopt" solve "$dir/$name.job.json" \
                -o "$dir/$name.json" --quiet >"$dir/$name.log" 2>&1 || true
        fi
    done
    python3 - "$dir" "$k" <<'PY' | tee -a "$dir/bench.tsv"
import json, sys
out, starts = sys.argv[1], int(sys.argv[2])
rows = []
for seed in range(1, starts + 1):
    try:
        r = json.load(open(f"{out}/seed{seed}.json"))
        u, s = (float(x) for x in open(f"{out}/seed{seed}.time").read().split("\n")[-2].split()[:2])
    except Exception as e:
        print(f"seed{seed:<4d} no result ({e})"); continue
    acl = r["summary"]["peak_acl_bw"]
    row = (r["status"], r["solver"]["iterations"], u + s, r["objective"]["total"], acl["r"], acl["l"])
    rows.append(row)
    print(f"seed{seed:<4d} {row[0]:14s} {row[1]:5d} {row[2]:8.1f} {row[3]:10.6f} {row[4]:7.3f} {row[5]:7.3f}")
def spread(k):
    v = [r[k] for r in rows if r[0] in ("optimal", "acceptable")]
    return 100 * (max(v) - min(v)) / (sum(v) / len(v)) if len(v) > 1 else float("nan")
conv = sum(r[0] in ("optimal", "acceptable") for r in rows)
its = sorted(r[1] for r in rows)
cpu = sorted(r[2] for r in rows)
if rows:
    print(f"iterations: median {its[len(its) // 2]}, range {its[0]}-{its[-1]}; CPU s: median "
          f"{cpu[len(cpu) // 2]:.1f}, range {cpu[0]:.1f}-{cpu[-1]:.1f}; CPU s per iteration: median "
          f"{sorted(r[2] / max(1, r[1]) for r in rows)[len(rows) // 2]:.3f}")
print(f"converged {conv} of {starts}; spread (max-min)/mean over the converged: objective "
      f"{spread(3):.2f} %, peak ACL right {spread(4):.2f} %, left {spread(5):.2f} %")
PY
}
if [[ $compare == 0 ]]; then
    run_grid "$out" "$nodes"
    exit 0
fi
n1="${nodes:-60}"
n2=$((2 * n1))
run_grid "$out/N$n1" "$n1"
run_grid "$out/N$n2" "$n2"
python3 - "$out" "$n1" "$n2" "$starts" <<'PY' | tee "$out/compare.tsv"
import json, sys
out, n1, n2, k = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
def grid(n):
    its, cpi, conv = [], [], 0
    for seed in range(1, k + 1):
        try:
            r = json.load(open(f"{out}/N{n}/seed{seed}.json"))
            u, s = (float(x) for x in open(f"{out}/N{n}/seed{seed}.time").read().split("\n")[-2].split()[:2])
        except Exception:
            continue
        it = r["solver"]["iterations"]
        its.append(it)
        cpi.append((u + s) / max(1, it))
        conv += r["status"] in ("optimal", "acceptable")
    med = lambda v: sorted(v)[len(v) // 2] if v else float("nan")
    return its, med(its), med(cpi), conv
a, b = grid(n1), grid(n2)
print(f"N against 2N ({k} start(s) each):")
print(f"{'nodes':>6s} {'iterations per start':>28s} {'median':>7s} {'CPU s/it':>9s} {'converged':>9s}")
for n, g in ((n1, a), (n2, b)):
    print(f"{n:>6s} {' '.join(map(str, g[0])):>28s} {g[1]:7d} {g[2]:9.3f} {g[3]:5d}/{k}")
print(f"ratio 2N/N: median iterations {b[1] / a[1]:.2f} (target < 1.3), CPU s per iteration "
      f"{b[2] / a[2]:.2f} (linear in N: 2.0)")
PY
