#!/usr/bin/env python3
"""make_reference_landing.py: builds landopt's reference landing (data/reference_landing.*).

The tracking data of Heinrich et al. (2020) (a World Cup downhill skier's safe landing, Nachbauer
et al. 1996) are not public. This script constructs a plausible landing for the same situation
from the published numbers, in the model's frame and sign conventions (core/model.h):
slope-aligned frame, x down the landing slope, y normal to it, snow at y = 0; trunk_tx/trunk_ty
the hip position [m]; trunk_tilt ccw positive (backwards) from the slope normal; hip_flexion > 0
in flexion, knee_angle < 0 in flexion, ankle_angle > 0 in dorsiflexion. Angles are written in
degrees. Time 0 is the touchdown of the right ski (the first contact); the window is the paper's,
t0 = -0.1 s to t1 = 0.27 s (peak knee flexion), sampled 25 ms beyond it on both sides.

How it is built (data/README.md says the same in prose, with every number's source):

1. The hip path normal to the slope, trunk_ty(t). In flight (t < 0) it is ballistic in the slope
   frame, y'' = -g cos(slope), and reaches the snow with the normal velocity of the paper's
   equivalent landing height, v = sqrt(2 g 1.29 m) = 5.03 m/s. After touchdown the hip
   decelerates under a normal-force profile n(t) [BW] = P * (t/tp)^2 exp(2 (1 - t/tp)) + Q * s(t)
   (an impact peak at tp = 33 ms, the paper's time of peak GRF, rising from zero slope, plus a
   plateau s(t) rising over 80 ms); y'' = g (n - cos(slope)). P and Q are solved so that the
   peak is the paper's 6.92 BW and the normal velocity is zero at t1 = 0.27 s (peak knee
   flexion, the lowest point).
2. The hip height: at 33 ms the paper's right-leg posture (hip, knee, ankle) with its flat ski
   sunk into the lumped contact by its share of n(t) (d = F / (9 k), the model's stiffness);
   at touchdown that height plus the fall of the first 33 ms. Without the sinking the paper's
   posture and its 5.03 m/s touchdown cannot both hold with a nearly flat ski (the hip falls
   15 cm in 33 ms; the paper's posture reaches 9 cm less than a straight leg).
3. The right leg: at touchdown its ski is pitched 3 deg tail first and its ankle is at the
   boot's free-play angle (13 deg dorsiflexion, the neutral lean 15 deg); the thigh and knee
   that reach the hip height follow (thigh 10 deg from the slope normal, knee 20 deg). After
   touchdown the knee flexion is a cubic Hermite curve through the paper's knee at 33 ms and a
   peak at 0.27 s; the ski is flat from 12 ms; the thigh follows from the contact closure (the
   ski's lowest point sunk d below the surface). The first template landed the ski 8 deg tail
   first with the knee at 30 deg: a tail 0.88 m behind the ankle cannot brake the body (the
   boot's rear spoiler would need about 1000 N m per BW), so the model fell freely for 25 ms
   and both skis slapped flat (15 BW; data/README.md, Calibration).
4. The left leg the same way from its own touchdown at T_LEFT, its ski 2 deg tail first; the
   normal force moves from the right ski to an even split over SHARE_RAMP after it. Before
   each touchdown the leg's angles continue linearly backwards from the touchdown posture with
   small pre-landing rates (the legs reach for the snow); the ski is above the snow there
   (checked). Where the closure asks for more reach than the leg has, the leg is straight and
   the template's ski hangs slightly above its depth (the summary's largest_reach_shortfall_m).
5. trunk_tilt is a Hermite curve through the paper's trunk lean at 33 ms (54.9 deg to the
   vertical = 54.9 - slope deg forward of the slope normal) and estimates before and after.
6. trunk_tx: 25 m/s along the slope at touchdown (approach speed 20-30 m/s), gravity along the
   slope, Coulomb friction mu = 0.05 times the normal force n(t) after touchdown.
7. The reference (reference_landing.*) is noise-free. SIGMA below are the noise levels to use as
   the tracking sigma_i (angles: the paper's residual-analysis range 2.5-5.0 deg; trunk position:
   an estimate). reference_landing_noisy.csv adds that noise: zero-mean Gaussian, independent
   per sample, from Python's Mersenne Twister with a fixed seed (byte-for-byte reproducible).

Run: python3 data/make_reference_landing.py [--outdir DIR] [--noise SCALE] [--summary]
Writes DIR/reference_landing.csv, .mot and .json, reference_landing_sigma.json (the noise levels
as a job's "sigma" member) and reference_landing_noisy.csv; default DIR: this script's
directory.
Python 3 standard library only.
"""
import argparse
import json
import math
import os
import random
import sys

