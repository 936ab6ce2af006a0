/*
 * ocp_model.c: the skier model (core/model.h) seen as an lo_dae (ocp.h), so the collocation and
 * the IPOPT adapter treat it like any other implicit DAE f(x, xdot, u) = 0.
 *
 * Sizes: nx = LO_NX = 82 states [q, qdot, a, lce], nu = LO_NU = 16 excitations, nf = LO_NX
 * residuals in model.h's row order. Row names say which equation of which coordinate or muscle
 * a residual is, so a diagnosis reads "multibody/knee_angle_r at t = 0.033 s":
 *   rows  0..24  "kinematics/<coord>"   qdot - dq/dt                       [m/s or rad/s]
 *   rows 25..49  "multibody/<coord>"    M qddot + c - Q                    [N or N m]
 *   rows 50..65  "activation/<muscle>"  He et al. 1991                     [1/s]
 *   rows 66..81  "contraction/<muscle>" McLean et al. 2003 (gait2d form)   [Fmax]
 * Variable names are lo_state_name() ("q/knee_angle_r", "a/vasti_r", ...) and "u/<muscle>".
 * The contraction rows get node 0's envelope (lo_ocp_model_initial_envelope, ocp.h "Node 0"):
 * lcedot in [-vmax, vmax], chosen by their kind (lo_row_kind).
 *
 * Nominal sizes (ocp.h, "Scaling"): the multibody rows of the two translations in body weights
 * (BW = body_mass g [N], lo_model_params_body_weight), of the rotations in body-weight-metres
 * (BW x 1 m [N m]); kinematic rows per m/s or rad/s, activation rows per 1/s, contraction rows
 * per Fmax (all nominal 1). Variables: positions 1 m, angles 1 rad, velocities 10 m/s or rad/s
 * (landing speeds: about 10 m/s along the slope, joint rates up to ~10 rad/s), activations,
 * fibre lengths (in Lceopt) and excitations 1.
 * The model is borrowed as ctx; its patterns and evaluation are used as they are.
 */
#include <stdio.h>
#include <string.h>

#include "model.h"
#include "ocp.h"

static int model_eval(void *ctx, const double *x, const double *xdot, const double *u, double *f,
                      double *jx, double *jxdot, double *ju)
{
    return lo_model_eval((lo_model *)ctx, x, xdot, u, f, jx, jxdot, ju);
}

static void model_row_name(void *ctx, int r, char *buf, size_t len)
{
    int kind = lo_row_kind(r), item = lo_row_item(r);
    const char *name = kind == LO_ROW_KINEMATICS || kind == LO_ROW_MULTIBODY ? lo_coord_name(item)
                                                                              : lo_muscle_name(item);
    const char *kn = lo_row_kind_name(kind);
    snprintf(buf, len, "%s/%s", kn ? kn : "?", name ? name : "?");
}

static void model_var_name(void *ctx, int v, char *buf, size_t len)
{
    const char *name = NULL;
    if (v >= 0 && v < LO_NX) {
        name = lo_state_name(v);
        snprintf(buf, len, "%s", name ? name : "?");
    } else {
        name = lo_muscle_name(v - LO_NX);
        snprintf(buf, len, "u/%s", name ? name : "?");
    }
}

static void model_nominal(void *ctx, double *row, double *var)
{
    const lo_model *m = ctx;
    double bw = lo_model_params_body_weight(lo_model_params_of(m)); /* [N] */
    for (int r = 0; r < LO_NX; r++)
        row[r] = 1.0;
    for (int q = 0; q < LO_NQ; q++)
        row[LO_F_MB + q] = q == LO_Q_TRUNK_TX || q == LO_Q_TRUNK_TY ? bw : bw * 1.0 /* m */;
    for (int v = 0; v < LO_NX + LO_NU; v++)
        var[v] = v >= LO_X_QD && v < LO_X_QD + LO_NQ ? 10.0 : 1.0;
}

int lo_ocp_dae_from_model(struct lo_model *m, lo_dae *dae, lo_error *err)
{
    if (!m || !dae) return lo_error_set(err, LO_EINVAL, "", "missing model or DAE");
    memset(dae, 0, sizeof *dae);
    dae->nx = LO_NX;
    dae->nu = LO_NU;
    dae->nf = LO_NX;
    dae->eval = model_eval;
    dae->ctx = m;
    dae->jx = lo_model_pattern(m, LO_JAC_X);
    dae->jxdot = lo_model_pattern(m, LO_JAC_XDOT);
    dae->ju = lo_model_pattern(m, LO_JAC_U);
    dae->row_name = model_row_name;
    dae->var_name = model_var_name;
    dae->nominal = model_nominal;
    if (!dae->jx || !dae->jxdot || !dae->ju)
        return lo_error_set(err, LO_EINTERNAL, "", "the model has no Jacobian patterns");
    return 0;
}

int lo_ocp_model_initial_envelope(const struct lo_model *m, int *rows, double *xdot_lo,
                                  double *xdot_hi, int cap)
{
    const lo_model_params *p = m ? lo_model_params_of(m) : NULL;
    if (!p) return LO_EINVAL;
    double vmax = p->muscle_shared.vmax; /* [Lceopt/s]; the state lce is in Lceopt */
    for (int v = 0; v < LO_NX && xdot_lo && xdot_hi; v++)
        xdot_lo[v] = xdot_hi[v] = 0.0;
    int n = 0;
    for (int r = 0; r < LO_NX; r++) {
        if (lo_row_kind(r) != LO_ROW_CONTRACTION) continue;
        if (xdot_lo && xdot_hi) {
            xdot_lo[LO_X_LCE + lo_row_item(r)] = -vmax;
            xdot_hi[LO_X_LCE + lo_row_item(r)] = vmax;
        }
        if (rows && n < cap) rows[n] = r;
        n++;
    }
    return n;
}
