/*
 * test_campaign.c: a campaign's random numbers, sampling, sample jobs and statistics against
 * hand computations (api/campaign_stats.h, api/campaign.h).
 *
 * - splitmix64 from state 1234567 gives the published first outputs 6457827717110365317,
 *   3203168211198807973, 9817491932198370423; xoshiro256** from state {1, 2, 3, 4} gives 11520
 *   (rotl(2 * 5, 7) * 9), then 0 (s[1] is 2 ^ 2 = 0 after one step), by hand;
 * - quantiles (Hyndman-Fan 7) of {1, 2, 3, 4, 10}: q05 1.2, q25 2, median 3, q95 8.8; ranks of
 *   {10, 20, 20, 30, 20} are {1, 3, 3, 5, 3}; Spearman of x {1, 2, 2, 3}, y {1, 3, 2, 4} (a tie)
 *   is 4.5 / sqrt(4.5 * 5) = 3 / sqrt(10);
 * - a sample's values depend only on (seed, index): the same with 4 or 10 samples, the same in a
 *   second parse, other with another seed; normal draws stay within +-truncate sd, uniform ones
 *   within [min, max]; the mean and sd of 4000 draws are those asked for within sampling error;
 * - a sample's job carries the base data with the offsets: knee_angle_r + offset before
 *   touchdown, fading to 0 after fade_s; trunk_ty - v (t - tc) before touchdown; the left leg
 *   delayed (q_l(t - d)); model estimates scaled, others refused;
 * - the report of hand-made summaries: quantiles, share above the failure load, Spearman,
 *   non-converged and not-run samples counted, minimize_acl reductions.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "campaign.h"
#include "campaign_stats.h"
#include "job.h"
#include "lo_test.h"

static void prng_vectors(void)
{
    uint64_t s = 1234567;
    uint64_t a = lo_splitmix64(&s), b = lo_splitmix64(&s), c = lo_splitmix64(&s);
    printf("splitmix64(1234567): %llu %llu %llu\n", (unsigned long long)a, (unsigned long long)b,
           (unsigned long long)c);
    EXPECT_TRUE(a == 6457827717110365317ULL);
    EXPECT_TRUE(b == 3203168211198807973ULL);
    EXPECT_TRUE(c == 9817491932198370423ULL);
    lo_rng r = {{1, 2, 3, 4}};
    uint64_t x0 = lo_rng_next(&r), x1 = lo_rng_next(&r);
    printf("xoshiro256**({1,2,3,4}): %llu %llu (by hand 11520 0)\n", (unsigned long long)x0,
           (unsigned long long)x1);
    EXPECT_TRUE(x0 == 11520ULL);
    EXPECT_TRUE(x1 == 0ULL);
    /* uniform = top 53 bits; normal = Box-Muller of the next two uniforms */
    lo_rng p, q;
    lo_rng_seed(&p, 42, 7);
    lo_rng_seed(&q, 42, 7);
    double u = lo_rng_uniform(&p);
    uint64_t raw = lo_rng_next(&q);
    EXPECT_NEAR(u, (double)(raw >> 11) / 9007199254740992.0, 0);
    double u1 = lo_rng_uniform(&q), u2 = lo_rng_uniform(&q);
    double z = lo_rng_normal(&p);
    EXPECT_NEAR(z, sqrt(-2 * log(1 - u1)) * cos(2 * M_PI * u2), 1e-15);
    lo_rng_seed(&p, 42, 8);
    lo_rng_seed(&q, 43, 7);
    lo_rng_seed(&r, 42, 7);
    uint64_t v8 = lo_rng_next(&p), v43 = lo_rng_next(&q), v7 = lo_rng_next(&r);
    EXPECT_TRUE(v8 != v7 && v43 != v7);
}

