/*
 * model_names.h: the skier's index space and names (model_names.c): the sizes of q, x and u, the
 * offsets of the state blocks and residual rows, the coordinate and muscle indices, and their
 * names and units. A leaf: it knows no parameters and no dynamics, so the parameter table
 * (model_params.c) and every writer of results can name things without the model.
 * Sign conventions of the coordinates: model.h.
 */
#ifndef LO_MODEL_NAMES_H
#define LO_MODEL_NAMES_H

#define LO_NQ 25       /* generalised coordinates */
#define LO_NMUS 16     /* muscles, 8 per leg */
#define LO_NX 82       /* states: q, qdot, a, lce */
#define LO_NU 16       /* controls: excitations */
#define LO_NSKISEG 9   /* rigid segments per ski */
#define LO_NSKIJOINT 8 /* ski joints per ski */
#define LO_NCONTACT 18 /* snow contact points: one per ski segment, both skis */
#define LO_NBODY 23    /* trunk, 2 thighs, 2 shanks, 2 feet (with boot and middle ski segment),
                          16 free ski segments */

/* Offsets into x. */
#define LO_X_Q 0
#define LO_X_QD 25
#define LO_X_A 50
#define LO_X_LCE 66

/* Offsets into the residual f. */
#define LO_F_KIN 0
#define LO_F_MB 25
#define LO_F_ACT 50
#define LO_F_CON 66

enum lo_coord {
    LO_Q_TRUNK_TX = 0, /* hip (trunk origin) position along the slope [m] */
    LO_Q_TRUNK_TY,     /* hip position normal to the slope [m] */
    LO_Q_TRUNK_TILT,   /* trunk angle from the slope normal, ccw (backward) positive [rad] */
    LO_Q_HIP_R,        /* hip_flexion_r [rad] */
    LO_Q_KNEE_R,       /* knee_angle_r, negative in flexion [rad] */
    LO_Q_ANKLE_R,      /* ankle_angle_r, positive in dorsiflexion [rad] */
    LO_Q_HIP_L,
    LO_Q_KNEE_L,
    LO_Q_ANKLE_L,
    LO_Q_SKI_R_J1, /* ski_r_joint1 .. ski_r_joint8: numbered from the tail to the tip [rad] */
    LO_Q_SKI_L_J1 = LO_Q_SKI_R_J1 + LO_NSKIJOINT,
};

enum lo_muscle {
    LO_M_ILIOPSOAS_R = 0,
    LO_M_GLUTEI_R,
    LO_M_HAMSTRINGS_R,
    LO_M_RECTUS_R,
    LO_M_VASTI_R,
    LO_M_GASTROC_R,
    LO_M_SOLEUS_R,
    LO_M_TIBANT_R,
    LO_M_ILIOPSOAS_L,
    LO_M_GLUTEI_L,
    LO_M_HAMSTRINGS_L,
    LO_M_RECTUS_L,
    LO_M_VASTI_L,
    LO_M_GASTROC_L,
    LO_M_SOLEUS_L,
    LO_M_TIBANT_L,
};

enum lo_side { LO_RIGHT = 0, LO_LEFT = 1 };

/* The kind of equation a residual row is (model.h's row order): kinematics qdot - dq/dt,
 * multibody equations of motion, activation dynamics, contraction dynamics. The contraction
 * rows get node 0's envelope (ocp.h, "Node 0"; lo_ocp_model_initial_envelope). */
enum lo_row_kind {
    LO_ROW_KINEMATICS = 0,
    LO_ROW_MULTIBODY = 1,
    LO_ROW_ACTIVATION = 2,
    LO_ROW_CONTRACTION = 3
};
/* The kind of row r (0..LO_NX-1), or -1 out of range. */
int lo_row_kind(int r);
/* "kinematics", "multibody", "activation", "contraction"; NULL for another value. */
const char *lo_row_kind_name(int kind);
/* The coordinate (kinematics, multibody) or muscle (activation, contraction) of row r. */
int lo_row_item(int r);

/* Names: "trunk_tx", "hip_flexion_r", "knee_angle_r", "ski_r_joint3", "vasti_r", ...; state names
 * "q/<coord>", "qdot/<coord>", "a/<muscle>", "lce/<muscle>". Static strings; NULL out of range. */
const char *lo_coord_name(int i);
const char *lo_coord_unit(int i); /* "m" or "rad" */
const char *lo_muscle_name(int j);
const char *lo_state_name(int k); /* k in 0..LO_NX-1 */
/* Index of a coordinate or muscle name, or -1. */
int lo_coord_index(const char *name);
int lo_muscle_index(const char *name);
/* +1 or -1: multiply a model joint moment of coordinate i by this to get the paper's reporting
 * sign (hip extension, knee extension, ankle plantarflexion positive). 0 for non-joint coords. */
int lo_model_paper_moment_sign(int i);

/* Bodies, in the order of lo_model_outputs.body_points: 0 trunk; 1, 2, 3 right thigh, shank and
 * foot; 4, 5, 6 the same left; 7..14 the right ski's free segments in the order of the joints
 * that move them (ski_r_joint1..8 move segments 1, 2, 3, 4, 6, 7, 8, 9; segment 5 is part of the
 * foot); 15..22 the left ski's. Names: "trunk", "thigh_r", "shank_r", "foot_r", ...,
 * "ski_r_seg1" .. "ski_r_seg9" (no "ski_r_seg5"). Static string; NULL out of range. */
const char *lo_body_name(int b);

#endif
