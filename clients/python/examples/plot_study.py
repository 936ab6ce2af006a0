#!/usr/bin/env python3
"""plot_study.py: redraws the figures of Heinrich et al. (2020) from a landopt study.

The paper compares the baseline landing (tracking + effort) with the landing that minimises
ACL force (baseline objective + J_acl over 50 ms after touchdown). This script

  1. gets the two solves: from a study job (--job ID), from two jobs (--baseline ID --acl ID),
     from a saved result file (--file RESULT.json), or by submitting the reference study itself;
  2. prints the comparison table (peak ACL force of both knees and when, peak snow force,
     trunk lean at the right knee's peak);
  3. draws, when matplotlib is installed (Debian: apt-get install python3-matplotlib):
       fig_acl.png          ACL force of both knees over time
       fig_angles.png       trunk lean and hip, knee, ankle angles (dotted: the tracked data)
       fig_moments.png      hip, knee, ankle moments
       fig_activations.png  the 16 muscle activations
       fig_snow.png         snow normal and tangential forces
     baseline solid, ACL-minimised dashed; right knee/leg red, left blue.

Usage:
  python3 examples/plot_study.py [--url URL] [--token T] [--job ID | --baseline ID --acl ID |
                                  --file RESULT.json] [--nodes N] [--out DIR] [--show]
"""

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from landopt_client import Client, LandoptError, runs_of  # noqa: E402

SIDE_COLOR = {"r": "#d62728", "l": "#1f77b4", "total": "#333333"}
RUN_STYLE = ["-", "--", ":"]


def split_side(name):
    """'knee_flexion_r_deg' -> ('knee_flexion', 'r'); 'vasti_l' -> ('vasti', 'l');
    'r_normal' -> ('normal', 'r')."""
    for side in ("total", "r", "l"):
        if name.startswith(side + "_"):
            return name[len(side) + 1:], side
    for side in ("total", "r", "l"):
        tag = "_" + side
        if name.endswith(tag):
            return name[: -len(tag)], side
        i = name.find(tag + "_")
        if i >= 0:
            return name[:i] + name[i + len(tag):], side
    return name, ""


def groups(result, prefix, suffix):
    """{base: {side: full series name}} for series named prefix + base_side + suffix."""
    out = {}
    for name in result.get("series", {}):
        if not (name.startswith(prefix) and name.endswith(suffix)):
            continue
        base, side = split_side(name[len(prefix): len(name) - len(suffix)])
        out.setdefault(base, {})[side] = name
    return out


ANGLE_COORD = {"trunk_lean": "trunk_tilt", "hip_flexion": "hip_flexion",
               "knee_flexion": "knee_angle", "ankle_dorsiflexion": "ankle_angle"}


def data_angle(result, name):
    """The tracked data of angle series `name` (angle/<signal>_deg) in the paper's convention.

    data/<coord> is in model coordinates (rad); the reported angle differs from q/<coord> by a
    sign and an offset, fitted here from the result itself and used only when the fit is exact.
    Returns a list, or None."""
    import math

    if not (name.startswith("angle/") and name.endswith("_deg")):
        return None
    base, side = split_side(name[len("angle/"):-len("_deg")])
    if base not in ANGLE_COORD:
        return None
    coord = ANGLE_COORD[base] + ("_" + side if side else "")
    s = result.get("series", {})
    y, q, d = s.get(name), s.get("q/" + coord), s.get("data/" + coord)
    if y is None or q is None or d is None or len(y) != len(q) or len(y) < 2:
        return None
    x = [math.degrees(v) for v in q]
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    if sxx == 0:
        return None
    k = sum((a - mx) * (b - my) for a, b in zip(x, y)) / sxx
    b0 = my - k * mx
    if abs(abs(k) - 1) > 1e-6 or any(abs(b - (k * a + b0)) > 1e-6 * max(1, abs(b))
                                     for a, b in zip(x, y)):
        return None
    return [k * math.degrees(v) + b0 for v in d]


def summary_table(runs):
    rows = [
        ("status", lambda r: str(r.get("status", ""))),
        ("peak ACL right [BW]", lambda r: "%.2f" % r["summary"]["peak_acl_bw"]["r"]),
        ("  at [ms]", lambda r: "%.0f" % (1000 * r["summary"]["peak_acl_time_s"]["r"])),
        ("peak ACL left [BW]", lambda r: "%.2f" % r["summary"]["peak_acl_bw"]["l"]),
        ("  at [ms]", lambda r: "%.0f" % (1000 * r["summary"]["peak_acl_time_s"]["l"])),
        ("peak snow force [BW]", lambda r: "%.2f" % r["summary"]["peak_grf_bw"]),
        ("trunk lean at peak [deg]",
         lambda r: "%.1f" % r["summary"]["at_peak_acl_r"]["trunk_lean_deg"]),
    ]
    lines = ["%-26s" % "" + "".join("%16s" % name[:15] for name, _ in runs)]
    for label, f in rows:
        cells = []
        for _, r in runs:
            try:
                cells.append("%16s" % f(r))
            except (KeyError, TypeError):
                cells.append("%16s" % "-")
        lines.append("%-26s" % label + "".join(cells))
    return "\n".join(lines)


