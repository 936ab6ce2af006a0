/*
 * model_params.h: every number of the skier model in one flat description (DESIGN.md section 3).
 *
 * lo_model_params holds the body (mass, height and the gait2d/Winter reference segments that are
 * scaled by them), the boot, binding and skis, the snow, the passive joint limits, the boot's
 * ankle moment, the 16 Hill muscles and their shared constants, the knee model's data, gravity
 * and the slope. All values are SI (m, kg, s, rad, N, N m); each field says its unit. The
 * defaults (lo_model_params_default) are the skier of Heinrich et al. (2020) as far as the paper
 * and its cited sources give it (docs/PARAMETERS.md: each value's source); every value that is
 * an engineering estimate is flagged as one in the parameter table (model_params.c), which
 * is the single list that drives the JSON loader (api/model_json.c), the range checks
 * (lo_model_params_validate) and `landopt model describe`.
 *
 * Segment data are stored as the reference values of gait2d for a 75 kg, 1.80 m person and scaled
 * by body mass M and height H with gait2d's rules (masses x M/75, lengths and centres of mass x
 * H/1.8, inertias x (M/75)(H/1.8)^2) by lo_model_segment_geom; the equipment (boot, binding, ski)
 * is not scaled.
 */
#ifndef LO_MODEL_PARAMS_H
#define LO_MODEL_PARAMS_H

#include "knee_params.h"
#include "lo_error.h"
#include "lo_option.h"

#include <stddef.h>

#define LO_PARAM_NMUS      16 /* = LO_NMUS of model.h */
#define LO_PARAM_NSKISEG   9  /* = LO_NSKISEG */
#define LO_PARAM_NSKIJOINT 8  /* = LO_NSKIJOINT */
#define LO_PARAM_MIDSEG    4  /* index (0 = tail) of the ski segment fixed under the boot */

/* One Hill-type muscle (Gerritsen et al. 1996 via gait2d, docs/PARAMETERS.md section 9). */
typedef struct lo_muscle_params {
    double fmax;     /* maximal isometric force [N] */
    double lceopt;   /* optimal fibre length [m] */
    double width;    /* force-length width [Lceopt] */
    double peeslack; /* PEE slack length [Lceopt] */
    double seeslack; /* SEE (tendon) slack length [m] */
    double l0;       /* muscle-tendon length at all angles zero [m] */
    double arm[3];   /* moment arms at hip, knee, ankle of the muscle's own side [m]:
                        Lm = l0 - sum_j arm[j] * angle_j (gait2d, docs/PARAMETERS.md 9) */
} lo_muscle_params;

/* Constants shared by all muscles (implicit gait2d, docs/PARAMETERS.md section 10). */
typedef struct lo_muscle_shared {
    double kpee;    /* PEE quadratic stiffness [Fmax/Lceopt^2] */
    double umax;    /* SEE strain at Fmax [-]; kSEE = 1/(umax seeslack)^2 [Fmax/m^2] */
    double vmax;    /* maximal shortening velocity [Lceopt/s] */
    double tact;    /* activation time constant [s] */
    double tdeact;  /* deactivation time constant [s] */
    double arel;    /* Hill's a/Fmax (force-velocity curvature) [-] */
    double gmax;    /* maximal eccentric force [Fmax] */
    double damping; /* contractile-element damping [Fmax s/Lceopt] */
    double see_lin; /* linear SEE stiffness, also below slack [Fmax/m] (gait2d code: 0.01) */
    double pee_lin; /* linear PEE stiffness, also below slack, per metre of fibre length
                       [Fmax/m] (gait2d code: 0.01) */
} lo_muscle_shared;

/* A rigid segment, in its own frame (origin at the proximal joint, y along the long axis). */
typedef struct lo_segment_geom {
    double mass;    /* [kg] */
    double inertia; /* about the centre of mass [kg m^2] */
    double cm[2];   /* centre of mass in the segment frame [m] */
    double length;  /* proximal to distal joint [m] (trunk: hip to shoulder; foot: foot length) */
} lo_segment_geom;

enum lo_segment_kind { LO_SEG_TRUNK = 0, LO_SEG_THIGH, LO_SEG_SHANK, LO_SEG_FOOT, LO_NSEGKIND };

