/*
 * test_layer_contracts.c: the contracts between the layers that issue 17 found broken
 * (ARCHITECTURE.md, "Layers"). Each case failed before its fix:
 *   - one enum lo_option_type for the job settings (api/job.h) and the daemon settings
 *     (server/settings.h): this file includes both, which did not compile while each header
 *     declared its own enum with other values;
 *   - one source of the hard limits: the daemon's settings defaults are lo_job_limits_default,
 *     and GET /processes/{id} advertises the limits the daemon enforces (it advertised the job
 *     format's defaults: max_sweep 32, max_wall_s 14400 while the daemon enforced 64, 3600);
 *   - the bundled reference data belong to the library that runs the job: a job names them
 *     ({"reference": "reference_landing"} for the tracking and the sigma) and the daemon reads
 *     them without a data directory on its disk or the client's;
 *   - the base model is loaded once: what GET /model describes is what lo_runner_init loaded;
 *   - core names its own parameters in err->pointer (lo_ocp_create's "/n", lo_ocp_solve's
 *     "/guess"), and the api maps them to the job's pointers (lo_error_map_pointer).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "engine.h"
#include "job.h"
#include "lo_test.h"
#include "ocp.h"
#include "routes.h"
#include "settings.h"
#include "testproblems.h"

#define PI 3.14159265358979323846

static char tmpdir[512];

static const lo_option *job_row(const char *name)
{
    int n = 0;
    const lo_option *t = lo_job_setting_table(&n);
    for (int k = 0; k < n; k++)
        if (!strcmp(t[k].name, name)) return &t[k];
    return NULL;
}

static const lo_option *daemon_row(const char *name)
{
    size_t n = 0;
    const lo_option *t = lo_settings_table(&n);
    for (size_t k = 0; k < n; k++)
        if (!strcmp(t[k].name, name)) return &t[k];
    return NULL;
}

static void one_setting_type_for_both_tables(void)
{
    const lo_option *nodes = job_row("nodes"), *c = job_row("c");
    const lo_option *max_nodes = daemon_row("max_nodes"), *wall = daemon_row("max_wall_s");
    ASSERT_TRUE(nodes && c && max_nodes && wall);
    /* the same enumerator means the same type in both tables */
    EXPECT_INT_EQ(nodes->type, LO_OPT_INT);
    EXPECT_INT_EQ((int)max_nodes->type, LO_OPT_INT);
    EXPECT_INT_EQ(c->type, LO_OPT_DOUBLE);
    EXPECT_INT_EQ((int)wall->type, LO_OPT_DOUBLE);
    EXPECT_INT_EQ(nodes->type, (int)max_nodes->type);
}

static void limits_have_one_source(void)
{
    lo_settings s;
    lo_settings_defaults(&s);
    lo_job_limits l;
    lo_job_limits_default(&l);
    EXPECT_INT_EQ(s.max_nodes, l.max_nodes);
    EXPECT_INT_EQ(s.max_iter, l.max_iter);
    EXPECT_NEAR(s.max_wall_s, l.max_wall_s, 0);
    EXPECT_INT_EQ(s.max_samples, l.max_samples);
    EXPECT_INT_EQ(s.max_sweep, l.max_sweep);
    EXPECT_INT_EQ(s.max_content_bytes, l.max_content_bytes);
}

static json_t *schema_property(json_t *desc, const char *input, const char *name)
{
    json_t *in = json_object_get(json_object_get(desc, "inputs"), input);
    json_t *schema = json_object_get(in, "schema");
    return name ? json_object_get(json_object_get(schema, "properties"), name) : schema;
}

