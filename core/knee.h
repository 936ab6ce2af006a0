/*
 * knee.h: knee loading and ACL force, Heinrich et al. 2020 section 2.3, eqs. 6-8 (the
 * "data-driven knee model" of Kernozek & Ragan 2008, Laughlin et al. 2011, Weinhandl et al. 2014).
 *
 * Per knee and instant, in newtons (body weights are the caller's division):
 *   F_J    force of the thigh on the shank [N, slope frame], from inverse dynamics of the sub-tree
 *          below the knee (shank, foot with boot, ski): lo_model_joint_reaction (model.h);
 *   xhat, yhat  the tibia's axes: yhat along the shank from ankle to knee, xhat anterior
 *          (the shank's local +x, +y at absolute angle alpha = lo_model_shank_angle:
 *          xhat = (cos alpha, sin alpha), yhat = (-sin alpha, cos alpha));
 *   Fax := -F_J . yhat   axial load, compression of the tibia positive;
 *   Fap := -F_J . xhat   anterior shear load, positive when the load from below the knee pushes
 *          the tibia anteriorly relative to the femur (the direction that strains the ACL).
 *          (Fap, Fax) are the components of -F_J, the force of the shank on the thigh, in the
 *          tibia frame: an external anterior push on the lower leg makes Fap > 0.
 *   Fq = rectus femoris + vasti, Fh = hamstrings, Fg = gastrocnemius of that side [N];
 *   phi_q(theta), phi_h(theta), phi_g, phi_tf [deg] lines of action relative to the tibial axis
 *          (knee_params.h): quadriceps (patellar tendon) inclined anteriorly, hamstrings
 *          posteriorly, gastrocnemius parallel, tibial plateau sloping down posteriorly.
 *
 * Free body of the leg below the knee, cut through the joint. The forces crossing the cut act on
 * the tibia (xhat, yhat components):
 *   contact of the femur   Ftf (sin phi_tf, -cos phi_tf)  (normal to the sloped plateau)
 *   quadriceps             Fq  (sin phi_q,  cos phi_q)
 *   hamstrings             Fh  (-sin phi_h, cos phi_h)
 *   gastrocnemius          Fg  (sin phi_g,  cos phi_g)
 *   ligaments              (-Flig, 0): Flig is the anterior drawer load the ligaments carry,
 *                          they pull the tibia posteriorly by Flig.
 * Their sum is F_J (in the model the muscles act as pure joint moments, so the inverse-dynamics
 * joint force is the sum of everything that crosses the knee). Hence
 *   Fax = Ftf cos phi_tf - Fq cos phi_q - Fh cos phi_h - Fg cos phi_g              (eq. 6)
 *   Flig = Fap + Ftf sin phi_tf + Fq sin phi_q - Fh sin phi_h + Fg sin phi_g       (eq. 7')
 *   F_ACL_linear = F0(theta) + (F100(theta) - F0(theta)) / 100 * Flig             (eq. 8)
 *   F_ACL = softplus(F_ACL_linear) = (z + sqrt(z^2 + eps^2)) / 2, eps = acl_smooth
 *
 * How eq. 7' maps to the printed eq. 7, Fap = Ftf sin phi_tf + Fq sin phi_q - Fh sin phi_h +
 * Fg sin phi_g + Flig. The printed equation is exactly the xhat component of the sum above if its
 * Fap is F_J . xhat (the anterior force of the femur on the tibia, = -Fap here) and its Flig is
 * the ligaments' force on the tibia, anterior positive (= -Flig here). But that printed Flig is
 * negative when the ACL is taut, so it cannot be the argument of the printed eq. 8: Markolf's
 * F100 is the ACL force under a 100 N anterior drawer, where the ligaments pull the tibia back by
 * 100 N, and eq. 8 with the printed Flig = -100 N would give F0 - (F100 - F0) instead of F100.
 * The two equations are consistent only with one sign flipped, and the physics decides which:
 * eq. 8 needs the drawer load, Flig here = -(printed Flig). So eq. 7' is the printed eq. 7 with
 * Fap -> -Fap and Flig -> -Flig; equivalently Flig = A - F_J . xhat with A the muscle and
 * contact terms. The sign of the reported Fap is then a free choice, made so that (Fap, Fax) are
 * both components of -F_J (the load the lower leg puts on the knee) and both are positive in the
 * ACL-relevant sense, compression and anterior shear. The consequences, pinned by
 * tests/unit/test_knee_eqs.c and test_knee_model.c: quadriceps pull at small flexion
 * (phi_q > 0) loads the ACL, hamstring pull unloads it, compression with the posterior tibial
 * slope loads it (Flig = Fax tan phi_tf), an anterior push on the lower leg loads it (Markolf's
 * test: Fap = Flig = 100 N gives F_ACL_linear = F100), a posterior push (e.g. snow friction on a
 * ski sliding forwards under a vertical shank) unloads it. Eq. 6 is used as printed.
 *
 * Ftf from eq. 6 is not clamped (a negative value would mean the muscles cannot balance a
 * tensile joint load; the caller can see it). The ACL cannot push: F_ACL_linear < 0 (posterior
 * shear beyond what F0 offsets) is mapped smoothly to ~0 by the softplus, which adds at most
 * eps/2 at z = 0 and eps^2/(4 z) for z >> eps (0.025 N at 1000 N with eps = 10 N).
 *
 * Units: forces [N], angles [deg], theta = knee flexion [deg] = -knee_angle * 180/pi.
 * Derivatives with respect to theta are per degree.
 */
