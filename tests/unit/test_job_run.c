/*
 * test_job_run.c: lo_job_run in-process through the runner.h hooks: the selftest (a real IPOPT
 * solve) reports every iteration and converges to the closed form; a cancel hook that says yes
 * stops it with status "cancelled"; an unresolvable warm-start reference of a skier job is an
 * error with the reference's pointer, and a resolved one is asked for by its id.
 */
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
    if (p->iteration == 0) c->stages++;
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

int main(void)
{
    TEST_RUN(selftest_runs_and_reports_progress);
    TEST_RUN(unresolved_reference_is_an_error_at_its_pointer);
    return TEST_DONE();
}
