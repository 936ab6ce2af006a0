/*
 * multibody.h: planar tree kinematics and dynamics of the 23-body skier, in closed form with
 * exact first derivatives (the "multibody" rows 25..49 of model.h).
 *
 * The tree: a floating trunk (coordinates 0, 1 = hip position, 2 = trunk angle), per leg thigh,
 * shank and foot (the foot body also carries boot, binding and the middle ski segment), and per
 * ski 8 free ski segments chained outwards from the foot towards tail and tip. Body b is rotated
 * by exactly one coordinate, b + 2, with gear sign s_b = +1 or -1: theta_b = theta_parent +
 * s_b q_{b+2} (s = -1 for the tail-side ski joints, whose child lies on the tail side, so that a
 * positive ski joint angle always bends the tip-side segment ccw). Every body frame has its origin
 * at the joint with the parent; in the neutral posture x points forward (+x of the slope frame)
 * and y up.
 *
 * Equations (virtual work, Kane's form). With o_k the world position of coordinate k's joint,
 * perp(v) = (-v_y, v_x), cross(r, f) = r_x f_y - r_y f_x, per body b: mass m_b, inertia I_b about
 * the centre of mass (CM) p_b, CM acceleration a_b, angular acceleration alpha_b, gravity g:
 *   translational row k (0, 1): sum_b m_b (a_b - g)_k - sum_P F_P,k
 *   rotational row k: s_k sum_{b below k} [m_b cross(p_b - o_k, a_b - g) + I_b alpha_b]
 *                     - s_k sum_{P below k} cross(P - o_k, F_P)
 * (the joint moments tau_k are subtracted by the caller, model.c). F_P are the snow forces on
 * the contact points, functions of the point's height y and velocity (vx, vy), supplied by the
 * caller with their partials between lo_mb_kinematics and lo_mb_dynamics.
 *
 * Derivatives. Writing a point as p = (q0, q1) + sum_a w_a (w_a = R(theta_a) r_a, one link
 * vector per body a on the path), and for a rotational ancestor j: rel_j = p - o_j,
 * W_j = sum_{a below j} omega_a w_a, S_j = sum_{a below j} (-alpha_a w_a - omega_a^2 perp(w_a)):
 *   dp/dq_j = s_j perp(rel_j), dv/dq_j = -s_j W_j, dv/dqd_j = s_j perp(rel_j),
 *   da/dq_j = s_j S_j, da/dqd_j = -2 s_j W_j, da/dqdd_j = s_j perp(rel_j),
 *   d(p - o_k)/dq_j = s_j perp(p - o_{deeper of j and k}).
 * The mass matrix is the qdd derivative: s_k s_j sum_b (m_b rel_k . rel_j + I_b). Cost is
 * O(bodies x depth^2); no loop over unrelated coordinate pairs (different legs or skis).
 *
 * Units: SI. No allocation: an lo_mb is a plain struct with fixed-size work arrays.
 */
#ifndef LO_MULTIBODY_H
#define LO_MULTIBODY_H

#define LO_MB_NQ       25
#define LO_MB_NBODY    23
#define LO_MB_NCONTACT 18
#define LO_MB_MAXDEPTH                                                                             \
    8 /* rotational coordinates on the longest path: trunk, hip, knee, ankle,                      \
         four ski joints */

/* Bodies (body b is rotated by coordinate b + 2). */
enum lo_mb_body_id {
    LO_B_TRUNK = 0,
    LO_B_THIGH_R,
    LO_B_SHANK_R,
    LO_B_FOOT_R,
    LO_B_THIGH_L,
    LO_B_SHANK_L,
    LO_B_FOOT_L,
    LO_B_SKI_R =
        7, /* 7 + (j - 1): body moved by ski_r_joint j (segment j for j <= 4, j + 1 above) */
    LO_B_SKI_L = 15, /* 15 + (j - 1) */
};

typedef struct lo_mb_body {
    int parent;       /* parent body, -1 for the trunk */
    int sign;         /* gear sign s of the body's coordinate: +1 or -1 */
    double joint[2];  /* position of the body's origin (its joint) in the parent frame [m] */
    double cm[2];     /* centre of mass in the body frame [m] */
    double mass;      /* [kg] */
    double inertia;   /* about the centre of mass [kg m^2] */
    double distal[2]; /* drawing: distal end point in the body frame [m] (origin = proximal) */
} lo_mb_body;

typedef struct lo_mb_contact {
    int body;    /* body carrying the point */
    double r[2]; /* point in the body frame [m] */
} lo_mb_contact;

typedef struct lo_mb_geom {
    lo_mb_body body[LO_MB_NBODY];
    lo_mb_contact contact[LO_MB_NCONTACT]; /* right ski segment 1..9 (tail..tip), then left */
    double gravity[2];                     /* gravity vector in the slope frame [m/s^2] */
} lo_mb_geom;