static void quantiles_ranks_spearman(void)
{
    double x[5] = {10, 1, 4, 3, 2};
    lo_stats_sort(x, 5);
    EXPECT_NEAR(lo_stats_quantile(x, 5, 0.05), 1.2, 1e-12);
    EXPECT_NEAR(lo_stats_quantile(x, 5, 0.25), 2.0, 1e-12);
    EXPECT_NEAR(lo_stats_quantile(x, 5, 0.5), 3.0, 1e-12);
    EXPECT_NEAR(lo_stats_quantile(x, 5, 0.95), 8.8, 1e-12);
    EXPECT_NEAR(lo_stats_quantile(x, 5, 0), 1.0, 0);
    EXPECT_NEAR(lo_stats_quantile(x, 5, 1), 10.0, 0);
    double one = 7;
    EXPECT_NEAR(lo_stats_quantile(&one, 1, 0.3), 7.0, 0);
    EXPECT_TRUE(isnan(lo_stats_quantile(x, 0, 0.5)));
    EXPECT_NEAR(lo_stats_mean(x, 5), 4.0, 1e-12);
    double t[5] = {10, 20, 20, 30, 20}, rk[5];
    int iw[5];
    lo_stats_ranks(t, 5, rk, iw);
    printf("ranks of {10,20,20,30,20}: %g %g %g %g %g (by hand 1 3 3 5 3)\n", rk[0], rk[1], rk[2],
           rk[3], rk[4]);
    EXPECT_NEAR(rk[0], 1, 0);
    EXPECT_NEAR(rk[1], 3, 0);
    EXPECT_NEAR(rk[2], 3, 0);
    EXPECT_NEAR(rk[3], 5, 0);
    EXPECT_NEAR(rk[4], 3, 0);
    double sx[4] = {1, 2, 2, 3}, sy[4] = {1, 3, 2, 4}, w[8];
    int iw4[4];
    double rho = lo_stats_spearman(sx, sy, 4, w, iw4);
    printf("spearman with a tie: %.12f (by hand 3/sqrt(10) = %.12f)\n", rho, 3 / sqrt(10));
    EXPECT_NEAR(rho, 3 / sqrt(10), 1e-12);
    double dy[4] = {4, 3, 2, 1};
    double inc[4] = {1, 2, 3, 4};
    EXPECT_NEAR(lo_stats_spearman(inc, dy, 4, w, iw4), -1.0, 1e-12);
    double cst[4] = {5, 5, 5, 5};
    EXPECT_TRUE(isnan(lo_stats_spearman(cst, dy, 4, w, iw4)));
    EXPECT_TRUE(isnan(lo_stats_spearman(inc, dy, 2, w, iw4)));
}

static lo_campaign *parse_text(const char *text, lo_error *err, int *rc)
{
    json_error_t je;
    json_t *doc = json_loads(text, 0, &je);
    if (!doc) {
        fprintf(stderr, "bad test JSON: %s\n", je.text);
        *rc = -1;
        return NULL;
    }
    lo_job_limits lim;
    lo_job_limits_default(&lim);
    lo_campaign *c = NULL;
    lo_error_clear(err);
    *rc = lo_campaign_parse(doc, &lim, &c, err);
    json_decref(doc);
    return c;
}

#define GRID "\"grid\": {\"t0\": -0.1, \"t1\": 0.06, \"nodes\": 8}"

