/*
 * test_job_run.c: lo_job_run in-process through the runner.h hooks: the selftest (a real IPOPT
 * solve) reports every iteration and converges to the closed form; a cancel hook that says yes
 * stops it with status "cancelled"; an unresolvable warm-start reference of a skier job is an
 * error with the reference's pointer, and a resolved one is asked for by its id.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lo_test.h"
#include "runner.h"

typedef struct counter {
    int progress, stages, last_iter, cancel_after, asked;
    char asked_id[80];
    double last_fraction;
    int fraction_decreased;
} counter;

static void on_progress(void *ctx, const lo_progress *p)
{
    counter *c = ctx;
    c->progress++;
    if (p->iteration == 0 && p->objective != p->objective) c->stages++; /* stage event: NaN */
    c->last_iter = p->iteration;
    if (p->fraction < c->last_fraction) c->fraction_decreased = 1;
    c->last_fraction = p->fraction;
}

static int on_cancelled(void *ctx)
{
    counter *c = ctx;
    return c->cancel_after >= 0 && c->progress > c->cancel_after;
}

static json_t *on_resolve(void *ctx, const char *id)
{
    counter *c = ctx;
    c->asked++;
    snprintf(c->asked_id, sizeof c->asked_id, "%s", id);
    return NULL;
}

static void selftest_runs_and_reports_progress(void)
{
    json_t *doc = json_pack("{s:s}", "process", "selftest");
    lo_job *job = NULL;
    lo_error err;
    ASSERT_INT_EQ(lo_job_parse(NULL, doc, NULL, &job, &err), 0);
    counter c = {0};
    c.cancel_after = -1;
    lo_run_hooks h = {&c, on_progress, on_cancelled, on_resolve};
    json_t *res = NULL;
    ASSERT_INT_EQ(lo_job_run(job, &h, &res, &err), 0);
    EXPECT_STR_EQ(json_string_value(json_object_get(res, "status")), "optimal");
    int iters =
        (int)json_integer_value(json_object_get(json_object_get(res, "solver"), "iterations"));
    EXPECT_TRUE(iters > 0);
    EXPECT_INT_EQ(c.last_iter, iters);
    EXPECT_TRUE(c.progress >= iters + 1); /* the stage event and one per iteration */
    EXPECT_TRUE(!c.fraction_decreased && c.last_fraction > 0 && c.last_fraction < 1);
    json_t *v = json_object_get(res, "verification");
    EXPECT_TRUE(json_is_true(json_object_get(v, "passed")));
    EXPECT_TRUE(json_number_value(json_object_get(v, "max_u_error_vs_closed_form")) < 0.015);
    json_decref(res);
    /* cancelled after the third event */
    c = (counter){0};
    c.cancel_after = 3;
    ASSERT_INT_EQ(lo_job_run(job, &h, &res, &err), 0);
    EXPECT_STR_EQ(json_string_value(json_object_get(res, "status")), "cancelled");
    EXPECT_TRUE(c.last_iter <= 3);
    json_decref(res);
    lo_job_destroy(job);
    json_decref(doc);
}

static void unresolved_reference_is_an_error_at_its_pointer(void)
{
    json_t *doc =
        json_pack("{s:s,s:{s:{s:i,s:f,s:f},s:{s:s}}}", "process", "minimize_acl", "inputs", "grid",
                  "nodes", 5, "t0", -0.1, "t1", 0.06, "warm_start", "job", "baseline-42");
    lo_job *job = NULL;
    lo_error err;
    int rc = lo_job_parse(NULL, doc, NULL, &job, &err);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    const char *const *refs = lo_job_references(job);
    EXPECT_STR_EQ(refs[0], "baseline-42");
    EXPECT_TRUE(refs[1] == NULL); /* the posture comes from the same job */
    counter c = {0};
    c.cancel_after = -1;
    lo_run_hooks h = {&c, on_progress, on_cancelled, on_resolve};
    json_t *res = NULL;
    EXPECT_INT_EQ(lo_job_run(job, &h, &res, &err), LO_ENOTFOUND);
    EXPECT_STR_EQ(err.pointer, "/inputs/warm_start/job");
    EXPECT_INT_EQ(c.asked, 1);
    EXPECT_STR_EQ(c.asked_id, "baseline-42");
    EXPECT_TRUE(res == NULL);
    /* no hooks at all: the same error, no crash */
    EXPECT_INT_EQ(lo_job_run(job, NULL, &res, &err), LO_ENOTFOUND);
    lo_job_destroy(job);
    json_decref(doc);
}

