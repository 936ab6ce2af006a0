/*
 * snow.h: the force of the snow on one ski segment's contact point (Heinrich et al. 2014's
 * penetration force and Coulomb friction; gait2d's smoothing (van den Bogert et al. 2011);
 * numbers and their sources: docs/PARAMETERS.md section 6).
 *
 * y is the point's height above the snow surface (slope frame, y = 0 the surface, negative when
 * penetrating) [m], vx, vy its velocity [m/s]. With r = sqrt(y^2 + y0^2):
 *   d  = (r - y)/2                              smoothed penetration [m] (> 0 everywhere)
 *   g  = 1 + c vs tanh(-vy/vs)                  rate factor [-]
 *   Fy = k d g - k_lin y                        normal force [N]
 *   Fx = -mu Fy tanh(vx/v0)                     Coulomb friction against the sliding [N]
 * The rate factor is Hunt-Crossley's (1 - c vy) for slow penetration (|vy| << vs) and saturates
 * at 1 +- c vs for fast motion: the snow (and the lumped equipment compliance the contact stands
 * for) resists a 5 m/s impact at most (1 + c vs) times its static stiffness, not (1 + 5c) times,
 * and a point leaving the snow fast is never pulled back (g >= 1 - c vs > 0; the parameter
 * check requires c vs < 1; vs <= 0, refused there, gives the unsaturated 1 - c vy).
 * The damping part k d (g - 1) only dissipates: its power k d (g - 1) vy is never positive.
 *
 * What the contact stands for: not the snow alone (a race piste's hardness, Moessner et al., gives
 * 1.5e6-1.5e7 N/m per segment, under 1 mm at 7 BW) but everything in series between the rigid
 * skeleton and the snow that rigid bodies leave out: heel pad and liner, boot sole, binding and
 * plate, the ski's local flattening, the shank's soft tissue (wobbling masses, which rigid
 * landing models lack and which lower their impact forces by up to ~50 %, Pain and Challis
 * 2006), then the compacting snow. Its stiffness is not published for Heinrich's model; it is a
 * calibrated estimate (data/README.md, "Calibration"): on the model's own landing, 40 nodes,
 * the peak snow normal force was 23.1 / 19.9 / 13.7 / 10.4 BW at 36 / 41 / 46 / 66 ms after
 * first contact for 1e5 / 3e4 / 1e4 / 5e3 N/m per segment on the first (tail-first) template.
 * On the present template (a nearly flat right ski, the left 45 ms later) each ski's own peak
 * is its lower leg and equipment (about 12 kg) stopped on the contact, F ~ v sqrt(9 k m): the
 * right ski's peak was 8.2-8.5 / 7.0 / 6.0 BW for 1e4 / 7e3 / 5e3 N/m (the paper: 6.92 BW at
 * 33 ms). The default, 7e3 N/m per segment (6.3e4 N/m per ski, a third of gait2d's 2e5 N/m per
 * shod foot), is the nearest: ~6 mm deep standing, ~85 mm under one ski's 7 BW peak.
 * A force-capped (crushing) snow was tried and not adopted: without a history state it is
 * reversible, and it lowered the peak only at 45-85 mm of penetration.
 *
 * energy = k P(y) + k_lin y^2/2 [J] is the exact potential of the elastic part k d - k_lin y,
 * P(y) = -int_0^y d = (y^2/2 - (y r + y0^2 ln((y + r)/y0))/2)/2, zero at the surface; in the air
 * it is slightly negative (about -k y0^2 (ln(2y/y0) + 1/2)/4), which energy checks must include.
 * The smoothing leaves a small attraction in the air, k y0^2/(4y) for y >> y0.
 */
#ifndef LO_SNOW_H
#define LO_SNOW_H

#include "model_params.h"

typedef struct lo_snow_force {
    double fx, fy;                                    /* [N] tangential (x), normal (y) */
    double dfx_dy, dfx_dvy, dfx_dvx, dfy_dy, dfy_dvy; /* [N/m], [N s/m] */
    double energy;                                    /* [J] */
    double depth; /* smoothed penetration d [m] (for reporting) */
} lo_snow_force;

void lo_snow_force_eval(const lo_snow_params *p, double y, double vx, double vy,
                        lo_snow_force *out);

#endif
