/*
 * job.c: parsing and validation of a job document (api/FORMATS.md, "Job"; runner.h).
 *
 * Everything a job says is checked here, before it is queued, so a solve never starts on input
 * that could have been refused: JSON types, ranges from one settings table (below), array
 * lengths, unknown members (refused, so a misspelt field never passes silently), the consistency
 * of the time grid and the ACL window, the tracking data (read, checked and splined here), and
 * the caller's hard limits (lo_job_limits). Every error carries a JSON pointer into the job and a
 * sentence that says what is allowed. The process a job names is parsed once, into enum
 * lo_process_id (process.h); the base model its overrides apply to lives in base_model.c; the
 * descriptions of the processes, generated from this file's settings table, in process.c.
 *
 * Defaults are the paper's settings (Heinrich et al. 2020): the nine tracked signals of eq. 4
 * (trunk_tx, trunk_ty, trunk_tilt; hip, knee and ankle of both legs), w_mus = 10 (eq. 5), the
 * ACL term of eq. 10 with c = 1000 N over the first 50 ms after touchdown and w = 1 in
 * minimize_acl (eq. 9), the grid t0 = -0.1 s .. t1 = 0.27 s with touchdown at 0, eq. 3c (initial
 * hip position = data) on. The sigmas of eq. 4 are not printed in the paper: the defaults (5 deg
 * for angles, the upper end of the measurement noise the paper reports, 2 cm for the trunk
 * position) are estimates, and a job can change every one.
 *
 * Touchdown t_c: the job's acl.touchdown_s, in the data's time (default 0: the data put
 * touchdown at t = 0). The result also reports the touchdown the solution shows (first node
 * where the total snow normal force exceeds 0.1 BW, result.c), so a user can check the two agree.
 */
#include "job.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ocp.h"
#include "option_json.h"
#include "result.h"

#define LO_PI 3.14159265358979323846

const int lo_job_body_coords[LO_JOB_NBODY] = {LO_Q_TRUNK_TX, LO_Q_TRUNK_TY, LO_Q_TRUNK_TILT,
                                              LO_Q_HIP_R,    LO_Q_KNEE_R,   LO_Q_ANKLE_R,
                                              LO_Q_HIP_L,    LO_Q_KNEE_L,   LO_Q_ANKLE_L};

void lo_job_limits_default(lo_job_limits *lim)
{
    *lim = (lo_job_limits){.max_nodes = LO_LIMIT_NODES,
                           .max_iter = LO_LIMIT_ITER,
                           .max_wall_s = LO_LIMIT_WALL_S,
                           .max_samples = LO_LIMIT_SAMPLES,
                           .max_sweep = LO_LIMIT_SWEEP,
                           .max_content_bytes = LO_LIMIT_CONTENT_BYTES};
}

#define OFF(f) offsetof(lo_job_settings, f)
#define ROW(g, n, t, f, d, mn, mx, ch, u, text)                                                     \
    {                                                                                              \
        .group = g, .name = n, .type = t, .offset = f, .def = d, .min = mn, .max = mx,        \
        .choices = ch, .unit = u, .doc = text                                                      \
    }
