#!/usr/bin/env python3
"""Writes the data-driven invalid-job cases of tests/unit/test_job_cases.c: one directory per
case with job.json (the job) and expected.json ({"pointer", "code", optional "text_contains"}).
Run: python3 tests/cases/job/make_cases.py"""
import json, os, math, shutil
root = os.path.dirname(os.path.abspath(__file__))
# Regenerates every case directory under tests/cases/job (this script lives there too).
os.makedirs(root, exist_ok=True)
for d in os.listdir(root):
    if os.path.isdir(os.path.join(root, d)): shutil.rmtree(os.path.join(root, d))
coords = ["trunk_tx","trunk_ty","trunk_tilt","hip_flexion_r","knee_angle_r","ankle_angle_r","hip_flexion_l","knee_angle_l","ankle_angle_l"]
times = [-0.1 + 0.037*k for k in range(11)]  # -0.1 .. 0.27
def sig(c, t):
    base = {"trunk_tx": 20*t, "trunk_ty": 1.0 - 0.5*t, "trunk_tilt": -26 - 10*t}.get(c, None)
    if base is not None: return round(base, 6)
    return round(40 + 50*t if 'hip' in c else (-30 - 60*t if 'knee' in c else 10 + 5*t), 6)
def arrays(cs=coords, ts=times):
    return {"time": [round(t, 6) for t in ts], "signals": {c: [sig(c, t) for t in ts] for c in cs}, "angle_unit": "deg"}
def csv(cs=coords, ts=times, bad=None):
    lines = ["time," + ",".join(cs), "s," + ",".join("m" if c in ("trunk_tx","trunk_ty") else "deg" for c in cs)]
    for k, t in enumerate(ts):
        vals = [str(sig(c, t)) for c in cs]
        if bad and bad[0] == k: vals[bad[1]] = bad[2]
        lines.append("%.6f," % t + ",".join(vals))
    return "\n".join(lines) + "\n"
def mot(cs=coords, ts=times, bad=None, header=True, indeg=True, labels=None, ascale=1.0, degword="yes"):
    # labels: the label row instead of cs; ascale: factor on the angles (pi/180: radians)
    h = ["landing", "version=1", "nRows=%d" % len(ts), "nColumns=%d" % (len(cs)+1)]
    if indeg: h.append("inDegrees=" + degword)
    if header: h.append("endheader")
    lines = h + ["time\t" + "\t".join(labels or cs)]
    for k, t in enumerate(ts):
        vals = [str(sig(c, t) if c in ("trunk_tx", "trunk_ty") else round(sig(c, t) * ascale, 8)) for c in cs]
        if bad and bad[0] == k: vals[bad[1]] = bad[2]
        lines.append("%.6f\t" % t + "\t".join(vals))
    return "\n".join(lines) + "\n"
def job(process="track", **inputs):
    inp = {"tracking": {"format": "csv", "content": csv()}, "grid": {"nodes": 20}}
    for k, v in inputs.items():
        if v is None: inp.pop(k, None)
        else: inp[k] = v
    return {"process": process, "inputs": inp}
cases = {}
def case(name, doc, pointer, code="LO_EINVAL", contains=None, raw=None):
    d = os.path.join(root, name); os.makedirs(d)
    with open(os.path.join(d, "job.json"), "w") as f:
        f.write(raw if raw is not None else json.dumps(doc, indent=1) + "\n")
    exp = {"pointer": pointer, "code": code}
    if contains: exp["text_contains"] = contains
    with open(os.path.join(d, "expected.json"), "w") as f: json.dump(exp, f, indent=1); f.write("\n")