def plot_groups(plt, runs, title, prefix, suffix, ylabel, path, ncols=2, ylim=None, g=None):
    base = runs[0][1]
    if g is None:
        g = groups(base, prefix, suffix)
    if not g:
        print("plot_study: no %s* series in the result; skipped %s" % (prefix, path))
        return
    n = len(g)
    ncols = min(ncols, n)
    nrows = (n + ncols - 1) // ncols
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.2 * ncols, 3.0 * nrows), squeeze=False,
                             sharex=True)
    for ax, (key, sides) in zip(axes.flat, g.items()):
        for k, (run_name, run) in enumerate(runs):
            for side, name in sides.items():
                y = run["series"].get(name)
                if y is None:
                    continue
                ax.plot(run["time"], y, RUN_STYLE[k % 3], color=SIDE_COLOR.get(side, "k"),
                        lw=1.4, label="%s %s" % (side.upper() or key, run_name))
        if prefix == "angle/":
            for side, name in sides.items():
                d = data_angle(base, name)
                if d is not None:
                    ax.plot(base["time"], d, ":", color=SIDE_COLOR.get(side, "k"), alpha=0.6,
                            lw=1.2, label="data %s" % side.upper())
        ax.axvline(0.0, color="k", lw=0.6, ls=":")
        ax.axvspan(0.0, 0.05, color="orange", alpha=0.08)
        ax.set_title(key.replace("_", " "), fontsize=10)
        ax.set_ylabel(ylabel)
        if ylim:
            ax.set_ylim(*ylim)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("time [s] (touchdown at 0)")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print("plot_study: wrote", path)


def get_runs(args, client):
    if args.file:
        with open(args.file) as f:
            doc = json.load(f)
        return runs_of(doc)
    if args.baseline and args.acl:
        b = client.results(args.baseline, arrays=False)
        a = client.results(args.acl, arrays=False)
        return [("baseline", runs_of(b)[0][1]), ("ACL-minimised", runs_of(a)[-1][1])]
    job = args.job
    if not job:
        st = client.submit_reference(process="study", nodes=args.nodes)
        job = st["jobID"]
        print("plot_study: submitted the reference study as job", job)

    def show(s):
        it = s.get("iteration")
        sys.stderr.write("\r%-10s %5.1f%%  %s%s" % (
            s.get("status", ""), float(s.get("progress") or 0), s.get("stage", ""),
            "  it %s" % it if it is not None else ""))
        sys.stderr.flush()

    final = client.wait(job, progress=show, raise_on_failure=False)
    sys.stderr.write("\n")
    if final.get("status") == "dismissed":
        raise LandoptError("job %s was cancelled" % job)
    if final.get("status") != "successful":
        # a solve that stopped short (not_converged) still has a result worth looking at
        print("plot_study: job %s %s (%s); plotting what it has"
              % (job, final.get("status"), final.get("message", "")))
    return runs_of(client.results(job, arrays=False))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", help="the daemon (default $LANDOPT_URL or http://127.0.0.1:8080)")
    ap.add_argument("--token", help="bearer token (default $LANDOPT_TOKEN)")
    ap.add_argument("--job", help="a finished (or running) study job")
    ap.add_argument("--baseline", help="a baseline (track) job")
    ap.add_argument("--acl", help="an ACL-minimising job")
    ap.add_argument("--file", help="a saved result document (landopt results JOB > FILE)")
    ap.add_argument("--nodes", type=int, help="grid nodes when submitting the reference study")
    ap.add_argument("--out", default="landopt-figures", help="directory for the PNG files")
    ap.add_argument("--show", action="store_true", help="also open the figures in a window")
    args = ap.parse_args()

    try:
        runs = get_runs(args, Client(args.url, args.token))
    except LandoptError as e:
        print("plot_study:", e, file=sys.stderr)
        return 1
    if not runs:
        print("plot_study: the result holds no solves", file=sys.stderr)
        return 1
    names = ["baseline", "ACL-minimised"] if len(runs) == 2 else [n for n, _ in runs]
    runs = [(names[i] if len(runs) == 2 else n, r) for i, (n, r) in enumerate(runs)]
    print(summary_table(runs))

    try:
        import matplotlib

        if not args.show:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_study: matplotlib is not installed (apt-get install python3-matplotlib); "
              "printed the table only")
        return 0
    os.makedirs(args.out, exist_ok=True)
    out = lambda name: os.path.join(args.out, name)  # noqa: E731
    acl = {k: v for k, v in (("r", "knee_r/F_acl_bw"), ("l", "knee_l/F_acl_bw"))
           if v in runs[0][1].get("series", {})}
    plot_groups(plt, runs, "ACL force", "knee_", "/F_acl_bw", "F_ACL [BW]", out("fig_acl.png"),
                ncols=1, g={"ACL force of both knees": acl} if acl else {})
    plot_groups(plt, runs, "Trunk lean and joint angles", "angle/", "_deg", "[deg]",
                out("fig_angles.png"))
    plot_groups(plt, runs, "Joint moments", "moment/", "_nm_per_kg", "[N m/kg]",
                out("fig_moments.png"), ncols=3)
    plot_groups(plt, runs, "Muscle activations", "a/", "", "activation",
                out("fig_activations.png"), ncols=4, ylim=(0, 1))
    plot_groups(plt, runs, "Snow forces", "snow/", "_bw", "[BW]", out("fig_snow.png"))
    if args.show:
        plt.show()
    return 0


if __name__ == "__main__":
    sys.exit(main())