static const lo_option settings[] = {
    ROW("weights", "tracking", LO_OPT_DOUBLE, OFF(w_tracking), 1.0, 0, 1e6, NULL, "",
     "weight of the tracking term J1 (paper eq. 4)"),
    ROW("weights", "effort", LO_OPT_DOUBLE, OFF(w_effort), 10.0, 0, 1e6, NULL, "",
     "w_mus, weight of the effort term J2 = w_mus/(16 T) sum integral a^2 dt (eq. 5)"),
    ROW("weights", "acl", LO_OPT_DOUBLE, OFF(w_acl), 1.0, 0, 1e6, NULL, "",
     "w, weight of the ACL term J_acl (eq. 9); 0 in track, 1 by default in minimize_acl and "
     "study"),
    ROW("weights", "regularization", LO_OPT_DOUBLE, OFF(w_reg), 1e-4, 0, 1e6, NULL, "",
     "weight of the regularisation term of regularization_kind (not in the paper; keeps the "
     "problem well posed where activations do not depend on excitations)"),
    ROW("weights", "regularization_kind", LO_OPT_ENUM, OFF(reg_kind), 0, 0, 1, "du|xdot", "",
     "du: w/(16 (N-1)) sum of squared excitation changes between nodes; xdot: w/(82 T) integral "
     "of the squared state derivatives (helps when the dual infeasibility stalls)"),
    ROW("acl", "c", LO_OPT_DOUBLE, OFF(acl_c), 1000.0, 1.0, 1e6, NULL, "N",
     "normalising force c of eq. 10"),
    ROW("acl", "window_s", LO_OPT_DOUBLE, OFF(acl_window_s), 0.05, 1e-3, 1.0, NULL, "s",
     "length Delta t of the ACL window after touchdown (eq. 10)"),
    ROW("acl", "form", LO_OPT_ENUM, OFF(acl_form), 0, 0, 1, "mean|integral", "",
     "mean: J_acl is eq. 10's integral divided by window_s, a mean over time like J1 and J2 "
     "(the reading under which c = 1000 N makes the terms of the same order, as the paper says); "
     "integral: eq. 10 as printed (20x smaller at window_s = 0.05, so its w = 1 is mean's "
     "w = 0.05)"),
    ROW("acl", "touchdown_s", LO_OPT_DOUBLE, OFF(touchdown_s), 0.0, -10.0, 10.0, NULL, "s",
     "time of initial ground contact t_c in the data's time (the data put it at 0)"),
    ROW("constraints", "initial_hip", LO_OPT_BOOL, OFF(initial_hip), 1, 0, 1, NULL, "",
     "eq. 3c: the hip (trunk_tx, trunk_ty) at the first node equals the data"),
    ROW("constraints", "initial_ski", LO_OPT_BOOL, OFF(initial_ski), 1, 0, 1, NULL, "",
     "the ski joints are straight and at rest in bending (angles and rates 0) at the first "
     "node: the skis are unloaded in flight; without it the optimiser can start from folded, "
     "whipping skis"),
    ROW("constraints", "initial_muscle_envelope", LO_OPT_BOOL, OFF(initial_muscle_envelope), 0, 0,
     1, NULL, "",
     "node 0's muscle states within the force-velocity envelope (some fibre velocity in [-vmax, "
     "vmax] solves each contraction equation there; core/ocp.h, Node 0); without it node 0's "
     "fibre lengths are free and its muscle forces can be unphysical (60 kN in the default "
     "baseline), with it the default study's mesh check takes 227 iterations instead of 72 "
     "(data/STUDY.md)"),
    ROW("grid", "t0", LO_OPT_DOUBLE, OFF(t0), -0.1, -10.0, 10.0, NULL, "s", "first node time"),
    ROW("grid", "t1", LO_OPT_DOUBLE, OFF(t1), 0.27, -10.0, 10.0, NULL, "s", "last node time"),
    ROW("grid", "nodes", LO_OPT_INT, OFF(nodes), 60, 3, LO_OCP_MAX_NODES, NULL, "",
     "number of collocation nodes (the daemon's limit applies)"),
    ROW("grid", "scheme", LO_OPT_ENUM, OFF(scheme), 0, 0, 1, "backward_euler|midpoint", "",
     "collocation scheme"),
    ROW("grid", "touchdown_refine", LO_OPT_DOUBLE, OFF(touchdown_refine), 4.0, 1.0, 100.0, NULL, "",
     "node density factor in [t_c - refine_before_s, t_c + max(window_s, refine_after_s)] relative to the rest "
     "(1: uniform grid; the default 4 gives 3 ms steps through the impact and 12 ms outside on "
     "60 nodes, so that the skis' contact (period ~34 ms per segment) is resolved: `landopt "
     "study` checks it against twice the nodes)"),
    ROW("grid", "refine_before_s", LO_OPT_DOUBLE, OFF(refine_before_s), 0.01, 0.0, 1.0, NULL, "s",
     "how long before t_c the dense window of touchdown_refine begins (the model's own first "
     "snow contact may precede the data's t_c: summary.touchdown_detected_s)"),
    ROW("grid", "refine_after_s", LO_OPT_DOUBLE, OFF(refine_after_s), 0.1, 0.0, 1.0, NULL, "s",
     "how long after t_c the dense window ends (never before the ACL window, acl.window_s)"),
    ROW("guess", "activation", LO_OPT_DOUBLE, OFF(guess_activation), 0.05, 0.0, 1.0, NULL, "",
     "activations and excitations of the initial guess from the data (no warm start)"),
    ROW("guess", "smoothing_s", LO_OPT_DOUBLE, OFF(guess_smoothing_s), 0.01, 0.0, 0.1, NULL, "s",
     "width of the Gaussian kernel smoothing the data for the guess's q and qdot (local linear "
     "regression); 0: the interpolating spline and its derivative"),
};
#undef ROW
#undef OFF
static const int nsettings = (int)(sizeof settings / sizeof settings[0]);