static void sampling_is_reproducible(void)
{
    lo_error err;
    int rc;
    lo_campaign *a = parse_text(
        "{\"inputs\": {" GRID ", \"campaign\": {\"samples\": 4, \"seed\": 9}}}", &err, &rc);
    ASSERT_INT_EQ(rc, 0);
    lo_campaign *b = parse_text(
        "{\"inputs\": {" GRID ", \"campaign\": {\"samples\": 10, \"seed\": 9}}}", &err, &rc);
    ASSERT_INT_EQ(rc, 0);
    lo_campaign *c = parse_text(
        "{\"inputs\": {" GRID ", \"campaign\": {\"samples\": 4, \"seed\": 10}}}", &err, &rc);
    ASSERT_INT_EQ(rc, 0);
    int nv = lo_campaign_nvars(a);
    EXPECT_INT_EQ(nv, 9);
    EXPECT_STR_EQ(lo_campaign_var_name(a, 0), "ankle_angle_l_deg"); /* name order */
    EXPECT_STR_EQ(lo_campaign_sample_process(a), "study");
    double va[LO_CAMPAIGN_VARS_MAX], vb[LO_CAMPAIGN_VARS_MAX], vc[LO_CAMPAIGN_VARS_MAX];
    for (int i = 0; i < 4; i++) {
        lo_campaign_sample_values(a, i, va);
        lo_campaign_sample_values(b, i, vb);
        lo_campaign_sample_values(c, i, vc);
        int same = 1, other = 0;
        for (int k = 0; k < nv; k++) {
            same &= va[k] == vb[k];
            other |= va[k] != vc[k];
        }
        printf("sample %d: %s %+.6f (N=4), %+.6f (N=10), %+.6f (seed 10)\n", i,
               lo_campaign_var_name(a, 0), va[0], vb[0], vc[0]);
        EXPECT_TRUE(same);
        EXPECT_TRUE(other);
    }
    /* the same sample job twice: identical text (the daemon's idempotent re-creation needs it) */
    json_t *j1 = NULL, *j2 = NULL;
    ASSERT_INT_EQ(lo_campaign_sample_job(a, 3, &j1, &err), 0);
    ASSERT_INT_EQ(lo_campaign_sample_job(b, 3, &j2, &err), 0);
    char *t1 = json_dumps(j1, JSON_COMPACT), *t2 = json_dumps(j2, JSON_COMPACT);
    EXPECT_TRUE(t1 && t2 && !strcmp(t1, t2));
    free(t1);
    free(t2);
    json_decref(j1);
    json_decref(j2);
    lo_campaign_destroy(a);
    lo_campaign_destroy(b);
    lo_campaign_destroy(c);
}

static void distributions(void)
{
    lo_error err;
    int rc;
    lo_campaign *c = parse_text(
        "{\"inputs\": {" GRID ", \"campaign\": {\"samples\": 4000, \"seed\": 1, \"perturb\": {"
        "\"trunk_tilt_deg\": {\"dist\": \"normal\", \"mean\": 1, \"sd\": 4, \"truncate\": 2},"
        "\"knee_angle_r_deg\": {\"dist\": \"normal\", \"sd\": 5, \"truncate\": 0},"
        "\"normal_velocity_m_s\": {\"dist\": \"uniform\", \"min\": -0.5, \"max\": 1.5}}}}}",
        &err, &rc);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    /* name order: knee_angle_r_deg, normal_velocity_m_s, trunk_tilt_deg */
    double s[3] = {0}, s2[3] = {0}, lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    int n = 4000;
    for (int i = 0; i < n; i++) {
        double v[LO_CAMPAIGN_VARS_MAX];
        lo_campaign_sample_values(c, i, v);
        for (int k = 0; k < 3; k++) {
            s[k] += v[k];
            s2[k] += v[k] * v[k];
            if (v[k] < lo[k]) lo[k] = v[k];
            if (v[k] > hi[k]) hi[k] = v[k];
        }
    }
    double m[3], sd[3];
    for (int k = 0; k < 3; k++) {
        m[k] = s[k] / n;
        sd[k] = sqrt(s2[k] / n - m[k] * m[k]);
        printf("%s: mean %.4f sd %.4f min %.4f max %.4f\n", lo_campaign_var_name(c, k), m[k], sd[k],
               lo[k], hi[k]);
    }
    /* 4000 draws: standard error of the mean 5/63 = 0.08, of the sd about 1.1 % */
    EXPECT_NEAR(m[0], 0.0, 0.3);
    EXPECT_NEAR(sd[0], 5.0, 0.2);
    EXPECT_TRUE(hi[0] > 15 && lo[0] < -15); /* untruncated: beyond 3 sd occurs (p ~ 0.27 %) */
    EXPECT_NEAR(m[1], 0.5, 0.03);           /* uniform [-0.5, 1.5]: mean 0.5, sd 2/sqrt(12) */
    EXPECT_NEAR(sd[1], 2 / sqrt(12.0), 0.02);
    EXPECT_TRUE(lo[1] >= -0.5 && hi[1] < 1.5);
    EXPECT_TRUE(lo[2] >= 1 - 2 * 4 && hi[2] <= 1 + 2 * 4); /* truncated at 2 sd about mean 1 */
    EXPECT_NEAR(m[2], 1.0, 0.2);
    /* a normal truncated at +-2 sd has sd 0.8796 sigma (E[z^2 | |z|<2] = 1 - 4 phi(2)/0.9545) */
    EXPECT_NEAR(sd[2], 4 * 0.8796, 0.15);
    lo_campaign_destroy(c);
}

