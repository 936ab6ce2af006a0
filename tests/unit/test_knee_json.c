/*
 * test_knee_json.c: the model file's "knee" object (api/knee_json.c): round trip, partial
 * updates, and the JSON pointer of every kind of error.
 */
#include <jansson.h>

#include "knee.h"
#include "knee_json.h"
#include "lo_test.h"

static int table_equal(const lo_knee_table *a, const lo_knee_table *b)
{
    if (a->n != b->n || a->below != b->below || a->above != b->above) return 0;
    for (int i = 0; i < a->n; i++)
        if (a->theta[i] != b->theta[i] || a->value[i] != b->value[i]) return 0;
    return 1;
}

static int params_equal(const lo_knee_params *a, const lo_knee_params *b)
{
    return table_equal(&a->phi_q, &b->phi_q) && table_equal(&a->phi_h, &b->phi_h) &&
           table_equal(&a->f0, &b->f0) && table_equal(&a->f100, &b->f100) && a->phi_g == b->phi_g &&
           a->phi_tf == b->phi_tf && a->acl_smooth == b->acl_smooth;
}

/* Parses text as the "knee" object into a default parameter set; returns the code. */
static int load(const char *text, lo_knee_params *p, lo_error *e)
{
    json_error_t je;
    json_t *o = json_loads(text, 0, &je);
    if (!o) {
        fprintf(stderr, "bad test JSON: %s\n", je.text);
        return 99;
    }
    lo_knee_params_default(p);
    int rc = lo_knee_params_from_json(o, p, "/knee", e);
    json_decref(o);
    return rc;
}

static void expect_error(const char *text, const char *pointer)
{
    lo_knee_params p, d;
    lo_error e;
    lo_error_clear(&e);
    lo_knee_params_default(&d);
    EXPECT_INT_EQ(load(text, &p, &e), LO_EINVAL);
    EXPECT_STR_EQ(e.pointer, pointer);
    EXPECT_TRUE(e.text[0] != '\0');
    EXPECT_TRUE(params_equal(&p, &d)); /* unchanged on error */
}

static void test_round_trip(void)
{
    lo_knee_params p, q;
    lo_knee_params_default(&p);
    json_t *o = lo_knee_params_to_json(&p);
    ASSERT_TRUE(o != NULL);
    char *s = json_dumps(o, JSON_COMPACT);
    ASSERT_TRUE(s != NULL);
    EXPECT_TRUE(strstr(s, "\"below\":\"linear\"") != NULL);
    EXPECT_TRUE(strstr(s, "\"above\":\"hold\"") != NULL);
    memset(&q, 0, sizeof q);
    lo_knee_params_default(&q);
    q.phi_tf = 1.0; /* must be overwritten by the document */
    lo_error e;
    EXPECT_INT_EQ(lo_knee_params_from_json(o, &q, "/knee", &e), 0);
    EXPECT_NEAR(q.phi_tf, 9.0, 0.0);
    EXPECT_TRUE(params_equal(&p, &q));
    free(s);
    json_decref(o);
}

static void test_partial_update(void)
{
    lo_knee_params p;
    lo_error e;
    ASSERT_INT_EQ(load("{\"f100\": {\"theta\": [0, 45, 90], \"value\": [160, 100, 90], "
                       "\"above\": \"linear\"}, \"phi_tf\": 7}",
                       &p, &e),
                  0);
    EXPECT_INT_EQ(p.f100.n, 3);
    EXPECT_NEAR(p.f100.value[1], 100.0, 0.0);
    EXPECT_NEAR(p.f100.theta[3], 0.0, 0.0); /* unused knots cleared */
    EXPECT_INT_EQ(p.f100.above, LO_KNEE_EXTRAP_LINEAR);
    EXPECT_INT_EQ(p.f100.below, LO_KNEE_EXTRAP_LINEAR); /* kept */
    EXPECT_NEAR(p.phi_tf, 7.0, 0.0);
    EXPECT_INT_EQ(p.f0.n, 11); /* untouched */
    EXPECT_NEAR(lo_knee_table_eval(&p.f100, 45.0, NULL), 100.0, 1e-12);
    ASSERT_INT_EQ(load("{}", &p, &e), 0);
}

static void test_errors(void)
{
    expect_error("{\"f100\": {\"theta\": [-5, 0, 5, 5, 15], \"value\": [1, 2, 3, 4, 5]}}",
                 "/knee/f100/theta/3");
    expect_error("{\"f100\": {\"theta\": [0, 10, 20], \"value\": [1, 2]}}", "/knee/f100/value");
    expect_error("{\"f0\": {\"theta\": [0], \"value\": [1]}}", "/knee/f0/theta");
    expect_error("{\"phi_q\": {\"theta\": [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, "
                 "16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32], "
                 "\"value\": [0]}}",
                 "/knee/phi_q/theta");
    expect_error("{\"phi_h\": {\"theta\": [0, \"x\"], \"value\": [1, 2]}}", "/knee/phi_h/theta/1");
    expect_error("{\"phi_h\": {\"theta\": [0, 10], \"value\": [1, 500]}}", "/knee/phi_h/value/1");
    expect_error("{\"phi_h\": {\"theta\": [0, 10]}}", "/knee/phi_h/value");
    expect_error("{\"phi_h\": {\"value\": [0, 10]}}", "/knee/phi_h/theta");
    expect_error("{\"phi_h\": [0, 10]}", "/knee/phi_h");
    expect_error("{\"f0\": {\"theta\": [0, 10], \"value\": [1, 2], \"above\": \"flat\"}}",
                 "/knee/f0/above");
    expect_error("{\"f0\": {\"theta\": [0, 10], \"value\": [1, 2], \"unit\": \"N\"}}",
                 "/knee/f0/unit");
    expect_error("{\"f0\": {\"theta\": [-100, 10], \"value\": [1, 2]}}", "/knee/f0/theta/0");
    expect_error("{\"phi_tf\": \"9\"}", "/knee/phi_tf");
    expect_error("{\"phi_tf\": 40}", "/knee/phi_tf");
    expect_error("{\"acl_smooth\": -1}", "/knee/acl_smooth");
    expect_error("{\"phi_gastroc\": 0}", "/knee/phi_gastroc");
    expect_error("[1, 2]", "/knee");
}

int main(void)
{
    TEST_RUN(test_round_trip);
    TEST_RUN(test_partial_update);
    TEST_RUN(test_errors);
    return TEST_DONE();
}
