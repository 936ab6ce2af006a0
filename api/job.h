/*
 * job.h: the parsed, validated job behind runner.h's opaque lo_job (api/FORMATS.md, "Job"),
 * shared by job.c (parsing and validation), process.c (the catalogue, whose schema it generates
 * from the same tables) and runner.c (running it). Not for callers outside api/: they use
 * runner.h.
 *
 * Every number here has been range-checked against the settings table of job.c and the caller's
 * lo_job_limits; the tracking data have been read, checked and splined; the references to other
 * jobs (warm start, initial posture) are names to be resolved at run time through the hooks.
 * Units: SI (s, m, rad, N); sigma is stored in the coordinate's unit (rad or m), the job gives
 * degrees for angles.
 */
#ifndef LO_JOB_H
#define LO_JOB_H

#include <jansson.h>

#include "base_model.h"
#include "ipopt_adapter.h"
#include "lo_option.h"
#include "model.h"
#include "process.h"
#include "runner.h"
#include "tracking.h"

#define LO_JOB_REF_MAX 65 /* bytes of a referenced job id incl. NUL */
#define LO_JOB_MAX_SWEEP                                                                           \
    256                /* absolute cap on sweep weights (the limit in lo_job_limits rules)         \
                        */
#define LO_JOB_NBODY 9 /* the body coordinates: trunk x, y, tilt, hip/knee/ankle r, l */

/* Where a warm start or an initial posture comes from. */
enum lo_job_source {
    LO_SRC_NONE = 0, /* none */
    LO_SRC_JOB,      /* {"job": "<id>"}: an earlier job's result, through hooks->resolve_result */
    LO_SRC_RESULT,   /* {"result": {...}}: a result document inlined in the job */
    LO_SRC_Q,        /* {"q": [25]}: a posture given in numbers (initial posture only) */
    LO_SRC_WARM      /* the warm start's result (initial posture's default when a warm start is
                        given), or for later stages of a study/sweep the first stage's result */
};

/* How eq. 10 is read. The paper prints J_acl as the bare integral over the window, while J1 and
 * J2 (eqs. 4-5) are means over time, and it chose c = 1000 N "such that the terms in the
 * objective function are of the same order": that holds for the mean over the 50 ms window
 * (0.16 against J_ref ~ 1.4 with the paper's forces), not for the integral (~0.008). */
enum lo_acl_form {
    LO_ACL_MEAN = 0,    /* (1/Delta t) integral_{tc}^{tc+Delta t} 1/2 ((F_R/c)^2 + (F_L/c)^2) dt */
    LO_ACL_INTEGRAL = 1 /* integral_{tc}^{tc+Delta t} ..., eq. 10 as printed */
};

/* The flat settings of a job: one field per row of the table in job.c. */
typedef struct lo_job_settings {
    double w_tracking;       /* weight of J1 (eq. 4) [-] */
    double w_effort;         /* w_mus of J2 (eq. 5) [-] */
    double w_acl;            /* w of J_acl (eq. 9) [-] */
    double w_reg;            /* weight of the regularisation [-] */
    int reg_kind;            /* enum lo_reg_kind: LO_REG_DU (excitation changes) or LO_REG_XDOT */
    double acl_c;            /* c of eq. 10 [N] */
    double acl_window_s;     /* Delta t of eq. 10 [s] */
    int acl_form;            /* enum lo_acl_form: J_acl as the window mean (default) or integral */
    double touchdown_s;      /* t_c of eq. 10, in the data's time [s] */
    int initial_hip;         /* eq. 3c on (1) or off (0) */
    int initial_ski;         /* ski joints straight and at rest at the first node (1) or free (0) */
    int initial_muscle_envelope; /* node 0's contraction rows' envelope (core/ocp.h) on (1) or off (0) */
    double t0, t1;           /* grid ends [s] */
    int nodes;               /* grid nodes [-] */
    int scheme;              /* enum lo_ocp_scheme */
    double touchdown_refine; /* node density factor around touchdown [-], 1 = uniform */
    double refine_before_s;  /* the dense window starts this long before touchdown [s] */
    double refine_after_s;   /* ... and ends this long after it, at least the ACL window [s] */
    double guess_activation; /* activations and excitations of the data guess [-] */
    double guess_smoothing_s; /* kernel width of the data smoothing for the guess [s], 0: spline */
} lo_job_settings;

/* The factor that turns the integral of eq. 10 into the job's J_acl (enum lo_acl_form):
 * 1/window_s for the mean, 1 for the integral. */
double lo_job_acl_factor(const lo_job_settings *s);

struct lo_job {
    int process; /* enum lo_process_id (process.h) */
    lo_job_settings s;
    lo_solver_options solver; /* IPOPT options (ipopt_adapter.h), validated */
    json_t *model;            /* model-file overrides (new reference) or NULL */
    lo_tracking *tracking;    /* owned; NULL for selftest */
    double sigma[LO_NQ];      /* per coordinate, in its unit (rad, m); 0: not tracked */
    int warm_kind;            /* enum lo_job_source: NONE, JOB or RESULT */
    char warm_job[LO_JOB_REF_MAX];
    json_t *warm_result; /* LO_SRC_RESULT: new reference */
    int posture_kind;    /* enum lo_job_source: NONE, JOB, Q or WARM */
    char posture_job[LO_JOB_REF_MAX];
    double posture_q[LO_NQ]; /* LO_SRC_Q [m, rad] */
    int nsweep;              /* weights of the stages: sweep's list; study: 0 and w_acl */
    double sweep[LO_JOB_MAX_SWEEP];
    const char *refs[3]; /* NULL-terminated, pointing into warm_job / posture_job */
    json_t *options;     /* the job's inputs without bulky data, for provenance (new) */
};

/* The table (static) and its length. */
const lo_option *lo_job_setting_table(int *count);
/* A setting's default in a process (weights.acl is 0 in track, the table's default elsewhere). */
double lo_job_setting_default(const lo_option *si, int process);
/* A setting's effective maximum under the caller's limits (grid.nodes <= lim->max_nodes). */
double lo_job_setting_max(const lo_option *si, const lo_job_limits *lim);
/* A solver option's effective maximum under the caller's limits (max_iter, max_wall_s). */
double lo_job_solver_max(const lo_option *oi, const lo_job_limits *lim);

/* The default sigma of coordinate i in its unit (rad or m), 0 if not tracked by default. */
double lo_job_default_sigma(int i);

/* The nine body coordinates, in the paper's order. */
extern const int lo_job_body_coords[LO_JOB_NBODY];

#endif
