#!/usr/bin/env python3
"""knee_moment_check.py: the knee moment of a landopt result, recomputed by hand.

A check of core/'s inverse dynamics that shares no code with it, and a reading of what the
moment is made of. From the result's states alone (q, qdot per node; qddot as the backward-Euler
difference of qdot, the study's default scheme) and the model's parameters (`landopt model
describe`, with the result's model file if it had one), the sub-tree below one knee (shank; foot
body = foot, boot, binding and the ski's middle segment; the 8 free ski segments) is walked
link by link: positions, velocities and accelerations of every centre of mass and snow contact
point, the snow's force on each point from the contact law of core/snow.h, and then Newton-Euler
about the knee:

    tau_knee = sum_b [cross(p_b - knee, m_b (a_b - g)) + I_b alpha_b] - sum_C cross(C - knee, F_C)

(the moment the thigh must put on the shank, ccw positive = knee extension, the paper's sign
too). It is printed per node beside the result's own `moment/knee_<s>_nm_per_kg`, split by body:

    leg    the shank and the foot body: the snow on the middle contact, gravity, inertia
    ski    the 8 free ski segments: the snow on their contacts, their inertia (with gravity),
           and the sum, which is what the ski hands to the binding (the result's
           `moment/knee_<s>_ski_nm_per_kg`)
    front  the same for the 4 segments ahead of the boot (they are part of ski)

and, with --node T, each body's mass, lever, acceleration and share at the node nearest T.

    python3 data/knee_moment_check.py study/baseline.json [--side r] [--from -0.01 --to 0.06]
        [--node 0.033] [--model FILE] [--landopt build/clients/cli/landopt]

All moments per kg of body mass [N m/kg]; accelerations [m/s^2]. Only the Python standard
library; it needs the landopt binary for the parameters.
"""
import argparse
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def params(landopt, model_file):
    cmd = [landopt, "model", "describe"] + (["--model", model_file] if model_file else [])
    d = json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)
    return {p["name"]: p["value"] for p in d["parameters"]}


def rot(th, v):
    c, s = math.cos(th), math.sin(th)
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


def cross(r, f):
    return r[0] * f[1] - r[1] * f[0]


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def carry(pt, th, w, al, local):
    """A point fixed at `local` in a body frame of angle th (rate w, acceleration al) whose
    origin is pt = (p, v, a): its position, velocity and acceleration."""
    p, v, a = pt
    r = rot(th, local)
    return ((p[0] + r[0], p[1] + r[1]),
            (v[0] - w * r[1], v[1] + w * r[0]),
            (a[0] - al * r[1] - w * w * r[0], a[1] + al * r[0] - w * w * r[1]))


def snow_force(P, y, vx, vy):
    """core/snow.h: Fy = k d (1 + c vs tanh(-vy/vs)) - k_lin y, Fx = -mu Fy tanh(vx/v0)."""
    y0 = P["snow.y0"]
    r = math.hypot(y, y0)
    d = 0.5 * y0 * y0 / (r + y) if y > 0 else 0.5 * (r - y)
    vs = P["snow.damping_speed"]
    fy = P["snow.stiffness"] * d * (1 + P["snow.damping"] * vs * math.tanh(-vy / vs)) \
        - P["snow.k_lin"] * y
    return (-P["snow.mu"] * fy * math.tanh(vx / P["snow.v0"]), fy)


