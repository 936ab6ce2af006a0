#!/usr/bin/env bash
# test_study_coarse.sh: `landopt study` on a coarse version of the paper's study.
# The reference landing on a coarse uniform grid (STUDY_NODES, default 30 instead of 60), the
# baseline (tracking + effort) started from data/reference_synthesis.json (the model's own
# landing that the reference was made from, interpolated onto this grid; test_reference_synthesis
# keeps it consistent with today's model, so it is no stale guess; the default study starts cold,
# which takes minutes) and the ACL-minimising landing (+ w J_acl, warm-started from the baseline with
# IPOPT's multipliers, initial posture held). Checks the direction of the paper's effect, not its
# numbers: both solves converge, the ACL-minimising landing's peak ACL force on the leading
# (right) leg is lower than the baseline's by more than 5 %, J_acl falls, the kinematics change
# by less than 2.5 deg RMSD (a regression bound: the paper has < 1 deg), the initial posture is held, the files of -o are complete and agree
# with the printed table, and bad options are refused. 44 s on 2 cores at load 3 (2.4 min at 7).
set -euo pipefail
build="${LANDOPT_BUILD_DIR:-$(cd "$(dirname "$0")/../.." && pwd)/build}"
tmp="${LANDOPT_TEST_TMP:-$(mktemp -d)}/coarse"
rm -rf "$tmp" && mkdir -p "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }
landopt="$build/clients/cli/landopt"
[[ -x "$landopt" ]] || fail "$landopt not built"

# refusals first (cheap): usage 2
set +e
"$landopt" study --nodes 0 >/dev/null 2>&1; [[ $? -eq 2 ]] || fail "--nodes 0 not refused with 2"
"$landopt" study --sweep 1,x >/dev/null 2>&1; [[ $? -eq 2 ]] || fail "--sweep 1,x not refused with 2"
"$landopt" study --bogus >/dev/null 2>&1; [[ $? -eq 2 ]] || fail "unknown option not refused with 2"
"$landopt" study --tracking "$tmp/none.txt" -o "$tmp/x" >/dev/null 2>&1
[[ $? -eq 3 ]] || fail "a tracking file of unknown type not refused with 3"
set -e

src="${LANDOPT_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}"
nodes="${STUDY_NODES:-30}"
start=$(date +%s)
set +e
"$landopt" study --nodes "$nodes" --warm-start "$src/data/reference_synthesis.json" --no-mesh-check \
    --no-plots --quiet -o "$tmp/out" \
    >"$tmp/table.txt" 2>"$tmp/err.txt"
rc=$?
set -e
cat "$tmp/table.txt"
[[ $rc -eq 0 ]] || { cat "$tmp/err.txt"; fail "landopt study exited $rc"; }
echo "coarse study: $(( $(date +%s) - start )) s"
for f in study.json baseline.json baseline.csv baseline.sto baseline_controls.sto baseline.mot \
         baseline_derived.sto minimize_acl.json minimize_acl.csv minimize_acl.sto minimize_acl.mot; do
    [[ -s "$tmp/out/$f" ]] || fail "-o did not write $f"
done

python3 - "$tmp/out" "$tmp/table.txt" <<'PY'
import json, sys
out, table = sys.argv[1], open(sys.argv[2]).read()
b = json.load(open(out + "/baseline.json"))
m = json.load(open(out + "/minimize_acl.json"))
for r, name in ((b, "baseline"), (m, "minimize_acl")):
    if r["status"] not in ("optimal", "acceptable"):
        sys.exit("FAIL: %s did not converge: %s" % (name, r["status"]))
def peak(r, s):  # over the nodes after the first, as `landopt study` reports
    return max(r["series"]["knee_%s/F_acl_bw" % s][1:])
pb, pm = peak(b, "r"), peak(m, "r")
print("peak ACL right: baseline %.3f BW, minimize_acl %.3f BW" % (pb, pm))
if not pb > 0.05:
    sys.exit("FAIL: the baseline shows no ACL load on the leading leg (%.3f BW)" % pb)
if not pm < 0.95 * pb:
    sys.exit("FAIL: minimising the ACL force did not lower the leading leg's peak by 5 %% (%.3f vs %.3f)" % (pm, pb))
jb, jm = b["objective"]["acl_unweighted"], m["objective"]["acl_unweighted"]
if not jm < jb:
    sys.exit("FAIL: J_acl did not fall (%.5f -> %.5f)" % (jb, jm))
for k in b["series"]:
    if k.startswith("angle/"):
        x, y = b["series"][k][1:], m["series"][k][1:]
        d = (sum((p - q) ** 2 for p, q in zip(x, y)) / len(x)) ** 0.5
        # the paper: < 1 deg; this model's landing: 1.48 deg at 60 nodes (data/STUDY.md), so
        # the bound here is a regression bound of 2.5 deg, not the paper's figure
        if d > 2.5:
            sys.exit("FAIL: %s changed by %.2f deg RMSD (regression bound 2.5 deg)" % (k, d))
# the initial posture is held: first-node coordinates equal
for k in b["series"]:
    if k.startswith("q/"):
        if abs(b["series"][k][0] - m["series"][k][0]) > 1e-6:
            sys.exit("FAIL: initial posture not held: %s %.8f vs %.8f" % (k, b["series"][k][0], m["series"][k][0]))
# the printed table shows the files' peak
if ("%.3f" % pb) not in table or ("%.3f" % pm) not in table:
    sys.exit("FAIL: the table does not show the peaks of the written results")
print("coarse study: checks passed")
PY

# --initial-muscle-envelope reaches the job (constraints.initial_muscle_envelope) and the result
# carries node 0's 16 envelope rows after the intervals' (3 iterations: the layout, not a solve)
set +e
"$landopt" study --initial-muscle-envelope --nodes 12 --max-iter 3 --no-mesh-check --no-plots -q \
    -o "$tmp/env" --job "$tmp/env.job.json" >/dev/null 2>"$tmp/env.err"
set -e
python3 - "$tmp/env.job.json" "$tmp/env/baseline.json" <<'PY' || fail "--initial-muscle-envelope"
import json, sys
job = json.load(open(sys.argv[1])); res = json.load(open(sys.argv[2]))
assert job["inputs"]["constraints"] == {"initial_muscle_envelope": True}, job["inputs"].get("constraints")
m = res["multipliers"]
print("envelope: %d node-0 rows, ncon %d" % (len(m["initial_envelope_rows"]), m["ncon"]))
assert len(m["initial_envelope_rows"]) == 16 and m["ncon"] == 11 * 82 + 32, m["ncon"]
PY
echo "PASS test_study_coarse"
