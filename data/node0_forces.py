#!/usr/bin/env python3
"""node0_forces.py: nodes 0 and 1 of a `landopt study` result directory (core/ocp.h, "Node 0").

For baseline.csv, baseline_fine.csv (the mesh check's fine solve) and minimize_acl.csv in DIR:
the vasti forces, the largest muscle force and each knee's ACL force at the first two nodes
(node 0's knee loads are null: node 0 has no equations of motion of its own).

    python3 data/node0_forces.py study
"""
import csv
import sys


def main(d):
    for f in ("baseline.csv", "baseline_fine.csv", "minimize_acl.csv"):
        try:
            rows = list(csv.DictReader(open(d + "/" + f)))[1:]  # the second line: units
        except FileNotFoundError:
            continue
        mus = [k for k in rows[0] if k.startswith("muscle_force/")]
        for k in range(2):
            r = rows[k]
            mx = max(mus, key=lambda m: abs(float(r[m])))
            print("%-18s node %d t %7.2f ms  vasti_r %9.1f N  vasti_l %9.1f N  largest %s %9.1f N"
                  "  ACL r %s l %s BW" % (f, k, float(r["time"]) * 1e3,
                                          float(r["muscle_force/vasti_r"]),
                                          float(r["muscle_force/vasti_l"]), mx[len("muscle_force/"):],
                                          float(r[mx]), r["knee_r/F_acl_bw"], r["knee_l/F_acl_bw"]))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: node0_forces.py STUDY_DIR")
    main(sys.argv[1])
