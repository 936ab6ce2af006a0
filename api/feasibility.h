/*
 * feasibility.h: can the skier model perform what the tracking data ask? A check of the data
 * alone, before any solve, in the model's own geometry (core/model.h forward kinematics).
 *
 * The tracked signals (trunk_tx, trunk_ty, trunk_tilt, hip/knee/ankle of both legs) fix the
 * skeleton; the skis are taken straight (ski joints at 0), since the data say nothing of them.
 * At every sample inside [t0, t1] (and on a 1 ms grid between samples) the check computes the
 * height above the snow of the lowest contact point of each ski (the 9 segment midpoints), and
 * from the trunk_ty spline the hip's acceleration normal to the slope. It reports:
 *   - contact: the first time each ski's lowest point reaches the snow (y <= contact_tol), and
 *     its normal speed then (how hard the data land);
 *   - penetration: the deepest the data push the ski's segment under the boot into the snow
 *     (that segment is part of the foot, so ski bending cannot lift it; y < -penetration_tol
 *     means the leg is longer than the data's hip height allows: the data cannot be performed
 *     without compressing the lumped contact that far);
 *   - floating: the largest hip deceleration normal to the slope beyond gravity's normal
 *     component (a_n + g cos(slope) > brake_tol) at a time when no ski point is within
 *     float_tol of the snow: the data brake the body with nothing to brake against (the case of
 *     a hip that the data hold higher than the legs reach; Heinrich et al. 2020 land on the snow
 *     from the first contact);
 * and a verdict: ok when neither penetration nor floating exceed their tolerances.
 *
 * Tolerances (lo_feasibility_defaults, from the model): contact 2 mm; penetration the depth at
 * which one flat, evenly sunk ski carries 15 BW, about twice the paper's peak: 15 BW / (9
 * snow.stiffness), 185 mm at the default 7e3 N/m per segment (the model's own reference landing
 * pushes the right boot's segment 124 mm deep at its 7.3 BW peak, its centre of pressure 14 cm
 * ahead of the ankle; data asking more are longer-legged than the model); floating 5 mm of
 * clearance and 1 g of unexplained deceleration (a spline through measured data carries
 * acceleration noise).
 * Units: SI (m, s, m/s, m/s^2).
 */
#ifndef LO_FEASIBILITY_H
#define LO_FEASIBILITY_H

#include "lo_error.h"
#include "model.h"
#include "tracking.h"

typedef struct lo_feasibility_tol {
    double contact_tol;     /* a point this close to the snow counts as touching [m] */
    double penetration_tol; /* deepest straight-ski penetration the data may ask [m] */
    double float_tol;       /* clearance above which a ski cannot brake the body [m] */
    double brake_tol;       /* unexplained normal deceleration allowed while floating [m/s^2] */
} lo_feasibility_tol;

void lo_feasibility_defaults(const lo_model *m, lo_feasibility_tol *tol);

typedef struct lo_feasibility {
    int ok;                      /* 1: neither penetration nor floating beyond tolerance */
    double contact_t[2];         /* first time each ski (0 right, 1 left) touches [s]; NAN: never */
    double contact_speed[2];     /* that ski's lowest point's speed into the snow then [m/s] */
    double max_penetration;      /* deepest point under a boot below the snow [m] (>= 0) */
    double max_penetration_t;    /* its time [s] */
    int max_penetration_side;    /* 0 right, 1 left */
    double max_float_brake;      /* largest unexplained normal deceleration while floating [m/s^2] */
    double max_float_brake_t;    /* its time [s] */
    double max_float_clearance;  /* lowest ski clearance at that time [m] */
    char message[512];           /* a sentence a user can act on (empty when ok) */
} lo_feasibility;

/* Checks tr (borrowed; needs the 9 tracked signals, else LO_ENOTFOUND) on [t0, t1] in model m's
 * geometry (borrowed; its work arrays are used, so not while m is solving elsewhere). tol may
 * be NULL (defaults). Returns 0 and fills *out; a verdict of "not ok" is not an error. */
int lo_feasibility_check(lo_model *m, const lo_tracking *tr, double t0, double t1,
                         const lo_feasibility_tol *tol, lo_feasibility *out, lo_error *err);

#endif
