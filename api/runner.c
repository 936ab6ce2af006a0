/*
 * runner.c: runs a parsed job (runner.h, job.h) and writes its result document (FORMATS.md).
 *
 * One solve (a "stage") is Heinrich et al. 2020's optimal control problem on the skier:
 *   model     the base parameters loaded once by lo_runner_init, with the job's overrides;
 *   grid      t0..t1 with `nodes` nodes, denser by touchdown_refine in [tc - refine_before_s,
 *             tc + max(window, refine_after_s)] s (lo_ocp_grid_refined), tc = acl.touchdown_s;
 *   bounds    0 <= u <= 1 (eq. 3b), 0 <= a <= 1, 0.2 <= lce <= 2.5 Lceopt, |ski joint| <= 0.5
 *             rad; with constraints.initial_ski (default) the ski joints are straight and at rest
 *             at the first node (without it the optimiser started from folded, whipping skis:
 *             179 deg at a ski joint and 9000 BW of snow force at t0);
 *   eq. 3c    read as: the hip position (trunk_tx and trunk_ty, the trunk's origin at the hip) at
 *             the first node t0, where the simulation begins, equals the data there. The paper
 *             writes t = 0 but explains it as "the initial position of the hip ... at the
 *             beginning of the simulations", i.e. at t0 = -0.1 s;
 *   posture   optionally all 25 coordinates at the first node fixed to a given posture (the
 *             ACL-minimising job holds the baseline's, section 2.4);
 *   objective J1 (eq. 4) over the tracked signals, J2 (eq. 5) over the 16 activations, w J_acl
 *             (eqs. 9-10, lo_knee_acl_cost over [tc, tc + window], divided by the window's length
 *             unless acl.form is "integral": job.h lo_acl_form), and a small regularisation
 *             of excitation changes between nodes (weights.regularization);
 *   guess     q and qdot from the data smoothed by Gaussian-weighted local linear regression
 *             (guess.smoothing_s, 10 ms: measured data are noisy, and an interpolating spline's
 *             derivative amplifies the noise), activations guess.activation (0.05), fibre lengths
 *             of static equilibrium (lo_model_equilibrium_state), excitations 0.05; or a warm
 *             start: a result's series interpolated linearly onto this grid.
 * A study solves w = 0 and then w = weights.acl, the second warm-started from the first and
 * holding its first-node posture; a sweep does the same through its list of weights, each stage
 * starting from its neighbour. A stage that is cancelled, failed or infeasible ends the job; one
 * that stopped at a limit (not_converged) is reported and the next stage starts from it.
 *
 * Post-processing per node: states and controls, the rows of core's derived-quantity table
 * (core/derived.h: muscle forces, paper-sign moments per kg, snow forces and knee loads in N and
 * BW, the paper's angles; null where the table says so, e.g. node 0's forces), the data, and the
 * stick figure. Node 0 has no equations of its own (the collocation imposes at most the
 * envelope of the muscles' contraction rows there, with constraints.initial_muscle_envelope,
 * core/ocp.h "Node 0": some fibre velocity in [-vmax, vmax] solves each; its xdot is interval
 * 1's), so its joint moments, knee loads and snow forces are null; its muscle forces lie within
 * the force-velocity envelope with that constraint, and are free without it. Its
 * excitations u_0 enter no equation with backward Euler (lo_ocp_controls_at_node0): they are
 * reported as solved but mean nothing. Verification:
 * lo_model_simulate integrates the optimal excitations from the optimal first state with 4
 * backward-Euler substeps per interval; the largest distance between that trajectory and the
 * collocation one is reported.
 */
#include "runner.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "derived.h"
#include "feasibility.h"
#include "ipopt_adapter.h"
#include "job.h"
#include "knee.h"
#include "lo_clock.h"
#include "model.h"
#include "model_json.h"
#include "ocp.h"
#include "result.h"
#include "testproblems.h"

#define LO_PI              3.14159265358979323846
#define LO_LCE_MIN         0.2 /* fibre length bounds [Lceopt] */
#define LO_LCE_MAX         2.5
#define LO_SKI_JOINT_MAX   0.5 /* |ski joint angle| bound [rad]: a ski bends a few degrees */
#define LO_VERIFY_SUBSTEPS 4   /* forward-simulation steps per collocation interval */

static int apply_overrides(const json_t *overrides, const char *pointer, lo_model_params *p,
                           lo_error *err)
{
    return lo_job_model_params(overrides, pointer, p, err);
}

/* ------------------------------------------------------------------------ progress plumbing */

typedef struct run_ctx {
    const lo_run_hooks *hooks;
    const char *stage;
    int stage_index, stage_count;
    double t_start;
    int cancelled;
    int iter_offset; /* iterations of a stage's earlier solves (solve_continued) */
} run_ctx;

static int on_iteration(void *vctx, const lo_ocp_progress *p)
{
    run_ctx *c = vctx;
    if (c->hooks && c->hooks->progress) {
        int it = p->iteration + c->iter_offset;
        lo_progress e = {c->stage,   c->stage_index,       c->stage_count,
                         it,         p->objective,         p->inf_pr,
                         p->inf_du,  lo_mono() - c->t_start, 0.0};
        double within = it / (it + 100.0);
        e.fraction = (c->stage_index + within) / c->stage_count;
        c->hooks->progress(c->hooks->ctx, &e);
    }
    if (c->hooks && c->hooks->cancelled && c->hooks->cancelled(c->hooks->ctx)) {
        c->cancelled = 1;
        return 1;
    }
    return 0;
}

static void stage_event(run_ctx *c)
{
    if (!c->hooks || !c->hooks->progress) return;
    lo_progress e = {c->stage,
                     c->stage_index,
                     c->stage_count,
                     0,
                     NAN,
                     NAN,
                     NAN,
                     lo_mono() - c->t_start,
                     (double)c->stage_index / c->stage_count};
    c->hooks->progress(c->hooks->ctx, &e);
}

/* --------------------------------------------------------------------------------- JSON bits */