/* value of signal name at sample k of a job's inline tracking data */
static double sig(const json_t *job, const char *name, int k)
{
    return json_number_value(json_array_get(
        json_object_get(
            json_object_get(json_object_get(json_object_get(job, "inputs"), "tracking"), "signals"),
            name),
        (size_t)k));
}

static void sample_job_perturbs_the_data(void)
{
    lo_error err;
    int rc;
    lo_campaign *c = parse_text(
        "{\"inputs\": {" GRID ", \"campaign\": {\"samples\": 2, \"seed\": 3, \"fade_s\": 0.05,"
        " \"stages\": \"baseline\", \"perturb\": {"
        "\"knee_angle_r_deg\": {\"dist\": \"uniform\", \"min\": 4, \"max\": 4},"
        "\"normal_velocity_m_s\": {\"dist\": \"uniform\", \"min\": 0.5, \"max\": 0.5},"
        "\"left_touchdown_delay_s\": {\"dist\": \"uniform\", \"min\": 0.01, \"max\": 0.01},"
        "\"model.snow.stiffness\": {\"dist\": \"uniform\", \"min\": 0.5, \"max\": 0.5},"
        "\"model.knee.markolf_scale\": {\"dist\": \"uniform\", \"min\": -0.2, \"max\": -0.2}}}}}",
        &err, &rc);
    if (rc) fprintf(stderr, "%s: %s\n", err.pointer, err.text);
    ASSERT_INT_EQ(rc, 0);
    EXPECT_STR_EQ(lo_campaign_sample_process(c), "track");
    json_t *job = NULL;
    ASSERT_INT_EQ(lo_campaign_sample_job(c, 1, &job, &err), 0);
    /* the base data as a plain job reads them */
    json_t *base = json_loads("{\"inputs\": {" GRID "}}", 0, NULL);
    lo_job_limits lim;
    lo_job_limits_default(&lim);
    lo_job *bj = NULL;
    ASSERT_INT_EQ(lo_job_parse("track", base, &lim, &bj, &err), 0);
    const lo_tracking *tr = bj->tracking;
    const json_t *time =
        json_object_get(json_object_get(json_object_get(job, "inputs"), "tracking"), "time");
    ASSERT_INT_EQ((long)json_array_size(time), tr->n);
    double off = 4 * M_PI / 180, worst_k = 0, worst_y = 0, worst_l = 0;
    for (int k = 0; k < tr->n; k++) {
        double t = tr->t[k];
        double w = t <= 0 ? 1 : t >= 0.05 ? 0 : 0.5 * (1 + cos(M_PI * t / 0.05));
        double dk = fabs(sig(job, "knee_angle_r", k) - (tr->v[LO_Q_KNEE_R][k] + off * w));
        double ey = tr->v[LO_Q_TRUNK_TY][k] - (t < 0 ? 0.5 * t : 0);
        double dy = fabs(sig(job, "trunk_ty", k) - ey);
        double ql, dq;
        lo_tracking_eval(tr, LO_Q_KNEE_L, t - 0.01, &ql, &dq);
        double dl = fabs(sig(job, "knee_angle_l", k) - ql);
        if (dk > worst_k) worst_k = dk;
        if (dy > worst_y) worst_y = dy;
        if (dl > worst_l) worst_l = dl;
    }
    printf("largest differences from the hand computation: knee_r %.3g rad, trunk_ty %.3g m,"
           " knee_l %.3g rad\n",
           worst_k, worst_y, worst_l);
    EXPECT_NEAR(worst_k, 0, 1e-12);
    EXPECT_NEAR(worst_y, 0, 1e-12);
    EXPECT_NEAR(worst_l, 0, 1e-12);
    /* the data's first sample (t < 0): the hip 0.5 m/s x |t| higher */
    printf("trunk_ty at t = %g s: %+.4f m (by hand %+.4f m)\n", tr->t[0],
           sig(job, "trunk_ty", 0) - tr->v[LO_Q_TRUNK_TY][0], -0.5 * tr->t[0]);
    EXPECT_TRUE(tr->t[0] < 0);
    EXPECT_NEAR(sig(job, "trunk_ty", 0) - tr->v[LO_Q_TRUNK_TY][0], -0.5 * tr->t[0], 1e-12);
    const json_t *model = json_object_get(json_object_get(job, "inputs"), "model");
    double k_snow = json_number_value(json_object_get(json_object_get(model, "snow"), "stiffness"));
    printf("snow.stiffness: %g (base 7e3 x 1.5)\n", k_snow);
    EXPECT_NEAR(k_snow, lo_job_base_params()->snow.stiffness * 1.5, 1e-6);
    const json_t *f0 =
        json_object_get(json_object_get(json_object_get(model, "knee"), "f100"), "value");
    EXPECT_NEAR(json_number_value(json_array_get(f0, 0)), 0.8 * 190.0, 1e-9);
    double v[LO_CAMPAIGN_VARS_MAX];
    lo_campaign_sample_values(
        c, 1, v); /* knee_angle_r_deg, left_..., model.knee..., model.snow..., normal_... */
    EXPECT_NEAR(v[2], 0.8, 1e-12);
    EXPECT_NEAR(v[3], lo_job_base_params()->snow.stiffness * 1.5, 1e-6);
    /* the sample job parses as a track job */
    lo_job *sj = NULL;
    EXPECT_INT_EQ(lo_job_parse(NULL, job, &lim, &sj, &err), 0);
    lo_job_destroy(sj);
    lo_job_destroy(bj);
    json_decref(base);
    json_decref(job);
    lo_campaign_destroy(c);
    /* refusals name the field */
    static const struct {
        const char *body, *ptr;
    } bad[] = {
        {"{\"inputs\": {\"campaign\": {\"perturb\": {\"model.muscles.vasti_r.fmax\": {\"sd\": "
         "1}}}}}",
         "/inputs/campaign/perturb/model.muscles.vasti_r.fmax"},
        {"{\"inputs\": {\"campaign\": {\"perturb\": {\"trunk_tilt_deg\": {\"sd\": -1}}}}}",
         "/inputs/campaign/perturb/trunk_tilt_deg/sd"},
        {"{\"inputs\": {\"campaign\": {\"perturb\": {\"trunk_tilt_deg\": {\"dist\": \"beta\"}}}}}",
         "/inputs/campaign/perturb/trunk_tilt_deg/dist"},
        {"{\"inputs\": {\"campaign\": {\"samples\": 100000}}}", "/inputs/campaign/samples"},
        {"{\"inputs\": {\"campaign\": {\"seed\": -1}}}", "/inputs/campaign/seed"},
        {"{\"inputs\": {\"campaign\": {\"fade_s\": 2}}}", "/inputs/campaign/fade_s"},
        {"{\"process\": \"track\", \"inputs\": {}}", "/process"},
        {"{\"inputs\": {\"warm_start\": {\"job\": \"x\"}, \"campaign\": {}}}",
         "/inputs/warm_start"},
    };
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        lo_campaign *x = parse_text(bad[k].body, &err, &rc);
        printf("refused: %s -> %d %s: %s\n", bad[k].ptr, rc, err.pointer, err.text);
        EXPECT_TRUE(rc != 0 && x == NULL);
        EXPECT_STR_EQ(err.pointer, bad[k].ptr);
        lo_campaign_destroy(x);
    }
}

