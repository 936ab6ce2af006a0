/*
 * result.h: the result document (api/FORMATS.md, "Result"): its summary, its trajectory (for
 * warm starts), and its writers in JSON, CSV and OpenSim 4 files. Functions here work on a stored
 * result JSON alone, so the daemon can serve GET /jobs/{id}/results?format=csv|sto from the
 * store without the model (?format=csv|sto|controls|mot|derived).
 *
 * A single-solve result has "time", "series" and "units" at the top. A multi-solve result
 * (study, sweep) has "stages": [single results, each with "name" and "weight"] on one shared
 * grid; the CSV writer then emits one column per stage and series, named "<stage>:<series>".
 *
 * CSV: first line "time,<series names in document order>", second line the units
 * ("s,m,rad,..."), then one row per node, numbers with 10 significant digits ("nan" where a value
 * is null). The reader of tracking data (tracking.h) accepts that second line as its units row.
 * OpenSim 4 files of one solve (opensim_sto.c, FORMATS.md "OpenSim files"): "sto" (alias
 * "states") the states with OpenSim state paths, "controls" the excitations, "mot" (alias
 * "motion") the coordinates in degrees for the GUI, "derived" the loads and other series with
 * their unit in the label. A multi-stage result gives one stage (the last unless named).
 */
#ifndef LO_RESULT_H
#define LO_RESULT_H

#include <jansson.h>
#include <stddef.h>

#include "lo_error.h"

enum lo_result_format {
    LO_FMT_JSON = 0,
    LO_FMT_CSV = 1,
    LO_FMT_STO = 2, /* OpenSim states */
    LO_FMT_CONTROLS = 3,
    LO_FMT_MOT = 4,
    LO_FMT_DERIVED = 5
};

/* "json" | "csv" | "sto" | "states" | "controls" | "mot" | "motion" | "derived" -> enum
 * lo_result_format, or -1. */
int lo_result_format_parse(const char *name);
/* MIME type of a format ("application/json", "text/csv", "text/plain"). Static string. */
const char *lo_result_content_type(int format);
/* The file-name ending of a format: ".json", ".csv", ".sto", "_controls.sto", ".mot",
 * "_derived.sto". Static string. */
const char *lo_result_file_suffix(int format);

/* Renders result (borrowed) in a format into *text (malloc'd, NUL-terminated, caller frees) of
 * *len bytes. Returns 0, LO_EINVAL when the document lacks "time"/"series" or they disagree in
 * length (err->pointer names the member), LO_ENOMEM. */
int lo_result_emit(const json_t *result, int format, char **text, size_t *len, lo_error *err);
/* The same with the stage of a multi-stage result named (NULL: the last) for the OpenSim
 * formats; LO_EINVAL naming the stages when there is no such stage. */
int lo_result_emit_stage(const json_t *result, int format, const char *stage, char **text,
                         size_t *len, lo_error *err);
/* The same into a file (path "-" = stdout). LO_EIO when it cannot be written. */
int lo_result_write_file(const json_t *result, int format, const char *path, lo_error *err);
/* The four OpenSim files of one solve (stage: of a multi-stage result, NULL = the last):
 * <base>.sto, <base>_controls.sto, <base>.mot, <base>_derived.sto (a .sto/.mot ending of base is
 * dropped first). Returns 0, LO_EINVAL, LO_EIO. */
int lo_result_write_opensim(const json_t *result, const char *stage, const char *base,
                            lo_error *err);

/* Nonzero for the result statuses of a converged solve: "optimal" and "acceptable" (the one
 * predicate the CLI's exit codes, the daemon's job states and the runner's stage rule use). */
int lo_result_status_ok(const char *status);

/* Computes the "summary" of a single-solve result from its series (replacing any) and returns
 * 0; fields whose series are missing are left out. Peaks are node values over the nodes after
 * the first: the first node's fibre lengths and rates are tied to the dynamics by no collocation
 * interval (backward Euler constrains nodes 1..N-1), so the muscle forces and the knee loads
 * derived from them mean nothing there (LO_RESULT_PEAK_FROM). rmsd: root mean
 * square over time (lo_result_rmsd_over_time) of q/<c> - data/<c>, in deg for angles
 * ("rmsd_deg") and m for positions ("rmsd_m"), for the coordinates of the result's "tracked"
 * object (all with data if absent). The
 * touchdown the solution shows: the first time the total snow normal force exceeds
 * LO_RESULT_TOUCHDOWN_BW (linear interpolation between nodes). */
#define LO_RESULT_TOUCHDOWN_BW 0.1
#define LO_RESULT_PEAK_FROM    1 /* the first node a peak is looked for at */
int lo_result_summarize(json_t *result, lo_error *err);

/* Root mean square over time of a - b (b NULL: of a) for series sampled at the node times
 * `time` [s]: sqrt(integral e^2 dt / duration) by the trapezoidal rule, intervals with a
 * non-finite end left out of both integrals; NaN when none is left or the lengths differ. The
 * paper's RMSDs are over its simulation time; on landopt's default grid, 4x denser through the
 * impact, a mean over the nodes would count those 3 ms steps four times. */
double lo_result_rmsd_over_time(const json_t *time, const json_t *a, const json_t *b);

/* A trajectory read back from a result document, for warm starts and initial postures: n node
 * times and, per node, nx states (names lo_state_name: "q/<coord>", ...) and nu controls
 * ("u/<muscle>"), row-major. A multi-solve result gives its last stage. */
#define LO_RESULT_MAX_INITIAL_ROWS 128
typedef struct lo_result_traj {
    int n, nx, nu;
    double *t; /* [n] [s] */
    double *x; /* [n * nx] */
    double *u; /* [n * nu] */
    /* the solve's final multipliers when the result has them ("multipliers": api/FORMATS.md),
     * else NULL: lambda[ncon] of the constraint rows in the units `rows` names (the solver's
     * constraint_scaling), zl, zu[nvar] of the bounds, of the collocation `scheme`; for
     * continuing a solution on the same grid */
    int ncon, nvar;
    char rows[16], scheme[24];
    double *lambda, *zl, *zu;
    /* the DAE rows with node 0's envelope (core/ocp.h, "Node 0"), whose multipliers are the last
     * 2 n_initial_rows of lambda (lower points, then upper); -1 when the result does not say
     * (multipliers.initial_envelope_rows absent: written before that layout, its lambda must not
     * be handed to a problem that has them) */
    int n_initial_rows;
    int initial_rows[LO_RESULT_MAX_INITIAL_ROWS];
} lo_result_traj;

/* Reads the skier's 82 states and 16 controls from result (borrowed), and its multipliers when
 * it has well-formed ones (none is not an error). pointer: where the result sits (for errors).
 * Returns 0, LO_EINVAL (missing or malformed series, non-finite values, times not increasing). */
int lo_result_read_trajectory(const json_t *result, const char *pointer, lo_result_traj *out,
                              lo_error *err);
/* Linear interpolation of the trajectory at time t (held at the ends): x[nx], u[nu]. */
void lo_result_traj_eval(const lo_result_traj *tr, double t, double *x, double *u);
void lo_result_traj_cleanup(lo_result_traj *tr); /* safe on a zeroed struct */

#endif
