/*
 * passive.c: joint-range limits, the ski boot's hysteretic ankle moment and the ski's bending
 * spring-dampers, with exact partials and stored energy. Equations and the dissipation argument
 * for the boot are in passive.h.
 *
 * The soft-plus f+(x; x0) = (x + sqrt(x^2 + x0^2))/2 is evaluated in the cancellation-free form
 * x0^2 / (2 (r - x)) for x < 0, and its antiderivative S = (x^2 + x r + x0^2 ln((x + r)/x0))/4
 * as x0^2 (x/(r - x) + ln(x0/(r - x)))/4 there, so deep in the free range neither loses digits.
 */
#include "passive.h"

#include <math.h>

double lo_softplus(double x, double x0, double *dfdx)
{
    double r = sqrt(x * x + x0 * x0);
    if (dfdx) *dfdx = 0.5 * (1.0 + x / r);
    return x >= 0 ? 0.5 * (x + r) : 0.5 * x0 * x0 / (r - x);
}

double lo_softplus_integral(double x, double x0)
{
    double r = sqrt(x * x + x0 * x0);
    if (x >= 0) return 0.25 * (x * x + x * r + x0 * x0 * log((x + r) / x0));
    /* x^2 + x r = x x0^2/(r - x) for x < 0, without the cancellation */
    return 0.25 * x0 * x0 * (x / (r - x) + log(x0 / (r - x)));
}

void lo_joint_limit_moment(const lo_joint_limit *p, double phi, double phidot, lo_moment *out)
{
    /* gait2d MAN eq. 1 */
    double d1, d2;
    double f1 = lo_softplus(phi - p->max, p->phi0, &d1);
    double f2 = lo_softplus(p->min - phi, p->phi0, &d2);
    out->m = -p->k * (f1 - f2) - p->b * phidot;
    out->dm_dphi = -p->k * (d1 + d2);
    out->dm_dphidot = -p->b;
    double half = 0.5 * (p->min - p->max);
    out->energy = p->k * (lo_softplus_integral(phi - p->max, p->phi0) +
                          lo_softplus_integral(p->min - phi, p->phi0) -
                          2.0 * lo_softplus_integral(half, p->phi0));
}

void lo_boot_moment(const lo_boot_params *p, double phi, double phidot, lo_moment *out)
{
    double eta = p->unload_ratio;
    double da, dr;
    double fa = lo_softplus(phi - p->neutral, p->smooth, &da);
    double rear0 = p->neutral - p->free_play;
    double fr = lo_softplus(rear0 - phi, p->smooth, &dr);
    double z = phidot / p->omega0, t = tanh(z);
    double sig = 0.5 * (1.0 + t);                  /* sigma(z); sigma(-z) = 1 - sig */
    double dsig = 0.5 * (1.0 - t * t) / p->omega0; /* d sigma(z) / d phidot */
    double bf = eta + (1.0 - eta) * sig;           /* forward branch: loading when phidot > 0 */
    double br = eta + (1.0 - eta) * (1.0 - sig);   /* rear branch: loading when phidot < 0 */
    out->m = -p->k_forward * fa * bf + p->k_rear * fr * br - p->damping * phidot;
    out->dm_dphi = -p->k_forward * da * bf - p->k_rear * dr * br;
    out->dm_dphidot = -(1.0 - eta) * dsig * (p->k_forward * fa + p->k_rear * fr) - p->damping;
    out->energy = 0.5 * (1.0 + eta) *
                  (p->k_forward * lo_softplus_integral(phi - p->neutral, p->smooth) +
                   p->k_rear * lo_softplus_integral(rear0 - phi, p->smooth));
}

void lo_ski_spring_moment(double k, double c, double phi, double phidot, lo_moment *out)
{
    out->m = -k * phi - c * phidot;
    out->dm_dphi = -k;
    out->dm_dphidot = -c;
    out->energy = 0.5 * k * phi * phi;
}