/* The skier's dimensions, from which lo_mb_geom_skier builds the tree. */
typedef struct lo_mb_skier_dims {
    double trunk_mass, trunk_inertia, trunk_cm[2], trunk_length; /* [kg, kg m^2, m, m] */
    double thigh_mass, thigh_inertia, thigh_cm[2], thigh_length; /* each leg */
    double shank_mass, shank_inertia, shank_cm[2], shank_length;
    double foot_mass, foot_inertia, foot_cm[2]; /* composite: foot, boot, binding, middle ski
                                                   segment; inertia about the composite CM */
    double foot_toe[2];                         /* drawing point of the foot (ankle frame) [m] */
    double ski_seg_length;                      /* length of one of the 9 ski segments [m] */
    double ski_seg_mass[9];                     /* per segment, tail to tip [kg]; [4] (the
                                                   middle one) belongs to the foot body and
                                                   is ignored here; inertia m L^2/12 */
    double ski_seg_cm_y;                        /* CM height above the ski base [m] */
    double ski_center_x;                        /* middle segment centre, foot frame x [m] */
    double ski_base_y;                          /* ski base line, foot frame y (< 0) [m] */
    double gravity[2];                          /* [m/s^2] */
} lo_mb_skier_dims;

/* Builds the 23-body skier tree from dims. */
void lo_mb_geom_skier(const lo_mb_skier_dims *d, lo_mb_geom *g);

/* A snow (external) force on a contact point with its partials w.r.t. the point's height y and
 * velocity (vx, vy). */
typedef struct lo_mb_force {
    double f[2];                     /* [N] */
    double dfx_dy, dfx_dvx, dfx_dvy; /* [N/m, N s/m, N s/m] */
    double dfy_dy, dfy_dvx, dfy_dvy;
} lo_mb_force;

/* Work state of one evaluation point (filled by lo_mb_kinematics). */
typedef struct lo_mb {
    lo_mb_geom g;
    int order[LO_MB_NBODY];                   /* bodies with every parent before its children */
    int depth[LO_MB_NBODY];                   /* rotational coordinates on the body's path */
    int chain[LO_MB_NBODY][LO_MB_MAXDEPTH];   /* those coordinates, root first, own last */
    int related[LO_MB_NQ][LO_MB_NQ];          /* 1 when the mass matrix entry can be nonzero */
    int in_subtree[LO_MB_NBODY][LO_MB_NBODY]; /* [root][b]: body b lies in root's subtree */
    /* kinematics of the current point */
    double theta[LO_MB_NBODY], omega[LO_MB_NBODY], alpha[LO_MB_NBODY]; /* [rad, /s, /s^2] */
    double rot[LO_MB_NBODY][2];                                        /* cos, sin of theta */
    double o[LO_MB_NBODY][2], vo[LO_MB_NBODY][2], ao[LO_MB_NBODY][2];  /* joint points */
    double p[LO_MB_NBODY][2], v[LO_MB_NBODY][2], a[LO_MB_NBODY][2];    /* centres of mass */
    double cp[LO_MB_NCONTACT][2], cv[LO_MB_NCONTACT][2];               /* contact points */
} lo_mb;

/* Sets up mb for geometry g (copied): paths, relations, subtrees. */
void lo_mb_init(lo_mb *mb, const lo_mb_geom *g);

/* Positions, velocities and accelerations of all bodies and contact points (qdd may be NULL:
 * zero accelerations). */
void lo_mb_kinematics(lo_mb *mb, const double *q, const double *qd, const double *qdd);

/* Where lo_mb_dynamics puts derivative values: value[map[r * LO_MB_NQ + c]] += d res_r / d c
 * for the three blocks (q, qd, qdd). A map entry of -1 means "structurally zero": adding to it is
 * a bug, counted in *misses (tests check it stays 0). NULL val skips that block. */
typedef struct lo_mb_jac {
    double *val[3];
    const int *map[3];
    int misses;
} lo_mb_jac;

/* The 25 residuals (without joint moments) at the state of the last lo_mb_kinematics call, with
 * external forces F[LO_MB_NCONTACT]; derivatives accumulated into jac when not NULL (jac's value
 * arrays must be zeroed by the caller). */
void lo_mb_dynamics(lo_mb *mb, const lo_mb_force *F, double *res, lo_mb_jac *jac);

/* Force [N] exerted by the parent on body `root` at its joint, from the subtree's inertia,
 * gravity and external forces; dF_dq, dF_dqd, dF_dqdd are dense 2 x LO_MB_NQ row-major (NULL to
 * skip all derivatives). */
void lo_mb_reaction(const lo_mb *mb, int root, const lo_mb_force *F, double out[2], double *dF_dq,
                    double *dF_dqd, double *dF_dqdd);

/* Kinetic and gravitational potential energy [J] at the last kinematics point. */
void lo_mb_energy(const lo_mb *mb, double *kinetic, double *potential);

/* World position of a point r (body frame) of body b at the last kinematics point. */
void lo_mb_point(const lo_mb *mb, int b, const double r[2], double out[2]);

/* True (1) when the multibody residual row k may depend on coordinate j's position, velocity or
 * acceleration (used to build the sparsity patterns). */
int lo_mb_row_depends(const lo_mb *mb, int k, int j, int block);

#endif