def geometry(P):
    """The sub-tree's constants from the parameters: body mass, gravity in the slope frame, ski
    segment length and masses, the thigh and shank lengths, the shank and the lumped foot body
    (foot, boot, binding, middle ski segment) as (mass, inertia, cm in the body frame)."""
    bm = P["body.mass"]
    sm, sl = bm / 75.0, P["body.height"] / 1.8  # gait2d's scaling rules (model_params.c)
    g = P["environment.gravity"]
    G = (g * math.sin(P["environment.slope"]), -g * math.cos(P["environment.slope"]))
    L = P["ski.length"] / 9
    segm = P["ski.segment_mass"]
    cx, by, cy = P["ski.center_x"], P["ski.base_y"], P["ski.cm_y"]
    shank = (P["segments.shank.mass"] * sm, P["segments.shank.inertia"] * sm * sl * sl,
             tuple(c * sl for c in P["segments.shank.cm"]))
    parts = [(P["segments.foot.mass"] * sm, P["segments.foot.inertia"] * sm * sl * sl,
              tuple(c * sl for c in P["segments.foot.cm"])),
             (P["boot.mass"], P["boot.inertia"], tuple(P["boot.cm"])),
             (P["binding.mass"], P["binding.inertia"], tuple(P["binding.cm"])),
             (segm[4], segm[4] * L * L / 12, (cx, by + cy))]
    M = sum(p[0] for p in parts)
    C = tuple(sum(p[0] * p[2][i] for p in parts) / M for i in (0, 1))
    J = sum(p[1] + p[0] * ((p[2][0] - C[0]) ** 2 + (p[2][1] - C[1]) ** 2) for p in parts)
    return {"bm": bm, "g": g, "G": G, "L": L, "segm": segm, "cx": cx, "by": by, "cy": cy,
            "L_th": P["segments.thigh.length"] * sl, "L_sh": P["segments.shank.length"] * sl,
            "shank": shank, "foot": (M, J, C)}


