#!/bin/bash
# test_cli_solve.sh: `landopt solve` end to end, in-process (no daemon).
#  - selftest: a real IPOPT solve, exit 0, status optimal, the closed-form check passed; the
#    same result as CSV (time + one column per series, units line); as OpenSim .sto refused;
#  - invalid jobs exit 3 and print the JSON pointer; text that is not JSON exits 3; a bad command
#    line exits 2;
#  - the skier on a very coarse short grid (8 nodes, -0.1..0.06 s, at most 40 iterations): the
#    exit code matches the result's status (0 only for optimal/acceptable), every series has one
#    value per node, summary, objective, solver statistics, verification and provenance exist;
#  - the flight phase (11 nodes) converges: exit 0, verification drift and RMSD small;
#  - minimize_acl warm-started from that result by job id (resolved from <id>.json next to the
#    job): the initial posture is held to the baseline's first node; its OpenSim files
#    (--format opensim) read by OpenSim's Storage rules (exact nRows x nColumns numbers a C++
#    stream parses: no nan) and hold what the JSON holds;
#  - SIGINT during a solve cancels it: exit 4, status "cancelled", the partial result written.
set -euo pipefail
B="${LANDOPT_BUILD_DIR:?}/clients/cli/landopt"
S="${LANDOPT_SOURCE_DIR:?}"
T="${LANDOPT_TEST_TMP:-/tmp/test_cli_solve}"
mkdir -p "$T"
fail() { echo "FAIL: $*" >&2; exit 1; }
expect_exit() { # want, then command
    local want=$1; shift
    set +e; "$@"; local got=$?; set -e
    [ "$got" = "$want" ] || fail "exit $got, expected $want: $*"
}

# --- selftest, and the writers
expect_exit 0 "$B" solve "$S/api/examples/selftest.json" -o "$T/self.json" --quiet
expect_exit 0 "$B" solve "$S/api/examples/selftest.json" -o "$T/self.csv" --format csv --quiet
# a selftest (a pendulum) has nothing an OpenSim model could read: refused, and said why
set +e; "$B" solve "$S/api/examples/selftest.json" -o "$T/self.sto" --format sto --quiet 2> "$T/self.err"; rc=$?; set -e
[ $rc = 3 ] && grep -q "selftest result has none" "$T/self.err" || fail "selftest as .sto: exit $rc: $(cat "$T/self.err")"
python3 - "$T" <<'PY'
import json, sys
t = sys.argv[1]
d = json.load(open(t + "/self.json"))
assert d["status"] == "optimal", d["status"]
assert d["verification"]["passed"] is True, d["verification"]
assert d["solver"]["iterations"] > 0 and d["solver"]["wall_s"] > 0
n = len(d["time"])
lines = open(t + "/self.csv").read().splitlines()
assert lines[0].split(",") == ["time"] + list(d["series"]), lines[0]
assert lines[1].split(",")[0] == "s" and len(lines) == n + 2, (lines[1], len(lines))
PY

# --- invalid input
echo '{"process": "track", "inputs": {"grid": {"nodes": "many"}}}' > "$T/bad.json"
set +e; "$B" solve "$T/bad.json" 2> "$T/bad.err"; rc=$?; set -e
[ $rc = 3 ] || fail "invalid job exited $rc"
grep -q "/inputs/grid/nodes" "$T/bad.err" || fail "no pointer in: $(cat "$T/bad.err")"
echo '{"process": ' > "$T/notjson.json"
expect_exit 3 "$B" solve "$T/notjson.json" 2>/dev/null
expect_exit 2 "$B" solve 2>/dev/null
expect_exit 2 "$B" solve "$T/bad.json" --format xlsx 2>/dev/null

# --- the skier, coarse and short
cat > "$T/base.job.json" <<'J'
{"process": "track",
 "inputs": {"grid": {"t0": -0.1, "t1": 0.06, "nodes": 8},
            "solver": {"max_iter": 40, "max_wall_s": 60}}}