const lo_option *lo_job_setting_table(int *count)
{
    if (count) *count = nsettings;
    return settings;
}

double lo_job_acl_factor(const lo_job_settings *s)
{
    return s->acl_form == LO_ACL_INTEGRAL ? 1.0 : 1.0 / s->acl_window_s;
}

double lo_job_default_sigma(int i)
{
    for (int k = 0; k < LO_JOB_NBODY; k++)
        if (lo_job_body_coords[k] == i)
            return (i == LO_Q_TRUNK_TX || i == LO_Q_TRUNK_TY) ? 0.02 : 5.0 * LO_PI / 180.0;
    return 0.0;
}

/* ---------------------------------------------------------------------------------- helpers */

static const char *ptr(char *buf, const char *a, const char *b, const char *c)
{
    snprintf(buf, LO_ERROR_POINTER_MAX, "/inputs%s%s%s%s%s", a ? "/" : "", a ? a : "", b ? "/" : "",
             b ? b : "", c ? c : "");
    return buf;
}

static void join_list(char *out, size_t size, const char *const *names, int n)
{
    out[0] = 0;
    for (int k = 0; k < n; k++) {
        strncat(out, k ? ", " : "", size - strlen(out) - 1);
        strncat(out, names[k], size - strlen(out) - 1);
    }
}

static int unknown_member(const json_t *obj, const char *const *allowed, int nallowed,
                          const char *pointer, const char *what, lo_error *err)
{
    const char *key;
    const json_t *v;
    json_object_foreach((json_t *)obj, key, v)
    {
        int ok = 0;
        for (int k = 0; k < nallowed && !ok; k++)
            ok = !strcmp(key, allowed[k]);
        if (!ok) {
            char list[400], p[LO_ERROR_POINTER_MAX];
            join_list(list, sizeof list, allowed, nallowed);
            snprintf(p, sizeof p, "%s/%s", pointer, key);
            return lo_error_set(err, LO_EINVAL, p, "unknown member '%.60s' of %s; allowed: %s", key,
                                what, list);
        }
    }
    return 0;
}

static int job_id_ok(const char *s)
{
    size_t n = s ? strlen(s) : 0;
    if (n == 0 || n >= LO_JOB_REF_MAX) return 0;
    for (size_t k = 0; k < n; k++)
        if (!isalnum((unsigned char)s[k]) && s[k] != '-' && s[k] != '_') return 0;
    return 1;
}

double lo_job_setting_default(const lo_option *si, int process)
{
    if (process == LO_PROC_TRACK && si->offset == offsetof(lo_job_settings, w_acl)) return 0.0;
    return si->def;
}

double lo_job_setting_max(const lo_option *si, const lo_job_limits *lim)
{
    if (si->offset == offsetof(lo_job_settings, nodes) && lim->max_nodes < si->max)
        return lim->max_nodes;
    return si->max;
}

double lo_job_solver_max(const lo_option *oi, const lo_job_limits *lim)
{
    if (oi->offset == offsetof(lo_solver_options, max_iter) && lim->max_iter < oi->max)
        return lim->max_iter;
    if (oi->offset == offsetof(lo_solver_options, max_wall_s) && lim->max_wall_s < oi->max)
        return lim->max_wall_s;
    return oi->max;
}

/* ----------------------------------------------------------------------- the settings groups */