case("malformed_json", None, "", "LO_EPARSE", raw='{"process": "track", "inputs": {\n')
case("not_an_object", [1, 2], "")
case("missing_process", {"inputs": {}}, "/process")
case("unknown_process", {"process": "fly", "inputs": {}}, "/process")
case("missing_inputs", {"process": "track"}, "/inputs")
case("unknown_top_member", dict(job(), proces="track"), "/proces")
case("unknown_input", job(weight={"acl": 1}), "/inputs/weight")
case("unknown_group_member", job(weights={"acll": 1}), "/inputs/weights/acll")
case("nodes_wrong_type", job(grid={"nodes": "20"}), "/inputs/grid/nodes")
case("nodes_not_integer", job(grid={"nodes": 20.5}), "/inputs/grid/nodes")
case("nodes_too_few", job(grid={"nodes": 2}), "/inputs/grid/nodes")
case("nodes_over_limit", job(grid={"nodes": 3000}), "/inputs/grid/nodes", "LO_ELIMIT")
case("weight_negative", job(weights={"effort": -1}), "/inputs/weights/effort")
case("acl_weight_in_track", job(weights={"acl": 1}), "/inputs/weights/acl")
case("regularization_kind_unknown", job(weights={"regularization_kind": "u2"}), "/inputs/weights/regularization_kind")
case("guess_activation_out_of_range", job(guess={"activation": 1.5}), "/inputs/guess/activation")
case("guess_unknown_member", job(guess={"a": 0.1}), "/inputs/guess/a")
case("scheme_unknown", job(grid={"scheme": "rk4"}), "/inputs/grid/scheme")
case("grid_reversed", job(grid={"t0": 0.2, "t1": 0.1}), "/inputs/grid/t1")
case("touchdown_outside_grid", job(acl={"touchdown_s": 0.5}), "/inputs/acl/touchdown_s")
case("window_past_grid_end", job(grid={"t1": 0.03}), "/inputs/acl/window_s")
case("window_zero", job(acl={"window_s": 0}), "/inputs/acl/window_s")
case("refine_below_one", job(grid={"touchdown_refine": 0.5}), "/inputs/grid/touchdown_refine")
case("refine_before_negative", job(grid={"refine_before_s": -0.01}), "/inputs/grid/refine_before_s")
case("sigma_zero", job(sigma={"knee_angle_r": 0}), "/inputs/sigma/knee_angle_r")
case("sigma_unknown_signal", job(sigma={"elbow_flexion": 3}), "/inputs/sigma/elbow_flexion")
case("sigma_none_tracked", job(sigma={c: None for c in coords}), "/inputs/sigma")
case("initial_hip_not_bool", job(constraints={"initial_hip": "yes"}), "/inputs/constraints/initial_hip")
case("initial_ski_not_bool", job(constraints={"initial_ski": 1}), "/inputs/constraints/initial_ski")
case("posture_wrong_length", job(constraints={"initial_posture": {"q": [0, 1]}}), "/inputs/constraints/initial_posture/q")
case("posture_unknown_member", job(constraints={"initial_posture": {"pose": [0]}}), "/inputs/constraints/initial_posture/pose")
case("warm_start_bad_id", job(warm_start={"job": "../etc/passwd"}), "/inputs/warm_start/job")
case("warm_start_bad_result", job(warm_start={"result": {"series": {}}}), "/inputs/warm_start/result")
case("warm_start_result_lacks_series", job(warm_start={"result": {"time": [-0.1, 0.27], "series": {"q/trunk_tx": [0, 1]}}}), "/inputs/warm_start/result/series/q/trunk_ty")
case("warm_start_two_sources", job(warm_start={"job": "a", "result": {}}), "/inputs/warm_start")
case("solver_unknown_option", job(solver={"foo": 1}), "/inputs/solver/foo")
case("solver_tol_out_of_range", job(solver={"tol": -1}), "/inputs/solver/tol")
case("solver_max_iter_over_limit", job(solver={"max_iter": 100000000}), "/inputs/solver/max_iter", "LO_ELIMIT")
case("solver_bad_string", job(solver={"mu_strategy": "fast"}), "/inputs/solver/mu_strategy")
case("sweep_missing", job("sweep"), "/inputs/sweep")
case("sweep_negative_weight", job("sweep", sweep={"weights": [0, -1]}), "/inputs/sweep/weights/1")
case("sweep_too_many", job("sweep", sweep={"weights": [0.1] * 100}), "/inputs/sweep/weights", "LO_ELIMIT")
case("sweep_in_track", job(sweep={"weights": [1]}), "/inputs/sweep")
case("study_without_acl", job("study", weights={"acl": 0}), "/inputs/weights/acl")
case("selftest_with_grid", {"process": "selftest", "inputs": {"grid": {"nodes": 5}}}, "/inputs/grid")
case("model_not_object", job(model=[1]), "/inputs/model")
case("model_unknown_field", job(model={"nonsense": 1}), "/inputs/model/nonsense")
case("process_not_string", {"process": 3, "inputs": {}}, "/process")
case("inputs_not_object", {"process": "track", "inputs": [1]}, "/inputs")
case("group_not_object", job(grid=5), "/inputs/grid")
case("sigma_not_object", job(sigma=[1]), "/inputs/sigma")
case("sigma_not_number", job(sigma={"hip_flexion_r": "3"}), "/inputs/sigma/hip_flexion_r")
case("posture_value_not_number", job(constraints={"initial_posture": {"q": [0] * 24 + ["x"]}}), "/inputs/constraints/initial_posture/q/24")
case("posture_from_result_not_allowed", job(constraints={"initial_posture": {"result": {}}}), "/inputs/constraints/initial_posture/result")
case("warm_start_q_not_allowed", job(warm_start={"q": [0] * 25}), "/inputs/warm_start/q")
case("solver_not_object", job(solver=1), "/inputs/solver")
case("solver_int_not_integer", job(solver={"max_iter": 10.5}), "/inputs/solver/max_iter")
case("sweep_not_object", job("sweep", sweep=[0, 1]), "/inputs/sweep")
case("sweep_unknown_member", job("sweep", sweep={"weights": [1], "order": "up"}), "/inputs/sweep/order")
case("sweep_weight_not_number", job("sweep", sweep={"weights": [0, "1"]}), "/inputs/sweep/weights/1")
case("sweep_empty", job("sweep", sweep={"weights": []}), "/inputs/sweep/weights")
# tracking: general
case("tracking_not_object", job(tracking="reference_landing"), "/inputs/tracking")
case("tracking_no_form", job(tracking={"interpolation": "cubic"}), "/inputs/tracking")
case("tracking_content_not_string", job(tracking={"format": "csv", "content": [1, 2]}), "/inputs/tracking/content")
case("tracking_reference_unknown", job(tracking={"reference": "no_such_set"}), "/inputs/tracking/reference")
case("tracking_reference_bad_name", job(tracking={"reference": "../x"}), "/inputs/tracking/reference")
case("tracking_format_unknown", job(tracking={"format": "xls", "content": "x"}), "/inputs/tracking/format")
case("tracking_unknown_member", job(tracking={"format": "csv", "content": csv(), "units": "deg"}), "/inputs/tracking/units")
case("tracking_interpolation_unknown", job(tracking=dict(arrays(), interpolation="quintic")), "/inputs/tracking/interpolation")
# tracking: inline JSON arrays
case("json_missing_signal", job(tracking=arrays(coords[:-1])), "/inputs/tracking", contains="ankle_angle_l")
a = arrays(); a["signals"]["knee_angle_r"][2] = None
case("json_nan", job(tracking=a), "/inputs/tracking/signals/knee_angle_r/2")
a = arrays(); a["time"][3] = a["time"][2]
case("json_time_not_increasing", job(tracking=a), "/inputs/tracking/time/3")
case("json_not_covering_grid", job(tracking=arrays(ts=times[1:])), "/inputs/tracking", contains="cover")
case("json_unknown_signal", job(tracking=dict(arrays(), signals=dict(arrays()["signals"], elbow=[0]*11))), "/inputs/tracking/signals/elbow")
case("json_too_few_samples", job(tracking=arrays(ts=times[:3])), "/inputs/tracking/time")
a = arrays(); a["signals"]["hip_flexion_r"] = a["signals"]["hip_flexion_r"][:5]
case("json_length_mismatch", job(tracking=a), "/inputs/tracking/signals/hip_flexion_r")
case("json_angle_unit_bad", job(tracking=dict(arrays(), angle_unit="grad")), "/inputs/tracking/angle_unit")
a = arrays(); a["signals"]["trunk_tilt"][0] = None
case("json_content_nan", job(tracking={"format": "json", "content": json.dumps(a)}), "/inputs/tracking/content", contains="/signals/trunk_tilt/0")
case("json_content_malformed", job(tracking={"format": "json", "content": "{\"time\": ["}), "/inputs/tracking/content", "LO_EPARSE")
# CSV
case("csv_missing_signal", job(tracking={"format": "csv", "content": csv(coords[1:])}), "/inputs/tracking", contains="trunk_tx")
case("csv_nan", job(tracking={"format": "csv", "content": csv(bad=(2, 4, "nan"))}), "/inputs/tracking/content", contains="line 5")
case("csv_not_a_number", job(tracking={"format": "csv", "content": csv(bad=(1, 0, "abc"))}), "/inputs/tracking/content", contains="line 4")
ts2 = list(times); ts2[5] = ts2[3]
case("csv_time_not_increasing", job(tracking={"format": "csv", "content": csv(ts=ts2)}), "/inputs/tracking/content", contains="line 8")
case("csv_not_covering_grid", job(tracking={"format": "csv", "content": csv(ts=times[:-1])}), "/inputs/tracking", contains="cover")
case("csv_unknown_column", job(tracking={"format": "csv", "content": csv(coords + ["elbow"])}), "/inputs/tracking/content", contains="elbow")
case("csv_bad_unit", job(tracking={"format": "csv", "content": csv().replace("s,m,m,deg", "s,m,m,grad", 1)}), "/inputs/tracking/content", contains="line 2")
case("csv_ragged_row", job(tracking={"format": "csv", "content": csv() + "0.3,1\n"}), "/inputs/tracking/content", contains="line 14")
case("csv_empty", job(tracking={"format": "csv", "content": ""}), "/inputs/tracking/content")
# .mot
case("mot_missing_signal", job(tracking={"format": "mot", "content": mot(coords[:4] + coords[5:])}), "/inputs/tracking", contains="knee_angle_r")
case("mot_nan", job(tracking={"format": "mot", "content": mot(bad=(3, 2, "NaN"))}), "/inputs/tracking/content", contains="line 11")
ts3 = list(times); ts3[8] = ts3[7] - 0.01
case("mot_time_not_increasing", job(tracking={"format": "mot", "content": mot(ts=ts3)}), "/inputs/tracking/content", contains="line 16")
case("mot_not_covering_grid", job(tracking={"format": "mot", "content": mot(ts=times[2:])}), "/inputs/tracking", contains="cover")
case("mot_no_endheader", job(tracking={"format": "mot", "content": mot(header=False)}), "/inputs/tracking/content", contains="endheader")
case("mot_no_indegrees", job(tracking={"format": "mot", "content": mot(indeg=False)}), "/inputs/tracking/content", contains="inDegrees")
# .mot/.sto ignore labels they do not know (muscle states, other models' coordinates) and name them
# when a signal is then missing
case("mot_unknown_column", job(tracking={"format": "mot", "content": mot(labels=coords[:7] + ["knee_angel_l"] + coords[8:])}), "/inputs/tracking", contains="knee_angel_l")
opath = ["/jointset/lumbar/lumbar_extension/value", "/jointset/x/foo/value", "/forceset/soleus_r/activation"]
case("sto_no_coordinate_column", job(tracking={"format": "sto", "content": mot(coords[:3], labels=opath, indeg=True, degword="no")}), "/inputs/tracking/content", contains="OpenSim 4 state paths")
case("mot_radians_declared_degrees", job(tracking={"format": "mot", "content": mot(ascale=math.pi/180)}), "/inputs/tracking/content", contains="inDegrees=no")
case("sto_degrees_declared_radians", job(tracking={"format": "sto", "content": mot(degword="no")}), "/inputs/tracking/content", contains="inDegrees=yes")
case("tracking_columns_unknown_label", job(tracking={"format": "mot", "content": mot(), "columns": {"nope": "knee_angle_r"}}), "/inputs/tracking/content", contains="nope")
case("tracking_columns_bad_target", job(tracking={"format": "mot", "content": mot(), "columns": {"knee_angle_r": "knee"}}), "/inputs/tracking/columns/knee_angle_r")
case("untracked_trunk_missing", job(tracking={"format": "mot", "content": mot(coords[1:])}, sigma={"trunk_tx": None}), "/inputs/tracking", contains="eq. 3c")
case("tracked_left_leg_missing", job(tracking={"format": "mot", "content": mot(coords[:6])}), "/inputs/tracking", contains="\"hip_flexion_l\": null")
a_rad = arrays(); a_rad["signals"] = {c: [v * (1 if c in ("trunk_tx", "trunk_ty") else math.pi/180) for v in vs] for c, vs in a_rad["signals"].items()}
case("json_radians_declared_degrees", job(tracking=a_rad), "/inputs/tracking/angle_unit", contains="\"rad\"")
print(sum(os.path.isdir(os.path.join(root, d)) for d in os.listdir(root)), "cases")
