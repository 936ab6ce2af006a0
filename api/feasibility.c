/*
 * feasibility.c: the tracking data's geometry checked against the skier model before a solve
 * (what is checked and why: feasibility.h).
 *
 * The scan runs on a 1 ms grid over [t0, t1], so a touchdown between samples is not missed. The
 * hip's normal acceleration is the central difference over +-10 ms of trunk_ty's derivative
 * from lo_tracking_smooth_eval (Gaussian local linear regression, width 10 ms): a spline's own
 * second derivative amplifies the data's rounding and noise (0.1 mm rounding at 200 Hz alone
 * gives +-8 m/s^2), and an impact's true acceleration is smoothed the same way the check's
 * 1 g tolerance allows for; so a time counts as floating only when no ski comes within
 * float_tol of the snow within +-20 ms of it. It is not checked where the kernel (4 widths)
 * would reach past the data's ends. Fibre
 * lengths, activations and rates play no part: only the skeleton's positions are evaluated
 * (lo_model_outputs_eval with zero rates).
 */
#include "feasibility.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define FEAS_DT   1e-3 /* scan step [s] */
#define FEAS_ACC_H 10e-3 /* smoothing width and half-step of the acceleration estimate [s] */

static const int tracked[9] = {LO_Q_TRUNK_TX, LO_Q_TRUNK_TY, LO_Q_TRUNK_TILT,
                               LO_Q_HIP_R,    LO_Q_KNEE_R,   LO_Q_ANKLE_R,
                               LO_Q_HIP_L,    LO_Q_KNEE_L,   LO_Q_ANKLE_L};

/* The penetration limit: the depth at which one flat, evenly sunk ski carries 15 BW (about twice
 * the paper's 6.92 BW peak; the lumped contact has LO_NSKISEG points per ski) [m]. */
#define FEAS_PEN_BW 15.0

/* The normal force [BW] that one flat ski, evenly sunk to depth d [m], carries in m's contact. */
static double pen_bw(const lo_model *m, double d)
{
    const lo_model_params *p = lo_model_params_of(m);
    return d * LO_NSKISEG * p->snow.stiffness / lo_model_params_body_weight(p);
}

void lo_feasibility_defaults(const lo_model *m, lo_feasibility_tol *tol)
{
    tol->contact_tol = 2e-3;
    tol->penetration_tol = FEAS_PEN_BW / pen_bw(m, 1.0);
    tol->float_tol = 5e-3;
    tol->brake_tol = 9.81;
}

/* lowest contact point height of each ski at time t, skis straight, and the height of the
 * contact point under the boot (segment 5, fixed to the foot: no ski bending moves it) [m] */
static int lowest_points(lo_model *m, const lo_tracking *tr, double t, double y[2], double yb[2])
{
    double x[LO_NX] = {0}, xdot[LO_NX] = {0};
    for (int k = 0; k < 9; k++) {
        int rc = lo_tracking_eval(tr, tracked[k], t, &x[LO_X_Q + tracked[k]], NULL);
        if (rc) return rc;
    }
    for (int j = 0; j < LO_NMUS; j++)
        x[LO_X_LCE + j] = 1.0; /* any admissible fibre length: positions do not depend on it */
    lo_model_outputs o;
    int rc = lo_model_outputs_eval(m, x, xdot, &o);
    if (rc) return rc;
    for (int s = 0; s < 2; s++) {
        y[s] = INFINITY;
        for (int c = 0; c < LO_NCONTACT / 2; c++)
            y[s] = fmin(y[s], o.contact_point[s * (LO_NCONTACT / 2) + c][1]);
        yb[s] = o.contact_point[s * (LO_NCONTACT / 2) + LO_NCONTACT / 4][1];
    }
    return 0;
}