static int parse_group(const json_t *inputs, const char *group, lo_job_settings *s,
                       const lo_job_limits *lim, lo_error *err)
{
    const json_t *obj = json_object_get(inputs, group);
    char p[LO_ERROR_POINTER_MAX];
    if (!obj) return 0;
    if (!json_is_object(obj))
        return lo_error_set(err, LO_EINVAL, ptr(p, group, NULL, NULL), "'%s' must be an object",
                            group);
    const char *names[16];
    int n = 0;
    for (int k = 0; k < nsettings; k++)
        if (!strcmp(settings[k].group, group)) names[n++] = settings[k].name;
    if (!strcmp(group, "constraints")) names[n++] = "initial_posture";
    int rc = unknown_member(obj, names, n, ptr(p, group, NULL, NULL), group, err);
    if (rc) return rc;
    for (int k = 0; k < nsettings; k++) {
        const lo_option *si = &settings[k];
        if (strcmp(si->group, group)) continue;
        const json_t *v = json_object_get(obj, si->name);
        if (!v) continue;
        if ((rc = lo_option_set_json(si, s, v, lo_job_setting_max(si, lim),
                                     ptr(p, group, si->name, NULL), err)))
            return rc;
    }
    return 0;
}

static int parse_solver(const json_t *inputs, lo_solver_options *o, const lo_job_limits *lim,
                        lo_error *err)
{
    lo_solver_options_default(o);
    if (o->max_wall_s > lim->max_wall_s) o->max_wall_s = lim->max_wall_s;
    if (o->max_iter > lim->max_iter) o->max_iter = lim->max_iter;
    const json_t *obj = json_object_get(inputs, "solver");
    char p[LO_ERROR_POINTER_MAX];
    if (!obj) return 0;
    if (!json_is_object(obj))
        return lo_error_set(err, LO_EINVAL, ptr(p, "solver", NULL, NULL),
                            "'solver' must be an object of IPOPT options");
    int n;
    const lo_option *tab = lo_solver_option_table(&n);
    const char *names[64];
    int nn = 0;
    for (int k = 0; k < n && nn < 64; k++)
        names[nn++] = tab[k].name;
    int rc = unknown_member(obj, names, nn, ptr(p, "solver", NULL, NULL), "solver", err);
    if (rc) return rc;
    for (int k = 0; k < n; k++) {
        const lo_option *oi = &tab[k];
        const json_t *v = json_object_get(obj, oi->name);
        if (!v) continue;
        if ((rc = lo_option_set_json(oi, o, v, lo_job_solver_max(oi, lim),
                                     ptr(p, "solver", oi->name, NULL), err)))
            return rc;
    }
    lo_error e2;
    if (lo_solver_options_validate(o, &e2)) {
        char p2[LO_ERROR_POINTER_MAX + 16];
        snprintf(p2, sizeof p2, "/inputs/solver%s", e2.pointer);
        return lo_error_set(err, LO_EINVAL, p2, "%s", e2.text);
    }
    return 0;
}

