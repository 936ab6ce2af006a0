#!/usr/bin/env python3
"""ipopt_log_phases.py: where a solve's iterations go, from its IPOPT log (issue 12, N against 2N).

    python3 bench/ipopt_log_phases.py LOG [LOG ...]

LOG is the console output of `landopt solve` at IPOPT print_level 5 (bench_solve.sh writes
N<n>_<hessian>.ipopt.log). Per log, one block:
- iterations; steps with alpha_pr < 0.5 and < 0.1 accepted at the first trial (ls 1: cut by the
  fraction-to-the-boundary rule, not by the line search); line-search backtracks (ls - 1, summed);
  iterations with a Hessian regularisation delta_w > 0 (the lg(rg) column); restoration iterations;
- the feasibility phase: the first iteration with inf_pr < 1e-2 and < 1e-4;
- the regularisation's climb and decay: the largest lg(delta_w) and its iteration, the first
  iteration after it with lg(delta_w) < 0, and the objective there (IPOPT decreases delta_w by
  perturb_dec_fact per iteration, 0.3 decades at 0.5, while the steps stay short);
- the descent: the first iteration whose objective is within 1 % of the final one;
- every 25 iterations: objective, inf_pr, inf_du, and the median lg(mu) and alpha_pr.
"""
import re
import sys


def parse(path):
    its = []
    for line in open(path):
        f = line.split()
        if len(f) != 10 or not re.fullmatch(r"\d+r?", f[0]):
            continue
        try:
            ap = f[8][:-1] if f[8][-1].isalpha() else f[8]
            its.append({"it": f[0], "obj": float(f[1]), "pr": float(f[2]), "du": float(f[3]),
                        "mu": float(f[4]), "rg": None if f[6] == "-" else float(f[6]),
                        "ap": float(ap), "ls": int(f[9])})
        except ValueError:
            continue
    return its


def median(v):
    v = sorted(v)
    return v[len(v) // 2] if v else float("nan")


def first(its, cond, start=0):
    return next((i for i in range(start, len(its)) if cond(its[i])), -1)


def report(path):
    its = parse(path)
    if len(its) < 2:
        print(f"{path}: no IPOPT iterations (print_level 5 needed)")
        return
    steps = its[1:]
    cut = [x for x in steps if x["ls"] == 1]
    rg = [x["rg"] if x["rg"] is not None else -99.0 for x in its]
    pk = max(range(len(rg)), key=lambda i: rg[i])
    down = first(its, lambda x: (x["rg"] if x["rg"] is not None else -99.0) < 0, pk)
    fin = its[-1]["obj"]
    print(f"{path}: {len(steps)} iterations")
    print(f"  alpha_pr < 0.5 at ls 1: {sum(x['ap'] < 0.5 for x in cut)}, < 0.1: "
          f"{sum(x['ap'] < 0.1 for x in cut)}; backtracks {sum(x['ls'] - 1 for x in steps)}; "
          f"delta_w > 0: {sum(x['rg'] is not None for x in steps)}; restoration "
          f"{sum(x['it'].endswith('r') for x in its)}")
    print(f"  feasible: inf_pr < 1e-2 at {first(its, lambda x: x['pr'] < 1e-2)}, < 1e-4 at "
          f"{first(its, lambda x: x['pr'] < 1e-4)}")
    print(f"  delta_w: largest 10^{rg[pk]:.1f} at {pk} (objective {its[pk]['obj']:.3f}); below 1 "
          f"again at {down} (objective {its[down]['obj'] if down >= 0 else float('nan'):.3f}); "
          f"iterations with delta_w >= 10: {sum(r >= 1 for r in rg)}")
    print(f"  objective within 1 % of the final {fin:.5f} at "
          f"{first(its, lambda x: abs(x['obj'] - fin) < 0.01 * abs(fin))}")
    for b in range(0, len(its), 25):
        seg = its[b:b + 25]
        print(f"  {b:4d}-{b + len(seg) - 1:4d}: objective {seg[-1]['obj']:9.4f} inf_pr "
              f"{seg[-1]['pr']:.1e} inf_du {seg[-1]['du']:.1e} lg(mu) median "
              f"{median([x['mu'] for x in seg]):5.1f} alpha_pr median "
              f"{median([x['ap'] for x in seg]):.2f}")


def main(argv):
    if len(argv) < 2:
        print(__doc__)
        return 2
    for p in argv[1:]:
        report(p)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