/* Passive joint-range limit (gait2d MAN eq. 1):
 * M = -k [f+(phi - max; phi0) - f+(min - phi; phi0)] - b phidot, f+(x; x0) = (x + sqrt(x^2 +
 * x0^2))/2. */
typedef struct lo_joint_limit {
    double min;  /* lower end of the free range [rad] */
    double max;  /* upper end of the free range [rad] */
    double k;    /* stiffness beyond the range [N m/rad] */
    double phi0; /* soft-plus smoothing width [rad] */
    double b;    /* viscous damping [N m s/rad] */
} lo_joint_limit;

/* The ski boot's passive ankle moment with smooth hysteresis (Eberle et al. 2017 shape; numbers
 * docs/PARAMETERS.md section 8, estimates). phi = ankle_angle (dorsiflexion
 * positive). See passive.h for the equations. */
typedef struct lo_boot_params {
    double neutral;      /* built-in forward lean: ankle angle where forward loading starts [rad] */
    double k_forward;    /* forward (dorsiflexion) loading stiffness [N m/rad] */
    double k_rear;       /* rear (plantarflexion) stiffness beyond the free play [N m/rad] */
    double free_play;    /* free play behind the neutral angle before the rear spoiler [rad] */
    double unload_ratio; /* unloading / loading moment at the same angle, fast motion [-] */
    double omega0;       /* angular-velocity scale of the loading/unloading blend [rad/s] */
    double smooth;       /* soft-plus smoothing width of both branches [rad] */
    double damping;      /* additional linear damping [N m s/rad] */
} lo_boot_params;

/* Snow under one ski segment (Heinrich et al. 2014 idea, gait2d smoothing; docs/PARAMETERS.md
 * section 6). See snow.h for the equations. */
typedef struct lo_snow_params {
    double stiffness;     /* normal stiffness per segment [N/m] */
    double damping;       /* Hunt-Crossley damping coefficient [s/m] */
    double damping_speed; /* speed scale at which the rate factor saturates [m/s]: the factor
                             is 1 + damping damping_speed tanh(-vy/damping_speed) */
    double y0;            /* soft-plus smoothing of the penetration [m] */
    double k_lin;         /* small bidirectional linear term (gait2d's "- y") [N/m] */
    double mu;            /* Coulomb friction coefficient ski-snow [-] */
    double v0;            /* velocity scale of the smoothed sign of sliding, tanh(vx/v0) [m/s] */
} lo_snow_params;

/* Equipment carried on each foot, in the foot frame (origin at the ankle). */
typedef struct lo_boot_mass {
    double mass;    /* [kg] */
    double cm[2];   /* [m] in the foot frame */
    double inertia; /* about its own cm [kg m^2] */
} lo_boot_mass;

typedef struct lo_ski_params {
    double length;                      /* nominal ski length [m]; segment = length/9 */
    double seg_mass[LO_PARAM_NSKISEG];  /* mass per segment, tail to tip [kg] */
    double joint_k[LO_PARAM_NSKIJOINT]; /* bending spring per joint, tail to tip [N m/rad] */
    double damping_time;                /* c_i = damping_time * k_i [s] */
    double base_y;                      /* ski base (running surface) in the foot frame [m]
                                           (negative: below the ankle) */
    double center_x;                    /* ski midpoint (centre of the middle segment) in
                                           the foot frame [m] */
    double cm_y;                        /* ski segments' centre of mass above the base line [m] */
} lo_ski_params;

typedef struct lo_model_params {
    double body_mass;                    /* skier without equipment [kg] */
    double body_height;                  /* [m] */
    lo_segment_geom segref[LO_NSEGKIND]; /* gait2d reference segments for 75 kg, 1.80 m */
    lo_boot_mass boot;                   /* boot, on each foot */
    lo_boot_mass binding;                /* binding + race plate, on each foot */
    lo_ski_params ski;
    lo_snow_params snow;
    lo_joint_limit hip_limit, knee_limit; /* the ankle's restraint is the boot (boot_moment) */
    lo_boot_params boot_moment;
    lo_muscle_params muscles[LO_PARAM_NMUS]; /* order of enum lo_muscle (model.h) */
    lo_muscle_shared muscle_shared;
    lo_knee_params knee; /* owned by the knee model (knee.c, api/knee_json.c) */
    double gravity;      /* [m/s^2] */
    double slope;        /* landing-slope inclination to the horizontal [rad] */
} lo_model_params;

