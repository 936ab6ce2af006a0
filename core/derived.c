/*
 * derived.c: the table of per-node quantities (derived.h). Each row names a family of series,
 * its unit and the function that computes item i of it from one evaluated node; the sign and
 * unit conventions of the paper live here, once, instead of in the code that writes results.
 */
#include "derived.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define LO_PI   3.14159265358979323846
#define NJOINT  6
#define NSNOW   6
#define NKNEE   5
#define NANGLE  7

/* The moment [N m, model signs] about each joint of one side of the load that the ski's free
 * segments put on the foot body, from the two joints by which the binding holds them (ski joints
 * 4, tail side, and 5, tip side): at joint o_i the foot exerts the force F_i on the chain
 * (lo_model_joint_reaction: its inertia, gravity and snow forces) and the moment s_i tau_i, tau_i
 * the joint's generalised force (net_moment) and s_i its gear sign (-1 for the tail-side joint,
 * whose child lies on the tail side: multibody.h). The chain asks of every joint above it
 * sum_i cross(o_i - P, F_i) + s_i tau_i, P that joint's centre; the hip, knee and ankle of the
 * side all have gear sign +1, so this is their share in the model's signs. */
static int ski_load_moments(lo_model *m, int side, const double *x, const double *xdot,
                            const lo_model_outputs *out, double moment[3])
{
    static const int tail_side[2] = {1, 0}; /* ski joints 4 and 5 */
    int j0 = (side ? LO_Q_SKI_L_J1 : LO_Q_SKI_R_J1) + 3;
    int thigh = 1 + 3 * side; /* model.h's body order: trunk, then thigh, shank, foot per leg */
    for (int a = 0; a < 3; a++)
        moment[a] = 0.0;
    for (int i = 0; i < 2; i++) {
        int c = j0 + i;
        double F[2];
        int rc = lo_model_joint_reaction(m, c, x, xdot, F, NULL, NULL);
        if (rc) return rc;
        const double *o = out->body_points[c - 2][0]; /* body c - 2 is moved by coordinate c */
        double tau = (tail_side[i] ? -1.0 : 1.0) * out->net_moment[c];
        for (int a = 0; a < 3; a++) {
            const double *pc = out->body_points[thigh + a][0]; /* hip, knee, ankle */
            moment[a] += (o[0] - pc[0]) * F[1] - (o[1] - pc[1]) * F[0] + tau;
        }
    }
    return 0;
}

int lo_derived_node_eval(lo_model *m, int k, const double *x, const double *xdot,
                         lo_derived_node *nd)
{
    const lo_model_params *p = lo_model_params_of(m);
    nd->k = k;
    nd->x = x;
    nd->body_weight = lo_model_params_body_weight(p);
    nd->body_mass = p->body_mass;
    nd->slope = p->slope;
    nd->have_outputs = lo_model_outputs_eval(m, x, xdot, &nd->out) == 0;
    static const double zero_qdd[LO_NQ] = {0};
    nd->have_static =
        k > 0 && lo_model_inverse_dynamics(m, x, x + LO_X_QD, zero_qdd, nd->tau_static) == 0;
    nd->have_ski = k > 0 && nd->have_outputs;
    for (int sd = 0; sd < 2 && nd->have_ski; sd++)
        nd->have_ski = ski_load_moments(m, sd, x, xdot, &nd->out, nd->ski_moment + 3 * sd) == 0;
    for (int sd = 0; sd < 2; sd++)
        nd->have_knee[sd] =
            k > 0 && lo_knee_eval_jac(m, (enum lo_side)sd, x, xdot, &nd->knee[sd], NULL, NULL) == 0;
    return 0;
}

/* ---------------------------------------------------------------------------- muscle forces */

static double muscle_force(const lo_derived_node *nd, int j)
{
    return nd->have_outputs ? nd->out.muscle_force[j] : NAN;
}

/* ------------------------------------------------------------- joint moments, paper's signs */

static const int joint_coord[NJOINT] = {LO_Q_HIP_R, LO_Q_KNEE_R, LO_Q_ANKLE_R,
                                        LO_Q_HIP_L, LO_Q_KNEE_L, LO_Q_ANKLE_L};

static const char *joint_item(int i)
{
    static const char *const names[NJOINT] = {"hip_r", "knee_r", "ankle_r",
                                              "hip_l", "knee_l", "ankle_l"};
    return names[i];
}

static double joint_moment(const lo_derived_node *nd, int i)
{
    if (!nd->have_outputs || nd->k == 0) return NAN;
    int c = joint_coord[i];
    return nd->out.net_moment[c] * lo_model_paper_moment_sign(c) / nd->body_mass;
}

/* The quasi-static part of the net joint moment: inverse dynamics at the node's q and qdot with
 * zero accelerations, i.e. what gravity, the snow's forces and the velocity terms alone ask of
 * the joint; net minus this is what the segments' inertia asks (in an impact, the lower leg and
 * its equipment decelerating). Paper's signs, per kg [N m/kg]. */