/* The multi-stage logic on a tiny grid with few iterations (the solves stop at the limit, which
 * must not end a study or sweep): stage names and weights, the later stages holding the first
 * stage's posture, the ACL term only where w > 0, the comparison summary, the worst status. */
static void study_and_sweep_chain_their_stages(void)
{
    json_t *doc = json_pack("{s:s,s:{s:{s:i,s:f,s:f},s:{s:i},s:{s:[f,f,f]}}}", "process", "sweep",
                            "inputs", "grid", "nodes", 4, "t0", -0.1, "t1", 0.06, "solver",
                            "max_iter", 2, "sweep", "weights", 0.0, 0.5, 2.0);
    lo_job *job = NULL;
    lo_error err;
    int rc = lo_job_parse(NULL, doc, NULL, &job, &err);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    counter c = {0};
    c.cancel_after = -1;
    lo_run_hooks h = {&c, on_progress, on_cancelled, on_resolve};
    json_t *res = NULL;
    rc = lo_job_run(job, &h, &res, &err);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    EXPECT_INT_EQ(c.stages, 3);
    EXPECT_TRUE(!c.fraction_decreased);
    json_t *st = json_object_get(res, "stages");
    ASSERT_INT_EQ(json_array_size(st), 3);
    EXPECT_STR_EQ(json_string_value(json_object_get(res, "status")), "not_converged");
    static const char *const names[] = {"w=0", "w=0.5", "w=2"};
    json_t *q0 =
        json_object_get(json_object_get(json_array_get(st, 0), "series"), "q/knee_angle_l");
    for (int k = 0; k < 3; k++) {
        json_t *sk = json_array_get(st, (size_t)k);
        EXPECT_STR_EQ(json_string_value(json_object_get(sk, "name")), names[k]);
        json_t *obj = json_object_get(sk, "objective");
        /* the ACL term exists (all stages share one problem) and carries the stage's weight */
        double acl = json_number_value(json_object_get(obj, "acl"));
        double un = json_number_value(json_object_get(obj, "acl_unweighted"));
        double w = json_number_value(json_object_get(sk, "weight"));
        EXPECT_NEAR(acl, w * un, 1e-9 + 1e-6 * acl);
        json_t *q = json_object_get(json_object_get(sk, "series"), "q/knee_angle_l");
        if (k > 0)
            EXPECT_NEAR(json_number_value(json_array_get(q, 0)),
                        json_number_value(json_array_get(q0, 0)), 1e-12);
    }
    json_t *rows = json_object_get(json_object_get(res, "summary"), "stages");
    EXPECT_INT_EQ(json_array_size(rows), 3);
    EXPECT_TRUE(json_object_get(json_array_get(rows, 2), "peak_acl_bw") != NULL);
    json_decref(res);
    lo_job_destroy(job);
    json_decref(doc);
}

/* A warm start from a result on another grid: job A (8 nodes on [-0.1, 0.06] s, a few
 * iterations) starts job B (11 nodes on [-0.1, 0.1] s, max_iter 0, so B's result is its initial
 * guess). The oracle is the test's own linear interpolation of A's series at B's times, held at
 * A's last sample beyond A's end; the generalised coordinates are compared (IPOPT moves only
 * variables near a bound off their start, the q have none near). B's grid reaches past A's
 * end, so B's result warns about that (field provenance.grid.t0/t1) and only about that: the
 * model is the same. */
