#!/bin/bash
# test_cli_model.sh: `landopt model describe` and `landopt model eval` end to end.
#  - describe lists the 25 coordinates and 16 muscles with the documented names, units and
#    paper moment signs, and every parameter with unit, provenance and estimate flag;
#  - a model file overrides a value (and changes the model hash);
#  - eval on a landing state (right ski just in the snow, 25 m/s down the slope, falling at
#    5 m/s) prints residuals, muscle forces, moments, snow forces, knee loads and energies; with lcedot = 0
#    and lce from static equilibrium every contraction residual is zero;
#  - a bad model file or state file exits 3 and names the field.
set -euo pipefail
B="${LANDOPT_BUILD_DIR:?}/clients/cli/landopt"
T="${LANDOPT_TEST_TMP:-/tmp/test_cli_model}"
mkdir -p "$T"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$B" model --help | grep -q "STATE.json" || fail "model --help does not document STATE.json"

"$B" model describe > "$T/describe.json"
python3 - "$T/describe.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
names = ["trunk_tx", "trunk_ty", "trunk_tilt"]
for s in "rl":
    names += ["hip_flexion_" + s, "knee_angle_" + s, "ankle_angle_" + s]
names += ["ski_r_joint%d" % j for j in range(1, 9)] + ["ski_l_joint%d" % j for j in range(1, 9)]
c = d["coordinates"]
assert len(c) == 25, len(c)
assert [x["name"] for x in c] == names, [x["name"] for x in c]
assert [x["index"] for x in c] == list(range(25))
for x in c:
    assert x["unit"] == ("m" if x["name"] in ("trunk_tx", "trunk_ty") else "rad"), x
    want = {"hip": -1, "knee": 1, "ankle": -1}.get(x["name"].split("_")[0], 0)
    assert x["paper_moment_sign"] == want, x
    assert x["sign_convention"], x
assert "flexion" in c[3]["sign_convention"] and "negative" in c[4]["sign_convention"]
assert "dorsiflexion" in c[5]["sign_convention"]
m = d["muscles"]
kinds = ["iliopsoas", "glutei", "hamstrings", "rectus_femoris", "vasti", "gastrocnemius",
         "soleus", "tibialis_anterior"]
assert [x["name"] for x in m] == [k + "_r" for k in kinds] + [k + "_l" for k in kinds], m
for x in m:
    p = x["parameters"]
    assert set(p) == {"fmax", "lceopt", "width", "peeslack", "seeslack", "l0", "arm"}, p
    assert p["fmax"]["unit"] == "N" and p["lceopt"]["unit"] == "m", p
assert m[4]["parameters"]["fmax"]["value"] == 7000
assert m[4]["parameters"]["arm"]["value"] == [0, 0.042, 0]
P = {x["name"]: x for x in d["parameters"]}
for x in d["parameters"]:
    assert x["unit"] and x["provenance"] and x["doc"] and isinstance(x["estimate"], bool), x
    assert x["pointer"] == "/" + x["name"].replace(".", "/"), x
assert P["snow.stiffness"]["value"] == 7e3 and P["snow.stiffness"]["estimate"]
assert P["snow.stiffness"]["unit"] == "N/m"
assert len(P["ski.joint_stiffness"]["value"]) == 8
assert "snow.stiffness" in d["estimates"] and "body.mass" not in d["estimates"]
assert abs(d["body_weight"] - 779.0) < 1e-6
assert d["model"]["snow"]["stiffness"] == 7e3 and "knee" in d["model"]
print("describe ok: %d parameters, %d estimates, hash %s" % (len(P), len(d["estimates"]),
                                                              d["model_hash"]))
EOF

# a model file overriding one value
echo '{"snow": {"stiffness": 2e6}, "muscles": {"vasti_l": {"fmax": 6500}}}' > "$T/model.json"
"$B" model describe --model "$T/model.json" > "$T/describe2.json"
python3 - "$T/describe.json" "$T/describe2.json" <<'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
pa = {x["name"]: x["value"] for x in a["parameters"]}
pb = {x["name"]: x["value"] for x in b["parameters"]}
assert pb["snow.stiffness"] == 2e6 and pb["muscles.vasti_l.fmax"] == 6500
assert [k for k in pa if pa[k] != pb[k]] == ["snow.stiffness", "muscles.vasti_l.fmax"]
assert a["model_hash"] != b["model_hash"]
EOF

# describe's "model" is a complete model file: read back, it gives the same hash
python3 -c "import json,sys; json.dump(json.load(open(sys.argv[1]))['model'], open(sys.argv[2], 'w'))" \
    "$T/describe.json" "$T/full_model.json"
"$B" model describe --model "$T/full_model.json" > "$T/describe3.json"
python3 - "$T/describe.json" "$T/describe3.json" <<'EOF'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
assert a["model_hash"] == b["model_hash"], (a["model_hash"], b["model_hash"])
EOF

