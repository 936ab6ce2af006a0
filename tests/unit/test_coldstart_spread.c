/*
 * test_coldstart_spread.c: cold starts of the baseline (process track, the bundled reference
 * landing) on a small grid (12 nodes over the default [-0.1, 0.27] s, touchdown-refined) from
 * five seeded perturbations of the data guess (solver guess_perturbation 0.02 of
 * each variable's nominal size, guess_seed 1..5, in the default shape `modes` since round 7;
 * api/FORMATS.md) at the job-default tolerances.
 *
 * Checks (issue 12): every start converges; the objective and the peak ACL force (the larger of
 * the two knees' peaks, the landing's headline figure) spread by less than 2 % ((max - min) /
 * mean) over the five; and a solve is bit-repeatable: the quickest of the five run again gives
 * the same objective, peak ACL force and iteration count to the last bit. Prints every start and
 * the spreads, each knee's too (the default-grid figures are bench/bench_coldstart.sh). About 20
 * s CPU in all (12 nodes, 60-270 iterations per start). Last, seed 1 with hessian_shift 0.5 (the
 * adapter's predicted inertia correction) must end at the same optimum within 2 % by another path.
 *
 * Measured on main's reference landing of f72f770: objectives within 0.44 %, the right knee's
 * peak (2.06-2.08 BW) within 1.1 %, the left knee's, ten times smaller (0.21-0.23 BW), within
 * 9.3 % (0.02 BW): the starts end in nearby local minima. On the short window [-0.1, 0.06] s one
 * of five starts ended optimal at an objective 80 times the others' (another local minimum).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lo_test.h"
#include "runner.h"

#define STARTS 5

typedef struct outcome {
    char status[24];
    int iterations;
    double objective, acl_r, acl_l;
} outcome;

/* shift: solver hessian_shift (0: the default, none) */
static int solve(int seed, double amp, double shift, outcome *out)
{
    json_t *doc = json_pack("{s:s,s:{s:{s:i},s:{s:f,s:i,s:f}}}", "process", "track", "inputs",
                            "grid", "nodes", 12, "solver", "guess_perturbation", amp,
                            "guess_seed", seed, "hessian_shift", shift);
    lo_job *job = NULL;
    lo_error err;
    int rc = lo_job_parse(NULL, doc, NULL, &job, &err);
    json_decref(doc);
    if (rc) {
        fprintf(stderr, "%s: %s\n", err.pointer, err.text);
        return rc;
    }
    json_t *res = NULL;
    rc = lo_job_run(job, NULL, &res, &err);
    lo_job_destroy(job);
    if (rc) {
        fprintf(stderr, "%s: %s\n", err.pointer, err.text);
        return rc;
    }
    const char *st = json_string_value(json_object_get(res, "status"));
    snprintf(out->status, sizeof out->status, "%s", st ? st : "?");
    out->iterations =
        (int)json_integer_value(json_object_get(json_object_get(res, "solver"), "iterations"));
    out->objective =
        json_number_value(json_object_get(json_object_get(res, "objective"), "total"));
    json_t *acl = json_object_get(json_object_get(res, "summary"), "peak_acl_bw");
    out->acl_r = json_number_value(json_object_get(acl, "r"));
    out->acl_l = json_number_value(json_object_get(acl, "l"));
    json_decref(res);
    return 0;
}

static double spread(const double *v, int n)
{
    double lo = v[0], hi = v[0], sum = 0;
    for (int k = 0; k < n; k++) {
        lo = fmin(lo, v[k]);
        hi = fmax(hi, v[k]);
        sum += v[k];
    }
    return (hi - lo) / (sum / n);
}

static outcome g_start[STARTS]; /* the five starts, for the repeat */
static int g_have_starts;

static void five_cold_starts_agree_within_two_percent(void)
{
    double obj[STARTS], ar[STARTS], al[STARTS], am[STARTS];
    for (int k = 0; k < STARTS; k++) {
        outcome o;
        ASSERT_INT_EQ(solve(k + 1, 0.02, 0.0, &o), 0);
        g_start[k] = o;
        printf("seed %d: %s, %d iterations, objective %.6f, peak ACL %.4f / %.4f BW\n", k + 1,
               o.status, o.iterations, o.objective, o.acl_r, o.acl_l);
        EXPECT_TRUE(!strcmp(o.status, "optimal") || !strcmp(o.status, "acceptable"));
        obj[k] = o.objective, ar[k] = o.acl_r, al[k] = o.acl_l, am[k] = fmax(o.acl_r, o.acl_l);
    }
    double so = spread(obj, STARTS), sm = spread(am, STARTS);
    printf("spread (max - min) / mean: objective %.3f %%, peak ACL force %.3f %% (limit 2 %% "
           "each); per knee: right %.3f %%, left %.3f %%\n",
           100 * so, 100 * sm, 100 * spread(ar, STARTS), 100 * spread(al, STARTS));
    EXPECT_TRUE(so < 0.02);
    EXPECT_TRUE(sm < 0.02);
    g_have_starts = 1;
}

/* the start of the five that took the fewest iterations, solved again */
static void a_solve_is_bit_repeatable(void)
{
    ASSERT_TRUE(g_have_starts);
    int k = 0;
    for (int j = 1; j < STARTS; j++)
        if (g_start[j].iterations < g_start[k].iterations) k = j;
    outcome a = g_start[k], b;
    ASSERT_INT_EQ(solve(k + 1, 0.02, 0.0, &b), 0);
    printf("seed %d twice: %d / %d iterations, objective %.17g / %.17g, peak ACL right %.17g / "
           "%.17g\n", k + 1, a.iterations, b.iterations, a.objective, b.objective, a.acl_r,
           b.acl_r);
    EXPECT_INT_EQ(a.iterations, b.iterations);
    EXPECT_TRUE(memcmp(&a.objective, &b.objective, sizeof(double)) == 0);
    EXPECT_TRUE(memcmp(&a.acl_r, &b.acl_r, sizeof(double)) == 0);
    EXPECT_TRUE(memcmp(&a.acl_l, &b.acl_l, sizeof(double)) == 0);
}

/* hessian_shift (ipopt_adapter.c): the same start with the predicted inertia correction ends at
 * the same optimum (within the 2 % of the spread), by another path (the shift acted) */
static void the_predicted_shift_reaches_the_same_optimum(void)
{
    ASSERT_TRUE(g_have_starts);
    outcome a = g_start[0], b;
    ASSERT_INT_EQ(solve(1, 0.02, 0.5, &b), 0);
    printf("seed 1, hessian_shift 0 / 0.5: %s / %s, %d / %d iterations, objective %.9f / %.9f, "
           "peak ACL right %.5f / %.5f BW\n",
           a.status, b.status, a.iterations, b.iterations, a.objective, b.objective, a.acl_r,
           b.acl_r);
    EXPECT_TRUE(!strcmp(b.status, "optimal") || !strcmp(b.status, "acceptable"));
    EXPECT_TRUE(fabs(b.objective - a.objective) < 0.02 * a.objective);
    EXPECT_TRUE(fabs(b.acl_r - a.acl_r) < 0.02 * a.acl_r);
    EXPECT_TRUE(a.iterations != b.iterations ||
                memcmp(&a.objective, &b.objective, sizeof(double)) != 0);
}

int main(void)
{
    TEST_RUN(five_cold_starts_agree_within_two_percent);
    TEST_RUN(a_solve_is_bit_repeatable);
    TEST_RUN(the_predicted_shift_reaches_the_same_optimum);
    return TEST_DONE();
}