J
set +e; "$B" solve "$T/base.job.json" -o "$T/base.json" 2> "$T/base.err"; rc=$?; set -e
[ $rc = 0 ] || [ $rc = 1 ] || fail "skier solve exited $rc: $(tail -5 "$T/base.err")"
grep -q "iter" "$T/base.err" || fail "no progress lines"
python3 - "$T/base.json" $rc <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1])); rc = int(sys.argv[2])
ok = d["status"] in ("optimal", "acceptable")
assert (rc == 0) == ok, (rc, d["status"])
n = len(d["time"]); assert n == 8, n
assert abs(d["time"][0] + 0.1) < 1e-12 and abs(d["time"][-1] - 0.06) < 1e-12
s = d["series"]
for name, v in s.items():
    assert len(v) == n, name
    assert name in d["units"], name
need = ["q/trunk_tx", "qdot/knee_angle_r", "a/vasti_r", "lce/soleus_l", "u/hamstrings_r",
        "muscle_force/vasti_r", "moment/knee_r_nm_per_kg", "snow/total_normal_bw",
        "snow/l_tangential_bw", "knee_r/F_acl_n", "knee_l/F_acl_bw", "knee_r/Ftf_bw",
        "angle/trunk_lean_deg", "angle/knee_flexion_l_deg", "data/knee_angle_r"]
for k in need: assert k in s, k
assert len([k for k in s if k.startswith("q/")]) == 25
# eq. 3c: the hip at the first node is the data's
assert abs(s["q/trunk_tx"][0] - s["data/trunk_tx"][0]) < 1e-9
assert abs(s["q/trunk_ty"][0] - s["data/trunk_ty"][0]) < 1e-9
# bounds
for k in s:
    if k.startswith("u/") or k.startswith("a/"):
        assert all(-1e-6 <= x <= 1 + 1e-6 for x in s[k]), k
# reporting convention: knee flexion = -knee_angle in degrees
assert abs(s["angle/knee_flexion_r_deg"][3] + math.degrees(s["q/knee_angle_r"][3])) < 1e-6
sm = d["summary"]
for k in ("peak_acl_bw", "peak_grf_bw", "rmsd_deg", "at_peak_acl_r", "iterations"):
    assert k in sm, k
assert len(sm["rmsd_deg"]) == 7 and len(sm["rmsd_m"]) == 2
assert set(d["objective"]) >= {"tracking", "effort", "total"}
for k in ("iterations", "wall_s", "ipopt_s", "eval_s", "primal_infeasibility"):
    assert k in d["solver"], k
v = d["verification"]
assert "max_q_drift_deg" in v and "max_trunk_drift_m" in v, v
p = d["provenance"]
assert len(p["model_hash"]) == 16 and len(p["data_hash"]) == 16 and p["estimates"], p
assert len(d["stick"]) == n and len(d["stick"][0]) == 46
print("skier: %s after %d iterations, %.1f s" % (d["status"], sm["iterations"], sm["solve_seconds"]))
PY

# --- a converged skier solve (the flight phase before touchdown, 11 nodes): exit 0, and the
#     forward simulation of its excitations stays on the collocation trajectory; with node 0's
#     muscle envelope (constraints.initial_muscle_envelope, off by default). At IPOPT's
#     tol, not its acceptable level: the continuation below needs a converged solution (with
#     the muscles' rows at node 0 an acceptable_tol 0.01 / acceptable_iter 10 stop came at
#     iteration 73, before the optimum at 95, and its restart then took 16 iterations)
cat > "$T/flight.job.json" <<'J'
{"process": "track",
 "inputs": {"grid": {"t0": -0.1, "t1": -0.03, "nodes": 11},
            "acl": {"touchdown_s": -0.09, "window_s": 0.01},
            "constraints": {"initial_muscle_envelope": true},
            "solver": {"max_iter": 600, "max_wall_s": 120}}}
J
set +e; "$B" solve "$T/flight.job.json" -o "$T/flight.json" --quiet 2> "$T/flight.err"; rc=$?; set -e
[ $rc = 0 ] || fail "the flight-phase solve did not converge (exit $rc): $(tail -4 "$T/flight.err")"
python3 - "$T/flight.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert d["status"] in ("optimal", "acceptable"), d["status"]
v = d["verification"]
assert v["completed"] and v["max_q_drift_deg"] < 2.0 and v["max_trunk_drift_m"] < 0.01, v
assert max(d["summary"]["rmsd_deg"].values()) < 2.0, d["summary"]["rmsd_deg"]
assert max(x for x in d["series"]["snow/total_normal_bw"] if x is not None) < 0.1  # in the air
assert d["series"]["snow/total_normal_bw"][0] is None  # node 0 has no dynamics
print("flight: %s, %d iterations, drift %.3f deg" % (d["status"], d["solver"]["iterations"],
                                                     v["max_q_drift_deg"]))
