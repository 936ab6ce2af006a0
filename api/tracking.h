/*
 * tracking.h: the measured motion a job tracks (the q_i,data(t) of Heinrich et al. 2020, eq. 4),
 * read from the job's "inputs/tracking" member and resampled onto the collocation grid.
 *
 * Sources (api/FORMATS.md, "Tracking data"):
 *   {"reference": "reference_landing"}   the bundled file data/<name>.csv
 *   {"format": "csv"|"mot"|"json", "content": "<text>"}   a file's text inlined in the job
 *   {"time": [..], "signals": {"<coord>": [..]}, "angle_unit": "deg"|"rad"}   inline arrays
 * Optional in every form: "interpolation": "cubic" (default) | "linear".
 *
 * Signals are named as the model's coordinates (lo_coord_name: trunk_tx, trunk_ty, trunk_tilt,
 * hip_flexion_r, knee_angle_r, ankle_angle_r, ..., ski_r_joint1 ..), in the model's signs; OpenSim
 * .mot files may use pelvis_tx/pelvis_ty/pelvis_tilt for the trunk's three, and columns of
 * gait2392 coordinates a sagittal model does not have are ignored. A landopt result written as
 * CSV or .sto is tracking data too: its "q/<coord>" columns are read, its other series (names with
 * a '/') are ignored. Angles are stored in rad,
 * positions in m, times in s. Any sampling rate, uniform or not; times must strictly increase.
 *
 * Resampling: a natural cubic spline through the samples of each signal (C2; its exact derivative
 * gives the initial guess for qdot), or piecewise linear interpolation (with the slope of the
 * interval as derivative). The spline's second derivatives are computed once when the data are
 * read, so evaluation never allocates.
 *
 * Errors carry a JSON pointer into the job: for inline arrays the offending element
 * ("/inputs/tracking/signals/knee_angle_r/17"), for file content the "content" member with the
 * line (1-based) and column named in the sentence.
 */
#ifndef LO_TRACKING_H
#define LO_TRACKING_H

#include <jansson.h>
#include <stdint.h>

#include "lo_error.h"
#include "model.h"

#define LO_TRACKING_MIN_SAMPLES 4   /* a cubic spline and a derivative need a few */
#define LO_TRACKING_MAX_COLUMNS 256 /* columns of a CSV or .mot file */

enum lo_interp { LO_INTERP_CUBIC = 0, LO_INTERP_LINEAR = 1 };

typedef struct lo_tracking {
    int n;             /* samples */
    double *t;         /* [n] sample times [s], strictly increasing */
    double *v[LO_NQ];  /* [n] signal of coordinate i in SI (m or rad), NULL when absent */
    double *m2[LO_NQ]; /* [n] spline second derivatives [unit/s^2] (cubic only) */
    int interp;        /* enum lo_interp */
    char origin[80];   /* "reference:reference_landing", "csv", "mot", "json", "arrays" */
    uint64_t hash;     /* FNV-1a of the times and values, for provenance */
} lo_tracking;

/* Reads the tracking member of a job. tracking is borrowed; pointer is its JSON pointer in the
 * job ("/inputs/tracking"); max_samples and max_bytes are the hard limits (samples per signal,
 * bytes of inline content or of a reference file). On success *out is new (lo_tracking_destroy). */
int lo_tracking_from_json(const json_t *tracking, const char *pointer, int max_samples,
                          long max_bytes, lo_tracking **out, lo_error *err);

/* Parsers of one file's text (len bytes, need not be NUL-terminated). angle_unit_deg: whether
 * angles are in degrees when the file does not say (CSV without a units row). pointer: where the
 * text sits in the job (error pointer). */
int lo_tracking_parse_csv(const char *text, size_t len, int angle_unit_deg, const char *pointer,
                          int max_samples, lo_tracking **out, lo_error *err);
int lo_tracking_parse_mot(const char *text, size_t len, const char *pointer, int max_samples,
                          lo_tracking **out, lo_error *err);

void lo_tracking_destroy(lo_tracking *tr);

/* Checks that coordinates need[0..nneed-1] are present and that [t0, t1] lies within the data's
 * time range. pointer names the tracking member for the error. */
int lo_tracking_check(const lo_tracking *tr, const int *need, int nneed, double t0, double t1,
                      const char *pointer, lo_error *err);

/* Value and time derivative of coordinate i at time t (t inside the data's range; outside, the
 * end value is held with zero slope). Returns 0, LO_ENOTFOUND when the signal is absent. */
int lo_tracking_eval(const lo_tracking *tr, int i, double t, double *value, double *deriv);

/* A smoothed value and derivative of coordinate i at time t: Gaussian-weighted local linear
 * regression over the samples (kernel standard deviation width_s [s], samples within 4 widths),
 * the intercept being the value and the slope the derivative. Measured data carry noise that an
 * interpolating spline passes on, amplified, to its derivative; this is for initial guesses.
 * Returns 0, LO_ENOTFOUND when the signal is absent. Never allocates. */
int lo_tracking_smooth_eval(const lo_tracking *tr, int i, double t, double width_s, double *value,
                            double *deriv);

/* The data directory of reference files: $LANDOPT_DATA_DIR, else the source tree's data/.
 * Static string. */
const char *lo_tracking_data_dir(void);

#endif