#ifndef LO_KNEE_H
#define LO_KNEE_H

#include "knee_params.h"
#include "lo_error.h"
#include "model.h"

/* One knee at one instant [N, deg]. */
typedef struct lo_knee_loads {
    double theta_deg;    /* knee flexion [deg] */
    double fax;          /* axial load, compression positive [N] */
    double fap;          /* anterior shear load on the tibia, ACL-straining positive [N] */
    double fq, fh, fg;   /* quadriceps (RF + vasti), hamstrings, gastrocnemius forces [N] */
    double phi_q_deg;    /* quadriceps line of action at theta [deg] */
    double phi_h_deg;    /* hamstrings line of action at theta [deg] */
    double ftf;          /* tibiofemoral contact force, eq. 6 [N] */
    double flig;         /* anterior drawer load carried by the ligaments, eq. 7' [N] */
    double f_acl_linear; /* eq. 8 as printed [N] (may be negative) */
    double f_acl;        /* softplus(f_acl_linear) >= 0 [N] */
} lo_knee_loads;

/* Columns of the partials of lo_knee_loads_eval. */
enum lo_knee_input {
    LO_KNEE_IN_FAX = 0,
    LO_KNEE_IN_FAP,
    LO_KNEE_IN_FQ,
    LO_KNEE_IN_FH,
    LO_KNEE_IN_FG,
    LO_KNEE_IN_THETA, /* per degree */
    LO_KNEE_NIN
};
/* Rows of the partials of lo_knee_loads_eval. */
enum lo_knee_result {
    LO_KNEE_OUT_FTF = 0,
    LO_KNEE_OUT_FLIG,
    LO_KNEE_OUT_FACL_LINEAR,
    LO_KNEE_OUT_FACL,
    LO_KNEE_NRES
};

/* Pure eqs. 6-8: from Fax, Fap, the muscle forces and theta. partials (when not NULL) receives
 * d(ftf, flig, f_acl_linear, f_acl)/d(fax, fap, fq, fh, fg, theta_deg) (rows enum
 * lo_knee_result, columns enum lo_knee_input). Returns 0, or LO_EDOMAIN when an
 * input or result is not finite. p must be valid (lo_knee_params_validate). */
int lo_knee_loads_eval(const lo_knee_params *p, double theta_deg, double fax, double fap, double fq,
                       double fh, double fg, lo_knee_loads *out,
                       double partials[LO_KNEE_NRES][LO_KNEE_NIN]);

/* Rows of the Jacobians of lo_knee_eval_jac (each LO_NX long). */
enum lo_knee_jac_row {
    LO_KNEE_J_FAX = 0,
    LO_KNEE_J_FAP,
    LO_KNEE_J_FTF,
    LO_KNEE_J_FLIG,
    LO_KNEE_J_FACL_LINEAR,
    LO_KNEE_J_FACL,
    LO_KNEE_NJ
};

/* One knee from a model state (x, xdot: LO_NX each): F_J from lo_model_joint_reaction at the
 * side's knee, the tibia axes from lo_model_shank_angle, Fq, Fh, Fg from lo_model_muscle_forces,
 * theta = -knee_angle, the data from lo_model_params_of(m)->knee. jx and jxdot (when not NULL,
 * LO_KNEE_NJ x LO_NX row-major, fully written) receive d(Fax, Fap, Ftf, Flig, F_ACL_linear,
 * F_ACL)/dx and /dxdot (only the qddot part of xdot enters, through F_J). Uses the model's work
 * arrays (not thread-safe, like lo_model_eval) and the stack, never the heap. Returns 0 or
 * LO_EDOMAIN. */
int lo_knee_eval_jac(lo_model *m, enum lo_side side, const double *x, const double *xdot,
                     lo_knee_loads *out, double *jx, double *jxdot);
/* The same with only the gradients of F_ACL (LO_NX each, when not NULL). */
int lo_knee_eval(lo_model *m, enum lo_side side, const double *x, const double *xdot,
                 lo_knee_loads *out, double *dfacl_dx, double *dfacl_dxdot);

/* The paper's J_acl integrand (eq. 10) as an lo_node_cost_fn (ocp.h):
 * g = 1/2 ((F_ACL,R / c)^2 + (F_ACL,L / c)^2) with gradients ADDED to dg_dx, dg_dxdot (the
 * caller zeroes them); dg_du is untouched (F_ACL does not depend on u). ctx: lo_knee_acl_ctx. */
typedef struct lo_knee_acl_ctx {
    lo_model *model; /* borrowed */
    double c;        /* normalising force [N] (the paper: 1000 N), > 0 */
} lo_knee_acl_ctx;
int lo_knee_acl_cost(void *ctx, double t, const double *x, const double *xdot, const double *u,
                     double *g, double *dg_dx, double *dg_dxdot, double *dg_du);
/* The same J_acl integrand in residual form (ocp.h lo_node_residual_fn, 2 residuals): r[side]
 * = F_ACL,side / c (side 0 right, 1 left), g = 1/2 (r_0^2 + r_1^2), and the rows of
 * dr_dx[2 * LO_NX], dr_dxdot[2 * LO_NX] (dr_du untouched), for the Gauss-Newton Hessian. */
int lo_knee_acl_residuals(void *ctx, double t, const double *x, const double *xdot,
                          const double *u, double *r, double *dr_dx, double *dr_dxdot,
                          double *dr_du);

#endif