static double interp(json_t *t, json_t *v, double tt)
{
    size_t n = json_array_size(t);
    if (tt <= json_number_value(json_array_get(t, 0)))
        return json_number_value(json_array_get(v, 0));
    for (size_t k = 0; k + 1 < n; k++) {
        double a = json_number_value(json_array_get(t, k)),
               b = json_number_value(json_array_get(t, k + 1));
        if (tt <= b) {
            double w = (tt - a) / (b - a);
            return (1 - w) * json_number_value(json_array_get(v, k)) +
                   w * json_number_value(json_array_get(v, k + 1));
        }
    }
    return json_number_value(json_array_get(v, n - 1));
}

static void print_warnings(const char *what, const json_t *w)
{
    fprintf(stderr, "%s: %zu warning(s)\n", what, json_array_size(w));
    for (size_t k = 0; k < json_array_size(w); k++)
        fprintf(stderr, "   %s [%s]: %s\n",
                json_string_value(json_object_get(json_array_get(w, k), "pointer")),
                json_string_value(json_object_get(json_array_get(w, k), "field")),
                json_string_value(json_object_get(json_array_get(w, k), "message")));
}

/* 1 when warnings has one for `field` whose message contains `text` */
static int has_warning(const json_t *w, const char *field, const char *text)
{
    for (size_t k = 0; k < json_array_size(w); k++) {
        const json_t *x = json_array_get(w, k);
        const char *f = json_string_value(json_object_get(x, "field"));
        const char *m = json_string_value(json_object_get(x, "message"));
        if (f && m && !strcmp(f, field) && strstr(m, text)) return 1;
    }
    return 0;
}

static void warm_start_from_another_grid_is_interpolated(void)
{
    json_t *da = json_pack("{s:s,s:{s:{s:i,s:f,s:f},s:{s:i}}}", "process", "track", "inputs",
                           "grid", "nodes", 8, "t0", -0.1, "t1", 0.06, "solver", "max_iter", 5);
    lo_job *ja = NULL;
    lo_error err;
    ASSERT_INT_EQ(lo_job_parse(NULL, da, NULL, &ja, &err), 0);
    json_t *ra = NULL;
    ASSERT_INT_EQ(lo_job_run(ja, NULL, &ra, &err), 0);
    json_t *db = json_pack("{s:s,s:{s:{s:i,s:f,s:f},s:{s:i},s:{s:O}}}", "process", "track",
                           "inputs", "grid", "nodes", 11, "t0", -0.1, "t1", 0.1, "solver",
                           "max_iter", 0, "warm_start", "result", ra);
    lo_job *jb = NULL;
    int rc = lo_job_parse(NULL, db, NULL, &jb, &err);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    json_t *rb = NULL;
    rc = lo_job_run(jb, NULL, &rb, &err);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    json_t *ta = json_object_get(ra, "time"), *tb = json_object_get(rb, "time");
    ASSERT_INT_EQ(json_array_size(tb), 11);
    EXPECT_NEAR(json_number_value(json_array_get(tb, 10)), 0.1, 1e-12);
    static const char *const qs[] = {"q/trunk_tx",      "q/trunk_ty",     "q/trunk_tilt",
                                     "q/hip_flexion_r", "q/knee_angle_r", "q/ankle_angle_l",
                                     "q/ski_r_joint3"};
    double worst = 0;
    for (size_t i = 0; i < sizeof qs / sizeof qs[0]; i++) {
        json_t *va = json_object_get(json_object_get(ra, "series"), qs[i]);
        json_t *vb = json_object_get(json_object_get(rb, "series"), qs[i]);
        ASSERT_TRUE(va && vb);
        for (size_t k = 1; k < 11; k++) {
            double tt = json_number_value(json_array_get(tb, k));
            double want = interp(ta, va, tt), got = json_number_value(json_array_get(vb, k));
            worst = fmax(worst, fabs(got - want));
            EXPECT_NEAR(got, want, 1e-6 * (1 + fabs(want)));
        }
    }
    fprintf(stderr, "warm start across grids: worst |q - interpolated A| = %.3g\n", worst);
    const char *ha =
        json_string_value(json_object_get(json_object_get(ra, "provenance"), "model_hash"));
    const char *hb =
        json_string_value(json_object_get(json_object_get(rb, "provenance"), "model_hash"));
    EXPECT_TRUE(ha && hb && !strcmp(ha, hb));
    json_t *wb = json_object_get(rb, "warnings");
    print_warnings("B from A", wb);
    EXPECT_INT_EQ((int)json_array_size(wb), 1);
    EXPECT_TRUE(has_warning(wb, "provenance.grid.t0, provenance.grid.t1", "[-0.1, 0.06] s"));
    EXPECT_TRUE(json_object_get(ra, "warnings") == NULL); /* A had no start to check */
    json_decref(rb);
    json_decref(ra);
    lo_job_destroy(jb);
    lo_job_destroy(ja);
    json_decref(db);
    json_decref(da);
}

