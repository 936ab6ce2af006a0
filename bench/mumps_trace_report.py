#!/usr/bin/env python3
"""mumps_trace_report.py: one line of linear-algebra figures from a solve's IPOPT log.

    python3 bench/mumps_trace_report.py LOG [NAME]     # the line (bench_solve.sh --trace)
    python3 bench/mumps_trace_report.py --legend       # what the columns mean

LOG is the console output of `landopt solve` at IPOPT print_level 5 run under
bench/mumps_trace.c (LD_PRELOAD=build/bench/libmumps_trace.so): IPOPT's iteration lines with the
trace's "mumps_trace ..." lines between them. Prints nothing when the log has no trace.
"""
import re
import sys

LEGEND = """columns: iter = IPOPT iterations, fact/it = MUMPS factorisations per iteration (1 + IPOPT's
inertia corrections), reg_it = iterations with delta_w > 0 (IPOPT's lg(rg) column), lg_rg =
their median log10(delta_w), resto = restoration iterations, ord = the ordering MUMPS chose
(INFOG(7): 0 AMD, 2 AMF, 3 SCOTCH, 4 PORD, 6 QAMD), est_fill / fill = entries in the factors
(analysis estimate / median over the factorisations), delayed = median delayed pivots,
flops/f and cpu_s/f = median per factorisation, GF/s = all flops / all factorisation CPU,
fact_s / solve_s = CPU of all factorisations / of all solves (bench/mumps_trace.c)."""


def median(v):
    return sorted(v)[len(v) // 2] if v else float("nan")


def main(argv):
    if len(argv) > 1 and argv[1] == "--legend":
        print(LEGEND)
        return 0
    path = argv[1]
    name = argv[2] if len(argv) > 2 else path
    try:
        lines = open(path).read().splitlines()
    except OSError:
        return 0
    its, facs, ana, tot = [], [], None, {}
    for line in lines:
        f = line.split()
        if len(f) == 10 and re.fullmatch(r"\d+r?", f[0]):
            its.append(f)
        elif line.startswith("mumps_trace factorization"):
            facs.append(f)
        elif line.startswith("mumps_trace analysis") and ana is None:
            ana = f
        elif line.startswith("mumps_trace total") and len(f) > 6:
            tot[f[2]] = float(f[6])
    if not its or not facs or ana is None:
        return 0
    rg = [float(f[6]) for f in its if f[6] != "-"]
    fill = [int(f[5]) for f in facs]
    dl = [int(f[11]) for f in facs]
    fl = [float(f[7]) for f in facs]
    cp = [float(f[15]) for f in facs]
    steps = max(1, len(its) - 1)
    resto = sum(1 for f in its if f[0].endswith("r"))
    rate = sum(fl) / max(1e-9, sum(cp)) / 1e9
    print(f"{name:22s} {steps:5d} {len(facs) / steps:7.2f} {len(rg):6d} {median(rg):6.1f} "
          f"{resto:5d} {ana[7]:>4s} {int(ana[9]):9d} {median(fill):9d} {median(dl):7d} "
          f"{median(fl):9.3e} {median(cp):8.4f} {rate:6.2f} "
          f"{tot.get('factorization', float('nan')):8.1f} {tot.get('solve', float('nan')):8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