# --- published numbers (Heinrich et al. 2020; sections 2.2 and 3.1) --
G = 9.81                 # gravity [m/s^2]
LANDING_HEIGHT = 1.29    # equivalent landing height [m] (paper, section 3.1)
T0, T1 = -0.1, 0.27      # window [s]: 0.1 s before touchdown to peak knee flexion (paper, 2.2)
T_PEAK = 0.033           # time of peak GRF and peak right ACL force after touchdown [s]
PEAK_GRF_BW = 6.92       # peak normal ground reaction force [BW] (paper, section 3.1)
# posture at T_PEAK (paper, section 3.1), degrees, paper conventions (flexion/dorsiflexion > 0)
TRUNK_LEAN_VERTICAL = 54.9
POSTURE_R = {"hip": 58.4, "knee": 40.1, "ankle": 10.3}
POSTURE_L = {"hip": 61.5, "knee": 47.3, "ankle": 13.1}

# --- model geometry (core/model_params.c defaults; keep in step) ---------------------------------
SLOPE_DEG = 26.0         # landing slope [deg]; must equal the model's default slope parameter
BODY_HEIGHT = 1.80       # body height [m]; gait2d segment lengths are scaled by height / 1.8
L_THIGH = 0.4410 * BODY_HEIGHT / 1.8   # [m] gait2d
L_SHANK = 0.4428 * BODY_HEIGHT / 1.8   # [m] gait2d
ANKLE_HEIGHT = 0.15      # ankle joint above the ski base (foot + boot sole + plate + ski) [m]
SKI_LENGTH = 2.11        # [m] (paper)
SKI_CENTER_X = 0.06      # ski midpoint ahead of the ankle [m] (model_params.c ski.center_x)
SKI_SEGMENTS = 9         # rigid segments per ski (paper); the model's contact points are the
                         # midpoints of the segments' bases (core/multibody.c), so the lowest
                         # point of a pitched ski is the tail (or tip) SEGMENT'S MIDPOINT, half a
                         # segment inboard of the ski's end
SEG = SKI_LENGTH / SKI_SEGMENTS
ANKLE_TO_TAIL = SKI_LENGTH / 2 - SKI_CENTER_X - SEG / 2   # ankle to the tail contact point [m]
                         # (the midpoint is AHEAD of the ankle, so the tail is the nearer end)
ANKLE_TO_TIP = SKI_LENGTH / 2 + SKI_CENTER_X - SEG / 2    # ankle to the tip contact point [m]

# --- estimates for the parts the paper does not give (README: "estimates") -----------------------
V_ALONG = 25.0           # speed along the slope at touchdown [m/s] (20-30 m/s)
MU = 0.05                # ski-snow friction coefficient
T_LEFT = 0.045           # left ski touchdown [s] (the paper: right ski first; its left knee carries
                         # 0.62 of the right's 1.62 N m/kg at 33 ms, so the left lands later;
                         # 45 ms: the right ski then carries the first peak alone; the sweep of
                         # 20-55 ms is in data/README.md, Calibration)
# Touchdown postures (estimates). The hip height at touchdown is the right leg's reach in this
# posture with the ski's tail on the snow; the skis land nearly flat (a tail-first pitch of a few
# degrees), because a tail contact 0.88 m behind the ankle cannot brake the body (the boot's rear
# spoiler would need ~1000 N m per BW): with the 8 deg tail-first landing of the first template
# the body fell freely for 25 ms and then both skis slapped flat (15 BW, data/README.md).
PITCH_TD_R = 3.0         # right ski pitch at touchdown, tail first (tip up) [deg]
T_FLAT_R = 0.012         # the right ski is flat from this time [s]
PITCH_TD_L = 2.0         # left ski pitch at its touchdown, tail first [deg]
FLAT_AFTER_L = 0.012     # the left ski is flat this long after its touchdown [s]
# Hermite knots (t [s], value [deg], slope [deg/s]) after touchdown; before touchdown the angle
# continues linearly backwards with the slope PRE_RATE_* from its touchdown value.
ANKLE_TD_R = 13.0        # right ankle dorsiflexion at touchdown [deg]: 2 deg behind the boot's
                         # 15 deg neutral lean, inside its free play (docs/PARAMETERS.md, boot)