/* Fills p with the compiled-in default skier. */
void lo_model_params_default(lo_model_params *p);

/* Checks every value against its range in the parameter table and the cross-field rules
 * (joint-limit min < max, Tact <= Tdeact, ...). Returns 0 or LO_EINVAL with err->pointer naming
 * the field as a JSON pointer ("/snow/stiffness") and err->text giving the allowed range and
 * unit. */
int lo_model_params_validate(const lo_model_params *p, lo_error *err);

/* Segment geometry after scaling by body mass and height (gait2d rules), without equipment. */
void lo_model_segment_geom(const lo_model_params *p, enum lo_segment_kind k, lo_segment_geom *out);

/* Ski segment i (0 = tail .. 8 = tip, 4 = the middle one under the boot) in a frame with its
 * origin at the segment's tail-side end on the base line and x towards the tip: mass, inertia of
 * a thin rod m l^2/12 about the CM, cm = (l/2, cm_y), length l = ski length / 9. */
void lo_model_ski_segment_geom(const lo_model_params *p, int i, lo_segment_geom *out);

/* The composite foot body in the foot frame (origin at the ankle): scaled foot + boot + binding +
 * middle ski segment (centred at (center_x, base_y + cm_y)); inertia about the composite CM,
 * length = the scaled foot length. */
void lo_model_foot_body_geom(const lo_model_params *p, lo_segment_geom *out);

/* Damping of ski joint j (0..7): damping_time * joint_k[j] [N m s/rad]. */
double lo_model_ski_joint_damping(const lo_model_params *p, int j);

/* Body weight used for reporting (BW): body_mass * gravity [N]; equipment excluded. */
double lo_model_params_body_weight(const lo_model_params *p);

/* Total mass incl. both boots, bindings and skis [kg]. */
double lo_model_params_total_mass(const lo_model_params *p);

/* ---- The parameter table ---------------------------------------------------------------- */

#define LO_PARAM_NAME_MAX  64
#define LO_PARAM_ARRAY_MAX 16 /* longest array entry of the table */

/* One scalar or fixed-length array of lo_model_params, as seen by JSON and `describe`: a row of
 * the table (model_params.c, lo_option rows with their defaults) expanded per muscle. */
typedef struct lo_param_info {
    char name[LO_PARAM_NAME_MAX]; /* dotted path: "snow.stiffness", "muscles.vasti_r.fmax" */
    const lo_option *row;         /* the table row (per-muscle rows: the field's one row) */
    lo_option_type type;          /* LO_OPT_DOUBLE or LO_OPT_ARRAY */
    int n;                        /* 1, or the array length */
    size_t offset;                /* byte offset of the (first) double in lo_model_params */
    double min, max;              /* allowed range of each value (inclusive) */
    const char *unit;             /* "N/m", "rad", "-", ... */
    const char *provenance;
    int is_estimate; /* 1: engineering estimate [E] (docs/PARAMETERS.md section 0) */
    const char *doc;
} lo_param_info;

/* Number of entries of the (expanded) table; per-muscle entries count once per muscle. */
int lo_model_params_count(void);
/* Entry i (0..count-1) into *out; returns 0 or LO_ENOTFOUND. */
int lo_model_params_info(int i, lo_param_info *out);
/* Index of the entry named name ("snow.stiffness"), or -1. */
int lo_model_params_find(const char *name);
/* Pointer to the first double of entry info within p. */
double *lo_model_params_value(lo_model_params *p, const lo_param_info *info);
const double *lo_model_params_cvalue(const lo_model_params *p, const lo_param_info *info);

/* The row of entry info as one of lo_model_params (its dotted name, its offset in the struct; a
 * per-muscle row for that muscle), for lo_option_set / lo_option_check. row->name points into
 * info. */
void lo_model_params_row(const lo_param_info *info, lo_option *row);

/* Writes a stable hash of all values (table entries and the knee data) as 16 hex digits + NUL
 * into hex (FNV-1a 64 over the IEEE-754 bytes, little-endian order). */
void lo_model_params_hash(const lo_model_params *p, char hex[17]);

/* Calls fn(info, ctx) for every table entry flagged as an estimate; for result provenance. */
void lo_model_params_estimates(void (*fn)(const lo_param_info *info, void *ctx), void *ctx);

#endif