/* a summary made by hand: converged, peak, one value, minimize_acl peak (NAN: none) */
static json_t *fake(int i, const char *status, double peak, double x, double after)
{
    json_t *s =
        json_pack("{s:i, s:s, s:s, s:s, s:b, s:f, s:{s:f}}", "index", i, "job", "j", "job_status",
                  "successful", "status", status, "converged", !strcmp(status, "optimal"),
                  "peak_acl_max_n", peak, "values", "trunk_tilt_deg", x);
    if (!isnan(after))
        json_object_set_new(s, "minimize_acl",
                            json_pack("{s:s, s:b, s:f, s:{s:f, s:f, s:f, s:f}}", "status",
                                      "optimal", "converged", 1, "peak_acl_max_n", after,
                                      "posture_change_at_peak", "trunk_lean_deg", 1.0,
                                      "hip_flexion_r_deg", 2.0, "knee_flexion_r_deg", -4.0,
                                      "ankle_dorsiflexion_r_deg", 0.5));
    return s;
}

static void report_by_hand(void)
{
    lo_error err;
    int rc;
    lo_campaign *c = parse_text(
        "{\"inputs\": {" GRID ", \"campaign\": {\"samples\": 7, \"perturb\": {\"trunk_tilt_deg\": "
        "{\"sd\": 5}}}}}",
        &err, &rc);
    ASSERT_INT_EQ(rc, 0);
    /* converged peaks 1000, 3000, 2000, 2500, 1500 with trunk tilt 1, 5, 3, 3, 2 (a tie);
     * one not_converged, one never run */
    json_t *sums = json_array();
    json_array_append_new(sums, fake(0, "optimal", 1000, 1, 500));
    json_array_append_new(sums, fake(1, "optimal", 3000, 5, 2000));
    json_array_append_new(sums, fake(2, "optimal", 2000, 3, 1900));
    json_array_append_new(sums, fake(3, "not_converged", 9000, 9, NAN));
    json_array_append_new(sums, fake(4, "optimal", 2500, 3, 2100));
    json_array_append_new(sums, fake(5, "optimal", 1500, 2, 1000));
    json_array_append_new(sums, json_null());
    json_t *r = NULL;
    ASSERT_INT_EQ(lo_campaign_report(c, sums, 0, &r, &err), 0);
    const json_t *cn = json_object_get(r, "counts"), *pq = json_object_get(r, "peak_acl_n");
    EXPECT_INT_EQ(json_integer_value(json_object_get(cn, "converged")), 5);
    EXPECT_INT_EQ(json_integer_value(json_object_get(cn, "not_converged")), 1);
    EXPECT_INT_EQ(json_integer_value(json_object_get(cn, "not_run")), 1);
    EXPECT_STR_EQ(json_string_value(json_object_get(r, "status")), "not_converged");
    /* sorted 1000 1500 2000 2500 3000: median 2000, q25 1500, q05 1000 + 0.2 x 500 = 1100 */
    EXPECT_NEAR(json_number_value(json_object_get(pq, "median")), 2000, 1e-9);
    EXPECT_NEAR(json_number_value(json_object_get(pq, "q25")), 1500, 1e-9);
    EXPECT_NEAR(json_number_value(json_object_get(pq, "q05")), 1100, 1e-9);
    EXPECT_NEAR(json_number_value(json_object_get(pq, "mean")), 2000, 1e-9);
    /* above 2167 N: 3000 and 2500 */
    const json_t *af = json_object_get(r, "above_failure");
    EXPECT_INT_EQ(json_integer_value(json_object_get(af, "count")), 2);
    EXPECT_NEAR(json_number_value(json_object_get(af, "share")), 0.4, 1e-12);
    /* Spearman: x 1 5 3 3 2 -> ranks 1 5 3.5 3.5 2; y 1000 3000 2000 2500 1500 -> 1 5 3 4 2;
     * dx -2 2 .5 .5 -1, dy -2 2 0 1 -1: sxy 4+4+0+.5+1 = 9.5, sxx 4+4+.25+.25+1 = 9.5,
     * syy 10: rho = 9.5 / sqrt(95) */
    double rho = json_number_value(
        json_object_get(json_object_get(r, "spearman_peak_acl"), "trunk_tilt_deg"));
    printf("report: spearman %.12f (by hand %.12f)\n", rho, 9.5 / sqrt(95.0));
    EXPECT_NEAR(rho, 9.5 / sqrt(95.0), 1e-12);
    /* injury-prone (3000, 2500) mean tilt (5 + 3) / 2 = 4, others (1 + 3 + 2) / 3 = 2 */
    const json_t *ip = json_object_get(r, "injury_prone");
    EXPECT_NEAR(
        json_number_value(json_object_get(json_object_get(ip, "mean_values"), "trunk_tilt_deg")),
        4.0, 1e-12);
    EXPECT_NEAR(json_number_value(
                    json_object_get(json_object_get(ip, "others_mean_values"), "trunk_tilt_deg")),
                2.0, 1e-12);
    /* minimize_acl: reductions 500 1000 100 400 500 -> median 500; prone 3000 -> 2000 (below),
     * 2500 -> 2100 (below): 2 of 2 */
    const json_t *mo = json_object_get(r, "minimize_acl");
    EXPECT_NEAR(json_number_value(json_object_get(json_object_get(mo, "reduction_n"), "median")),
                500, 1e-9);
    EXPECT_INT_EQ(json_integer_value(json_object_get(mo, "brought_below_failure")), 2);
    EXPECT_INT_EQ(json_integer_value(json_object_get(mo, "injury_prone_with_both_converged")), 2);
    EXPECT_NEAR(json_number_value(json_object_get(
                    json_object_get(mo, "mean_posture_change_at_peak"), "knee_flexion_r_deg")),
                -4.0, 1e-12);
    EXPECT_INT_EQ((long)json_array_size(json_object_get(r, "sample_list")), 6);
    char *csv = NULL;
    size_t len = 0;
    ASSERT_INT_EQ(lo_campaign_csv(r, &csv, &len, &err), 0);
    int rows = 0;
    for (char *p = csv; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : p + strlen(p))
        rows += *p != '#';
    printf("CSV: %d table lines\n", rows);
    EXPECT_INT_EQ(rows, 7); /* header + 6 samples */
    EXPECT_TRUE(strstr(csv, "3,j,successful,not_converged,0,9") != NULL);
    free(csv);
    json_decref(r);
    /* cancelled: the status says so whatever the samples */
    ASSERT_INT_EQ(lo_campaign_report(c, sums, 1, &r, &err), 0);
    EXPECT_STR_EQ(json_string_value(json_object_get(r, "status")), "cancelled");
    json_decref(r);
    json_decref(sums);
    lo_campaign_destroy(c);
}

int main(void)
{
    TEST_RUN(prng_vectors);
    TEST_RUN(quantiles_ranks_spearman);
    TEST_RUN(sampling_is_reproducible);
    TEST_RUN(distributions);
    TEST_RUN(sample_job_perturbs_the_data);
    TEST_RUN(report_by_hand);
    return TEST_DONE();
}