static int parse_sigma(const json_t *inputs, double *sigma, lo_error *err)
{
    for (int i = 0; i < LO_NQ; i++)
        sigma[i] = lo_job_default_sigma(i);
    const json_t *obj = json_object_get(inputs, "sigma");
    char p[LO_ERROR_POINTER_MAX];
    if (!obj) return 0;
    if (!json_is_object(obj))
        return lo_error_set(err, LO_EINVAL, ptr(p, "sigma", NULL, NULL),
                            "'sigma' must be an object: {\"<coordinate>\": sigma (deg for angles, "
                            "m for trunk_tx/ty) or null to stop tracking it}");
    /* {"reference": name}: the noise levels bundled with that data set, read by the process that
     * runs the job (api/tracking.h); members beside it override them */
    json_t *bundled = NULL;
    const json_t *ref = json_object_get(obj, "reference");
    if (ref) {
        ptr(p, "sigma", "reference", NULL);
        if (!json_is_string(ref))
            return lo_error_set(err, LO_EINVAL, p,
                                "'reference' names the data set whose noise levels are the "
                                "sigmas, e.g. \"reference_landing\"");
        int rc = lo_tracking_reference_sigma(json_string_value(ref), p, &bundled, err);
        if (rc) return rc;
    }
    const json_t *from[2] = {bundled, obj};
    for (int s = 0; s < 2; s++) {
        const char *key;
        const json_t *v;
        if (!from[s]) continue;
        json_object_foreach((json_t *)from[s], key, v)
        {
            if (s == 1 && !strcmp(key, "reference")) continue;
            ptr(p, "sigma", s ? key : "reference", NULL);
            int c = lo_coord_index(key);
            double d = json_is_number(v) ? json_number_value(v) : NAN;
            int ang = c >= 0 && !strcmp(lo_coord_unit(c), "rad"), rc = 0;
            if (c < 0)
                rc = lo_error_set(err, LO_EINVAL, p,
                                  "'%.60s' is not a model coordinate; sigma is given per tracked "
                                  "coordinate (trunk_tx, trunk_ty, trunk_tilt, hip_flexion_r, "
                                  "knee_angle_r, ankle_angle_r, ..._l)",
                                  key);
            else if (json_is_null(v))
                sigma[c] = 0;
            else if (!(d > 0 && d <= (ang ? 180.0 : 10.0)))
                rc = lo_error_set(err, LO_EINVAL, p,
                                  "sigma of '%s' must be a number > 0 and <= %s, or null to not "
                                  "track it",
                                  key, ang ? "180 deg" : "10 m");
            else
                sigma[c] = ang ? d * LO_PI / 180.0 : d;
            if (rc) {
                json_decref(bundled);
                return rc;
            }
        }
    }
    json_decref(bundled);
    int any = 0;
    for (int i = 0; i < LO_NQ; i++)
        any |= sigma[i] > 0;
    if (!any)
        return lo_error_set(err, LO_EINVAL, ptr(p, "sigma", NULL, NULL),
                            "no signal is tracked: keep at least one sigma");
    return 0;
}

/* {"job": id} | {"result": {...}} | {"q": [...]} | null */
static int parse_source(const json_t *v, const char *pointer, int allow_q, int allow_result,
                        int *kind, char *job, json_t **result, double *q, lo_error *err)
{
    char p[LO_ERROR_POINTER_MAX];
    const char *what = allow_q ? "null, {\"job\": \"<jobID>\"} or {\"q\": [25 numbers]}"
                               : "null, {\"job\": \"<jobID>\"} or {\"result\": {result document}}";
    *kind = LO_SRC_NONE;
    if (json_is_null(v)) return 0;
    if (!json_is_object(v) || json_object_size(v) != 1)
        return lo_error_set(err, LO_EINVAL, pointer, "must be %s", what);
    const json_t *j = json_object_get(v, "job");
    const json_t *r = json_object_get(v, "result");
    const json_t *qa = json_object_get(v, "q");
    if (j) {
        snprintf(p, sizeof p, "%s/job", pointer);
        if (!job_id_ok(json_string_value(j)))
            return lo_error_set(err, LO_EINVAL, p, "a job id is 1..64 letters, digits, '-' or '_'");
        snprintf(job, LO_JOB_REF_MAX, "%s", json_string_value(j));
        *kind = LO_SRC_JOB;
        return 0;
    }
    if (r && allow_result) {
        snprintf(p, sizeof p, "%s/result", pointer);
        if (!json_is_object(r) || !json_is_array(json_object_get(r, "time")))
            return lo_error_set(err, LO_EINVAL, p,
                                "must be a landopt result document (with \"time\" and "
                                "\"series\", or \"stages\")");
        lo_result_traj tr;
        int rc = lo_result_read_trajectory(r, p, &tr, err);
        lo_result_traj_cleanup(&tr);
        if (rc) return rc;
        *result = json_deep_copy(r);
        *kind = LO_SRC_RESULT;
        return 0;
    }
    if (qa && allow_q) {
        snprintf(p, sizeof p, "%s/q", pointer);
        if (!json_is_array(qa) || json_array_size(qa) != LO_NQ)
            return lo_error_set(err, LO_EINVAL, p,
                                "'q' must be an array of %d numbers: the generalised coordinates "
                                "in model order and units (m, rad)",
                                LO_NQ);
        for (int i = 0; i < LO_NQ; i++) {
            const json_t *e = json_array_get(qa, (size_t)i);
            double d = json_is_number(e) ? json_number_value(e) : NAN;
            if (!isfinite(d) || fabs(d) > 100.0) {
                snprintf(p, sizeof p, "%s/q/%d", pointer, i);
                return lo_error_set(err, LO_EINVAL, p,
                                    "q[%d] (%s) must be a finite number within +-100 (m or rad)", i,
                                    lo_coord_name(i));
            }
            q[i] = d;
        }
        *kind = LO_SRC_Q;
        return 0;
    }
    const char *key = json_object_iter_key(json_object_iter((json_t *)v));
    snprintf(p, sizeof p, "%s/%s", pointer, key);
    return lo_error_set(err, LO_EINVAL, p, "unknown member '%.60s': must be %s", key, what);
}

