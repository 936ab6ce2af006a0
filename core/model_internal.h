/*
 * model_internal.h: the inside of an lo_model, shared by model.c and simulate.c (and the model's
 * own tests and benchmark). Not part of the public contract; other modules use model.h.
 */
#ifndef LO_MODEL_INTERNAL_H
#define LO_MODEL_INTERNAL_H

#include "model.h"
#include "multibody.h"
#include "passive.h"

struct lo_model {
    lo_model_params p;               /* owned copy */
    lo_mb mb;                        /* tree and kinematics work state */
    lo_mb_force force[LO_NCONTACT];  /* snow forces of the last evaluation */
    double snow_energy[LO_NCONTACT]; /* their elastic energy [J] */
    int has_passive[LO_NQ];          /* coordinate carries a passive moment */
    lo_sparse_pattern pat[3];        /* df/dx, df/dxdot, df/du */
    int map_x[LO_NX * LO_NX];        /* (row, col) -> slot of df/dx, -1 absent */
    int map_xd[LO_NX * LO_NX];       /* (row, col) -> slot of df/dxdot */
    int map_u[LO_NX * LO_NU];        /* (row, col) -> slot of df/du */
    int mbmap[3][LO_NQ * LO_NQ];     /* multibody blocks (q, qd -> df/dx; qdd -> df/dxdot) */
    int misses;                      /* multibody values outside the pattern (must stay 0) */
    /* union pattern of df/dx and df/dxdot (for the Newton matrix df/dx + df/dxdot / h of
     * implicit integration), CSC, and where each slot of the two lands in it */
    lo_sparse_pattern un;
    int *x_to_un, *xd_to_un; /* [pat[LO_JAC_X].nnz], [pat[LO_JAC_XDOT].nnz] */
};

/* Coordinate index of joint j (0 hip, 1 knee, 2 ankle) of muscle mus's side. */
int lo_muscle_joint_coord(int mus, int j);

/* The multibody dimensions of a parameter set (scaled segments, composite foot). */
void lo_model_skier_dims(const lo_model_params *p, lo_mb_skier_dims *d);

/* Passive moment on coordinate k (hip/knee limits, the boot at the ankle, ski springs; zero on the
 * trunk coordinates). */
void lo_model_passive(const lo_model *m, int k, double phi, double phidot, lo_moment *out);

/* The model's multibody state (borrowed). */
const lo_mb *lo_model_multibody(const lo_model *m);

/* Number of multibody derivative values that fell outside the pattern since creation. */
int lo_model_pattern_misses(const lo_model *m);

#endif