KNEE_R = [(0.0, None, 300.0),  # None: the knee of the touchdown posture
          (T_PEAK, POSTURE_R["knee"], 900.0), (0.10, 72.0, 300.0),
          (T1, 95.0, 0.0), (T1 + 0.1, 93.0, -20.0)]
KNEE_L_PEAK_RATE = 700.0  # the left knee's flexion rate at 33 ms when the left lands before it [deg/s]
ANKLE_TD_L = 13.0        # left ankle dorsiflexion at its touchdown [deg]
KNEE_L = [(None, None, 400.0),   # None, None: at T_LEFT, the knee of its touchdown posture
          (0.10, 77.0, 280.0),
          (T1, 96.0, 0.0), (T1 + 0.1, 94.0, -20.0)]
PRE_RATE_KNEE = -50.0    # knee flexion rate before touchdown [deg/s] (extending towards the snow)
PRE_RATE_THIGH = -40.0   # thigh angle rate before touchdown [deg/s] (ankle nearly constant)
PRE_RATE_PITCH = 0.0     # ski pitch rate before touchdown [deg/s]
# The left leg's own rates before its touchdown [deg/s]: it flexes at the knee and the hip as it
# nears the snow, so that its ski arrives at about 2 m/s instead of the hip's 4 m/s (the trailing
# leg lands softly; with the right leg's rates its ski hit at 4 m/s and made a second impact peak
# of 5-6 BW at 57-66 ms, larger than the right's own: the template sweep in data/README.md).
PRE_RATE_KNEE_L = 300.0
PRE_RATE_THIGH_L = 250.0
# The lumped contact gives: a flat ski sinks d = F / (9 k) under a normal force F. The template's
# closure puts the ski's lowest point d below the snow surface, with the normal-force profile n(t)
# shared between the skis: the right carries all of it until the left lands, then its share falls
# linearly to half over SHARE_RAMP. Without it the paper's posture at 33 ms and its 5.03 m/s
# touchdown speed cannot both hold with a flat ski (the hip falls 15 cm in 33 ms; the leg's
# reach in the paper's posture is 9 cm shorter than at touchdown).
BODY_WEIGHT_N = 779.0      # body weight [N] (model_params.c body_mass 779/9.81 kg; the BW unit)
SNOW_K = 7.0e3           # snow.stiffness per ski segment [N/m] (model_params.c; keep in step)
SHARE_RAMP = 0.05        # the load's move to an even split after the left touchdown [s]
TILT = [(-0.2, -22.0, -40.0), (0.0, -26.5, -60.0), (T_PEAK, None, -60.0), (0.15, -33.0, -40.0),
        (T1, -36.0, -10.0), (T1 + 0.1, -36.5, 0.0)]   # None: from the paper's trunk lean
IMPACT_TP = T_PEAK       # impact-peak time of the normal-force profile [s]
IMPACT_K_RISE = 2.0      # shape of the impact peak: (r e^(1-r))^k, r = t / IMPACT_TP, with
IMPACT_K_DECAY = 4.0     # k = RISE before and DECAY after the peak (a fast rise, a faster decay)
PLATEAU_RISE = 0.08      # rise time of the plateau [s]

# --- measurement noise (standard deviations; also the tracking sigma_i) --------------------------
SIGNALS = ["trunk_tx", "trunk_ty", "trunk_tilt", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
           "hip_flexion_l", "knee_angle_l", "ankle_angle_l"]
SIGMA = {"trunk_tx": 0.03, "trunk_ty": 0.02, "trunk_tilt": 2.5, "hip_flexion_r": 3.5,
         "knee_angle_r": 3.0, "ankle_angle_r": 5.0, "hip_flexion_l": 3.5, "knee_angle_l": 3.0,
         "ankle_angle_l": 5.0}
SEED = 20201113          # the paper's online publication date
RATE_HZ = 200.0
MARGIN = 0.025           # samples extend this far beyond the window on both sides [s], so that
                         # splines and their derivatives at t0 and t1 are interior values


def hermite(knots, t):
    """Piecewise cubic Hermite through (t, value, slope) knots; linear beyond the ends."""
    if t <= knots[0][0]:
        return knots[0][1] + knots[0][2] * (t - knots[0][0])
    if t >= knots[-1][0]:
        return knots[-1][1] + knots[-1][2] * (t - knots[-1][0])
    for (ta, ya, da), (tb, yb, db) in zip(knots, knots[1:]):
        if ta <= t <= tb and tb > ta:
            h = tb - ta
            s = (t - ta) / h
            h00 = 2 * s**3 - 3 * s**2 + 1
            h10 = s**3 - 2 * s**2 + s
            h01 = -2 * s**3 + 3 * s**2
            h11 = s**3 - s**2
            return h00 * ya + h10 * h * da + h01 * yb + h11 * h * db
    raise ValueError("unreachable")


