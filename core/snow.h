/*
 * snow.h: the force of the snow on one ski segment's contact point (Heinrich et al. 2014's
 * penetration force and Coulomb friction; gait2d's smoothing, shared/reference/gait2d_parameters.md
 * 4.1; numbers acl_and_ski_parameters.md 3.3, estimates; choice of law and numbers:
 * /work/notes/contact.md).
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
 * check requires c vs < 1). Energy dissipated per cycle is k d (g - 1) vy, always >= 0.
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