static void advertised_limits_are_the_enforced_ones(void)
{
    static lo_server srv;
    memset(&srv, 0, sizeof srv);
    lo_settings_defaults(&srv.cfg);
    srv.cfg.max_sweep = 7;
    srv.cfg.max_wall_s = 123;
    srv.cfg.max_nodes = 99;
    lo_server_limits(&srv);
    srv.engine = lo_engine_landopt();
    lo_error err;
    ASSERT_INT_EQ(lo_store_open(":memory:", &srv.store, &err), 0);
    srv.ready = 1;
    lo_request rq;
    memset(&rq, 0, sizeof rq);
    rq.method = "GET";
    rq.path = "/processes/sweep";
    lo_response rs;
    lo_routes_handle(&srv, &rq, &rs);
    EXPECT_INT_EQ(rs.status, 200);
    json_t *d = rs.body ? json_loadb(rs.body, rs.len, 0, NULL) : NULL;
    ASSERT_TRUE(d != NULL);
    json_t *sweep = schema_property(d, "sweep", "weights");
    EXPECT_NEAR(json_number_value(json_object_get(sweep, "maxItems")), 7, 0);
    EXPECT_NEAR(
        json_number_value(json_object_get(schema_property(d, "solver", "max_wall_s"), "maximum")),
        123, 0);
    EXPECT_NEAR(json_number_value(json_object_get(schema_property(d, "grid", "nodes"), "maximum")),
                99, 0);
    json_decref(d);
    lo_response_cleanup(&rs);
    lo_store_close(srv.store);
}