static double joint_moment_static(const lo_derived_node *nd, int i)
{
    if (!nd->have_static) return NAN; /* node 0 included: it is never evaluated there */
    int c = joint_coord[i];
    return nd->tau_static[c] * lo_model_paper_moment_sign(c) / nd->body_mass;
}

/* The ski's share of the net joint moment: the load of its free segments on the binding taken
 * about the joint (ski_load_moments); net minus it is what the body segments and the boot,
 * binding and middle ski segment ask. Paper's signs, per kg [N m/kg]. */
static double joint_moment_ski(const lo_derived_node *nd, int i)
{
    if (!nd->have_ski) return NAN;
    int c = joint_coord[i];
    return nd->ski_moment[i] * lo_model_paper_moment_sign(c) / nd->body_mass;
}

/* ------------------------------------------------------------------------------ snow forces */

static const char *snow_item(int i)
{
    static const char *const names[NSNOW] = {"r_normal",     "l_normal",     "total_normal",
                                             "r_tangential", "l_tangential", "total_tangential"};
    return names[i];
}

/* i: 0..2 normal (right, left, total), 3..5 tangential; per body weight */
static double snow_force(const lo_derived_node *nd, int i)
{
    if (!nd->have_outputs || nd->k == 0) return NAN;
    int axis = i < 3 ? 1 : 0, side = i % 3;
    const double(*f)[2] = nd->out.snow_force;
    if (side < 2) return f[side][axis] / nd->body_weight;
    return f[0][axis] / nd->body_weight + f[1][axis] / nd->body_weight;
}

/* ------------------------------------------------ centre of pressure and the knee's lever */

#define NCOP 4

static const char *cop_item(int i)
{
    static const char *const names[NCOP] = {"r_cop_ahead_of_ankle", "l_cop_ahead_of_ankle",
                                            "r_knee_ahead_of_cop", "l_knee_ahead_of_cop"};
    return names[i];
}

/* The centre of pressure of one ski's normal snow force along the slope (x, downhill), from the
 * contact points' normal forces, relative to that leg's ankle (items 0, 1) and the knee's
 * distance ahead of it (items 2, 3: the lever of the ski's normal force about the knee, the
 * quantity that with the force sets the knee moment in a quasi-static reading). The shank of
 * side s is body 2 + 3 s in model.h's body order (trunk, thigh, shank, foot per leg); its
 * proximal point is the knee, its distal point the ankle. Undefined (NaN) while the ski carries
 * less than 1 % of body weight. [m] */
static double snow_cop(const lo_derived_node *nd, int i)
{
    if (!nd->have_outputs || nd->k == 0) return NAN;
    int side = i % 2, first = side * LO_NSKISEG, shank = 2 + 3 * side;
    double fsum = 0.0, mx = 0.0;
    for (int c = first; c < first + LO_NSKISEG; c++) {
        fsum += nd->out.contact_force[c][1];
        mx += nd->out.contact_force[c][1] * nd->out.contact_point[c][0];
    }
    if (!(fsum > 0.01 * nd->body_weight)) return NAN;
    double cop = mx / fsum;
    const double(*shank_pts)[2] = nd->out.body_points[shank];
    return i < 2 ? cop - shank_pts[1][0] : shank_pts[0][0] - cop;
}

/* ------------------------------------------------------------------------------- knee loads */

static const char *knee_n_item(int i)
{
    static const char *const names[NKNEE] = {"Fax_n", "Fap_n", "Ftf_n", "Flig_n", "F_acl_n"};
    return names[i];
}

static const char *knee_bw_item(int i)
{
    static const char *const names[NKNEE] = {"Fax_bw", "Fap_bw", "Ftf_bw", "Flig_bw", "F_acl_bw"};
    return names[i];
}

static double knee_load(const lo_derived_node *nd, int side, int i)
{
    if (!nd->have_knee[side]) return NAN;
    const lo_knee_loads *l = &nd->knee[side];
    const double v[NKNEE] = {l->fax, l->fap, l->ftf, l->flig, l->f_acl};
    return v[i];
}

static double knee_r_n(const lo_derived_node *nd, int i)
{
    return knee_load(nd, 0, i);
}
static double knee_r_bw(const lo_derived_node *nd, int i)
{
    return knee_load(nd, 0, i) / nd->body_weight;
}
static double knee_l_n(const lo_derived_node *nd, int i)
{
    return knee_load(nd, 1, i);
}
static double knee_l_bw(const lo_derived_node *nd, int i)
{
    return knee_load(nd, 1, i) / nd->body_weight;
}

/* ------------------------------------------------------------ angles, paper's convention */