/* Parses and runs a job document (d stays the caller's); the result, or NULL with the error
 * printed under `who`. */
static json_t *run_doc(const json_t *d, const char *who)
{
    lo_job *j = NULL;
    lo_error err;
    json_t *r = NULL;
    int rc = lo_job_parse(NULL, d, NULL, &j, &err);
    if (!rc) rc = lo_job_run(j, NULL, &r, &err);
    if (rc) fprintf(stderr, "%s: %s: %s\n", who, err.pointer, err.text);
    lo_job_destroy(j);
    return rc ? NULL : r;
}

/* Runs a track job of `nodes` nodes on [-0.1, t1] s (max_iter 0: the result is its guess) with
 * the given model overrides (NULL: none) and warm start result (NULL: none). */
static json_t *run_track(int nodes, double t1, json_t *model, json_t *warm)
{
    json_t *d = json_pack("{s:s,s:{s:{s:i,s:f,s:f},s:{s:i}}}", "process", "track", "inputs",
                          "grid", "nodes", nodes, "t0", -0.1, "t1", t1, "solver", "max_iter", 0);
    json_t *in = json_object_get(d, "inputs");
    if (model) json_object_set_new(in, "model", model);
    if (warm) json_object_set_new(in, "warm_start", json_pack("{s:O}", "result", warm));
    json_t *r = run_doc(d, "run_track");
    json_decref(d);
    return r;
}

/* A warm start from another model is detected: the result of A (the default model) starts B,
 * whose inputs.model doubles the snow stiffness. The oracle is the two results' own
 * provenance.model_hash (each computed from the parameters that job ran with): B warns with
 * field provenance.model_hash and names both hashes; the same start on the same model and grid
 * gives no warning at all; on 11 nodes instead of 8 (same interval) the warning is the grid's
 * (field provenance.grid, both grids named); a start whose provenance was stripped (a
 * hand-made result) is named as unchecked. */
static void warm_start_from_another_model_is_detected(void)
{
    json_t *ra = run_track(8, 0.06, NULL, NULL);
    ASSERT_TRUE(ra != NULL);
    const char *ha =
        json_string_value(json_object_get(json_object_get(ra, "provenance"), "model_hash"));
    ASSERT_TRUE(ha != NULL);

    json_t *same = run_track(8, 0.06, NULL, ra);
    ASSERT_TRUE(same != NULL);
    print_warnings("same model and grid", json_object_get(same, "warnings"));
    EXPECT_TRUE(json_object_get(same, "warnings") == NULL);

    json_t *rb = run_track(8, 0.06, json_pack("{s:{s:f}}", "snow", "stiffness", 2e4), ra);
    ASSERT_TRUE(rb != NULL);
    const char *hb =
        json_string_value(json_object_get(json_object_get(rb, "provenance"), "model_hash"));
    ASSERT_TRUE(hb != NULL);
    EXPECT_TRUE(strcmp(ha, hb) != 0);
    json_t *wb = json_object_get(rb, "warnings");
    print_warnings("stiffer snow from the default model", wb);
    EXPECT_INT_EQ((int)json_array_size(wb), 1);
    EXPECT_TRUE(has_warning(wb, "provenance.model_hash", ha));
    EXPECT_TRUE(has_warning(wb, "provenance.model_hash", hb));
    EXPECT_TRUE(has_warning(wb, "provenance.model_hash", "same model"));
    EXPECT_STR_EQ(json_string_value(json_object_get(json_array_get(wb, 0), "pointer")),
                  "/inputs/warm_start/result");

    /* the same interval on 11 nodes: inside A's span, so "another grid, interpolated" */
    json_t *rg = run_track(11, 0.06, NULL, ra);
    ASSERT_TRUE(rg != NULL);
    json_t *wg = json_object_get(rg, "warnings");
    print_warnings("11 nodes from 8", wg);
    EXPECT_INT_EQ((int)json_array_size(wg), 1);
    EXPECT_TRUE(has_warning(wg, "provenance.grid", "8 nodes on [-0.1, 0.06] s"));
    EXPECT_TRUE(has_warning(wg, "provenance.grid", "this job: 11 nodes"));
    json_decref(rg);

    json_t *bare = json_deep_copy(ra);
    json_object_del(bare, "provenance");
    json_t *rc = run_track(8, 0.06, NULL, bare);
    ASSERT_TRUE(rc != NULL);
    json_t *wc = json_object_get(rc, "warnings");
    print_warnings("start without provenance", wc);
    EXPECT_TRUE(has_warning(wc, "provenance.model_hash", "no provenance.model_hash"));

    json_decref(rc);
    json_decref(bare);
    json_decref(rb);
    json_decref(same);
    json_decref(ra);
}