# eval: right ski 0.1 mm in the snow (the skis are flat: tilt + hip + knee + ankle = 0)
cat > "$T/state.json" <<'EOF'
{"q": {"trunk_ty": 0.9791, "trunk_tilt": -0.6, "hip_flexion_r": 1.0, "knee_angle_r": -0.7,
       "ankle_angle_r": 0.3, "hip_flexion_l": 1.0, "knee_angle_l": -0.8, "ankle_angle_l": 0.4},
 "qdot": {"trunk_tx": 25, "trunk_ty": -5},
 "a": {"vasti_r": 0.3, "hamstrings_r": 0.2, "soleus_r": 0.1},
 "u": {"vasti_r": 0.5},
 "xdot": {"qdot/trunk_ty": -9.81}}
EOF
"$B" model eval "$T/state.json" > "$T/eval.json"
python3 - "$T/eval.json" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
r = d["residuals"]
assert len(r["kinematic"]) == 25 and len(r["multibody"]) == 25
assert len(r["activation"]) == 16 and len(r["contraction"]) == 16
# lce from static equilibrium, lcedot = 0: the contraction residuals vanish
assert max(abs(v) for v in r["contraction"].values()) < 1e-9, r["contraction"]
# kinematic rows: qdot - dq/dt with dq/dt = 0
assert abs(r["kinematic"]["trunk_tx"] - 25) < 1e-12
# activation: vasti_r excited (u 0.5 > a 0.3) -> h = -(u - a)(c1 u + c2) < 0
assert r["activation"]["vasti_r"] < 0 and abs(r["activation"]["glutei_r"]) < 1e-12
m = {x["name"]: x for x in d["muscles"]}
assert len(m) == 16 and m["vasti_r"]["force"] > 100 and m["vasti_r"]["length"] > 0.2
s = d["snow"]
assert len(s["points"]) == 18
right = [p for p in s["points"] if p["ski"] == "right"]
left = [p for p in s["points"] if p["ski"] == "left"]
assert all(p["point"][1] < 0 for p in right), right      # right ski in the snow
assert all(p["point"][1] > 0.01 for p in left), left     # left ski in the air
assert s["right"][1] > 100 and abs(s["left"][1]) < 50, (s["right"], s["left"])
assert s["right"][0] < 0                                  # friction against sliding downhill
assert abs(s["total"][1] - s["right"][1] - s["left"][1]) < 1e-6
assert "net" in d["moments"]["knee_angle_r"]
assert d["energy"]["kinetic"] > 0.5 * 90 * 25 ** 2
k = d["knee"]
assert abs(k["right"]["flexion_deg"] - 0.7 * 180 / 3.141592653589793) < 1e-9, k
assert abs(k["left"]["flexion_deg"] - 0.8 * 180 / 3.141592653589793) < 1e-9, k
assert all(k[s]["f_acl"] >= 0 and k[s]["fax"] == k[s]["fax"] for s in ("right", "left"))
assert abs(k["right"]["fq"] - m["vasti_r"]["force"] - m["rectus_femoris_r"]["force"]) < 1e-6
print("eval ok: right ski %.0f N normal (%.2f BW), kinetic energy %.0f J" %
      (s["right"][1], s["normal_bw"], d["energy"]["kinetic"]))
EOF

# errors: exit 3, the field named
expect_invalid() { # expected-pointer command...
    local ptr="$1"; shift
    set +e
    "$@" > "$T/out.txt" 2> "$T/err.txt"
    local rc=$?
    set -e
    [ "$rc" = 3 ] || fail "exit $rc (expected 3) for $*: $(cat "$T/err.txt")"
    grep -qF -- "$ptr" "$T/err.txt" || fail "stderr does not name $ptr: $(cat "$T/err.txt")"
    echo "exit 3 naming $ptr: $(cat "$T/err.txt")"
}
echo '{"snow": {"stiffness": -5}}' > "$T/bad1.json"
expect_invalid /snow/stiffness "$B" model describe --model "$T/bad1.json"
echo '{"ski": {"joint_stiffness": [1, 2]}}' > "$T/bad2.json"
expect_invalid /ski/joint_stiffness "$B" model eval "$T/state.json" --model "$T/bad2.json"
echo '{"boot": {"k_forwad": 400}}' > "$T/bad3.json"
expect_invalid /boot/k_forwad "$B" model describe --model "$T/bad3.json"
echo '{"q": {"knee_angle_x": 0.1}}' > "$T/badstate.json"
expect_invalid /q/knee_angle_x "$B" model eval "$T/badstate.json"
echo '{"q": {"knee_angle_r": "bent"}}' > "$T/badstate2.json"
expect_invalid /q/knee_angle_r "$B" model eval "$T/badstate2.json"

set +e
"$B" model eval > /dev/null 2>&1
[ $? = 2 ] || fail "model eval without a state file should exit 2"
set -e
echo "test_cli_model: all passed"