static void reference_data_need_no_directory(void)
{
    /* neither the operator's data directory (empty here) nor the working directory has them */
    setenv("LANDOPT_DATA_DIR", tmpdir, 1);
    char cwd[1024];
    ASSERT_TRUE(getcwd(cwd, sizeof cwd) != NULL);
    ASSERT_INT_EQ(chdir(tmpdir), 0);
    json_t *doc = json_loads("{\"process\": \"track\", \"inputs\": {"
                             "\"tracking\": {\"reference\": \"reference_landing\"},"
                             "\"sigma\": {\"reference\": \"reference_landing\"}}}",
                             0, NULL);
    ASSERT_TRUE(doc != NULL);
    lo_job *job = NULL;
    lo_error err;
    lo_error_clear(&err);
    int rc = lo_job_parse(NULL, doc, NULL, &job, &err);
    if (rc) fprintf(stderr, "   %s: %s\n", err.pointer, err.text);
    EXPECT_INT_EQ(rc, 0);
    if (job) {
        /* data/reference_landing_sigma.json: knee 3.0 deg, trunk_tx 0.03 m, ankle 5.0 deg */
        EXPECT_NEAR(job->sigma[LO_Q_KNEE_R] * 180.0 / PI, 3.0, 1e-12);
        EXPECT_NEAR(job->sigma[LO_Q_TRUNK_TX], 0.03, 1e-15);
        EXPECT_NEAR(job->sigma[LO_Q_ANKLE_L] * 180.0 / PI, 5.0, 1e-12);
        EXPECT_TRUE(job->tracking != NULL);
    }
    lo_job_destroy(job);
    json_decref(doc);
    /* an unknown data set names the field and the fix */
    doc = json_loads("{\"process\": \"track\", \"inputs\": {"
                     "\"sigma\": {\"reference\": \"no_such_set\"}}}",
                     0, NULL);
    job = NULL;
    EXPECT_INT_EQ(lo_job_parse(NULL, doc, NULL, &job, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/inputs/sigma/reference");
    EXPECT_TRUE(strstr(err.text, "reference_landing") != NULL);
    lo_job_destroy(job);
    json_decref(doc);
    ASSERT_INT_EQ(chdir(cwd), 0);
    unsetenv("LANDOPT_DATA_DIR");
}

static void base_model_is_loaded_once(void)
{
    char path[600];
    snprintf(path, sizeof path, "%s/model.json", tmpdir);
    FILE *f = fopen(path, "w");
    ASSERT_TRUE(f != NULL);
    fprintf(f, "{\"body\": {\"mass\": 61.5}}\n");
    fclose(f);
    lo_error err;
    /* the CLI's and the tests' way in: the runner alone */
    ASSERT_INT_EQ(lo_runner_init(path, &err), 0);
    EXPECT_NEAR(lo_job_base_params()->body_mass, 61.5, 0);
    const lo_engine *e = lo_engine_landopt();
    json_t *m = e->model_json();
    ASSERT_TRUE(m != NULL);
    EXPECT_NEAR(json_number_value(json_object_get(json_object_get(m, "body"), "mass")), 61.5, 0);
    json_decref(m);
    /* the daemon's way in: the engine, then the same copy */
    ASSERT_INT_EQ(lo_runner_init(NULL, &err), 0);
    ASSERT_INT_EQ(e->init(path, &err), 0);
    EXPECT_NEAR(lo_job_base_params()->body_mass, 61.5, 0);
    m = e->model_json();
    EXPECT_NEAR(json_number_value(json_object_get(json_object_get(m, "body"), "mass")), 61.5, 0);
    json_decref(m);
    ASSERT_INT_EQ(lo_runner_init(NULL, &err), 0);
}

static void core_names_its_own_parameters(void)
{
    lo_pendulum p;
    lo_pendulum_default(&p);
    lo_dae d;
    ASSERT_INT_EQ(lo_pendulum_dae(&p, &d, NULL), 0);
    double t[4] = {0, 0.1, 0.2, 0.3};
    lo_ocp *o = NULL;
    lo_error err;
    EXPECT_INT_EQ(lo_ocp_create(&d, 1, t, LO_SCHEME_BACKWARD_EULER, &o, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/n");
    EXPECT_INT_EQ(lo_ocp_create(&d, 4, t, (enum lo_ocp_scheme)7, &o, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/scheme");
    t[2] = 0.1;
    EXPECT_INT_EQ(lo_ocp_create(&d, 4, t, LO_SCHEME_BACKWARD_EULER, &o, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/t");
    t[2] = 0.2;
    ASSERT_INT_EQ(lo_ocp_create(&d, 4, t, LO_SCHEME_BACKWARD_EULER, &o, &err), 0);
    int nvar = lo_ocp_nvar(o), m = lo_ocp_ncon(o);
    double *x = calloc((size_t)nvar, sizeof(double)), *lam = calloc((size_t)m + 1, sizeof(double));
    ASSERT_TRUE(x && lam);
    lo_ocp_guess g = {x, x + 4 * d.nx, lam, NULL, NULL};
    lo_ocp_result r;
    memset(&r, 0, sizeof r);
    EXPECT_INT_EQ(lo_ocp_solve(o, NULL, &g, NULL, NULL, NULL, &r, &err), LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/guess");
    lo_ocp_result_cleanup(&r);
    lo_ocp_destroy(o);
    free(x);
    free(lam);

    /* the api's map: whole segments only, the rest of the pointer kept */
    static const char *const map[][2] = {{"/n", "/inputs/grid/nodes"},
                                         {"/t", "/inputs/grid"},
                                         {"/guess", "/inputs/warm_start"},
                                         {NULL, NULL}};
    lo_error_set(&err, LO_EINVAL, "/t/2", "x");
    lo_error_map_pointer(&err, map);
    EXPECT_INT_EQ(err.code, LO_EINVAL);
    EXPECT_STR_EQ(err.pointer, "/inputs/grid/2");
    lo_error_set(&err, LO_EINVAL, "/t1", "x");
    lo_error_map_pointer(&err, map);
    EXPECT_STR_EQ(err.pointer, "/t1");
    lo_error_set(&err, LO_EINVAL, "/guess", "x");
    lo_error_map_pointer(&err, map);
    EXPECT_STR_EQ(err.pointer, "/inputs/warm_start");
    lo_error_map_pointer(NULL, map); /* allowed */
}

int main(void)
{
    /* a fresh scratch directory of this run: the data-set lookup must find nothing in it */
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/test_layer_contracts.XXXXXX",
             base && *base ? base : "/tmp");
    if (!mkdtemp(tmpdir)) {
        perror(tmpdir);
        return 1;
    }
    TEST_RUN(one_setting_type_for_both_tables);
    TEST_RUN(limits_have_one_source);
    TEST_RUN(advertised_limits_are_the_enforced_ones);
    TEST_RUN(reference_data_need_no_directory);
    TEST_RUN(base_model_is_loaded_once);
    TEST_RUN(core_names_its_own_parameters);
    char path[600];
    snprintf(path, sizeof path, "%s/model.json", tmpdir);
    unlink(path);
    rmdir(tmpdir);
    return TEST_DONE();
}