/* A copy of the inputs for provenance: the tracking member is replaced by a description. */
static json_t *options_copy(const json_t *inputs, const lo_job *job)
{
    json_t *o = inputs ? json_deep_copy(inputs) : json_object();
    if (!o) return NULL;
    if (job->tracking)
        json_object_set_new(
            o, "tracking",
            json_pack("{s:s,s:i}", "origin", job->tracking->origin, "samples", job->tracking->n));
    json_t *ws = json_object_get(o, "warm_start");
    if (ws && json_object_get(ws, "result"))
        json_object_set_new(o, "warm_start", json_pack("{s:s}", "result", "(inline)"));
    return o;
}

void lo_job_destroy(lo_job *job)
{
    if (!job) return;
    lo_tracking_destroy(job->tracking);
    json_decref(job->model);
    json_decref(job->warm_result);
    json_decref(job->options);
    free(job);
}

const char *lo_job_process(const lo_job *job)
{
    return lo_process_name(job->process);
}

const char *const *lo_job_references(const lo_job *job)
{
    return job->refs;
}

static int parse_inputs(lo_job *job, const json_t *inputs, const lo_job_limits *lim, lo_error *err);

int lo_job_parse(const char *process_id, const json_t *doc, const lo_job_limits *lim, lo_job **out,
                 lo_error *err)
{
    lo_job_limits dl;
    if (!lim) {
        lo_job_limits_default(&dl);
        lim = &dl;
    }
    if (!json_is_object(doc))
        return lo_error_set(err, LO_EINVAL, "",
                            "a job is a JSON object: {\"process\": ..., \"inputs\": {...}}");
    static const char *const top[] = {"process", "inputs", "outputs", "response", "subscriber"};
    int rc = unknown_member(doc, top, 5, "", "the job", err);
    if (rc) return rc;
    const json_t *jp = json_object_get(doc, "process");
    if (jp && !json_is_string(jp))
        return lo_error_set(err, LO_EINVAL, "/process", "'process' must be one of %s",
                            lo_process_names());
    const char *name = process_id ? process_id : json_string_value(jp);
    if (!name)
        return lo_error_set(err, LO_EINVAL, "/process",
                            "the job names no process: add \"process\": one of %s",
                            lo_process_names());
    int proc = lo_process_parse(name);
    if (proc < 0)
        return lo_error_set(err, process_id ? LO_ENOTFOUND : LO_EINVAL, "/process",
                            "unknown process '%.40s': one of %s", name, lo_process_names());
    if (process_id && jp && strcmp(json_string_value(jp), process_id))
        return lo_error_set(err, LO_EINVAL, "/process",
                            "the job says process '%.40s' but was posted to '%s'",
                            json_string_value(jp), process_id);
    const json_t *inputs = json_object_get(doc, "inputs");
    if (inputs && !json_is_object(inputs))
        return lo_error_set(err, LO_EINVAL, "/inputs", "'inputs' must be an object");
    if (!inputs && proc != LO_PROC_SELFTEST)
        return lo_error_set(err, LO_EINVAL, "/inputs",
                            "the job has no 'inputs' (use {} for every default)");
    lo_job *job = calloc(1, sizeof *job);
    if (!job) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    job->process = proc;
    json_t *empty = json_object();
    rc = parse_inputs(job, inputs ? inputs : empty, lim, err);
    json_decref(empty);
    if (!rc) {
        job->options = options_copy(inputs, job);
        int nr = 0;
        if (job->warm_kind == LO_SRC_JOB) job->refs[nr++] = job->warm_job;
        if (job->posture_kind == LO_SRC_JOB &&
            !(job->warm_kind == LO_SRC_JOB && !strcmp(job->warm_job, job->posture_job)))
            job->refs[nr++] = job->posture_job;
        job->refs[nr] = NULL;
    }
    if (rc) {
        lo_job_destroy(job);
        return rc;
    }
    *out = job;
    return 0;
}