int lo_feasibility_check(lo_model *m, const lo_tracking *tr, double t0, double t1,
                         const lo_feasibility_tol *tol, lo_feasibility *out, lo_error *err)
{
    lo_feasibility_tol def;
    if (!tol) {
        lo_feasibility_defaults(m, &def);
        tol = &def;
    }
    memset(out, 0, sizeof *out);
    out->contact_t[0] = out->contact_t[1] = NAN;
    out->contact_speed[0] = out->contact_speed[1] = NAN;
    out->max_penetration_t = out->max_float_brake_t = NAN;
    out->max_float_clearance = NAN;
    for (int k = 0; k < 9; k++)
        if (!tr->v[tracked[k]])
            return lo_error_set(err, LO_ENOTFOUND, "",
                                "the feasibility check needs all 9 tracked signals; signal %d "
                                "is absent",
                                tracked[k]);
    if (!(t1 > t0))
        return lo_error_set(err, LO_EINVAL, "", "the check's window [%g, %g] s is empty", t0, t1);
    double gn = 9.81 * cos(lo_model_params_of(m)->slope); /* gravity normal to the slope */
    double yprev[2] = {NAN, NAN};
    int nstep = (int)ceil((t1 - t0) / FEAS_DT - 1e-9);
    double *clear = malloc((size_t)(nstep + 1) * 2 * sizeof(double)), *brake = clear + nstep + 1;
    if (!clear) return lo_error_set(err, LO_ENOMEM, "", "no memory for the feasibility scan");
    for (int k = 0; k <= nstep; k++) {
        double t = fmin(t0 + k * FEAS_DT, t1), y[2], yb[2];
        int rc = lowest_points(m, tr, t, y, yb);
        if (rc) {
            free(clear);
            return lo_error_set(err, rc, "", "the model could not evaluate the data's posture at "
                                             "t = %.3f s", t);
        }
        for (int s = 0; s < 2; s++) {
            if (isnan(out->contact_t[s]) && y[s] <= tol->contact_tol) {
                out->contact_t[s] = t;
                out->contact_speed[s] = k > 0 ? (yprev[s] - y[s]) / FEAS_DT : NAN;
            }
            if (-yb[s] > out->max_penetration) {
                out->max_penetration = -yb[s];
                out->max_penetration_t = t;
                out->max_penetration_side = s;
            }
        }
        /* hip normal acceleration: difference of the smoothed derivative, only where the
         * smoothing kernel lies inside the data (NAN elsewhere) */
        double va, vb, y_unused; /* the smoothed value; only the slopes are differenced */
        clear[k] = fmin(y[0], y[1]);
        brake[k] = NAN;
        if (t - FEAS_ACC_H - 4 * FEAS_ACC_H >= tr->t[0] &&
            t + FEAS_ACC_H + 4 * FEAS_ACC_H <= tr->t[tr->n - 1]) {
            lo_tracking_smooth_eval(tr, LO_Q_TRUNK_TY, t - FEAS_ACC_H, FEAS_ACC_H, &y_unused, &va);
            lo_tracking_smooth_eval(tr, LO_Q_TRUNK_TY, t + FEAS_ACC_H, FEAS_ACC_H, &y_unused, &vb);
            brake[k] = (vb - va) / (2 * FEAS_ACC_H) + gn; /* what a snow force per kg supplies */
        }
        yprev[0] = y[0];
        yprev[1] = y[1];
    }
    /* floating: braked while no ski comes within float_tol of the snow anywhere inside the
     * estimate's reach (+-2 smoothing widths), so an impact's smoothed deceleration is not
     * blamed on the instants just before it */
    int reach = (int)ceil(2 * FEAS_ACC_H / FEAS_DT);
    for (int k = 0; k <= nstep; k++) {
        if (isnan(brake[k]) || !(brake[k] > out->max_float_brake)) continue;
        double cmin = INFINITY;
        for (int j = k - reach; j <= k + reach; j++)
            if (j >= 0 && j <= nstep) cmin = fmin(cmin, clear[j]);
        if (cmin <= tol->float_tol) continue;
        out->max_float_brake = brake[k];
        out->max_float_brake_t = fmin(t0 + k * FEAS_DT, t1);
        out->max_float_clearance = clear[k];
    }
    free(clear);
    int pen = out->max_penetration > tol->penetration_tol;
    int flo = out->max_float_brake > tol->brake_tol;
    out->ok = !pen && !flo;
    int len = 0;
    if (pen)
        len += snprintf(out->message + len, sizeof out->message - (size_t)len,
                        "the data put the %s ski's segment under the boot %.0f mm into the "
                        "snow at t = %.3f s, deeper than the %.0f mm at which a flat ski would "
                        "carry %g BW (the legs at the data's angles are longer than the hip "
                        "height allows; lower trunk_ty there or flex the joints). ",
                        out->max_penetration_side ? "left" : "right", 1e3 * out->max_penetration,
                        out->max_penetration_t, 1e3 * tol->penetration_tol,
                        pen_bw(m, tol->penetration_tol));
    if (flo && len < (int)sizeof out->message)
        snprintf(out->message + len, sizeof out->message - (size_t)len,
                 "the data decelerate the hip by %.0f m/s^2 beyond gravity at t = %.3f s while "
                 "the nearest ski is %.0f mm above the snow (the hip is higher than the legs "
                 "reach: lower trunk_ty, or move the touchdown earlier).",
                 out->max_float_brake, out->max_float_brake_t, 1e3 * out->max_float_clearance);
    return 0;
}