def walk(geo, S, T, k, sd):
    """The sub-tree below the knee of side sd at node k (k >= 1): the knee and ankle as (p, v, a),
    the shank and foot angles, the bodies [(name, mass, inertia, cm (p, v, a), alpha)] and the snow
    contact points [(p, v, a)], the middle one (under the boot) first."""
    L, cx, by, cy, segm = geo["L"], geo["cx"], geo["by"], geo["cy"], geo["segm"]
    h = T[k] - T[k - 1]
    q = lambda c: S["q/" + c][k]
    qd = lambda c: S["qdot/" + c][k]
    qdd = lambda c: (S["qdot/" + c][k] - S["qdot/" + c][k - 1]) / h
    hip = ((q("trunk_tx"), q("trunk_ty")), (qd("trunk_tx"), qd("trunk_ty")),
           (qdd("trunk_tx"), qdd("trunk_ty")))
    th = q("trunk_tilt") + q("hip_flexion_" + sd)
    w = qd("trunk_tilt") + qd("hip_flexion_" + sd)
    al = qdd("trunk_tilt") + qdd("hip_flexion_" + sd)
    knee = carry(hip, th, w, al, (0, -geo["L_th"]))
    ths, ws, als = (th + q("knee_angle_" + sd), w + qd("knee_angle_" + sd),
                    al + qdd("knee_angle_" + sd))
    ankle = carry(knee, ths, ws, als, (0, -geo["L_sh"]))
    thf, wf, alf = (ths + q("ankle_angle_" + sd), ws + qd("ankle_angle_" + sd),
                    als + qdd("ankle_angle_" + sd))
    shank, foot = geo["shank"], geo["foot"]
    bodies = [("shank", shank[0], shank[1], carry(knee, ths, ws, als, shank[2]), als),
              ("foot", foot[0], foot[1], carry(ankle, thf, wf, alf, foot[2]), alf)]
    contacts = [carry(ankle, thf, wf, alf, (cx, by))]
    # tail side: joints 4..1 carry segments 4..1 (gear sign -1); tip side: joints 5..8
    # carry segments 6..9 (+1); each segment's frame origin is its joint towards the boot
    for sgn, joints, segs in ((-1, (4, 3, 2, 1), (4, 3, 2, 1)), (1, (5, 6, 7, 8), (6, 7, 8, 9))):
        o, t_, w_, a_ = ankle, thf, wf, alf
        for n, (j, s) in enumerate(zip(joints, segs)):
            o = carry(o, t_, w_, a_, (cx + sgn * L / 2, by) if n == 0 else (sgn * L, 0))
            jn = "ski_%s_joint%d" % (sd, j)
            t_, w_, a_ = t_ + sgn * q(jn), w_ + sgn * qd(jn), a_ + sgn * qdd(jn)
            m = segm[s - 1]
            bodies.append(("ski%d" % s, m, m * L * L / 12, carry(o, t_, w_, a_, (sgn * L / 2, cy)), a_))
            contacts.append(carry(o, t_, w_, a_, (sgn * L / 2, 0)))
    return {"knee": knee, "ankle": ankle, "shank_angle": ths, "foot_angle": thf,
            "bodies": bodies, "contacts": contacts}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("result")
    ap.add_argument("--side", default="r", choices=["r", "l"])
    ap.add_argument("--from", dest="t_from", type=float, default=-0.01)
    ap.add_argument("--to", dest="t_to", type=float, default=0.06)
    ap.add_argument("--node", type=float, default=None)
    ap.add_argument("--model", default=None, help="the result's model file, if it had one")
    ap.add_argument("--landopt", default=os.path.join(HERE, "..", "build", "clients", "cli", "landopt"))
    a = ap.parse_args()
    P = params(a.landopt, a.model)
    geo = geometry(P)
    d = json.load(open(a.result))
    S, T, sd = d["series"], d["time"], a.side
    bm, g, G = geo["bm"], geo["g"], geo["G"]

    print("# %s: knee_%s by hand [N m/kg], extension +; leg = shank + foot body (foot, boot, "
          "binding, middle ski segment), ski = its 8 free segments, front = the 4 ahead of the boot"
          % (os.path.basename(a.result), sd))
    print("#  t_ms   result   hand |  leg: snow   grav  inert    sum |  ski: snow  inert    sum "
          "| front: snow  inert    sum | snow on ski %s [BW]" % sd)
    bw = bm * g
    for k in range(1, len(T)):
        if not (a.t_from <= T[k] <= a.t_to) and a.node is None:
            continue
        h = T[k] - T[k - 1]
        wk = walk(geo, S, T, k, sd)
        knee, bodies, contacts = wk["knee"], wk["bodies"], wk["contacts"]
        kp = knee[0]

        def share(bs, cs):
            snow = -sum(cross(sub(c[0], kp), snow_force(P, c[0][1], c[1][0], c[1][1])) for c in cs)
            grav = -sum(b[1] * cross(sub(b[3][0], kp), G) for b in bs)
            inert = sum(b[1] * cross(sub(b[3][0], kp), b[3][2]) + b[2] * b[4] for b in bs)
            return snow / bm, grav / bm, inert / bm

        leg, ski, front = share(bodies[:2], contacts[:1]), share(bodies[2:], contacts[1:]), \
            share(bodies[6:], contacts[5:])
        hand = sum(leg) + sum(ski)
        fy = sum(snow_force(P, c[0][1], c[1][0], c[1][1])[1] for c in contacts) / bw
        res = S["moment/knee_%s_nm_per_kg" % sd][k]
        if a.t_from <= T[k] <= a.t_to:
            print("%7.1f %7.2f %6.2f | %10.2f %6.2f %6.2f %6.2f | %10.2f %6.2f %6.2f | %11.2f %6.2f "
                  "%6.2f | %5.2f" % (T[k] * 1e3, res if res is not None else float("nan"), hand,
                                     leg[0], leg[1], leg[2], sum(leg), ski[0], ski[1] + ski[2],
                                     sum(ski), front[0], front[1] + front[2], sum(front), fy))
        if a.node is not None and abs(T[k] - a.node) <= 0.5 * h and (k + 1 == len(T) or abs(T[k] - a.node) <= abs(T[k + 1] - a.node)):
            print("# at t = %.1f ms, per body: mass [kg], cm from the knee [m], velocity (x relative to the knee, y) [m/s], "
                  "acceleration [m/s^2], inertial share cross(p - knee, m a) + I alpha [N m/kg]"
                  % (T[k] * 1e3))
            for nm, m, I, cm, alpha in bodies:
                r = sub(cm[0], kp)
                print("#   %-5s %5.2f  (%6.3f, %6.3f)  (%6.2f, %6.2f)  (%7.1f, %7.1f)  %6.2f"
                      % (nm, m, r[0], r[1], cm[1][0] - knee[1][0], cm[1][1], cm[2][0], cm[2][1],
                         (m * cross(r, cm[2]) + I * alpha) / bm))
    return 0


if __name__ == "__main__":
    sys.exit(main())