static int parse_inputs(lo_job *job, const json_t *in, const lo_job_limits *lim, lo_error *err)
{
    char p[LO_ERROR_POINTER_MAX];
    int rc;
    const int proc = job->process;
    int selftest = proc == LO_PROC_SELFTEST, track = proc == LO_PROC_TRACK;
    int sweep = proc == LO_PROC_SWEEP, study = proc == LO_PROC_STUDY;
    /* defaults from the table */
    lo_option_defaults(settings, nsettings, &job->s);
    job->s.w_acl = lo_job_setting_default(lo_option_find(settings, nsettings, "weights", "acl"), proc);
    if (job->s.nodes > lim->max_nodes) job->s.nodes = lim->max_nodes;

    if (selftest) {
        static const char *const allowed[] = {"solver"};
        if ((rc = unknown_member(in, allowed, 1, "/inputs", "a selftest job's inputs", err)))
            return rc;
        return parse_solver(in, &job->solver, lim, err);
    }
    static const char *const allowed[] = {"model",  "tracking",    "sigma", "weights",
                                          "acl",    "constraints", "grid",  "guess",
                                          "solver", "warm_start",  "sweep"};
    if ((rc = unknown_member(in, allowed, sweep ? 11 : 10, "/inputs",
                             sweep ? "a sweep job's inputs" : "a job's inputs", err)))
        return rc;
    if (!sweep && json_object_get(in, "sweep"))
        return lo_error_set(err, LO_EINVAL, "/inputs/sweep", "'sweep' belongs to sweep jobs only");
    static const char *const groups[] = {"weights", "acl", "constraints", "grid", "guess"};
    for (int g = 0; g < 5; g++)
        if ((rc = parse_group(in, groups[g], &job->s, lim, err))) return rc;
    if (track && job->s.w_acl != 0.0)
        return lo_error_set(err, LO_EINVAL, "/inputs/weights/acl",
                            "track is the baseline (J1 + J2) and has no ACL term: leave "
                            "weights.acl at 0 or use minimize_acl");
    if ((rc = parse_solver(in, &job->solver, lim, err))) return rc;
    if ((rc = parse_sigma(in, job->sigma, err))) return rc;

    /* model overrides: kept as given; checked when the job is run on the loaded base model */
    const json_t *model = json_object_get(in, "model");
    if (model && !json_is_object(model))
        return lo_error_set(err, LO_EINVAL, "/inputs/model",
                            "'model' must be an object of model-file overrides (see `landopt "
                            "model describe`)");
    if (model && json_object_size(model)) job->model = json_deep_copy(model);
    if (job->model && (rc = lo_runner_check_model(job->model, "/inputs/model", err))) return rc;

    /* grid and window consistency */
    const lo_job_settings *s = &job->s;
    if (!(s->t0 < s->t1))
        return lo_error_set(err, LO_EINVAL, "/inputs/grid/t1",
                            "the grid must end after it starts: t1 (%g s) must exceed t0 (%g s)",
                            s->t1, s->t0);
    if (!(s->touchdown_s > s->t0 && s->touchdown_s < s->t1))
        return lo_error_set(err, LO_EINVAL, "/inputs/acl/touchdown_s",
                            "touchdown (%g s) must lie inside the grid: t0 (%g s) < touchdown < "
                            "t1 (%g s)",
                            s->touchdown_s, s->t0, s->t1);
    if (s->touchdown_s + s->acl_window_s > s->t1 + 1e-12)
        return lo_error_set(err, LO_EINVAL, "/inputs/acl/window_s",
                            "the ACL window ends at %g s, after the grid's end t1 = %g s: "
                            "shorten window_s or extend the grid",
                            s->touchdown_s + s->acl_window_s, s->t1);
    double hmin = (s->t1 - s->t0) / (s->nodes - 1) / s->touchdown_refine;
    if (hmin < 1e-5)
        return lo_error_set(err, LO_EINVAL, "/inputs/grid/nodes",
                            "the grid would have steps of %.3g s; steps under 10 us are not "
                            "meaningful: use fewer nodes or a smaller touchdown_refine",
                            hmin);

    /* warm start and initial posture */
    const json_t *ws = json_object_get(in, "warm_start");
    if (ws && (rc = parse_source(ws, "/inputs/warm_start", 0, 1, &job->warm_kind, job->warm_job,
                                 &job->warm_result, NULL, err)))
        return rc;
    const json_t *cons = json_object_get(in, "constraints");
    const json_t *ip = cons ? json_object_get(cons, "initial_posture") : NULL;
    if (ip) {
        if ((rc = parse_source(ip, "/inputs/constraints/initial_posture", 1, 0, &job->posture_kind,
                               job->posture_job, NULL, job->posture_q, err)))
            return rc;
    } else if (job->warm_kind != LO_SRC_NONE && proc == LO_PROC_MINIMIZE_ACL) {
        job->posture_kind = LO_SRC_WARM; /* the paper: posture of the baseline it starts from */
    }

    /* stages */
    if (study) {
        job->nsweep = 2;
        job->sweep[0] = 0.0;
        job->sweep[1] = s->w_acl;
        if (s->w_acl <= 0)
            return lo_error_set(err, LO_EINVAL, "/inputs/weights/acl",
                                "a study compares the baseline with an ACL-minimising solve: "
                                "weights.acl must be > 0");
    } else if (sweep) {
        const json_t *sw = json_object_get(in, "sweep");
        const json_t *w = sw ? json_object_get(sw, "weights") : NULL;
        if (!json_is_object(sw))
            return lo_error_set(err, LO_EINVAL, "/inputs/sweep",
                                "a sweep needs \"sweep\": {\"weights\": [w1, w2, ...]}");
        static const char *const swk[] = {"weights"};
        if ((rc = unknown_member(sw, swk, 1, "/inputs/sweep", "sweep", err))) return rc;
        if (!json_is_array(w) || json_array_size(w) < 1)
            return lo_error_set(err, LO_EINVAL, "/inputs/sweep/weights",
                                "'weights' must be a non-empty array of ACL weights >= 0");
        int nmax = lim->max_sweep < LO_JOB_MAX_SWEEP ? lim->max_sweep : LO_JOB_MAX_SWEEP;
        if ((int)json_array_size(w) > nmax)
            return lo_error_set(err, LO_ELIMIT, "/inputs/sweep/weights",
                                "%zu weights exceed the limit of %d per sweep", json_array_size(w),
                                nmax);
        job->nsweep = (int)json_array_size(w);
        for (int k = 0; k < job->nsweep; k++) {
            const json_t *e = json_array_get(w, (size_t)k);
            double d = json_is_number(e) ? json_number_value(e) : NAN;
            if (!(d >= 0 && d <= 1e6)) {
                snprintf(p, sizeof p, "/inputs/sweep/weights/%d", k);
                return lo_error_set(err, LO_EINVAL, p, "each weight must be a number in 0..1e6");
            }
            job->sweep[k] = d;
        }
    } else {
        job->nsweep = 1;
        job->sweep[0] = s->w_acl;
    }

    /* tracking data */
    const json_t *tr = json_object_get(in, "tracking");
    json_t *def = NULL;
    if (!tr) tr = def = json_pack("{s:s}", "reference", "reference_landing");
    rc = lo_tracking_from_json(tr, "/inputs/tracking", lim->max_samples, lim->max_content_bytes,
                               &job->tracking, err);
    json_decref(def);
    if (rc) return rc;
    /* tracked signals present, trunk present, an untracked missing leg copied (tracking.h) */
    if ((rc = lo_tracking_complete(job->tracking, job->sigma, "/inputs/tracking", err))) return rc;
    if ((rc = lo_tracking_check(job->tracking, NULL, 0, s->t0, s->t1, "/inputs/tracking", err)))
        return rc;
    return 0;
}
