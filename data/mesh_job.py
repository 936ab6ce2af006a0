#!/usr/bin/env python3
"""mesh_job.py: the mesh check's fine solve as a job file, to run alone with `landopt solve`.

`landopt study` re-solves its baseline on twice the nodes, warm-started from it (a track job on
the bundled reference landing with data/reference_landing_sigma.json; clients/cli/cmd_study.c,
run_mesh_check). This writes that job from a baseline result, optionally with solver options
(e.g. a tiny guess perturbation to sample the fine solve's path sensitivity):

    python3 data/mesh_job.py study/baseline.json fine.job.json '{"guess_perturbation": 1e-6, "guess_seed": 1}'
    landopt solve fine.job.json -o fine.json --quiet
"""
import json
import os
import sys


def main(base_path, out_path, solver=None):
    base = json.load(open(base_path))
    here = os.path.dirname(os.path.abspath(__file__))
    sigma = json.load(open(os.path.join(here, "reference_landing_sigma.json")))
    inputs = {"tracking": {"reference": "reference_landing"}, "sigma": sigma,
              "grid": {"nodes": 2 * base["provenance"]["grid"]["nodes"]},
              "warm_start": {"result": base}}
    if solver:
        inputs["solver"] = json.loads(solver)
    json.dump({"process": "track", "inputs": inputs}, open(out_path, "w"))


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit("usage: mesh_job.py BASELINE.json OUT.json [SOLVER_JSON]")
    main(*sys.argv[1:])
