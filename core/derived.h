/*
 * derived.h: the per-node quantities a result reports beside the states and controls, as one
 * table of {name, unit, evaluate} (derived.c). The api layer writes each row as a series of the
 * result document (api/runner.c) and computes none of them itself.
 *
 * The quantities are the paper's (Heinrich et al. 2020, section 2.5): muscle forces [N]; net
 * joint moments in the paper's signs (hip extension, knee extension, ankle plantarflexion
 * positive) per kg of body mass [N m/kg]; the snow's normal and tangential forces per ski and in
 * total in body weights [BW]; each knee's loads of eqs. 6-8 (axial and anterior shear load,
 * tibiofemoral contact force, ligament drawer load, ACL force) in N and BW; the joint angles in
 * the paper's reporting convention (trunk lean to the vertical, hip and knee flexion, ankle
 * dorsiflexion positive) [deg]. Also J_acl of eq. 10 re-integrated from the nodes; and, not in
 * the paper, two readings of each joint moment and each ski's centre of pressure. The
 * quasi-static part (what gravity, the snow and the velocity terms ask, the rest being the
 * segments' inertia) splits the moment by cause; through an impact its two parts can be large
 * and opposed without meaning much, because a ski segment that the snow stops appears in both
 * (the snow's force on it in the first, its deceleration in the second). The ski's part (the
 * load the ski's free segments hand to the binding, their snow forces, gravity and inertia
 * together, taken about the joint) splits it by body: the ski, and the rest (shank, foot, boot,
 * binding, the ski's middle segment, for the hip the thigh too).
 *
 * Node 0: with backward Euler no collocation interval ties the first node's fibre lengths and
 * rates to the dynamics, so the forces that follow from them through the equations of motion
 * (net moments, snow forces, knee loads) mean nothing there and are NaN; muscle forces and
 * angles, functions of the state alone, are reported at every node.
 */
#ifndef LO_DERIVED_H
#define LO_DERIVED_H

#include <stddef.h>

#include "knee.h"
#include "model.h"

/* What a node's quantities are computed from (lo_derived_node_eval). Caller-owned: evaluation
 * allocates nothing. */
typedef struct lo_derived_node {
    int k;                 /* node index (0: see above) */
    const double *x;       /* the node's states [LO_NX], borrowed */
    double body_weight;    /* [N] */
    double body_mass;      /* [kg] */
    double slope;          /* [rad] */
    int have_outputs;      /* lo_model_outputs_eval succeeded */
    lo_model_outputs out;  /* the model's outputs at the node */
    int have_static;       /* tau_static was evaluated (k > 0) and is finite */
    double tau_static[LO_NQ]; /* inverse dynamics with zero accelerations: the generalised
                                 forces that balance gravity, the snow and the velocity terms
                                 alone, model signs [N, N m] */
    int have_ski;             /* ski_moment was evaluated (k > 0, outputs finite) */
    double ski_moment[6];     /* per joint (hip, knee, ankle right, then left): the moment about
                                 the joint of the load the ski's 8 free segments put on the binding
                                 (their snow forces, gravity and inertia together), model signs
                                 [N m] */
    int have_knee[2];      /* right, left: the knee model was evaluated (k > 0) and succeeded */
    lo_knee_loads knee[2]; /* right, left */
} lo_derived_node;

/* Evaluates the model's outputs and both knees at node k of a solution (x, xdot: LO_NX each).
 * Returns 0; a node whose outputs are not finite leaves have_outputs 0 and its quantities NaN. */
int lo_derived_node_eval(lo_model *m, int k, const double *x, const double *xdot,
                         lo_derived_node *nd);

/* One row of the table: a family of count series. */
typedef struct lo_derived_info {
    const char *name;           /* series name, "%s" standing for the item: "muscle_force/%s" */
    const char *unit;           /* "N", "N m/kg", "BW", "deg" */
    int count;                  /* series in the family */
    const char *(*item)(int i); /* item i's name (a muscle, a joint, ...) */
    double (*evaluate)(const lo_derived_node *nd, int i); /* NaN where it is not defined */
    const char *doc;
} lo_derived_info;

/* The table (static) and its number of rows. */
const lo_derived_info *lo_derived_table(int *nrows);
/* The series name of item i of row d into buf[n] ("muscle_force/vasti_r"). Returns 0, or
 * LO_ELIMIT when it does not fit. */
int lo_derived_name(const lo_derived_info *d, int i, char *buf, size_t n);

/* Node k's part of J_acl (eq. 10) unweighted: 1/2 ((F_R/c)^2 + (F_L/c)^2) times the overlap of
 * the interval (t_prev, t] with the window [ta, tb] [s], the rectangle rule of the OCP's
 * backward-Euler quadrature; 0 outside the window or where a knee was not evaluated. c [N]. */
double lo_derived_acl_step(const lo_derived_node *nd, double t_prev, double t, double ta, double tb,
                           double c);

#endif
