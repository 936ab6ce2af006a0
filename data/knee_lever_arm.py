#!/usr/bin/env python3
"""knee_lever_arm.py: the knee moment of a landopt result read as a force times a lever arm.

In a quasi-static reading the knee extensor moment is the load under the leg times the
perpendicular distance from its line of action to the knee: tau = |F| d. This script measures
that reading on a result's states (the sub-tree walk of knee_moment_check.py, no code shared with
core/) at one node and puts numbers on "how far behind the knee does the load pass, and what would
move it". Three loads are compared, all in the slope frame (x down the slope, y normal to it):

    snow    the resultant of the snow's forces on the ski's 9 contact points: F_s, and the
            moment about the knee it alone asks, tau_s = -sum cross(C - knee, F_C)
    binding what the ski's 8 free segments hand to the foot body: their snow forces minus
            their m (a - g), and the moment of that about the knee (the result's
            `moment/knee_<s>_ski_nm_per_kg`)
    knee    what the whole sub-tree below the knee hands to it: the snow's forces minus
            sum m (a - g) over the shank, the foot body and the ski; its moment about the knee
            is the knee moment itself, so tau = |F_k| d_k exactly

For each load, d (+ = the line passes behind the knee, on the tail side, and asks an extensor
moment; tau = |F| d) and where the line crosses the ankle's height, ahead of the ankle. The knee
moment is then split exactly as

    tau = F_ky (knee ahead of ankle) - F_ky (knee load's line ahead of ankle) + F_kx (ankle_y - knee_y)

(a "knee position" term, a "load position" term and the tangential term), and its first-order
sensitivities, the knee load held: per cm of the load's line moved toward the tail
(+F_ky 1 cm), and per degree of shank lean forward about the ankle (the knee moves,
cross(dknee, F_k)); and the change of either that would give the paper's knee moment.

    python3 data/knee_lever_arm.py RESULT [RESULT...] [--node 0.033] [--side r] [--model FILE]

RESULT is a result file (baseline.json), or a study or sweep file (study.json, sweep.json), whose
stages are all read. Without --node each result is read at its own peak right ACL force
(summary.at_peak_acl_r.time_s); the first result also gets the detailed block. Forces per body
weight [BW], distances [cm], moments per kg [N m/kg], angles [deg]. Standard library only; the
landopt binary gives the parameters (`landopt model describe`).
"""
import argparse
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import knee_moment_check as kmc  # noqa: E402  (the sub-tree walk and the contact law)

PAPER_KNEE_R = 1.62   # N m/kg, the paper's right knee moment at 33 ms (Heinrich et al. 2020, Fig. 3)
PAPER_GRF = 6.92      # BW, the paper's peak snow normal force at 33 ms (both skis)
PAPER_ANKLE_R = 10.3  # deg, the paper's right ankle dorsiflexion at 33 ms


def stages(path):
    d = json.load(open(path))
    if "stages" in d:
        return [("%s:%s" % (os.path.basename(path), s.get("name", i)), s)
                for i, s in enumerate(d["stages"])]
    return [(os.path.basename(path), d)]


def node_at(T, t):
    return min(range(1, len(T)), key=lambda k: abs(T[k] - t))


def loads(P, geo, S, T, k, sd):
    """The three loads at node k: {name: (F, tau)} with F = (Fx, Fy) [N] and tau [N m] the knee
    moment it asks (extension +), plus the walk."""
    wk = kmc.walk(geo, S, T, k, sd)
    K = wk["knee"][0]
    G = geo["G"]

    def load(bodies, contacts):
        fx = fy = tau = 0.0
        for c in contacts:
            f = kmc.snow_force(P, c[0][1], c[1][0], c[1][1])
            fx, fy = fx + f[0], fy + f[1]
            tau -= kmc.cross(kmc.sub(c[0], K), f)
        for _, m, inertia, cm, alpha in bodies:
            e = (m * (cm[2][0] - G[0]), m * (cm[2][1] - G[1]))  # m (a - g)
            fx, fy = fx - e[0], fy - e[1]
            tau += kmc.cross(kmc.sub(cm[0], K), e) + inertia * alpha
        return (fx, fy), tau

    b, c = wk["bodies"], wk["contacts"]
    return {"snow": load([], c), "binding": load(b[2:], c[1:]), "knee": load(b, c)}, wk


def line(F, tau, K, A):
    """Perpendicular distance d [m] (+ behind the knee: tau = |F| d) and the line's crossing of
    the ankle's height, ahead of the ankle [m]: tau = (K_x - P_x) F_y + (A_y - K_y) F_x."""
    Fn = math.hypot(*F)
    px = K[0] - (tau - (A[1] - K[1]) * F[0]) / F[1]
    return tau / Fn, px - A[0]


