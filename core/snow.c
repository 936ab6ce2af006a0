/*
 * snow.c: penetration force (with a speed-saturating Hunt-Crossley rate factor) and smoothed
 * Coulomb friction of the snow on one ski contact point, with exact partials and the potential of
 * the elastic part (equations in snow.h).
 *
 * The smoothed penetration d = (r - y)/2 is computed as y0^2/(2 (r + y)) in the air (y > 0), and
 * its slope (y/r - 1)/2 as -y0^2/(2 r (r + y)), where r - y would cancel, so the tiny force far
 * above the snow keeps its digits.
 */
#include "snow.h"

#include <math.h>

void lo_snow_force_eval(const lo_snow_params *p, double y, double vx, double vy, lo_snow_force *out)
{
    double y0 = p->y0;
    double r = sqrt(y * y + y0 * y0);
    double d = y > 0 ? 0.5 * y0 * y0 / (r + y) : 0.5 * (r - y); /* gait2d MAN eq. 12 */
    double dd = y > 0 ? -0.5 * y0 * y0 / (r * (r + y)) : 0.5 * (y / r - 1.0); /* (y - r)/(2r) */
    /* rate factor g = 1 + c vs tanh(-vy/vs): Hunt-Crossley 1 - c vy for slow motion, saturating
     * at 1 +- c vs (stiffer moving in, softer leaving, never pulling) */
    double vs = p->damping_speed, damp, ddamp; /* g and dg/dvy */
    if (vs > 0) {
        double th = tanh(-vy / vs);
        damp = 1.0 + p->damping * vs * th;
        ddamp = -p->damping * (1.0 - th * th);
    } else { /* vs <= 0 (refused by the parameter check; internal callers): unsaturated */
        damp = 1.0 - p->damping * vy;
        ddamp = -p->damping;
    }
    double fy = p->stiffness * d * damp - p->k_lin * y;
    double dfy_dy = p->stiffness * dd * damp - p->k_lin;
    double dfy_dvy = p->stiffness * d * ddamp;
    double t = tanh(vx / p->v0);
    out->fy = fy;
    out->dfy_dy = dfy_dy;
    out->dfy_dvy = dfy_dvy;
    out->fx = -p->mu * fy * t;
    out->dfx_dy = -p->mu * dfy_dy * t;
    out->dfx_dvy = -p->mu * dfy_dvy * t;
    out->dfx_dvx = -p->mu * fy * (1.0 - t * t) / p->v0;
    /* P(y) = -int_0^y d = (y^2/2 - (y r + y0^2 ln((y + r)/y0))/2)/2; for y > 0 written as
     * -y0^2 (y/(r + y) + ln((y + r)/y0))/4, since y^2 - y r = -y y0^2/(r + y) cancels */
    double P;
    if (y >= 0)
        P = -0.25 * y0 * y0 * (y / (r + y) + log((y + r) / y0));
    else
        P = 0.5 * (0.5 * y * y - 0.5 * (y * r + y0 * y0 * log(y0 / (r - y))));
    out->energy = p->stiffness * P + 0.5 * p->k_lin * y * y;
    out->depth = d;
}
