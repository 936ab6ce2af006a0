#!/usr/bin/env bash
# test_study_data.sh: the bundled reference landing is what its procedure makes, and its
# template has the properties data/README.md claims. Oracles: the paper's numbers for the
# template (touchdown normal velocity of a 1.29 m equivalent landing height, the posture at
# 33 ms, peak knee flexion at 0.27 s, skis clear of the snow before their touchdowns); byte
# identity for the reference files, which must be the resampling of the shipped synthesis
# (data/reference_synthesis.json; that it satisfies today's model's dynamics is
# tests/unit/test_reference_synthesis.c); the three formats agreeing sample by sample; the
# noisy variant's sample standard deviation against the stated sigma.
set -euo pipefail
src="${LANDOPT_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}"
tmp="${LANDOPT_TEST_TMP:-$(mktemp -d)}/data"
rm -rf "$tmp" && mkdir -p "$tmp"
fail() { echo "FAIL: $*" >&2; exit 1; }

python3 "$src/data/make_reference_landing.py" --outdir "$tmp" --summary >"$tmp/summary.json"
for f in reference_landing.csv reference_landing.mot reference_landing.json \
    reference_landing_sigma.json reference_landing_noisy.csv; do
    cmp -s "$tmp/$f" "$src/data/$f" || fail "data/$f differs from what make_reference_landing.py writes"
done

python3 - "$tmp" "$src/data" <<'PY'
import csv, json, math, sys
tmp, data = sys.argv[1], sys.argv[2]
s = json.load(open(tmp + "/summary.json"))
def near(name, a, b, tol):
    if not abs(a - b) <= tol:
        sys.exit("FAIL: %s = %.4f, expected %.4f +- %g" % (name, a, b, tol))
near("touchdown normal velocity", s["normal_velocity_td_m_s"], math.sqrt(2 * 9.81 * 1.29), 1e-9)
near("equivalent landing height", s["equivalent_landing_height_m"], 1.29, 1e-9)
at = s["at_33ms"]
near("trunk lean at 33 ms", s["trunk_lean_vertical_33ms_deg"], 54.9, 1e-6)
near("right hip at 33 ms", at["hip_flexion_r"], 58.4, 1e-3)
near("right knee at 33 ms", -at["knee_angle_r"], 40.1, 1e-6)
near("right ankle at 33 ms", at["ankle_angle_r"], 10.3, 0.5)
# the left ski lands later (data/README.md, T_LEFT), so the paper's left posture at 33 ms is not
# the template's; its touchdown posture is the stated one: the ankle inside the boot's free play
td = s["at_touchdown"]
near("right ankle at touchdown", td["ankle_angle_r"], 13.0, 1e-6)
near("left ankle at its touchdown", s["at_left_touchdown"]["ankle_angle_l"], 13.0, 0.3)
if not s["left_touchdown_s"] > 0.033:
    sys.exit("FAIL: the left ski lands at %g s, not after the right ski's peak" % s["left_touchdown_s"])
near("template's peak normal force (hip as centre of mass)", s["peak_normal_bw"], 6.92, 0.1)
for side in "rl":
    near("peak knee flexion time " + side, s["peak_knee_flexion_time_s"][side], 0.27, 1e-9)
# clear of the snow at every 200 Hz sample before its touchdown (the last is 5 ms before it: the
# right ski falls at 5 m/s, the left, giving way, at about 2 m/s: >= 5 mm)
if not (s["min_clearance_before_td_r_m"] > 0.005 and s["min_clearance_before_td_l_m"] > 0.005):
    sys.exit("FAIL: a ski touches the snow before its touchdown: %.4f / %.4f m" % (
        s["min_clearance_before_td_r_m"], s["min_clearance_before_td_l_m"]))
# the trailing leg gives way (data/README.md, Template construction 4): its ski approaches the
# snow at well under the hip's normal speed, so that it makes no second impact of its own
print("left ski %.2f m/s, hip %.2f m/s before the left touchdown" % (
    s["left_ski_speed_before_td_m_s"], s["hip_speed_before_left_td_m_s"]))
if not (0.5 < s["left_ski_speed_before_td_m_s"] < 0.6 * s["hip_speed_before_left_td_m_s"]):
    sys.exit("FAIL: the left ski approaches at %.2f m/s, the hip at %.2f" % (
        s["left_ski_speed_before_td_m_s"], s["hip_speed_before_left_td_m_s"]))
# the three formats carry the same samples
rows = [r for r in csv.reader(open(data + "/reference_landing.csv")) if r and not r[0].startswith("#")]
head, units, body = rows[0], rows[1], rows[2:]
if units[:3] != ["s", "m", "m"] or len(body) != 85:
    sys.exit("FAIL: CSV units row or sample count wrong: %s, %d" % (units, len(body)))
js = json.load(open(data + "/reference_landing.json"))
mot = [l.rstrip("\n").split("\t") for l in open(data + "/reference_landing.mot")]
mot = mot[mot.index(["endheader"]) + 2:]
for i, r in enumerate(body):
    for j, name in enumerate(head):
        v = float(r[j])
        w = js["time"][i] if j == 0 else js["signals"][name][i]
        if v != w or v != float(mot[i][j]):
            sys.exit("FAIL: %s sample %d differs between CSV, JSON and .mot" % (name, i))
if float(body[0][0]) != -0.125 or float(body[-1][0]) != 0.295:
    sys.exit("FAIL: samples do not span the window -0.1 .. 0.27 s plus 25 ms on both sides")
# the noisy variant differs from the clean one by about the stated sigma
sig = json.load(open(data + "/reference_landing_sigma.json"))
noisy = [r for r in csv.reader(open(data + "/reference_landing_noisy.csv")) if r and not r[0].startswith("#")][2:]
for j, name in enumerate(head[1:], 1):
    d = [float(a[j]) - float(b[j]) for a, b in zip(noisy, body)]
    sd = math.sqrt(sum(x * x for x in d) / len(d))
    if not 0.6 * sig[name] < sd < 1.4 * sig[name]:
        sys.exit("FAIL: noise of %s is %.4f, stated %.4f" % (name, sd, sig[name]))
print("PASS template and reference checks")
PY

# The synthesis job the procedure writes is valid JSON with every option (MODEL= and WARM= were
# once pasted into the here-document unquoted: invalid JSON)
echo '{"snow": {"stiffness": 6500}}' >"$tmp/model.json"
echo '{"status": "optimal", "time": [0, 1]}' >"$tmp/warm.json"
JOB_ONLY="$tmp/job.json" MODEL="$tmp/model.json" WARM="$tmp/warm.json" NODES=40 \
    SOLVER='"tol": 1e-3' LANDOPT="${LANDOPT:-/bin/true}" SET='T_LEFT=0.05' \
    "$src/scripts/make-reference-landing" >/dev/null
python3 - "$tmp/job.json" "$src/data/synthesis_sigma.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))["inputs"]
assert j["model"] == {"snow": {"stiffness": 6500}}, j.get("model")
assert j["warm_start"]["result"]["status"] == "optimal", j.get("warm_start")
assert j["grid"]["nodes"] == 40 and j["solver"]["tol"] == 1e-3, (j["grid"], j["solver"])
assert j["sigma"] == json.load(open(sys.argv[2])), "the synthesis sigma is not data/synthesis_sigma.json"
print("synthesis job: model, warm start, grid, solver and sigma as given")
PY
echo "PASS test_study_data"