/* Runs a track job on 8 nodes of [-0.1, 0.06] s, max_iter 0, with node 0's muscle envelope
 * (constraints.initial_muscle_envelope) on or off, from warm (NULL: cold; else
 * solver.warm_start 1). */
static json_t *run_node0(json_t *warm, int envelope)
{
    json_t *d = json_pack("{s:s,s:{s:{s:i,s:f,s:f},s:{s:i,s:i},s:{s:b}}}", "process", "track",
                          "inputs", "grid", "nodes", 8, "t0", -0.1, "t1", 0.06, "solver",
                          "max_iter", 0, "warm_start", warm != NULL, "constraints",
                          "initial_muscle_envelope", envelope);
    if (warm)
        json_object_set_new(json_object_get(d, "inputs"), "warm_start",
                            json_pack("{s:O}", "result", warm));
    json_t *r = run_doc(d, "run_node0");
    json_decref(d);
    return r;
}

static int warm_multipliers_used(const json_t *r)
{
    return json_is_true(json_object_get(json_object_get(r, "solver"), "warm_multipliers"));
}

/* The multipliers of node 0's envelope rows (core/ocp.h, "Node 0") are the last 32 of lambda
 * (16 lower points, 16 upper), and a result names their rows (multipliers.initial_envelope_rows:
 * the 16 contraction rows). A start with the same layout hands its multipliers over; one stored
 * before it is not handed them: round 6's (no node-0 rows, lambda 32 shorter) and the first
 * form's (round 7's equations at node 0: multipliers.initial_rows, the 32 muscle rows, and a
 * lambda of the same length as this layout's), and one whose rows differ. The stage then starts
 * its duals cold and a warning with field multipliers.initial_envelope_rows says why. */