def rad(d):
    return d * math.pi / 180.0


def deg(r):
    return r * 180.0 / math.pi


def ankle_over_contact(pitch_deg):
    """Height of the ankle above the lowest point of a rigid ski pitched by pitch (tip up > 0)."""
    p = rad(pitch_deg)
    tail = ANKLE_TO_TAIL * math.sin(p) + ANKLE_HEIGHT * math.cos(p)
    tip = -ANKLE_TO_TIP * math.sin(p) + ANKLE_HEIGHT * math.cos(p)
    return max(tail, tip)


def leg_height(thigh_deg, knee_deg):
    """Hip above the ankle, normal to the slope, for absolute thigh angle and knee flexion."""
    return L_THIGH * math.cos(rad(thigh_deg)) + L_SHANK * math.cos(rad(thigh_deg - knee_deg))


def solve_thigh(height, knee_deg, clamp=False):
    """Absolute thigh angle (ccw from the slope normal, knee forward > 0) that puts the ankle
    `height` below the hip; the branch with the knee forward of the hip. Bisection. When the leg
    cannot reach that far, clamp=True returns the angle of the longest reach (the template's
    ski then hangs slightly above the depth the profile gives it) and clamp=False refuses."""
    lo, hi = knee_deg / 2.0, 120.0   # leg_height decreases on this interval
    if leg_height(lo, knee_deg) < height:
        if clamp:
            return lo
        raise ValueError("leg too short: height %.4f m at knee %.1f deg" % (height, knee_deg))
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if leg_height(mid, knee_deg) > height:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def tilt_knots(slope_deg):
    tilt_peak = -(TRUNK_LEAN_VERTICAL - slope_deg)
    return [(t, tilt_peak if v is None else v, d) for (t, v, d) in TILT]


def normal_profile(t, P, Q):
    """Normal force [BW] on the skier after touchdown (0 before)."""
    if t < 0:
        return 0.0
    r = t / IMPACT_TP
    impact = P * (r * math.exp(1.0 - r)) ** (IMPACT_K_RISE if r < 1.0 else IMPACT_K_DECAY)
    s = min(t / PLATEAU_RISE, 1.0)
    return impact + Q * (3 * s * s - 2 * s * s * s)