static json_t *jnum(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static json_t *jarray(const double *v, int n, int stride)
{
    json_t *a = json_array();
    for (int k = 0; k < n; k++)
        json_array_append_new(a, jnum(v[(size_t)k * stride]));
    return a;
}

static void add_series(json_t *series, json_t *units, const char *name, const char *unit,
                       json_t *values)
{
    json_object_set_new(series, name, values);
    json_object_set_new(units, name, json_string(unit));
}

static json_t *solver_json(const lo_ocp_result *r)
{
    return json_pack(
        "{s:i,s:f,s:f,s:f,s:f,s:o,s:o,s:o,s:i,s:s,s:I,s:I,s:I,s:I,s:I,s:I}", "iterations",
        r->iterations, "hessian_s", r->eval.hess_seconds,
        "wall_s", r->wall_s, "ipopt_s", r->solver_s, "eval_s", r->eval_s, "primal_infeasibility",
        jnum(r->inf_pr), "dual_infeasibility", jnum(r->inf_du), "max_constraint_violation",
        jnum(r->max_violation), "ipopt_status", r->ipopt_status, "ipopt_message", r->message,
        "n_objective", (json_int_t)r->eval.n_obj, "n_gradient", (json_int_t)r->eval.n_grad,
        "n_constraints", (json_int_t)r->eval.n_con, "n_jacobian", (json_int_t)r->eval.n_jac,
        "n_domain_errors", (json_int_t)r->eval.n_domain_errors, "n_hessian",
        (json_int_t)r->eval.n_hess);
}

static json_t *objective_json(const lo_ocp_result *r)
{
    json_t *o = json_object();
    for (int k = 0; k < r->nterms; k++)
        json_object_set_new(o, r->term_name[k], jnum(r->term[k]));
    json_object_set_new(o, "total", jnum(r->objective));
    return o;
}

static json_t *diagnosis_json(const lo_ocp_result *r)
{
    json_t *d = json_array();
    for (int k = 0; k < r->ndiag; k++)
        json_array_append_new(d, json_string(r->diag[k]));
    return d;
}

/* ------------------------------------------------------------------------------- selftest */

/* The minimum-effort rest-to-rest move of a double integrator (testproblems.h, pendulum with
 * g = 0, d = 0): theta 0 -> 1 rad in T = 1 s; the exact optimum is u(t) = 6 (1 - 2t/T) I/(tmax
 * T^2). */
static int run_selftest(const lo_job *job, run_ctx *rc_, json_t **out, lo_error *err)
{
    lo_pendulum p;
    lo_pendulum_default(&p);
    p.gravity = 0;
    p.damping = 0;
    lo_dae dae;
    int rc = lo_pendulum_dae(&p, &dae, err);
    if (rc) return rc;
    enum { N = 41 };
    double t[N], x[N * 2], u[N];
    if ((rc = lo_ocp_grid_uniform(0.0, 1.0, N, t, err))) return rc;
    lo_ocp *ocp = NULL;
    if ((rc = lo_ocp_create(&dae, N, t, LO_SCHEME_MIDPOINT, &ocp, err))) return rc;
    int uvar = 2;
    if (!rc) rc = lo_ocp_set_bounds(ocp, -1, uvar, -1.0, 1.0, err);
    if (!rc) rc = lo_ocp_fix(ocp, 0, 0, 0.0, err);
    if (!rc) rc = lo_ocp_fix(ocp, 0, 1, 0.0, err);
    if (!rc) rc = lo_ocp_fix(ocp, N - 1, 0, 1.0, err);
    if (!rc) rc = lo_ocp_fix(ocp, N - 1, 1, 0.0, err);
    if (!rc) rc = lo_ocp_add_effort(ocp, "effort", 1.0, 1, &uvar, err);
    if (rc < 0) {
        lo_ocp_destroy(ocp);
        return rc;
    }
    for (int k = 0; k < N; k++) {
        x[2 * k] = t[k];
        x[2 * k + 1] = 1.0;
        u[k] = 0.0;
    }
    lo_ocp_guess g = {x, u, NULL, NULL, NULL};
    lo_ocp_result r;
    memset(&r, 0, sizeof r);
    rc_->stage = "selftest";
    stage_event(rc_);
    rc = lo_ocp_solve(ocp, &job->solver, &g, on_iteration, rc_, NULL, &r, err);
    lo_ocp_destroy(ocp);
    if (rc) {
        lo_ocp_result_cleanup(&r);
        return rc;
    }
    /* midpoint collocation imposes the dynamics with u_c = (u_{i-1} + u_i)/2, so compare that
     * interval control with the exact one at the interval's midpoint */
    double inertia = p.mass * p.length * p.length, maxerr = 0;
    for (int k = 1; k < N; k++) {
        double tc = 0.5 * (r.t[k - 1] + r.t[k]);
        double exact = 6.0 * (1.0 - 2.0 * tc) * inertia / p.tmax;
        maxerr = fmax(maxerr, fabs(0.5 * (r.u[k - 1] + r.u[k]) - exact));
    }
    double peak = 6.0 * inertia / p.tmax;
    int passed =
        lo_result_status_ok(lo_ocp_status_name(r.status)) && maxerr < 0.05 * peak;
    if (!passed && r.status == LO_OCP_OPTIMAL) {
        r.status = LO_OCP_FAILED;
        if (r.ndiag < LO_OCP_DIAG_MAX)
            snprintf(r.diag[r.ndiag++], LO_OCP_DIAG_LEN,
                     "selftest: the optimal excitation differs from the closed form by %.3g "
                     "(allowed %.3g): the solver or the linear algebra misbehaves on this host",
                     maxerr, 0.05 * peak);
    }
    json_t *series = json_object(), *units = json_object();
    add_series(series, units, "q/theta", "rad", jarray(r.x, N, 2));
    add_series(series, units, "qdot/theta", "rad/s", jarray(r.x + 1, N, 2));
    add_series(series, units, "u/torque", "-", jarray(r.u, N, 1));
    const char *status = lo_ocp_status_name(r.status);
    json_t *d = json_pack(
        "{s:s,s:s,s:s,s:s,s:o,s:o,s:o,s:o,s:o,s:o,s:{s:f,s:f,s:b,s:s},s:{s:s,s:s,s:s}}", "format",
        "landopt-result/1", "process", "selftest", "status", status, "message", r.message, "time",
        jarray(r.t, N, 1), "series", series, "units", units, "objective", objective_json(&r),
        "solver", solver_json(&r), "diagnosis", diagnosis_json(&r), "verification",
        "max_u_error_vs_closed_form", maxerr, "allowed", 0.05 * peak, "passed", passed, "problem",
        "double integrator rest-to-rest, minimum effort, 41 nodes, midpoint", "provenance",
        "landopt", lo_version(), "ipopt", lo_ipopt_version(), "problem", "testproblems.h pendulum");
    lo_ocp_result_cleanup(&r);
    if (!d) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    lo_result_summarize(d, NULL);
    *out = d;
    return 0;
}

/* ------------------------------------------------------------------------------ the skier */

typedef struct skier_run {
    const lo_job *job;
    lo_model_params *params;
    lo_model *model;
    lo_dae dae;
    int n;
    double *t;           /* [n] grid */
    double *data;        /* [ntr * n] tracked data per node */
    int ntr, trv[LO_NQ]; /* tracked variables (q indices) */
    double trsig[LO_NQ];
    lo_ocp *ocp;
    int acl_term; /* index or -1 */
    lo_knee_acl_ctx acl;
    double *gx, *gu; /* [n * nx], [n * nu] guess */
    double bw;       /* body weight [N] */
    /* a warm start's multipliers (its result on this very grid and problem shape), for the
     * first stage; NULL when the start has none or differs */
    double *wlambda, *wzl, *wzu;
    int warm_multipliers_used; /* the stage being written started from them */
    double continuation_w;     /* its intermediate ACL weight (solve_continued), or 0: none */
} skier_run;

static void skier_cleanup(skier_run *s)
{
    lo_ocp_destroy(s->ocp);
    lo_model_destroy(s->model);
    free(s->params);
    free(s->t);
    free(s->data);
    free(s->gx);
    free(s->gu);
    free(s->wlambda);
    free(s->wzl);
    free(s->wzu);
}

/* The collocation scheme's name in results (provenance.grid.scheme, multipliers.scheme). */
static const char *scheme_name(const lo_job *job)
{
    return job->s.scheme ? "midpoint" : "backward_euler";
}

/* Guess from the data: q spline, qdot its derivative, a = 0.05, lce of equilibrium. */
static int guess_from_data(skier_run *s, lo_error *err)
{
    const lo_tracking *tr = s->job->tracking;
    for (int k = 0; k < s->n; k++) {
        double q[LO_NQ], qd[LO_NQ];
        for (int i = 0; i < LO_NQ; i++) {
            q[i] = qd[i] = 0.0;
            if (s->job->s.guess_smoothing_s > 0)
                lo_tracking_smooth_eval(tr, i, s->t[k], s->job->s.guess_smoothing_s, &q[i], &qd[i]);
            else
                lo_tracking_eval(tr, i, s->t[k], &q[i], &qd[i]);
        }
        int rc = lo_model_equilibrium_state(s->model, q, qd, NULL, s->job->s.guess_activation,
                                            s->gx + (size_t)k * LO_NX);
        if (rc)
            return lo_error_set(err, LO_EINVAL, "/inputs/tracking",
                                "no muscle equilibrium for the data's posture at t = %.4g s (%s): "
                                "check the signals' units and signs",
                                s->t[k], lo_error_message(rc));
        for (int j = 0; j < LO_NU; j++)
            s->gu[(size_t)k * LO_NU + j] = s->job->s.guess_activation;
    }
    return 0;
}

static void guess_from_traj(skier_run *s, const lo_result_traj *tr)
{
    for (int k = 0; k < s->n; k++)
        lo_result_traj_eval(tr, s->t[k], s->gx + (size_t)k * LO_NX, s->gu + (size_t)k * LO_NU);
}

/* A start from another job's result is only an initial guess: it may come from another model or
 * grid (it is interpolated onto this job's times and held at its ends), which is allowed but is
 * no longer "this problem's solution". Each difference between the start's provenance and this
 * job becomes one warning in the result ("warnings": {pointer, field, message}) that names the
 * field and what to do about it. */
__attribute__((format(printf, 4, 5))) static void
warn_start(json_t *warnings, const char *pointer, const char *field, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    json_array_append_new(
        warnings, json_pack("{s:s,s:s,s:s}", "pointer", pointer, "field", field, "message", msg));
}

/* Whether the stored multipliers have this problem's constraint layout: the same node-0
 * envelope rows (core/ocp.h, "Node 0": lower points, then upper ones) in the same order after
 * the intervals' rows. */
static int same_initial_rows(const skier_run *s, const lo_result_traj *w)
{
    const int *rows = NULL;
    int n0 = lo_ocp_initial_rows(s->ocp, &rows);
    /* a result without multipliers.initial_envelope_rows (round 6, or this job format without
     * constraints.initial_muscle_envelope) has none; the first form's initial_rows equations
     * are told apart by their constraint count */
    if ((w->n_initial_rows < 0 ? 0 : w->n_initial_rows) != n0) return 0;
    for (int k = 0; k < n0; k++)
        if (w->initial_rows[k] != rows[k]) return 0;
    return 1;
}

/* Takes the warm start's multipliers when the start is a solution of this job's problem: the
 * same node times and scheme, the same NLP sizes and the same constraint-row units and layout.
 * A start stored before node 0's envelope (no multipliers.initial_envelope_rows: round 6, or
 * the first form's equations at node 0, multipliers.initial_rows) has other rows: its
 * multipliers are not used (the stage starts its duals cold from the start's primal solution)
 * and a warning says so. */
static void take_multipliers(skier_run *s, lo_result_traj *w, const char *pointer,
                             json_t *warnings)
{
    if (!w->lambda || w->n != s->n || w->nvar != lo_ocp_nvar(s->ocp) ||
        strcmp(w->rows, s->job->solver.constraint_scaling) ||
        strcmp(w->scheme, scheme_name(s->job)))
        return;
    if (w->ncon != lo_ocp_ncon(s->ocp) || !same_initial_rows(s, w)) {
        warn_start(warnings, pointer, "multipliers.initial_envelope_rows",
                   "the start's multipliers are for %d constraint rows with %s node-0 envelope "
                   "rows, this problem has %d with %d (the contraction rows' envelope at node 0, "
                   "core/ocp.h): they are not used, the first stage starts from the start's "
                   "states and controls with cold multipliers; solve the start again to continue "
                   "it exactly",
                   w->ncon, w->n_initial_rows < 0 ? "no" : "other", lo_ocp_ncon(s->ocp),
                   lo_ocp_initial_rows(s->ocp, NULL));
        return;
    }
    for (int k = 0; k < s->n; k++)
        if (fabs(w->t[k] - s->t[k]) > 1e-9 * (1.0 + fabs(s->t[k]))) return;
    s->wlambda = w->lambda;
    s->wzl = w->zl;
    s->wzu = w->zu;
    w->lambda = w->zl = w->zu = NULL; /* s owns them now */
}

static void check_start(const skier_run *s, const json_t *doc, const char *pointer,
                        const char *what, json_t *warnings)
{
    const json_t *prov = json_object_get(doc, "provenance");
    const char *mh = json_string_value(json_object_get(prov, "model_hash"));
    char own[17];
    lo_model_params_hash(s->params, own);
    if (!mh)
        warn_start(
            warnings, pointer, "provenance.model_hash",
            "the %s has no provenance.model_hash, so its model cannot be checked against this "
            "job's (%s); start from a result that landopt wrote",
            what, own);
    else if (strcmp(mh, own))
        warn_start(warnings, pointer, "provenance.model_hash",
                   "the %s was solved with model %s, this job's model is %s (inputs.model or the "
                   "daemon's model file differ): it is only an initial guess here; to continue a "
                   "solution, start from a job with the same model",
                   what, mh, own);
    const lo_job_settings *js = &s->job->s;
    const json_t *g = json_object_get(prov, "grid");
    if (!g) return;
    double t0 = json_number_value(json_object_get(g, "t0"));
    double t1 = json_number_value(json_object_get(g, "t1"));
    long nodes = (long)json_integer_value(json_object_get(g, "nodes"));
    const char *sc = json_string_value(json_object_get(g, "scheme"));
    const char *own_sc = scheme_name(s->job);
    double tr = json_number_value(json_object_get(g, "touchdown_refine"));
    const json_t *rbj = json_object_get(g, "refine_before_s"); /* absent before round 6: */
    const json_t *raj = json_object_get(g, "refine_after_s");  /* [tc - 0.01, tc + 0.1] */
    double rb = rbj ? json_number_value(rbj) : 0.01, ra = raj ? json_number_value(raj) : 0.1;
    if (t0 > js->t0 + 1e-9 || t1 < js->t1 - 1e-9)
        warn_start(
            warnings, pointer, "provenance.grid.t0, provenance.grid.t1",
            "the %s covers [%g, %g] s, this job's grid [%g, %g] s: outside it the guess holds "
            "the start's first or last node; use a start that covers the grid, or shorten "
            "inputs.grid",
            what, t0, t1, js->t0, js->t1);
    else if (fabs(t0 - js->t0) > 1e-9 || fabs(t1 - js->t1) > 1e-9 || nodes != s->n ||
             (sc && strcmp(sc, own_sc)) || fabs(tr - js->touchdown_refine) > 1e-9 ||
             fabs(rb - js->refine_before_s) > 1e-9 || fabs(ra - js->refine_after_s) > 1e-9)
        warn_start(
            warnings, pointer, "provenance.grid",
            "the %s is on another grid (%ld nodes on [%g, %g] s, %s, touchdown_refine %g from "
            "%g s before touchdown to %g s after; this job: %d nodes on [%g, %g] s, %s, "
            "touchdown_refine %g from %g to %g s): it was interpolated onto this job's times, "
            "so it is a guess, not a converged start; use the same inputs.grid to continue a "
            "solution",
            what, nodes, t0, t1, sc ? sc : "?", tr, rb, ra, s->n, js->t0, js->t1, own_sc,
            js->touchdown_refine, js->refine_before_s, js->refine_after_s);
}

static int resolve(const lo_run_hooks *hooks, const skier_run *s, int kind, const char *id,
                   const char *pointer, lo_result_traj *out, json_t *warnings, lo_error *err)
{
    const lo_job *job = s->job;
    json_t *doc = NULL;
    if (kind == LO_SRC_RESULT) {
        doc = json_incref(job->warm_result);
    } else {
        doc = hooks && hooks->resolve_result ? hooks->resolve_result(hooks->ctx, id) : NULL;
        if (!doc)
            return lo_error_set(err, LO_ENOTFOUND, pointer,
                                "job '%s' has no result to start from (unknown, not finished, or "
                                "failed)",
                                id);
    }
    lo_error e;
    lo_error_clear(&e);
    int rc = lo_result_read_trajectory(doc, pointer, out, &e);
    if (!rc)
        check_start(s, doc, pointer,
                    !strcmp(pointer, "/inputs/warm_start/result") ? "warm start's result"
                    : strstr(pointer, "posture")                  ? "initial posture's job"
                                                                  : "warm start's job",
                    warnings);
    json_decref(doc);
    if (rc && kind == LO_SRC_JOB)
        return lo_error_set(err, rc, pointer, "the result of job '%s' cannot start this job: %s",
                            id, e.text);
    if (rc) return lo_error_set(err, rc, e.pointer, "%s", e.text);
    return 0;
}

/* Where the grid's and the guess's core parameters (lo_error.h) come from in the job. */
static const char *const grid_pointers[][2] = {
    {"/n", "/inputs/grid/nodes"},
    {"/nodes", "/inputs/grid/nodes"},
    {"/scheme", "/inputs/grid/scheme"},
    {"/t1", "/inputs/grid/t1"},
    {"/touchdown_refine", "/inputs/grid/touchdown_refine"},
    {"/refine_before_s", "/inputs/grid/refine_before_s"},
    {"/refine_after_s", "/inputs/grid/refine_after_s"},
    {"/t", "/inputs/grid"},
    {NULL, NULL}};
static const char *const guess_pointers[][2] = {{"/guess", "/inputs/warm_start"}, {NULL, NULL}};

static int setup_skier(skier_run *s, const lo_job *job, lo_error *err)
{
    memset(s, 0, sizeof *s);
    s->job = job;
    s->acl_term = -1;
    const lo_job_settings *js = &job->s;
    s->params = malloc(sizeof *s->params);
    if (!s->params) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    int rc = apply_overrides(job->model, "/inputs/model", s->params, err);
    if (rc) return rc;
    lo_error e;
    if ((rc = lo_model_create(s->params, &s->model, &e))) {
        char p[LO_ERROR_POINTER_MAX + 16];
        snprintf(p, sizeof p, "/inputs/model%s", e.pointer);
        return lo_error_set(err, LO_EINVAL, p, "%s", e.text);
    }
    s->bw = lo_model_params_body_weight(s->params);
    s->n = js->nodes;
    s->t = malloc((size_t)s->n * sizeof(double));
    s->gx = malloc((size_t)s->n * LO_NX * sizeof(double));
    s->gu = malloc((size_t)s->n * LO_NU * sizeof(double));
    s->data = malloc((size_t)s->n * LO_NQ * sizeof(double));
    if (!s->t || !s->gx || !s->gu || !s->data)
        return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    double ta = js->touchdown_s - js->refine_before_s;
    double tb = js->touchdown_s + fmax(js->acl_window_s, js->refine_after_s);
    if (ta < js->t0) ta = js->t0;
    if (tb > js->t1) tb = js->t1;
    if ((rc = lo_ocp_grid_refined(js->t0, js->t1, s->n, ta, tb, js->touchdown_refine, s->t, err))) {
        lo_error_map_pointer(err, grid_pointers);
        return rc;
    }
    if ((rc = lo_ocp_dae_from_model(s->model, &s->dae, err))) return rc;
    if ((rc = lo_ocp_create(&s->dae, s->n, s->t, (enum lo_ocp_scheme)js->scheme, &s->ocp, err))) {
        lo_error_map_pointer(err, grid_pointers);
        return rc;
    }
    /* node 0's envelope of the contraction rows (core/ocp.h, "Node 0"), when the job asks for
     * it (constraints.initial_muscle_envelope, off by default: the mesh check's fine solve takes
     * 227 iterations with it, 72 without, data/STUDY.md): without it node 0's fibre lengths are
     * free, and so node 0's muscle forces (60 kN in the default baseline) */
    if (js->initial_muscle_envelope) {
        int rows0[LO_NX];
        double xlo[LO_NX], xhi[LO_NX];
        int n0 = lo_ocp_model_initial_envelope(s->model, rows0, xlo, xhi, LO_NX);
        if (n0 < 0) return lo_error_set(err, LO_EINTERNAL, "", "the model has no muscle parameters");
        if ((rc = lo_ocp_set_initial_rows(s->ocp, n0, rows0, xlo, xhi, err))) return rc;
    }
    /* bounds */
    for (int j = 0; j < LO_NU && !rc; j++)
        rc = lo_ocp_set_bounds(s->ocp, -1, LO_NX + j, 0, 1, err);
    for (int j = 0; j < LO_NMUS && !rc; j++)
        rc = lo_ocp_set_bounds(s->ocp, -1, LO_X_A + j, 0, 1, err);
    for (int j = 0; j < LO_NMUS && !rc; j++)
        rc = lo_ocp_set_bounds(s->ocp, -1, LO_X_LCE + j, LO_LCE_MIN, LO_LCE_MAX, err);
    if (rc) return rc;
    /* tracking data per node */
    for (int i = 0; i < LO_NQ; i++) {
        if (job->sigma[i] <= 0 || !job->tracking->v[i]) continue;
        s->trv[s->ntr] = LO_X_Q + i;
        s->trsig[s->ntr] = job->sigma[i];
        for (int k = 0; k < s->n; k++)
            lo_tracking_eval(job->tracking, i, s->t[k], &s->data[(size_t)s->ntr * s->n + k], NULL);
        s->ntr++;
    }
    int term = lo_ocp_add_tracking(s->ocp, "tracking", js->w_tracking, s->ntr, s->trv, s->data,
                                   s->trsig, err);
    if (term < 0) return term;
    int av[LO_NMUS];
    for (int j = 0; j < LO_NMUS; j++)
        av[j] = LO_X_A + j;
    if ((term = lo_ocp_add_effort(s->ocp, "effort", js->w_effort, LO_NMUS, av, err)) < 0)
        return term;
    int any_acl = 0;
    for (int k = 0; k < job->nsweep; k++)
        any_acl |= job->sweep[k] > 0;
    if (any_acl) {
        s->acl.model = s->model;
        s->acl.c = js->acl_c;
        s->acl_term = lo_ocp_add_node_cost(s->ocp, "acl", job->sweep[0] * lo_job_acl_factor(js),
                                           js->touchdown_s,
                                           js->touchdown_s + js->acl_window_s, lo_knee_acl_cost,
                                           &s->acl, err);
        if (s->acl_term < 0) return s->acl_term;
        /* for the exact Hessian's pattern: each knee's F_ACL depends on the variables of that
         * knee's multibody row (the sub-tree below the knee and the muscles crossing it) */
        int knee_rows[2] = {LO_F_MB + LO_Q_KNEE_R, LO_F_MB + LO_Q_KNEE_L};
        if ((rc = lo_ocp_set_node_cost_rows(s->ocp, s->acl_term, 2, knee_rows, err))) return rc;
        if ((rc = lo_ocp_set_node_cost_residuals(s->ocp, s->acl_term, 2, lo_knee_acl_residuals,
                                                 err)))
            return rc;
    }
    if (js->w_reg > 0 && (term = lo_ocp_add_regularization(s->ocp, "regularization", js->w_reg,
                                                           js->reg_kind ? LO_REG_XDOT : LO_REG_DU,
                                                           0, NULL, err)) < 0)
        return term;
    /* ski joints within a physical range everywhere, and straight and at rest at the first
     * node (the skis are unloaded in the air) */
    for (int j = LO_Q_SKI_R_J1; j < LO_NQ && !rc; j++)
        rc = lo_ocp_set_bounds(s->ocp, -1, LO_X_Q + j, -LO_SKI_JOINT_MAX, LO_SKI_JOINT_MAX, err);
    for (int j = LO_Q_SKI_R_J1; js->initial_ski && j < LO_NQ && !rc; j++) {
        rc = lo_ocp_fix(s->ocp, 0, LO_X_Q + j, 0.0, err);
        if (!rc) rc = lo_ocp_fix(s->ocp, 0, LO_X_QD + j, 0.0, err);
    }
    if (rc) return rc;
    /* eq. 3c: hip position at the first node = data */
    if (js->initial_hip) {
        double v;
        lo_tracking_eval(job->tracking, LO_Q_TRUNK_TX, s->t[0], &v, NULL);
        if ((rc = lo_ocp_fix(s->ocp, 0, LO_X_Q + LO_Q_TRUNK_TX, v, err))) return rc;
        lo_tracking_eval(job->tracking, LO_Q_TRUNK_TY, s->t[0], &v, NULL);
        if ((rc = lo_ocp_fix(s->ocp, 0, LO_X_Q + LO_Q_TRUNK_TY, v, err))) return rc;
    }
    return 0;
}

static int fix_posture(skier_run *s, const double *q, lo_error *err)
{
    for (int i = 0; i < LO_NQ; i++) {
        int rc = lo_ocp_fix(s->ocp, 0, LO_X_Q + i, q[i], err);
        if (rc) return rc;
        s->gx[i] = q[i]; /* the guess must agree with fixed values */
    }
    return 0;
}

static void collect_estimate(const lo_param_info *info, void *ctx)
{
    json_array_append_new((json_t *)ctx, json_string(info->name));
}

/* Forward simulation of the optimal excitations from node `start` over the rest of the grid,
 * LO_VERIFY_SUBSTEPS backward-Euler steps per interval; the largest distance from the
 * collocation trajectory (body angles in deg, hip position in m). */
static json_t *verify(skier_run *s, const lo_ocp_result *r, int start)
{
    const lo_job *job = s->job;
    json_t *ver = json_object();
    int n = r->n - start;
    const double *tn = r->t + start, *un = r->u + (size_t)start * LO_NU;
    const double *xn = r->x + (size_t)start * LO_NX;
    int nsim = (n - 1) * LO_VERIFY_SUBSTEPS + 1;
    double *ts = malloc((size_t)nsim * sizeof(double));
    double *us = malloc((size_t)nsim * LO_NU * sizeof(double));
    double *xs = malloc((size_t)nsim * LO_NX * sizeof(double));
    if (ts && us && xs) {
        for (int i = 0; i < n - 1; i++)
            for (int sub = 0; sub < LO_VERIFY_SUBSTEPS; sub++) {
                int k = i * LO_VERIFY_SUBSTEPS + sub;
                ts[k] = tn[i] + (tn[i + 1] - tn[i]) * sub / LO_VERIFY_SUBSTEPS;
                /* the control of interval i+1: backward Euler u_{i+1}, midpoint the mean */
                double *uk = us + (size_t)(k + 1) * LO_NU;
                const double *ua = un + (size_t)i * LO_NU, *ub = ua + LO_NU;
                for (int j = 0; j < LO_NU; j++)
                    uk[j] = job->s.scheme == LO_SCHEME_MIDPOINT ? 0.5 * (ua[j] + ub[j]) : ub[j];
            }
        ts[nsim - 1] = tn[n - 1];
        memcpy(us, un, LO_NU * sizeof(double));
        lo_error se;
        lo_error_clear(&se);
        double t0 = lo_mono();
        int rc = lo_model_simulate(s->model, xn, ts, nsim, us, xs, &se);
        double qang = 0, qpos = 0, tq = tn[0];
        int reached = 0;
        for (int i = 0; i < n; i++) {
            const double *xc = xn + (size_t)i * LO_NX;
            const double *xv = xs + (size_t)i * LO_VERIFY_SUBSTEPS * LO_NX;
            if (rc && i > 0) break; /* only up to where the simulation got */
            reached = i;
            for (int c = 0; c < LO_JOB_NBODY; c++) {
                int q = lo_job_body_coords[c];
                double d = fabs(xv[q] - xc[q]);
                if (q == LO_Q_TRUNK_TX || q == LO_Q_TRUNK_TY) {
                    qpos = fmax(qpos, d);
                } else if (d > qang) {
                    qang = d;
                    tq = tn[i];
                }
            }
        }
        char method[200];
        snprintf(method, sizeof method,
                 "lo_model_simulate: backward Euler with Newton/KLU, %d substeps per interval, "
                 "the optimal excitations held per interval, from node %d",
                 LO_VERIFY_SUBSTEPS, start);
        json_object_set_new(ver, "method", json_string(method));
        json_object_set_new(ver, "max_q_drift_deg", json_real(qang * 180.0 / LO_PI));
        json_object_set_new(ver, "max_q_drift_time_s", json_real(tq));
        json_object_set_new(ver, "max_trunk_drift_m", json_real(qpos));
        json_object_set_new(ver, "simulate_s", json_real(lo_mono() - t0));
        json_object_set_new(ver, "completed", json_boolean(rc == 0));
        if (rc) {
            json_object_set_new(ver, "message", json_string(se.text));
            json_object_set_new(ver, "compared_until_s", json_real(tn[reached]));
        }
    }
    free(ts);
    free(us);
    free(xs);
    return ver;
}

/* A later stage (its weight w, its neighbour's w0; the ACL term already at w), solved through
 * the intermediate weight w0 + f (w - w0) = f w when solver.stage_continuation f > 0, the
 * stage starts from its neighbour's multipliers and that neighbour is the baseline (w0 = 0: the
 * step away from it is the long one; the steps of a sweep between nonzero weights are not split,
 * not measured): the second solve starts from the first's primal and dual solution
 * (bench/README.md, round 6: the study's ACL stage 88 -> 83 iterations, 15.2 -> 11.3 s CPU;
 * noisy landing 97 -> 73, 16.2 -> 9.8 s). *r gets the last solve
 * with the iterations and times of both; an intermediate solve that ends failed or infeasible
 * is dropped (the stage then starts from its neighbour as without continuation). */
static int solve_continued(skier_run *s, const lo_solver_options *so, const lo_ocp_guess *g,
                           double w0, double w, double factor, run_ctx *c, lo_ocp_result *r,
                           lo_error *err)
{
    double f = so->stage_continuation;
    s->continuation_w = 0;
    if (!(f > 0) || !g->lambda || s->acl_term < 0 || w0 != 0 || !(w > 0))
        return lo_ocp_solve(s->ocp, so, g, on_iteration, c, NULL, r, err);
    lo_ocp_result mid;
    memset(&mid, 0, sizeof mid);
    s->continuation_w = w0 + f * (w - w0);
    int rc = lo_ocp_set_weight(s->ocp, s->acl_term, s->continuation_w * factor, err);
    if (!rc) rc = lo_ocp_solve(s->ocp, so, g, on_iteration, c, NULL, &mid, err);
    if (!rc && c->cancelled) {
        *r = mid; /* a cancelled stage ends here */
        return lo_ocp_set_weight(s->ocp, s->acl_term, w * factor, err);
    }
    if (!rc) rc = lo_ocp_set_weight(s->ocp, s->acl_term, w * factor, err);
    if (rc) {
        lo_ocp_result_cleanup(&mid);
        return rc;
    }
    lo_ocp_guess g2 = *g;
    if (lo_result_status_ok(lo_ocp_status_name(mid.status)) || mid.status == LO_OCP_NOT_CONVERGED) {
        memcpy(s->gx, mid.x, (size_t)s->n * LO_NX * sizeof(double));
        memcpy(s->gu, mid.u, (size_t)s->n * LO_NU * sizeof(double));
        g2 = (lo_ocp_guess){s->gx, s->gu, mid.lambda, mid.zl, mid.zu};
    }
    c->iter_offset = mid.iterations; /* the stage's progress goes on counting */
    rc = lo_ocp_solve(s->ocp, so, &g2, on_iteration, c, NULL, r, err);
    c->iter_offset = 0;
    if (!rc) {
        r->iterations += mid.iterations;
        r->wall_s += mid.wall_s;
        r->eval_s += mid.eval_s;
        r->solver_s += mid.solver_s;
        r->cpu_s += mid.cpu_s;
    }
    lo_ocp_result_cleanup(&mid);
    return rc;
}

/* The document of one stage from the solver's result. */
/* What the tracking data ask of the model (feasibility.h), as the result reports it: a check
 * of the data alone, so a solve that deviates from them can be read against it. */
static json_t *feasibility_json(lo_model *m, const lo_job *job)
{
    lo_feasibility f;
    lo_error err;
    if (lo_feasibility_check(m, job->tracking, job->s.t0, job->s.t1, NULL, &f, &err))
        return json_pack("{s:b,s:s}", "checked", 0, "message", err.text);
    return json_pack("{s:b,s:b,s:{s:o,s:o},s:{s:o,s:o},s:f,s:f,s:s,s:f,s:o,s:s}", "checked", 1,
                     "ok", f.ok, "contact_s", "right", jnum(f.contact_t[0]), "left",
                     jnum(f.contact_t[1]), "contact_speed_m_s", "right", jnum(f.contact_speed[0]),
                     "left", jnum(f.contact_speed[1]), "max_penetration_m", f.max_penetration,
                     "max_penetration_s", isfinite(f.max_penetration_t) ? f.max_penetration_t : 0.0,
                     "max_penetration_side", f.max_penetration_side ? "left" : "right",
                     "max_floating_brake_m_s2", f.max_float_brake, "max_floating_brake_s",
                     jnum(f.max_float_brake_t), "message", f.message);
}

static json_t *stage_document(skier_run *s, const lo_ocp_result *r, const char *name, double weight)
{
    const lo_job *job = s->job;
    const int n = r->n;
    const lo_model_params *p = s->params;
    json_t *series = json_object(), *units = json_object();
    char nm[96];
    for (int v = 0; v < LO_NX; v++) {
        const char *sn = lo_state_name(v);
        const char *unit = v < LO_X_QD ? lo_coord_unit(v)
                           : v < LO_X_A
                               ? (!strcmp(lo_coord_unit(v - LO_X_QD), "m") ? "m/s" : "rad/s")
                           : v < LO_X_LCE ? "-"
                                          : "Lceopt";
        add_series(series, units, sn, unit, jarray(r->x + v, n, LO_NX));
    }
    for (int j = 0; j < LO_NU; j++) {
        snprintf(nm, sizeof nm, "u/%s", lo_muscle_name(j));
        add_series(series, units, nm, "-", jarray(r->u + j, n, LO_NU));
    }
    /* the derived quantities of core's table (core/derived.h), one column per series */
    int nrows, ncols = 0;
    const lo_derived_info *dt = lo_derived_table(&nrows);
    for (int d = 0; d < nrows; d++)
        ncols += dt[d].count;
    double *o = malloc((size_t)ncols * n * sizeof(double));
    lo_derived_node *nd = malloc(sizeof *nd);
    json_t *stick = json_array();
    double jacl = 0.0, ta = job->s.touchdown_s, tb = ta + job->s.acl_window_s;
    for (int k = 0; o && nd && k < n; k++) {
        lo_derived_node_eval(s->model, k, r->x + (size_t)k * LO_NX, r->xdot + (size_t)k * LO_NX,
                             nd);
        double *row = o + (size_t)k * ncols;
        for (int d = 0; d < nrows; d++)
            for (int i = 0; i < dt[d].count; i++)
                *row++ = dt[d].evaluate(nd, i);
        json_t *pts = json_array();
        for (int b = 0; nd->have_outputs && b < LO_NBODY; b++)
            for (int e = 0; e < 2; e++)
                json_array_append_new(pts, json_pack("[o,o]", jnum(nd->out.body_points[b][e][0]),
                                                     jnum(nd->out.body_points[b][e][1])));
        json_array_append_new(stick, pts);
        if (k > 0) jacl += lo_derived_acl_step(nd, r->t[k - 1], r->t[k], ta, tb, job->s.acl_c);
    }
    free(nd);
    for (int d = 0, c = 0; o && d < nrows; d++)
        for (int i = 0; i < dt[d].count; i++, c++)
            if (!lo_derived_name(&dt[d], i, nm, sizeof nm))
                add_series(series, units, nm, dt[d].unit, jarray(o + c, n, ncols));
    free(o);
    /* the data on the grid */
    for (int i = 0; i < LO_NQ; i++) {
        if (!job->tracking->v[i]) continue;
        json_t *a = json_array();
        for (int k = 0; k < n; k++) {
            double v;
            lo_tracking_eval(job->tracking, i, r->t[k], &v, NULL);
            json_array_append_new(a, jnum(v));
        }
        snprintf(nm, sizeof nm, "data/%s", lo_coord_name(i));
        add_series(series, units, nm, lo_coord_unit(i), a);
    }

    /* verification: forward simulation of the optimal excitations, from node 0 (the optimal
     * initial state) and from node 1 (the first state the equations of motion govern: with
     * backward Euler the forces at node 0 act in no multibody row) */
    json_t *ver = verify(s, r, 0);
    if (n > 2) json_object_set_new(ver, "from_node_1", verify(s, r, 1));

    /* provenance */
    char mh[17], dh[17];
    lo_model_params_hash(p, mh);
    snprintf(dh, sizeof dh, "%016llx", (unsigned long long)job->tracking->hash);
    json_t *est = json_array();
    lo_model_params_estimates(collect_estimate, est);
    int nkp;
    const lo_knee_provenance_entry *kp = lo_knee_provenance(&nkp);
    for (int k = 0; k < nkp; k++)
        if (strchr(kp[k].tag, 'E')) json_array_append_new(est, json_string(kp[k].name));
    json_t *prov =
        json_pack("{s:s,s:s,s:s,s:s,s:s,s:s,s:{s:f,s:f,s:i,s:s,s:f,s:f,s:f},s:O,s:o}", "landopt",
                  lo_version(), "ipopt", lo_ipopt_version(), "model_hash", mh, "model_file",
                  lo_job_model_file(), "data_hash", dh, "data_origin", job->tracking->origin,
                  "grid", "t0", job->s.t0, "t1", job->s.t1, "nodes", n, "scheme", scheme_name(job),
                  "touchdown_refine", job->s.touchdown_refine, "refine_before_s",
                  job->s.refine_before_s, "refine_after_s", job->s.refine_after_s, "options",
                  job->options ? job->options : json_null(), "estimates", est);

    json_t *d = json_object();
    json_object_set_new(d, "format", json_string("landopt-result/1"));
    json_object_set_new(d, "process", json_string(lo_process_name(job->process)));
    json_object_set_new(d, "name", json_string(name));
    json_object_set_new(d, "weight", json_real(weight));
    json_object_set_new(d, "status", json_string(lo_ocp_status_name(r->status)));
    json_object_set_new(d, "message", json_string(r->message));
    json_object_set_new(d, "time", jarray(r->t, n, 1));
    json_object_set_new(d, "series", series);
    json_object_set_new(d, "units", units);
    json_object_set_new(d, "stick", stick);
    json_object_set_new(d, "objective", objective_json(r));
    json_object_set_new(json_object_get(d, "objective"), "acl_unweighted",
                        jnum(jacl * lo_job_acl_factor(&job->s)));
    json_t *tracked = json_object();
    for (int i = 0; i < LO_NQ; i++)
        if (job->sigma[i] > 0)
            json_object_set_new(tracked, lo_coord_name(i),
                                json_real(strcmp(lo_coord_unit(i), "rad")
                                              ? job->sigma[i]
                                              : job->sigma[i] * 180.0 / LO_PI));
    json_object_set_new(d, "tracked", tracked);
    json_t *lopt = json_object(); /* for OpenSim's fiber_length state [m] (opensim_sto.c) */
    for (int j = 0; j < LO_NMUS; j++)
        json_object_set_new(lopt, lo_muscle_name(j), json_real(p->muscles[j].lceopt));
    json_object_set_new(d, "muscle_lceopt_m", lopt);
    json_object_set_new(d, "solver", solver_json(r));
    json_object_set_new(json_object_get(d, "solver"), "warm_multipliers",
                        json_boolean(s->warm_multipliers_used));
    json_object_set_new(json_object_get(d, "solver"), "continuation_weight",
                        s->continuation_w > 0 ? jnum(s->continuation_w) : json_null());
    /* the final multipliers: a later job warm-started from this result on the same grid
     * continues the converged solution instead of re-converging (issue 12) */
    if (r->lambda && r->zl && r->zu) {
        int nvar = lo_ocp_nvar(s->ocp), ncon = lo_ocp_ncon(s->ocp);
        const int *rows0 = NULL;
        int n0 = lo_ocp_initial_rows(s->ocp, &rows0);
        json_t *ir = json_array();
        for (int k = 0; k < n0; k++)
            json_array_append_new(ir, json_integer(rows0[k]));
        json_object_set_new(d, "multipliers",
                            json_pack("{s:s,s:s,s:i,s:i,s:o,s:o,s:o,s:o}", "rows",
                                      job->solver.constraint_scaling, "scheme",
                                      scheme_name(job), "nvar", nvar, "ncon", ncon,
                                      "initial_envelope_rows", ir, "lambda", jarray(r->lambda, ncon, 1),
                                      "z_L", jarray(r->zl, nvar, 1), "z_U",
                                      jarray(r->zu, nvar, 1)));
    }
    json_object_set_new(d, "diagnosis", diagnosis_json(r));
    json_object_set_new(d, "verification", ver);
    json_object_set_new(d, "data_feasibility", feasibility_json(s->model, job));
    json_object_set_new(d, "provenance", prov);
    lo_result_summarize(d, NULL);
    json_object_set_new(json_object_get(d, "summary"), "touchdown_s",
                        json_real(job->s.touchdown_s));
    return d;
}

/* ------------------------------------------------------------------------------- the job */

static const char *stage_name(const lo_job *job, int k, char *buf, size_t len)
{
    switch (job->process) {
    case LO_PROC_TRACK: return "baseline";
    case LO_PROC_MINIMIZE_ACL: return "minimize_acl";
    case LO_PROC_STUDY: return k == 0 ? "baseline" : "minimize_acl";
    default: break;
    }
    snprintf(buf, len, "w=%g", job->sweep[k]);
    return buf;
}

/* The job's status is its stages' worst: cancelled > failed > infeasible > not_converged >
 * acceptable > optimal. */
static int status_rank(const char *s)
{
    static const char *const order[] = {"optimal",    "acceptable", "not_converged",
                                        "infeasible", "failed",     "cancelled"};
    for (int k = 0; k < 6; k++)
        if (!strcmp(s, order[k])) return k;
    return 4;
}

static json_t *comparison(json_t *stages)
{
    json_t *rows = json_array();
    int iters = 0;
    double secs = 0;
    const char *status = "optimal";
    for (size_t k = 0; k < json_array_size(stages); k++) {
        json_t *st = json_array_get(stages, k), *sm = json_object_get(st, "summary");
        json_t *row =
            json_pack("{s:O,s:O,s:O}", "name", json_object_get(st, "name"), "weight",
                      json_object_get(st, "weight"), "status", json_object_get(st, "status"));
        static const char *const keys[] = {"peak_acl_bw",     "peak_acl_time_s", "peak_grf_bw",
                                           "peak_grf_time_s", "rmsd_deg",        "rmsd_m",
                                           "iterations",      "solve_seconds"};
        for (int j = 0; j < 8; j++) {
            json_t *v = json_object_get(sm, keys[j]);
            if (v) json_object_set(row, keys[j], v);
        }
        iters += (int)json_integer_value(json_object_get(sm, "iterations"));
        secs += json_number_value(json_object_get(sm, "solve_seconds"));
        const char *s = json_string_value(json_object_get(st, "status"));
        if (s && status_rank(s) > status_rank(status)) status = s;
        json_array_append_new(rows, row);
    }
    return json_pack("{s:s,s:o,s:i,s:f}", "status", status, "stages", rows, "iterations", iters,
                     "solve_seconds", secs);
}

int lo_job_run(const lo_job *job, const lo_run_hooks *hooks, json_t **result, lo_error *err)
{
    *result = NULL;
    run_ctx rc_ = {hooks, "", 0, 1, lo_mono(), 0, 0};
    if (job->process == LO_PROC_SELFTEST) return run_selftest(job, &rc_, result, err);

    skier_run s;
    int rc = setup_skier(&s, job, err);
    lo_result_traj warm;
    memset(&warm, 0, sizeof warm);
    double posture[LO_NQ];
    int have_posture = 0;
    json_t *warnings = json_array();
    if (!rc && job->warm_kind != LO_SRC_NONE)
        rc = resolve(hooks, &s, job->warm_kind, job->warm_job,
                     job->warm_kind == LO_SRC_RESULT ? "/inputs/warm_start/result"
                                                     : "/inputs/warm_start/job",
                     &warm, warnings, err);
    if (!rc) {
        if (warm.n) {
            guess_from_traj(&s, &warm);
            take_multipliers(&s, &warm,
                             job->warm_kind == LO_SRC_RESULT ? "/inputs/warm_start/result"
                                                             : "/inputs/warm_start/job",
                             warnings);
        } else {
            rc = guess_from_data(&s, err);
        }
    }
    if (!rc && job->posture_kind == LO_SRC_Q) {
        memcpy(posture, job->posture_q, sizeof posture);
        have_posture = 1;
    } else if (!rc && job->posture_kind == LO_SRC_WARM && warm.n) {
        memcpy(posture, warm.x, sizeof posture);
        have_posture = 1;
    } else if (!rc && job->posture_kind == LO_SRC_JOB) {
        lo_result_traj pt;
        rc = resolve(hooks, &s, LO_SRC_JOB, job->posture_job,
                     "/inputs/constraints/initial_posture/job", &pt, warnings, err);
        if (!rc) {
            memcpy(posture, pt.x, sizeof posture);
            have_posture = 1;
        }
        lo_result_traj_cleanup(&pt);
    }
    lo_result_traj_cleanup(&warm);
    if (!rc && job->s.initial_ski)
        for (int j = LO_Q_SKI_R_J1; j < LO_NQ; j++)
            s.gx[LO_X_Q + j] = s.gx[LO_X_QD + j] = 0.0; /* node 0 agrees with the fixed values */
    if (!rc && have_posture) rc = fix_posture(&s, posture, err);
    if (rc) {
        skier_cleanup(&s);
        json_decref(warnings);
        return rc;
    }

    json_t *stages = json_array();
    rc_.stage_count = job->nsweep;
    lo_ocp_result r;
    memset(&r, 0, sizeof r);
    for (int k = 0; k < job->nsweep; k++) {
        char nb[48];
        rc_.stage = stage_name(job, k, nb, sizeof nb);
        rc_.stage_index = k;
        stage_event(&rc_);
        if (s.acl_term >= 0 && (rc = lo_ocp_set_weight(s.ocp, s.acl_term,
                                                            job->sweep[k] * lo_job_acl_factor(&job->s), err)))
            break;
        if (k > 0) {
            /* start from the neighbour; later stages hold the first stage's posture unless the
             * job says which posture to hold */
            memcpy(s.gx, r.x, (size_t)s.n * LO_NX * sizeof(double));
            memcpy(s.gu, r.u, (size_t)s.n * LO_NU * sizeof(double));
            if (!have_posture && job->posture_kind == LO_SRC_NONE && k == 1) {
                memcpy(posture, r.x, sizeof posture);
                have_posture = 1;
                if ((rc = fix_posture(&s, posture, err))) break;
            }
        }
        /* multipliers too, when the job asks for IPOPT warm starts: a later stage takes the
         * previous stage's (same problem shape: only a weight and the fixed posture differ),
         * the first the warm start's own (its result on this grid: take_multipliers) */
        lo_ocp_result prev = r;
        memset(&r, 0, sizeof r);
        lo_ocp_guess g = {s.gx, s.gu, NULL, NULL, NULL};
        lo_solver_options so = job->solver;
        lo_ocp_guess m = k > 0 ? (lo_ocp_guess){NULL, NULL, prev.lambda, prev.zl, prev.zu}
                               : (lo_ocp_guess){NULL, NULL, s.wlambda, s.wzl, s.wzu};
        /* a later stage hands over only when stage_warm_start says so (without it, it starts
         * as a cold one from the neighbour's primal solution, whatever warm_start says) */
        int hand_over = k > 0 ? so.stage_warm_start : so.warm_start || so.stage_warm_start;
        if (k > 0) so.warm_start = 0;
        if (hand_over && m.lambda && m.zl && m.zu) {
            so.warm_start = 1;
            g.lambda = m.lambda;
            g.zl = m.zl;
            g.zu = m.zu;
        }
        s.warm_multipliers_used = g.lambda != NULL;
        rc = k > 0 ? solve_continued(&s, &so, &g, job->sweep[k - 1], job->sweep[k],
                                     lo_job_acl_factor(&job->s), &rc_, &r, err)
                   : lo_ocp_solve(s.ocp, &so, &g, on_iteration, &rc_, NULL, &r, err);
        lo_ocp_result_cleanup(&prev);
        if (rc) {
            lo_error_map_pointer(err, guess_pointers);
            break;
        }
        if (rc_.cancelled) r.status = LO_OCP_CANCELLED;
        json_array_append_new(stages, stage_document(&s, &r, rc_.stage, job->sweep[k]));
        /* a stage that stopped at a limit (not_converged) still gives a usable start for the
         * next; cancelled, failed or infeasible end the job */
        if (!lo_result_status_ok(lo_ocp_status_name(r.status)) && r.status != LO_OCP_NOT_CONVERGED)
            break;
    }
    lo_ocp_result_cleanup(&r);
    skier_cleanup(&s);
    if (rc) {
        json_decref(stages);
        json_decref(warnings);
        return rc;
    }
    if (!lo_process_multistage(job->process)) {
        *result = json_incref(json_array_get(stages, 0));
        json_decref(stages);
    } else {
        json_t *last = json_array_get(stages, json_array_size(stages) - 1);
        json_t *cmp = comparison(stages);
        const char *status = json_string_value(json_object_get(cmp, "status"));
        if ((int)json_array_size(stages) < job->nsweep && !strcmp(status, "optimal"))
            status = "failed";
        char msg[512] = "";
        for (size_t k = 0; k < json_array_size(stages); k++) {
            json_t *st = json_array_get(stages, k);
            size_t used = strlen(msg);
            snprintf(msg + used, sizeof msg - used, "%s%s: %s", k ? "; " : "",
                     json_string_value(json_object_get(st, "name")),
                     json_string_value(json_object_get(st, "message")));
        }
        *result =
            json_pack("{s:s,s:s,s:s,s:s,s:o,s:o,s:O}", "format", "landopt-result/1", "process",
                      lo_process_name(job->process), "status", status, "message", msg, "stages", stages, "summary",
                      cmp, "provenance", json_object_get(last, "provenance"));
    }
    if (*result && json_array_size(warnings)) json_object_set(*result, "warnings", warnings);
    json_decref(warnings);
    if (!*result) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    return 0;
}
