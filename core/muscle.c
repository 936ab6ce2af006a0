/*
 * muscle.c: the Hill muscle of gait2d (McLean et al. 2003 contraction, He et al. 1991
 * activation) with exact partial derivatives; the equations are in muscle.h.
 *
 * Everything here is evaluated at every collocation node for 16 muscles, so it is branch-light
 * straight-line code without allocation. The piecewise terms (quadratic SEE/PEE above slack,
 * shortening/lengthening F2) switch at points where value and slope agree, so the partials are
 * continuous and a central difference straddling a switch still matches them to O(h).
 */
#include "muscle.h"
#include "lo_error.h"

#include <math.h>

void lo_muscle_see(const lo_muscle_params *m, const lo_muscle_shared *s, double lm, double lce,
                   double *fsee, double *dfsee_dlm, double *dfsee_dlce)
{
    /* gait2d MAN eqs. 7-8, kSEE after the G2D code (SEEslack, not Lceopt) */
    double ksee = 1.0 / (s->umax * m->seeslack * s->umax * m->seeslack);
    double e = lm - lce * m->lceopt - m->seeslack; /* tendon elongation [m] */
    double f = s->see_lin * e, df = s->see_lin;
    if (e > 0) {
        f += ksee * e * e;
        df += 2.0 * ksee * e;
    }
    if (fsee) *fsee = f;
    if (dfsee_dlm) *dfsee_dlm = df;
    if (dfsee_dlce) *dfsee_dlce = -df * m->lceopt;
}

void lo_muscle_pee(const lo_muscle_params *m, const lo_muscle_shared *s, double lce, double *fpee,
                   double *dfpee_dlce)
{
    double x = lce - m->peeslack; /* [Lceopt] */
    double f = s->pee_lin * m->lceopt * x, df = s->pee_lin * m->lceopt;
    if (x > 0) {
        f += s->kpee * x * x;
        df += 2.0 * s->kpee * x;
    }
    if (fpee) *fpee = f;
    if (dfpee_dlce) *dfpee_dlce = df;
}

void lo_muscle_force_velocity(const lo_muscle_shared *s, double v, double *f2, double *df2_dv)
{
    double f, df;
    if (v < 0) { /* shortening: Hill's hyperbola, McLean et al. 2003 eq. 3 */
        double den = s->vmax - v / s->arel;
        f = (s->vmax + v) / den;
        df = (den + (s->vmax + v) / s->arel) / (den * den);
    } else { /* lengthening, continuous slope at v = 0 (gait2d MAN eq. 5) */
        double c3 = s->vmax * s->arel * (s->gmax - 1.0) / (s->arel + 1.0);
        double den = v + c3;
        f = (s->gmax * v + c3) / den;
        df = (s->gmax * den - (s->gmax * v + c3)) / (den * den);
    }
    if (f2) *f2 = f;
    if (df2_dv) *df2_dv = df;
}

void lo_muscle_contraction(const lo_muscle_params *m, const lo_muscle_shared *s, double lm,
                           double lce, double lcedot, double a, double *g, double *dg_dlm,
                           double *dg_dlce, double *dg_dlcedot, double *dg_da)
{
    double fsee, dsee_dlm, dsee_dlce, fpee, dpee, f2, df2;
    lo_muscle_see(m, s, lm, lce, &fsee, &dsee_dlm, &dsee_dlce);
    lo_muscle_pee(m, s, lce, &fpee, &dpee);
    lo_muscle_force_velocity(s, lcedot, &f2, &df2);
    double z = (lce - 1.0) / m->width;
    double f1 = exp(-z * z); /* force-length, gait2d MAN eq. 4 */
    double df1 = -2.0 * z / m->width * f1;
    if (g) *g = fsee - a * f1 * f2 - s->damping * lcedot - fpee;
    if (dg_dlm) *dg_dlm = dsee_dlm;
    if (dg_dlce) *dg_dlce = dsee_dlce - a * df1 * f2 - dpee;
    if (dg_dlcedot) *dg_dlcedot = -a * f1 * df2 - s->damping;
    if (dg_da) *dg_da = -f1 * f2;
}

void lo_muscle_activation(const lo_muscle_shared *s, double a, double adot, double u, double *h,
                          double *dh_da, double *dh_dadot, double *dh_du)
{
    /* He et al. 1991 as in gait2d: da/dt = (u - a)(c1 u + c2) */
    double c2 = 1.0 / s->tdeact, c1 = 1.0 / s->tact - c2;
    double rate = c1 * u + c2;
    if (h) *h = adot - (u - a) * rate;
    if (dh_da) *dh_da = rate;
    if (dh_dadot) *dh_dadot = 1.0;
    if (dh_du) *dh_du = -rate - c1 * (u - a);
}

double lo_muscle_energy(const lo_muscle_params *m, const lo_muscle_shared *s, double lm, double lce)
{
    double ksee = 1.0 / (s->umax * m->seeslack * s->umax * m->seeslack);
    double e = lm - lce * m->lceopt - m->seeslack;
    double esee = 0.5 * s->see_lin * e * e + (e > 0 ? ksee * e * e * e / 3.0 : 0.0);
    double x = lce - m->peeslack;
    double epee = 0.5 * s->pee_lin * m->lceopt * x * x + (x > 0 ? s->kpee * x * x * x / 3.0 : 0.0);
    /* F_PEE acts over the fibre elongation Lceopt dx [m] */
    return m->fmax * (esee + m->lceopt * epee);
}

/* Static residual at lcedot = 0 (F2(0) = 1) and its slope in lce. */
static double static_residual(const lo_muscle_params *m, const lo_muscle_shared *s, double lm,
                              double a, double lce, double *dg)
{
    double g;
    lo_muscle_contraction(m, s, lm, lce, 0.0, a, &g, NULL, dg, NULL, NULL);
    return g;
}

int lo_muscle_equilibrium_lce(const lo_muscle_params *m, const lo_muscle_shared *s, double lm,
                              double a, double *lce)
{
    if (!isfinite(lm) || !isfinite(a)) return LO_EDOMAIN;
    /* g is positive for short fibres (stretched tendon) and negative for long ones (slack
     * tendon, stretched PEE); bracket around the fibre length of a slack tendon. */
    double mid = (lm - m->seeslack) / m->lceopt, dg;
    double lo = mid, hi = mid, step = 0.05;
    double glo = static_residual(m, s, lm, a, lo, &dg), ghi = glo;
    for (int i = 0; i < 60 && glo <= 0; i++, step *= 2) {
        lo = mid - step;
        glo = static_residual(m, s, lm, a, lo, &dg);
    }
    step = 0.05;
    for (int i = 0; i < 60 && ghi >= 0; i++, step *= 2) {
        hi = mid + step;
        ghi = static_residual(m, s, lm, a, hi, &dg);
    }
    if (!(glo > 0 && ghi < 0)) {
        if (glo == 0) return *lce = lo, 0;
        if (ghi == 0) return *lce = hi, 0;
        return LO_ENOCONV;
    }
    double x = 0.5 * (lo + hi);
    for (int it = 0; it < 200; it++) {
        double g = static_residual(m, s, lm, a, x, &dg);
        if (fabs(g) < 1e-12) {
            *lce = x;
            return 0;
        }
        if (g > 0)
            lo = x;
        else
            hi = x;
        double xn = (dg < 0) ? x - g / dg : 0.5 * (lo + hi);
        if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi); /* safeguard: stay in the bracket */
        if (hi - lo < 1e-15 * (1.0 + fabs(x))) {
            *lce = xn;
            return 0;
        }
        x = xn;
    }
    return LO_ENOCONV;
}