class Landing:
    def __init__(self, slope_deg):
        self.slope = slope_deg
        self.tilt = tilt_knots(slope_deg)
        self.v0 = math.sqrt(2 * G * LANDING_HEIGHT)          # normal speed at touchdown [m/s]
        self.pitch0_r = PITCH_TD_R
        self.pitch_r = self.knots_pitch(0.0, PITCH_TD_R, T_FLAT_R)
        self.pitch_l = self.knots_pitch(T_LEFT, PITCH_TD_L, T_LEFT + FLAT_AFTER_L)
        self.h0 = 0.0  # the profile and the fall do not depend on the start height
        self.P, self.Q = self.solve_profile()
        # the hip at 33 ms: the paper's right-leg posture then, its flat ski sunk by its load
        thigh_p = hermite(self.tilt, T_PEAK) + POSTURE_R["hip"]
        self.h_peak = (leg_height(thigh_p, POSTURE_R["knee"]) + ankle_over_contact(0.0)
                       - self.sink(T_PEAK, "r"))
        # the hip at touchdown: that height plus the fall of the first 33 ms under n(t)
        self.h0 = self.h_peak - self.integrate(self.P, self.Q, T_PEAK, dt=1e-5)[-1][1]
        # the right leg's touchdown posture that reaches it, the tail on the snow, the shank at
        # the boot's angle ANKLE_TD_R to the ski: thigh from the closure, knee = thigh - shank
        self.thigh0_r, knee0 = self.touchdown_posture(self.h0, PITCH_TD_R, ANKLE_TD_R)
        self.knee_r = [(0.0, knee0, KNEE_R[0][2])] + KNEE_R[1:]
        self.shortfall = 0.0   # the largest clamp of solve_thigh in build() [m]

    @staticmethod
    def touchdown_posture(hip_height, pitch, ankle):
        """Thigh angle and knee flexion [deg] of a leg whose ski touches the snow, pitched by
        pitch, with the hip at hip_height and the ankle at `ankle` (the shank at pitch - ankle
        from the slope normal): the thigh from the closure, knee = thigh - shank."""
        shank = pitch - ankle
        c = (hip_height - ankle_over_contact(pitch) - L_SHANK * math.cos(rad(shank))) / L_THIGH
        if not -1.0 < c < 1.0:
            raise ValueError("the touchdown posture cannot reach the hip height %.4f m" %
                             hip_height)
        thigh = deg(math.acos(c))
        return thigh, thigh - shank

    def share(self, t, side):
        """The right ski's (side "r") or the left's share of the normal force at t."""
        r = 1.0 if t <= T_LEFT else max(0.5, 1.0 - 0.5 * (t - T_LEFT) / SHARE_RAMP)
        return r if side == "r" else 1.0 - r

    def sink(self, t, side):
        """Depth of a flat ski in the lumped contact under its share of n(t) [m]."""
        return (self.share(t, side) * normal_profile(t, self.P, self.Q) * BODY_WEIGHT_N
                / (SKI_SEGMENTS * SNOW_K))

    @staticmethod
    def knots_pitch(t_td, p0, t_flat):
        """The ski rotates at a constant rate from p0 at its touchdown to flat at t_flat, then
        stays flat (knots of a piecewise-linear curve). The stop is abrupt in the template; the
        model's own landing (the synthesis solve, scripts/make-reference-landing) decides how
        the ski really comes to rest."""
        r = -p0 / (t_flat - t_td)
        return [(t_td, p0, r), (t_flat, 0.0, r), (t_flat, 0.0, 0.0), (T1 + 0.1, 0.0, 0.0)]

    def integrate(self, P, Q, t_end, dt=1e-5):
        """Hip normal position and velocity after touchdown: y'' = g (n - cos slope)."""
        y, v, t = self.h0, -self.v0, 0.0
        c = math.cos(rad(self.slope))
        out = [(0.0, y, v)]
        n = int(round(t_end / dt))
        for i in range(n):
            a1 = G * (normal_profile(t, P, Q) - c)
            a2 = G * (normal_profile(t + dt, P, Q) - c)
            v_new = v + 0.5 * dt * (a1 + a2)
            y += 0.5 * dt * (v + v_new)
            v = v_new
            t = (i + 1) * dt
            out.append((t, y, v))
        return out

    def solve_profile(self):
        """P, Q such that n(T_PEAK) = PEAK_GRF_BW and the normal velocity is zero at T1 (peak
        knee flexion, the lowest point): linear in P and Q."""
        def v_end(P, Q):
            return self.integrate(P, Q, T1, dt=1e-4)[-1][2]
        s_peak = normal_profile(T_PEAK, 0.0, 1.0)
        v00, v10, v01 = v_end(0.0, 0.0), v_end(1.0, 0.0), v_end(0.0, 1.0)
        # v(T1) = c + a P + b Q = 0 with P = PEAK_GRF_BW - s_peak Q
        a, b, c = v10 - v00, v01 - v00, v00
        Q = -(c + a * PEAK_GRF_BW) / (b - a * s_peak)
        P = PEAK_GRF_BW - s_peak * Q
        return P, Q

    def build(self, times):
        """Noise-free signals at the given times (dict name -> list; angles in degrees)."""
        c, s = math.cos(rad(self.slope)), math.sin(rad(self.slope))
        # hip normal path after touchdown on a fine grid, interpolated
        dt = 1e-5
        tr = self.integrate(self.P, self.Q, max(times) + 1e-3, dt)
        sig = {k: [] for k in SIGNALS}
        self.clear_r, self.clear_l, self.normal = [], [], []
        # along-slope: x'' = g sin - mu g n after touchdown; integrate on the same fine grid
        xs = [(0.0, 0.0, V_ALONG)]
        x, vx = 0.0, V_ALONG
        for i in range(len(tr) - 1):
            t = tr[i][0]
            a1 = G * (s - MU * normal_profile(t, self.P, self.Q))
            a2 = G * (s - MU * normal_profile(t + dt, self.P, self.Q))
            vn = vx + 0.5 * dt * (a1 + a2)
            x += 0.5 * dt * (vx + vn)
            vx = vn
            xs.append((t + dt, x, vx))

        def interp(table, t, col):
            i = min(int(t / dt), len(table) - 2)
            w = (t - table[i][0]) / dt
            return table[i][col] * (1 - w) + table[i + 1][col] * w

        # left leg: thigh at its touchdown from the closure with the hip height then
        hL = interp(tr, T_LEFT, 1)
        thigh0_l, knee0_l = self.touchdown_posture(hL, PITCH_TD_L, ANKLE_TD_L)
        knee_l = [(T_LEFT, knee0_l, KNEE_L[0][2])]
        if T_LEFT < T_PEAK - 0.005:   # the left ski down before the peak: the paper's left knee then
            knee_l.append((T_PEAK, POSTURE_L["knee"], KNEE_L_PEAK_RATE))
        knee_l += KNEE_L[1:]
        for t in times:
            if t < 0:
                ty = self.h0 - self.v0 * t - 0.5 * G * c * t * t
                tx = V_ALONG * t + 0.5 * G * s * t * t
            else:
                ty = interp(tr, t, 1)
                tx = interp(xs, t, 1)
            tilt = hermite(self.tilt, t)
            legs = []
            for side, knots_k, knots_p, t_td, thigh_td in (
                    ("r", self.knee_r, self.pitch_r, 0.0, self.thigh0_r),
                    ("l", knee_l, self.pitch_l, T_LEFT, thigh0_l)):
                if t >= t_td:
                    knee = hermite(knots_k, t)
                    pitch = hermite(knots_p, t)
                    need = ty - ankle_over_contact(pitch) + self.sink(t, side)
                    thigh = solve_thigh(need, knee, clamp=True)
                    self.shortfall = max(self.shortfall, need - leg_height(thigh, knee))
                else:
                    rk, rt = ((PRE_RATE_KNEE, PRE_RATE_THIGH) if side == "r" else
                              (PRE_RATE_KNEE_L, PRE_RATE_THIGH_L))
                    knee = knots_k[0][1] + rk * (t - t_td)
                    pitch = knots_p[0][1] + PRE_RATE_PITCH * (t - t_td)
                    thigh = thigh_td + rt * (t - t_td)
                shank = thigh - knee
                clearance = ty - leg_height(thigh, knee) - ankle_over_contact(pitch)
                legs.append((side, thigh - tilt, knee, pitch - shank, clearance))
            sig["trunk_tx"].append(tx)
            sig["trunk_ty"].append(ty)
            sig["trunk_tilt"].append(tilt)
            for side, hip, knee, ankle, clearance in legs:
                sig["hip_flexion_" + side].append(hip)
                sig["knee_angle_" + side].append(-knee)
                sig["ankle_angle_" + side].append(ankle)
            self.clear_r.append(legs[0][4])
            self.clear_l.append(legs[1][4])
            self.normal.append(normal_profile(t, self.P, self.Q))
        return sig




