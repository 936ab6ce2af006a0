#!/usr/bin/env python3
"""kinematic_change.py: the weight study's kinematic change, per stage of a sweep.

For each stage of a `landopt study --sweep ...` result (DIR/sweep.json): the largest RMSD over
time of the 7 tracked angles (trunk tilt, hips, knees, ankles) against the first stage (w = 0),
by the rule of api/result.c's lo_result_rmsd_over_time (trapezoids on the node times, divided by
the duration), with the stage's J1 (tracking) and J2 (effort) from its `objective`.

    python3 data/kinematic_change.py study/sweep.json
"""
import json
import math
import sys

ANGLES = ["trunk_tilt", "hip_flexion_r", "knee_angle_r", "ankle_angle_r", "hip_flexion_l",
          "knee_angle_l", "ankle_angle_l"]


def rmsd_over_time(t, a, b):
    s = sum(0.5 * ((a[i] - b[i]) ** 2 + (a[i - 1] - b[i - 1]) ** 2) * (t[i] - t[i - 1])
            for i in range(1, len(t)))
    return math.sqrt(s / (t[-1] - t[0]))


def main(path):
    stages = json.load(open(path))["stages"]
    ref = stages[0]["series"]
    print("%8s %8s %8s %24s" % ("w", "J1", "J2", "kinematic change [deg]"))
    for st in stages:
        ch = max(rmsd_over_time(st["time"], st["series"]["q/" + a], ref["q/" + a]) for a in ANGLES)
        o = st["objective"]
        print("%8g %8.3f %8.3f %24.2f" % (st["weight"], o["tracking"], o["effort"], ch * 180 / math.pi))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]) if len(sys.argv) == 2 else (print(__doc__), 2)[1])