static void warm_multipliers_need_the_same_rows(void)
{
    /* off by default: no node-0 rows, and a round-6 layout is this one */
    json_t *rd = run_node0(NULL, 0);
    ASSERT_TRUE(rd != NULL);
    json_t *md = json_object_get(rd, "multipliers");
    EXPECT_INT_EQ((int)json_integer_value(json_object_get(md, "ncon")), 7 * 82);
    EXPECT_INT_EQ((int)json_array_size(json_object_get(md, "initial_envelope_rows")), 0);
    json_t *r6 = json_deep_copy(rd);
    json_object_del(json_object_get(r6, "multipliers"), "initial_envelope_rows");
    json_t *rw = run_node0(r6, 0);
    ASSERT_TRUE(rw != NULL);
    print_warnings("a round-6 start, envelope off", json_object_get(rw, "warnings"));
    EXPECT_TRUE(json_object_get(rw, "warnings") == NULL);
    EXPECT_TRUE(warm_multipliers_used(rw));
    json_decref(rw);
    json_decref(r6);
    json_decref(rd);

    json_t *ra = run_node0(NULL, 1);
    ASSERT_TRUE(ra != NULL);
    json_t *m = json_object_get(ra, "multipliers");
    ASSERT_TRUE(m != NULL);
    json_t *ir = json_object_get(m, "initial_envelope_rows");
    long ncon = (long)json_integer_value(json_object_get(m, "ncon"));
    fprintf(stderr, "multipliers: ncon %ld, %zu node-0 envelope rows, the first %lld, lambda %zu\n",
            ncon, json_array_size(ir), json_integer_value(json_array_get(ir, 0)),
            json_array_size(json_object_get(m, "lambda")));
    EXPECT_INT_EQ((int)json_array_size(ir), 16);
    EXPECT_INT_EQ((int)ncon, 7 * 82 + 2 * 16);
    EXPECT_INT_EQ((int)json_integer_value(json_array_get(ir, 0)), 66); /* contraction/iliopsoas_r */
    EXPECT_TRUE(json_object_get(m, "initial_rows") == NULL);

    json_t *same = run_node0(ra, 1);
    ASSERT_TRUE(same != NULL);
    print_warnings("same layout", json_object_get(same, "warnings"));
    EXPECT_TRUE(json_object_get(same, "warnings") == NULL);
    EXPECT_TRUE(warm_multipliers_used(same));

    /* a result as round 6 wrote it: no node-0 rows in lambda, no initial_envelope_rows */
    json_t *old = json_deep_copy(ra);
    json_t *om = json_object_get(old, "multipliers");
    json_object_del(om, "initial_envelope_rows");
    json_object_set_new(om, "ncon", json_integer(7 * 82));
    json_t *lam = json_object_get(om, "lambda");
    while (json_array_size(lam) > 7 * 82)
        json_array_remove(lam, json_array_size(lam) - 1);
    json_t *ro = run_node0(old, 1);
    ASSERT_TRUE(ro != NULL);
    json_t *wo = json_object_get(ro, "warnings");
    print_warnings("a start stored before node 0's rows", wo);
    EXPECT_TRUE(has_warning(wo, "multipliers.initial_envelope_rows",
                            "574 constraint rows with no node-0"));
    EXPECT_TRUE(!warm_multipliers_used(ro));

    /* a result as the first form wrote it: ncon the same (7 * 82 + 32), initial_rows the 32
     * activation and contraction rows, no initial_envelope_rows */
    json_t *first = json_deep_copy(ra);
    json_t *fm = json_object_get(first, "multipliers");
    json_object_del(fm, "initial_envelope_rows");
    json_t *fr = json_array();
    for (int r = 50; r < 82; r++)
        json_array_append_new(fr, json_integer(r));
    json_object_set_new(fm, "initial_rows", fr);
    json_t *rf = run_node0(first, 1);
    ASSERT_TRUE(rf != NULL);
    json_t *wf = json_object_get(rf, "warnings");
    print_warnings("a start of the first form (equations at node 0)", wf);
    EXPECT_TRUE(has_warning(wf, "multipliers.initial_envelope_rows",
                            "606 constraint rows with no node-0"));
    EXPECT_TRUE(!warm_multipliers_used(rf));

    /* the same count, other rows: not handed over either */
    json_t *other = json_deep_copy(ra);
    json_array_set_new(
        json_object_get(json_object_get(other, "multipliers"), "initial_envelope_rows"), 0,
        json_integer(50));
    json_t *rx = run_node0(other, 1);
    ASSERT_TRUE(rx != NULL);
    json_t *wx = json_object_get(rx, "warnings");
    print_warnings("other node-0 rows", wx);
    EXPECT_TRUE(has_warning(wx, "multipliers.initial_envelope_rows", "with other node-0"));
    EXPECT_TRUE(!warm_multipliers_used(rx));

    json_decref(rx), json_decref(other), json_decref(rf), json_decref(first);
    json_decref(ro), json_decref(old), json_decref(same), json_decref(ra);
}