def read(P, geo, name, res, t, sd):
    S, T = res["series"], res["time"]
    if t is None:
        t = res["summary"]["at_peak_acl_%s" % sd]["time_s"]
    k = node_at(T, t)
    L, wk = loads(P, geo, S, T, k, sd)
    K, A = wk["knee"][0], wk["ankle"][0]
    bm, bw = geo["bm"], geo["bm"] * geo["g"]
    row = {"name": name, "t_ms": T[k] * 1e3, "k": k, "K": K, "A": A, "contacts": wk["contacts"],
           "result_tau": S["moment/knee_%s_nm_per_kg" % sd][k],
           "ankle_deg": S["angle/ankle_dorsiflexion_%s_deg" % sd][k],
           "knee_deg": S["angle/knee_flexion_%s_deg" % sd][k],
           "shank_lean_deg": -math.degrees(wk["shank_angle"]),  # forward of the slope normal
           "ski_pitch_deg": math.degrees(wk["foot_angle"]),  # the boot's ski segment, tip up +
           "acl_bw": S["knee_%s/F_acl_bw" % sd][k]}
    for nm, (F, tau) in L.items():
        d, x = line(F, tau, K, A)
        row[nm] = {"F": F, "Fn_bw": math.hypot(*F) / bw, "tau": tau / bm, "d_cm": 100 * d,
                   "x_cm": 100 * x}
    F, x = row["knee"]["F"], row["knee"]["x_cm"] / 100
    row["split"] = (F[1] * (K[0] - A[0]) / bm, -F[1] * x / bm, F[0] * (A[1] - K[1]) / bm)
    # the snow friction's own moment about the knee: tau = sum (C_y - K_y) F_Cx
    row["friction"] = sum((c[0][1] - K[1]) * kmc.snow_force(P, c[0][1], c[1][0], c[1][1])[0]
                          for c in wk["contacts"]) / bm
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", nargs="+")
    ap.add_argument("--side", default="r", choices=["r", "l"])
    ap.add_argument("--node", type=float, default=None, help="time [s]; default: each result's peak ACL")
    ap.add_argument("--model", default=None, help="the results' model file, if they had one")
    ap.add_argument("--landopt", default=os.path.join(kmc.HERE, "..", "build", "clients", "cli", "landopt"))
    a = ap.parse_args()
    P = kmc.params(a.landopt, a.model)
    geo = kmc.geometry(P)
    bm, bw = geo["bm"], geo["bm"] * geo["g"]
    rows = [read(P, geo, nm, res, a.node, a.side)
            for path in a.results for nm, res in stages(path)]

    sd = a.side
    print("# knee_%s = F_k times its lever: F_k the knee's load (the snow's force minus the lower "
          "leg's and ski's m (a - g)), d + = its line behind the knee, x = where it crosses the "
          "ankle's height, ahead of the ankle; split tau = knee-ahead-of-ankle term + line term + "
          "along-slope term; fric = the snow friction's own moment" % sd)
    hdr = "# %-19s %5s %6s %5s | %5s %5s %5s | %5s %5s %5s %5s | %5s %5s %5s | %5s | %5s %5s %5s %5s %5s"
    print(hdr % ("result", "t", "tau", "ACL", "snow", "d", "x", "F_k", "along", "d", "x", "K-A",
                 "line", "along", "fric", "tau/Fs", "K-A", "lean", "pitch", "ankle"))
    print(hdr % ("", "ms", "Nm/kg", "BW", "BW", "cm", "cm", "BW", "BW", "cm", "cm", "Nm/kg",
                 "Nm/kg", "Nm/kg", "Nm/kg", "cm", "cm", "deg", "deg", "deg"))
    for r in rows:
        s, kn = r["snow"], r["knee"]
        print("  %-19s %5.1f %6.2f %5.2f | %5.2f %5.1f %5.1f | %5.2f %5.2f %5.1f %5.1f | %5.2f %5.2f "
              "%5.2f | %5.2f | %5.1f %5.1f %5.1f %5.1f %5.1f"
              % (r["name"][:19], r["t_ms"], r["result_tau"], r["acl_bw"], s["Fn_bw"], s["d_cm"],
                 s["x_cm"], kn["Fn_bw"], kn["F"][0] / bw, kn["d_cm"], kn["x_cm"], r["split"][0],
                 r["split"][1], r["split"][2], r["friction"],
                 100 * r["result_tau"] * bm / (s["Fn_bw"] * bw), 100 * (r["K"][0] - r["A"][0]),
                 r["shank_lean_deg"], r["ski_pitch_deg"], r["ankle_deg"]))

    r = rows[0]
    kn, s = r["knee"], r["snow"]
    F, K, A = kn["F"], r["K"], r["A"]
    tau = kn["tau"]
    kpos, lpos, tang = r["split"]
    per_cm = F[1] * 0.01 / bm
    rvec = (K[0] - A[0], K[1] - A[1])
    dth = math.radians(1.0)
    dK = (dth * rvec[1], -dth * rvec[0])  # the shank 1 deg further forward about the ankle
    per_deg = kmc.cross(dK, F) / bm
    print()
    print("# %s at %.1f ms (node %d): knee moment %.2f N m/kg (the result's %.2f)"
          % (r["name"], r["t_ms"], r["k"], tau, r["result_tau"]))
    print("#   the snow's resultant %.2f BW (%.2f along, %.2f normal) passes %.1f cm %s the knee: "
          "alone it asks %.2f N m/kg"
          % (s["Fn_bw"], s["F"][0] / bw, s["F"][1] / bw, abs(s["d_cm"]),
             "behind" if s["d_cm"] > 0 else "ahead of", s["tau"]))
    print("#   the knee's load (snow minus the lower leg's and ski's m (a - g)) %.2f BW (%.2f along, "
          "%.2f normal) passes %.1f cm %s the knee"
          % (kn["Fn_bw"], F[0] / bw, F[1] / bw, abs(kn["d_cm"]),
             "behind" if kn["d_cm"] > 0 else "ahead of"))
    print("#   split: knee %.1f cm ahead of the ankle: %+.2f; the load's line %.1f cm ahead of it: "
          "%+.2f; along-slope part: %+.2f; sum %.2f N m/kg"
          % (100 * (K[0] - A[0]), kpos, kn["x_cm"], lpos, tang, kpos + lpos + tang))
    print("#   the snow's friction (%.2f BW along the slope, its contacts %.0f-%.0f cm below the knee) "
          "asks %+.2f N m/kg of it" % (s["F"][0] / bw, -100 * max(c[0][1] - K[1] for c in r["contacts"]),
                                       -100 * min(c[0][1] - K[1] for c in r["contacts"]), r["friction"]))
    print("#   the binding's load (the ski's 8 free segments) %.2f BW passes %.1f cm %s the knee: "
          "%.2f N m/kg" % (r["binding"]["Fn_bw"], abs(r["binding"]["d_cm"]),
                           "behind" if r["binding"]["d_cm"] > 0 else "ahead of", r["binding"]["tau"]))
    print("#   the brief's reading tau / |F_snow| = %.1f cm; the paper's %.2f N m/kg at %.2f BW "
          "(both skis' peak, an upper bound of the right's share) is %.1f cm"
          % (100 * tau * bm / (s["Fn_bw"] * bw), PAPER_KNEE_R, PAPER_GRF,
             100 * PAPER_KNEE_R / (PAPER_GRF * geo["g"])))
    print("#   sensitivity, the knee's load held: %+.2f N m/kg per cm of its line toward the tail; "
          "%+.2f N m/kg per degree of shank lean forward (the knee %.2f cm forward per degree)"
          % (per_cm, per_deg, 100 * dK[0]))
    print("#   held instead the inertia and the snow's force, %+.2f N m/kg per cm of the snow's centre of "
          "pressure toward the tail; %+.2f N m/kg per 0.01 of snow.mu (the friction's share scaled)"
          % (s["F"][1] * 0.01 / bm, r["friction"] / (P["snow.mu"] * 100)))
    need = PAPER_KNEE_R - tau
    print("#   to the paper's %.2f N m/kg (%+.2f): the line %.1f cm %s, or the shank %.1f deg %s "
          "(ankle dorsiflexion %.1f -> %.1f deg at the same ski pitch; the paper's %.1f: %+.2f "
          "N m/kg by this reading)"
          % (PAPER_KNEE_R, need, abs(need / per_cm), "toward the tail" if need > 0 else "toward the tip",
             abs(need / per_deg), "forward" if need / per_deg > 0 else "back", r["ankle_deg"],
             r["ankle_deg"] + need / per_deg, PAPER_ANKLE_R, (PAPER_ANKLE_R - r["ankle_deg"]) * per_deg))
    return 0


if __name__ == "__main__":
    sys.exit(main())