PY

# --- a result carries its multipliers: the same job warm-started from it (same grid) continues
#     the converged solution (a few iterations, the same objective) instead of re-converging
python3 - "$T/flight.job.json" "$T/flight2.job.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); j["inputs"]["warm_start"] = {"job": "flight"}
json.dump(j, open(sys.argv[2], "w"))
PY
set +e; "$B" solve "$T/flight2.job.json" -o "$T/flight2.json" --quiet 2> "$T/flight2.err"; rc=$?; set -e
[ $rc = 0 ] || fail "the flight job warm-started from its result exited $rc: $(tail -4 "$T/flight2.err")"
python3 - "$T/flight.json" "$T/flight2.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
m = a["multipliers"]
# the intervals' 82 rows each, then node 0's envelope of the 16 contraction rows, lower points
# and upper ones (core/ocp.h, "Node 0")
assert m["initial_envelope_rows"] == list(range(66, 82)), m.get("initial_envelope_rows")
assert m["rows"] == "physical" and m["nvar"] == 11 * 98 and m["ncon"] == 10 * 82 + 32, (m["nvar"], m["ncon"])
assert len(m["lambda"]) == m["ncon"] and len(m["z_L"]) == len(m["z_U"]) == m["nvar"]
assert a["solver"]["warm_multipliers"] is False and b["solver"]["warm_multipliers"] is True
ia, ib = a["solver"]["iterations"], b["solver"]["iterations"]
oa, ob = a["objective"]["total"], b["objective"]["total"]
assert ib <= max(5, ia // 10), (ia, ib)  # continued, not re-converged
assert abs(ob - oa) <= 1e-3 * abs(oa), (oa, ob)
print("flight continued from its result: %d iterations after %d, objective %.6g -> %.6g" % (ib, ia, oa, ob))
PY

# --- stage_warm_start 0: a later stage of a sweep starts from its neighbour's primal solution
#     only (no multipliers), also when the job itself is a warm start (warm_start 1); 1 (the
#     default) hands the multipliers over
for sws in 0 1; do
python3 - "$T/flight.job.json" "$T/sweep$sws.job.json" "$sws" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["process"] = "sweep"
j["inputs"]["warm_start"] = {"job": "flight"}
j["inputs"]["sweep"] = {"weights": [0, 0]}
j["inputs"]["solver"].update({"warm_start": 1, "stage_warm_start": int(sys.argv[3])})
json.dump(j, open(sys.argv[2], "w"))
PY
set +e; "$B" solve "$T/sweep$sws.job.json" -o "$T/sweep$sws.json" --quiet 2> "$T/sweep$sws.err"; rc=$?; set -e
[ $rc = 0 ] || fail "the sweep with stage_warm_start $sws exited $rc: $(tail -4 "$T/sweep$sws.err")"
python3 - "$T/sweep$sws.json" "$sws" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); sws = int(sys.argv[2])
w = [st["solver"]["warm_multipliers"] for st in d["stages"]]
print("sweep, stage_warm_start %d: multipliers handed over per stage %s" % (sws, w))
assert w == [True, bool(sws)], w
PY
done

# --- stage_continuation: a later stage from w = 0 to w > 0 is solved at f w first (the stage
#     document names it); a step between nonzero weights in one solve
python3 - "$T/flight.job.json" "$T/cont.job.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["process"] = "sweep"
j["inputs"]["warm_start"] = {"job": "flight"}
j["inputs"]["sweep"] = {"weights": [0, 1, 2]}
j["inputs"]["solver"].update({"stage_continuation": 0.3})
json.dump(j, open(sys.argv[2], "w"))
PY
set +e; "$B" solve "$T/cont.job.json" -o "$T/cont.json" --quiet 2> "$T/cont.err"; rc=$?; set -e
[ $rc = 0 ] || fail "the sweep with stage_continuation exited $rc: $(tail -4 "$T/cont.err")"
python3 - "$T/cont.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
c = [st["solver"]["continuation_weight"] for st in d["stages"]]
print("sweep 0, 1, 2 with stage_continuation 0.3: intermediate weights %s, statuses %s"
      % (c, [st["status"] for st in d["stages"]]))
