#!/usr/bin/env bash
# test_knee_scripts.sh: data/knee_moment_check.py and data/knee_lever_arm.py (the knee moment by
# hand, data/STUDY.md) agree with the result they read. Oracle: the result's own
# moment/knee_<s>_nm_per_kg (core/'s inverse dynamics, which the scripts share no code with):
# the hand sum of every node through the impact within the printed 0.01 N m/kg, and the lever
# reading's knee load times its distance, and its three-term split, equal to it. The result is
# a short track job on the reference landing (a few iterations: any states will do, the identity
# holds at every node of any trajectory).
set -euo pipefail
src="${LANDOPT_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}"
B="${LANDOPT_BUILD_DIR:?}/clients/cli/landopt"
tmp="${LANDOPT_TEST_TMP:-$(mktemp -d)}/knee"
rm -rf "$tmp" && mkdir -p "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat >"$tmp/job.json" <<'JSON'
{"process": "track",
 "inputs": {"tracking": {"reference": "reference_landing"},
            "grid": {"nodes": 24, "t0": -0.1, "t1": 0.06},
            "solver": {"max_iter": 3}}}
JSON
"$B" solve "$tmp/job.json" -o "$tmp/res.json" >/dev/null 2>&1 || true
[[ -s "$tmp/res.json" ]] || fail "landopt solve wrote no result"

for side in r l; do
    python3 "$src/data/knee_moment_check.py" "$tmp/res.json" --side $side --landopt "$B" \
        --from 0.0 --to 0.06 >"$tmp/check_$side.txt"
    python3 - "$tmp/check_$side.txt" $side <<'PY'
import sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip() and not l.startswith("#")]
if len(rows) < 5:
    sys.exit("FAIL: knee_moment_check.py printed %d nodes" % len(rows))
worst = max(abs(float(r[1]) - float(r[2])) for r in rows)
print("knee_%s: %d nodes, worst |result - hand| = %.3f N m/kg (want <= 0.011)" % (sys.argv[2], len(rows), worst))
if worst > 0.011:
    sys.exit("FAIL: the hand sum differs from the result's knee moment")
PY
    python3 "$src/data/knee_lever_arm.py" "$tmp/res.json" --side $side --landopt "$B" \
        --node 0.033 >"$tmp/lever_$side.txt"
    python3 - "$tmp/lever_$side.txt" $side <<'PY'
import re, sys
txt = open(sys.argv[1]).read()
m = re.search(r"knee moment (-?[0-9.]+) N m/kg \(the result's (-?[0-9.]+)\)", txt)
s = re.search(r"; sum (-?[0-9.]+) N m/kg", txt)
if not m or not s:
    sys.exit("FAIL: knee_lever_arm.py printed no detail block:\n" + txt)
tau, res, tot = float(m.group(1)), float(m.group(2)), float(s.group(1))
print("knee_%s at 33 ms: load x lever %.2f, split sum %.2f, result %.2f N m/kg" % (sys.argv[2], tau, tot, res))
if abs(tau - res) > 0.011 or abs(tot - res) > 0.011:
    sys.exit("FAIL: the lever reading does not add up to the result's knee moment")
PY
done
echo "knee scripts agree with the result"