def write_files(outdir, base, times, sig, noise, all_formats, note=None):
    os.makedirs(outdir, exist_ok=True)
    names = ["time"] + SIGNALS
    units = ["s"] + ["m" if k in ("trunk_tx", "trunk_ty") else "deg" for k in SIGNALS]
    rows = []
    for i, t in enumerate(times):
        row = ["%.3f" % t]
        for k in SIGNALS:
            row.append(("%.4f" if k in ("trunk_tx", "trunk_ty") else "%.3f") % sig[k][i])
        rows.append(row)
    note = (note or "constructed reference landing (not measured): see data/README.md; "
            "make_reference_landing.py") + (", noise scale %g" % noise) + (
                ", seed %d" % SEED if noise else "")
    with open(os.path.join(outdir, base + ".csv"), "w", newline="\n") as f:
        f.write("# " + note + "\n")
        f.write(",".join(names) + "\n")
        f.write(",".join(units) + "\n")
        for row in rows:
            f.write(",".join(row) + "\n")
    if not all_formats:
        return
    with open(os.path.join(outdir, base + ".mot"), "w", newline="\n") as f:
        f.write(base + "\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=yes\n"
                "endheader\n" % (len(rows), len(names)))
        f.write("\t".join(names) + "\n")
        for row in rows:
            f.write("\t".join(row) + "\n")
    doc = {"time": [float(r[0]) for r in rows],
           "signals": {k: [float(r[1 + j]) for r in rows] for j, k in enumerate(SIGNALS)},
           "angle_unit": "deg"}
    with open(os.path.join(outdir, base + ".json"), "w", newline="\n") as f:
        json.dump(doc, f, separators=(",", ":"))
        f.write("\n")
    # the noise levels, as a job's "sigma" member (deg for angles, m for positions)
    with open(os.path.join(outdir, base + "_sigma.json"), "w", newline="\n") as f:
        json.dump({k: SIGMA[k] for k in SIGNALS}, f, indent=1)
        f.write("\n")