assert c[0] is None and abs(c[1] - 0.3) < 1e-12 and c[2] is None, c
assert all(st["status"] in ("optimal", "acceptable") for st in d["stages"])
PY

# --- warm start by job id, initial posture held to the baseline's
cat > "$T/acl.job.json" <<'J'
{"process": "minimize_acl",
 "inputs": {"grid": {"t0": -0.1, "t1": 0.06, "nodes": 8},
            "warm_start": {"job": "base"},
            "solver": {"max_iter": 5, "max_wall_s": 60}}}
J
set +e; "$B" solve "$T/acl.job.json" -o "$T/acl.json" --quiet 2> "$T/acl.err"; rc=$?; set -e
[ $rc = 0 ] || [ $rc = 1 ] || fail "minimize_acl exited $rc: $(tail -5 "$T/acl.err")"
grep -q "resolved from" "$T/acl.err" || fail "warm start not resolved: $(cat "$T/acl.err")"
python3 - "$T/base.json" "$T/acl.json" <<'PY'
import json, sys
b = json.load(open(sys.argv[1])); a = json.load(open(sys.argv[2]))
assert a["weight"] == 1.0 and "acl" in a["objective"], a["objective"]
# the OCP's weighted J_acl equals the one recomputed from the result's knee traces
o = a["objective"]
assert abs(o["acl"] - o["acl_unweighted"]) <= 1e-9 + 1e-6 * o["acl"], o
assert set(a["tracked"]) == set(k[5:] for k in a["series"] if k.startswith("data/")), a["tracked"]
for k, v in b["series"].items():
    if k.startswith("q/"):
        assert abs(a["series"][k][0] - v[0]) < 1e-9, (k, a["series"][k][0], v[0])
PY
# --- summary of result files (no daemon): a column per file, the JSON rows are each file's
#     summary computed again (the stored one removed first must come back the same)
python3 - "$T/base.json" "$T/base_nosummary.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); d.pop("summary"); json.dump(d, open(sys.argv[2], "w"))
PY
"$B" summary "$T/base.json" "$T/acl.json" > "$T/summary.txt" || fail "summary of two files: exit $?"
head -1 "$T/summary.txt" | grep -q "base .*acl" || fail "summary columns: $(head -1 "$T/summary.txt")"
grep -q "peak ACL force right" "$T/summary.txt" || fail "summary table: $(cat "$T/summary.txt")"
"$B" summary "$T/base_nosummary.json" --json > "$T/summary.json" || fail "summary --json of a file"
python3 - "$T/base.json" "$T/summary.json" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))["summary"]; row = json.load(open(sys.argv[2]))["solves"][0]
assert row["name"] == "base_nosummary", row["name"]
assert abs(row["peak_acl_bw"]["r"] - b["peak_acl_bw"]["r"]) < 1e-9, (row["peak_acl_bw"], b["peak_acl_bw"])  # the file has 12 digits
assert row["rmsd_deg"].keys() == b["rmsd_deg"].keys()
for k in b["rmsd_deg"]: assert abs(row["rmsd_deg"][k] - b["rmsd_deg"][k]) < 1e-9 * (1 + b["rmsd_deg"][k]), k
PY
echo '{"not": "a result"}' > "$T/junk.json"
set +e; "$B" summary "$T/junk.json" 2> "$T/junk.err"; rc=$?; set -e
[ $rc = 3 ] && grep -q "junk.json is not a landopt result" "$T/junk.err" \
  || fail "summary of a non-result: exit $rc, $(cat "$T/junk.err")"