static const char *angle_item(int i)
{
    static const char *const names[NANGLE] = {
        "trunk_lean",    "hip_flexion_r",  "knee_flexion_r",      "ankle_dorsiflexion_r",
        "hip_flexion_l", "knee_flexion_l", "ankle_dorsiflexion_l"};
    return names[i];
}

/* trunk lean to the vertical = slope - trunk tilt; knee flexion = -knee angle; hip flexion and
 * ankle dorsiflexion are the model's angles */
static double angle(const lo_derived_node *nd, int i)
{
    const double *q = nd->x + LO_X_Q;
    switch (i) {
    case 0:
        return (-q[LO_Q_TRUNK_TILT] + nd->slope) * 180.0 / LO_PI;
    case 1:
        return q[LO_Q_HIP_R] * 180.0 / LO_PI;
    case 2:
        return -q[LO_Q_KNEE_R] * 180.0 / LO_PI;
    case 3:
        return q[LO_Q_ANKLE_R] * 180.0 / LO_PI;
    case 4:
        return q[LO_Q_HIP_L] * 180.0 / LO_PI;
    case 5:
        return -q[LO_Q_KNEE_L] * 180.0 / LO_PI;
    default:
        return q[LO_Q_ANKLE_L] * 180.0 / LO_PI;
    }
}

/* ---------------------------------------------------------------------------------- the table */

static const lo_derived_info table[] = {
    {"muscle_force/%s", "N", LO_NMUS, lo_muscle_name, muscle_force,
     "force of the muscle-tendon unit, F = Fmax F_SEE"},
    {"moment/%s_nm_per_kg", "N m/kg", NJOINT, joint_item, joint_moment,
     "net joint moment (inverse dynamics) per kg of body mass, hip extension, knee extension and "
     "ankle plantarflexion positive (the paper's signs)"},
    {"moment/%s_quasistatic_nm_per_kg", "N m/kg", NJOINT, joint_item, joint_moment_static,
     "the part of the net joint moment that gravity, the snow's forces and the velocity terms "
     "ask (inverse dynamics with zero accelerations); net minus it is the segments' inertia. "
     "Through an impact both parts can be large and opposed: a ski segment stopped by the snow "
     "is in both (its snow force here, its deceleration in the rest)"},
    {"moment/%s_ski_nm_per_kg", "N m/kg", NJOINT, joint_item, joint_moment_ski,
     "the part of the net joint moment that the ski hands to the binding: the load of its 8 "
     "free segments (their snow forces, gravity and inertia together) about the joint; net "
     "minus it is what the shank, foot, boot, binding and middle ski segment (for the hip also "
     "the thigh) ask"},
    {"snow/%s_bw", "BW", NSNOW, snow_item, snow_force,
     "the snow's force on each ski and on both, normal and tangential to the slope"},
    {"snow/%s_m", "m", NCOP, cop_item, snow_cop,
     "centre of pressure of each ski's normal force along the slope, ahead (downhill) of the "
     "ankle, and the knee's distance ahead of it (the lever of that force about the knee); NaN "
     "while the ski carries under 1 % of body weight"},
    {"knee_r/%s", "N", NKNEE, knee_n_item, knee_r_n,
     "right knee: axial load, anterior shear, tibiofemoral contact force (eq. 6), ligament drawer "
     "load (eq. 7), ACL force (eq. 8)"},
    {"knee_r/%s", "BW", NKNEE, knee_bw_item, knee_r_bw, "the same per body weight"},
    {"knee_l/%s", "N", NKNEE, knee_n_item, knee_l_n, "left knee: as the right"},
    {"knee_l/%s", "BW", NKNEE, knee_bw_item, knee_l_bw, "the same per body weight"},
    {"angle/%s_deg", "deg", NANGLE, angle_item, angle,
     "trunk lean to the vertical, hip and knee flexion, ankle dorsiflexion (the paper's "
     "reporting convention)"},
};

const lo_derived_info *lo_derived_table(int *nrows)
{
    if (nrows) *nrows = (int)(sizeof table / sizeof table[0]);
    return table;
}

int lo_derived_name(const lo_derived_info *d, int i, char *buf, size_t n)
{
    const char *at = strstr(d->name, "%s");
    int len = snprintf(buf, n, "%.*s%s%s", (int)(at - d->name), d->name, d->item(i), at + 2);
    return len < 0 || (size_t)len >= n ? LO_ELIMIT : 0;
}

double lo_derived_acl_step(const lo_derived_node *nd, double t_prev, double t, double ta, double tb,
                           double c)
{
    double ov = fmin(t, tb) - fmax(t_prev, ta);
    if (!(ov > 0)) return 0.0;
    double s = 0.0;
    for (int sd = 0; sd < 2; sd++)
        if (nd->have_knee[sd]) {
            double f = nd->knee[sd].f_acl / c;
            s += ov * 0.5 * f * f;
        }
    return s;
}