def resample_solution(path, times):
    """The 9 tracked coordinates of a landopt result (JSON, series q/<coord> in m and rad) at
    the given times, in the files' units (m, deg): piecewise-linear between the solution's
    nodes (backward Euler's own reading of a node trajectory). Refuses times outside it."""
    with open(path) as f:
        res = json.load(f)
    tn = res["time"]
    if times[0] < tn[0] - 1e-9 or times[-1] > tn[-1] + 1e-9:
        sys.exit("make_reference_landing: the solution spans %.3f..%.3f s, the samples "
                 "%.3f..%.3f s: solve the synthesis on a wider grid" % (tn[0], tn[-1], times[0],
                                                                        times[-1]))
    out = {}
    for k in SIGNALS:
        v = res["series"]["q/" + k]
        scale = 1.0 if k in ("trunk_tx", "trunk_ty") else 180.0 / math.pi
        col, j = [], 0
        for t in times:
            while j + 2 < len(tn) and tn[j + 1] < t:
                j += 1
            w = (t - tn[j]) / (tn[j + 1] - tn[j])
            w = min(max(w, 0.0), 1.0)
            col.append(scale * ((1 - w) * v[j] + w * v[j + 1]))
        out[k] = col
    return res, out


def write_synthesis(res, path):
    """The synthesis solve's landing as shipped: its states and controls per node (q/, qdot/,
    a/, lce/, u/ series, SI), node times, status, summary, data feasibility and provenance;
    the rest of the result (derived series, stick figure) is recomputed by landopt from these."""
    keep = ("q/", "qdot/", "a/", "lce/", "u/")
    doc = {"format": res.get("format"), "name": "reference_synthesis",
           "status": res.get("status"), "message": res.get("message"), "time": res["time"],
           "series": {k: v for k, v in res["series"].items() if k.startswith(keep)},
           "units": {k: v for k, v in res.get("units", {}).items() if k.startswith(keep)},
           "summary": res.get("summary"), "solver": res.get("solver"),
           "data_feasibility": res.get("data_feasibility"),
           "provenance": {k: v for k, v in res.get("provenance", {}).items() if k != "options"}}
    with open(path, "w", newline="\n") as f:
        json.dump(doc, f, separators=(",", ":"), sort_keys=True)
        f.write("\n")


SETTABLE = ("T_LEFT", "PITCH_TD_R", "T_FLAT_R", "PITCH_TD_L", "FLAT_AFTER_L", "ANKLE_TD_R",
            "ANKLE_TD_L", "SNOW_K", "SHARE_RAMP", "PRE_RATE_KNEE", "PRE_RATE_THIGH",
            "PRE_RATE_KNEE_L", "PRE_RATE_THIGH_L", "KNEE_L_PEAK_RATE",
            "IMPACT_K_RISE", "IMPACT_K_DECAY", "PLATEAU_RISE", "V_ALONG")
SETTINGS = []            # the --set assignments, for the provenance line