set +e; "$B" solve "$T/acl.job.json" -o "$T/acl_os" --format opensim --quiet 2>/dev/null; rc=$?; set -e
[ $rc = 0 ] || [ $rc = 1 ] || fail "minimize_acl --format opensim exited $rc"
python3 - "$T" <<'PY'
import json, math, re, sys
t = sys.argv[1]
d = json.load(open(t + "/acl.json")); n = len(d["time"])
num = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")  # what a C++ stream reads
def storage(path):
    lines = open(path).read().split("\n")
    keys, k = {}, 0
    while lines[k].strip() != "endheader":
        m = re.match(r"\s*([^ \t=]+)[ \t=]*(.*)", lines[k])
        if m: keys[m.group(1)] = m.group(2).strip()
        k += 1
    nr, nc = int(keys["nRows"]), int(keys["nColumns"])
    labels = lines[k + 1].split("\t")
    assert len(labels) == nc and labels[0] == "time" and all(" " not in l for l in labels), path
    rows = [l.split("\t") for l in lines[k + 2:] if l]
    assert len(rows) == nr and all(len(r) == nc for r in rows), (path, len(rows), nr)
    assert lines[-1] == "" and all(l for l in lines[k + 2:-1]), path  # no empty line inside
    for r in rows:
        for c in r: assert num.match(c), (path, c)
    return keys, labels, [[float(c) for c in r] for r in rows]
ks, ls, rs = storage(t + "/acl_os.sto")
assert ks["inDegrees"] == "no" and len(ls) == 1 + 50 + 32, len(ls)
c = ls.index("/jointset/knee_r/knee_angle_r/value")
assert max(abs(r[c] - q) for r, q in zip(rs, d["series"]["q/knee_angle_r"])) < 1e-8
c = ls.index("/forceset/vasti_l/fiber_length")
lo = d["muscle_lceopt_m"]["vasti_l"]
assert max(abs(r[c] - lo * x) for r, x in zip(rs, d["series"]["lce/vasti_l"])) < 1e-9
km, lm, rm = storage(t + "/acl_os.mot")
assert km["inDegrees"] == "yes"
c = lm.index("hip_flexion_r")
assert max(abs(r[c] - math.degrees(q)) for r, q in zip(rm, d["series"]["q/hip_flexion_r"])) < 1e-6
kc, lc, rc = storage(t + "/acl_os_controls.sto")
assert lc[1:] == ["/forceset/" + k[2:] for k in d["series"] if k.startswith("u/")], lc
kd, ld, rd = storage(t + "/acl_os_derived.sto")
assert len(rd) == n - 1 and abs(rd[0][0] - d["time"][1]) < 1e-9  # node 0 has no loads
for name in ("knee_r/F_acl_bw", "moment/knee_r_nm_per_kg", "snow/total_normal_bw",
             "angle/trunk_lean_deg", "muscle_force/vasti_r_n"):
    assert name in ld, name
c = ld.index("knee_r/F_acl_bw")
assert max(abs(r[c] - x) for r, x in zip(rd, d["series"]["knee_r/F_acl_bw"][1:])) < 1e-8
print("opensim files: states %dx%d, motion %dx%d, controls %dx%d, derived %dx%d" %
      (len(rs), len(ls), len(rm), len(lm), len(rc), len(lc), len(rd), len(ld)))
PY
echo '{"process": "minimize_acl", "inputs": {"warm_start": {"job": "nosuchjob"}}}' > "$T/ref.json"
expect_exit 3 "$B" solve "$T/ref.json" --quiet 2>/dev/null

# --- SIGINT cancels
# (tolerances no solve reaches, so it is still running when the signal comes)
sed 's/"max_iter": 40/"max_iter": 3000, "tol": 1e-12, "constr_viol_tol": 1e-12/' \
    "$T/base.job.json" > "$T/long.job.json"
"$B" solve "$T/long.job.json" -o "$T/long.json" 2> "$T/long.err" &
pid=$!
for _ in $(seq 100); do grep -q "iter    3" "$T/long.err" 2>/dev/null && break; sleep 0.2; done
kill -INT $pid
set +e; wait $pid; rc=$?; set -e
[ $rc = 4 ] || fail "cancelled solve exited $rc: $(tail -3 "$T/long.err")"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['status']=='cancelled', d['status']" "$T/long.json"
echo "test_cli_solve: ok"