/* grid.refine_before_s and grid.refine_after_s move the dense window: a 21-node track job on
 * [-0.1, 0.06] s with the window [-0.05, 0.05] s. The oracle is the grid's definition, not its
 * code: every step that lies inside the window is touchdown_refine (4) times shorter than every
 * step outside it, the dense steps begin at the window's start (to within one coarse step's
 * part), and the result's provenance.grid names the window; the default window (-0.01 s) puts
 * its first dense step later. */
static void refinement_window_is_the_jobs(void)
{
    double win[2][2] = {{0.05, 0.05}, {NAN, NAN}};
    double first_dense[2];
    for (int v = 0; v < 2; v++) {
        json_t *d = json_pack("{s:s,s:{s:{s:i,s:f,s:f},s:{s:i}}}", "process", "track", "inputs",
                              "grid", "nodes", 21, "t0", -0.1, "t1", 0.06, "solver", "max_iter", 0);
        json_t *g = json_object_get(json_object_get(d, "inputs"), "grid");
        if (isfinite(win[v][0])) {
            json_object_set_new(g, "refine_before_s", json_real(win[v][0]));
            json_object_set_new(g, "refine_after_s", json_real(win[v][1]));
        }
        json_t *r = run_doc(d, "refinement_window_is_the_jobs");
        ASSERT_TRUE(r != NULL);
        json_t *t = json_object_get(r, "time");
        ASSERT_INT_EQ(json_array_size(t), 21);
        double hin = INFINITY, hin_max = 0, hout = 0, hout_min = INFINITY;
        first_dense[v] = NAN;
        for (size_t k = 0; k + 1 < 21; k++) {
            double a = json_number_value(json_array_get(t, k)),
                   b = json_number_value(json_array_get(t, k + 1));
            double lo = v ? -0.01 : -win[v][0], hi = v ? 0.1 : win[v][1];
            if (a >= lo - 1e-12 && b <= hi + 1e-12) {
                hin = fmin(hin, b - a), hin_max = fmax(hin_max, b - a);
                if (!isfinite(first_dense[v])) first_dense[v] = a;
            } else if (b <= lo + 1e-12 || a >= hi - 1e-12) {
                hout = fmax(hout, b - a), hout_min = fmin(hout_min, b - a);
            }
        }
        fprintf(stderr,
                "window %s: dense steps %.4g..%.4g s, outside %.4g..%.4g s (ratio %.4g, want "
                "4), first dense node %.4g s\n",
                v ? "default" : "[-0.05, 0.05] s", hin, hin_max, hout_min, hout, hout / hin,
                first_dense[v]);
        EXPECT_NEAR(hin_max, hin, 1e-12);
        EXPECT_NEAR(hout_min, hout, 1e-12);
        EXPECT_NEAR(hout / hin, 4.0, 1e-9);
        json_t *pg = json_object_get(json_object_get(r, "provenance"), "grid");
        EXPECT_NEAR(json_number_value(json_object_get(pg, "refine_before_s")),
                    v ? 0.01 : win[v][0], 1e-12);
        EXPECT_NEAR(json_number_value(json_object_get(pg, "refine_after_s")),
                    v ? 0.1 : win[v][1], 1e-12);
        if (!v) EXPECT_TRUE(first_dense[v] >= -0.05 - 1e-12 && first_dense[v] < -0.05 + hout);
        json_decref(r);
        json_decref(d);
    }
    EXPECT_TRUE(first_dense[1] > first_dense[0] + 0.03);
}

int main(void)
{
    TEST_RUN(selftest_runs_and_reports_progress);
    TEST_RUN(unresolved_reference_is_an_error_at_its_pointer);
    TEST_RUN(study_and_sweep_chain_their_stages);
    TEST_RUN(warm_start_from_another_grid_is_interpolated);
    TEST_RUN(warm_start_from_another_model_is_detected);
    TEST_RUN(refinement_window_is_the_jobs);
    TEST_RUN(warm_multipliers_need_the_same_rows);
    return TEST_DONE();
}