def apply_settings(assignments):
    """--set NAME=VALUE: replace a scalar estimate (SETTABLE) before the landing is built."""
    for a in assignments:
        name, _, value = a.partition("=")
        if name not in SETTABLE:
            sys.exit("make_reference_landing: --set %s: not a settable estimate; one of %s"
                     % (name, ", ".join(SETTABLE)))
        try:
            globals()[name] = float(value)
        except ValueError:
            sys.exit("make_reference_landing: --set %s: %r is not a number" % (name, value))
        SETTINGS.append("%s=%s" % (name, value))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--outdir", default=os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--noise", type=float, default=1.0,
                    help="noise scale of reference_landing_noisy.csv: 1 = SIGMA (default)")
    ap.add_argument("--slope", type=float, default=SLOPE_DEG, help="landing slope [deg]")
    ap.add_argument("--summary", action="store_true", help="print the checks as JSON")
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="replace one of the template's scalar estimates (an upper-case constant "
                         "above, e.g. T_LEFT=0.035), for a sweep; the value is recorded in the "
                         "template's provenance line")
    ap.add_argument("--template", action="store_true",
                    help="write only the kinematic template (template_landing.csv), the input "
                         "of the synthesis solve (scripts/make-reference-landing)")
    ap.add_argument("--from-solution", metavar="RESULT.json",
                    help="the model's own landing (a landopt result) to build the reference "
                         "from (default: reference_synthesis.json beside this script, the one "
                         "the shipped files were made from)")
    args = ap.parse_args()
    apply_settings(args.set)
    here = os.path.dirname(os.path.abspath(__file__))
    if not args.from_solution:
        args.from_solution = os.path.join(here, "reference_synthesis.json")
    n = int(round((T1 - T0 + 2 * MARGIN) * RATE_HZ)) + 1
    times = [round(T0 - MARGIN + i / RATE_HZ, 6) for i in range(n)]
    land = Landing(args.slope)
    if args.template:  # twice the margin: the synthesis grid spans the reference's samples
        nt = int(round((T1 - T0 + 4 * MARGIN) * RATE_HZ)) + 1
        times = [round(T0 - 2 * MARGIN + i / RATE_HZ, 6) for i in range(nt)]
        write_files(args.outdir, "template_landing", times, land.build(times), 0.0,
                    all_formats=False, note="kinematic template of the reference landing "
                    "(input of the synthesis solve, not tracking data): make_reference_landing.py "
                    "--template" + "".join(" --set " + a for a in SETTINGS))
        return
    res, clean = resample_solution(args.from_solution, times)
    os.makedirs(args.outdir, exist_ok=True)
    if os.path.abspath(args.from_solution) != os.path.abspath(
            os.path.join(args.outdir, "reference_synthesis.json")):
        write_synthesis(res, os.path.join(args.outdir, "reference_synthesis.json"))
    prov = res.get("provenance", {})
    note = ("the skier model's own landing (landopt synthesis solve, model %s, %d nodes, "
            "status %s), resampled at %g Hz: see data/README.md" %
            (prov.get("model_hash", "?"), prov.get("grid", {}).get("nodes", 0),
             res.get("status", "?"), RATE_HZ))
    # the reference itself is noise-free; the noisy variant (only a CSV) adds the seeded noise
    write_files(args.outdir, "reference_landing", times, clean, 0.0, all_formats=True, note=note)
    rng = random.Random(SEED)
    noisy = {k: list(v) for k, v in clean.items()}
    for i in range(n):
        for k in SIGNALS:
            noisy[k][i] += args.noise * rng.gauss(0.0, SIGMA[k])
    write_files(args.outdir, "reference_landing_noisy", times, noisy, args.noise,
                all_formats=False, note=note and note + ", with seeded noise")
    if args.summary:  # the template's checks (the reference is the model's, see data/README.md)
        clean = land.build(times)
        at = Landing(args.slope)
        exact = at.build([T_PEAK])
        # the left ski's and the hip's normal speeds over the last 5 ms before the left touchdown
        near = Landing(args.slope)
        pre = near.build([T_LEFT - 0.006, T_LEFT - 0.001])
        ski_speed_l = (near.clear_l[0] - near.clear_l[1]) / 0.005
        hip_speed_l = (pre["trunk_ty"][0] - pre["trunk_ty"][1]) / 0.005
        ipk = max(range(n), key=lambda i: -clean["knee_angle_r"][i])
        ipl = max(range(n), key=lambda i: -clean["knee_angle_l"][i])
        summ = {
            "slope_deg": args.slope, "impact_P_bw": land.P, "plateau_Q_bw": land.Q,
            "normal_velocity_td_m_s": land.v0,
            "equivalent_landing_height_m": land.v0 ** 2 / (2 * G),
            "hip_height_td_m": land.h0, "hip_height_33ms_m": land.h_peak,
            "right_ski_pitch_td_deg": land.pitch0_r,
            "right_thigh_td_deg": land.thigh0_r,
            "largest_reach_shortfall_m": land.shortfall,
            "peak_normal_bw": max(land.normal),
            "min_clearance_before_td_r_m": min(c for t, c in zip(times, land.clear_r) if t < 0),
            "min_clearance_before_td_l_m": min(c for t, c in zip(times, land.clear_l)
                                               if t < T_LEFT - 1e-9),
            "at_33ms": {k: v[0] for k, v in exact.items()},
            "trunk_lean_vertical_33ms_deg": -exact["trunk_tilt"][0] + args.slope,
            "at_touchdown": {k: clean[k][times.index(0.0)] for k in SIGNALS},
            "left_touchdown_s": T_LEFT,
            "at_left_touchdown": {k: v[0] for k, v in Landing(args.slope).build([T_LEFT]).items()},
            "left_ski_speed_before_td_m_s": ski_speed_l,
            "hip_speed_before_left_td_m_s": hip_speed_l,
            "at_t1": {k: clean[k][-1] for k in SIGNALS},
            "peak_knee_flexion_time_s": {"r": times[ipk], "l": times[ipl]},
            "samples": n, "first_time_s": times[0], "last_time_s": times[-1],
            "ranges": {k: [min(clean[k]), max(clean[k])] for k in SIGNALS},
        }
        json.dump(summ, sys.stdout, indent=1)
        sys.stdout.write("\n")


if __name__ == "__main__":
    main()
