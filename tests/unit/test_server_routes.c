/*
 * test_server_routes.c: the HTTP semantics without sockets (lo_routes_handle) over an in-memory
 * store and the test engine: submission (201 + Location + status document), each kind of bad
 * input with its status and JSON pointer and no change in the store, tokens (401), ownership
 * (another owner's job is 404 like a missing one), the per-owner queue limit (429 + Retry-After),
 * idempotent replays, listing with pagination links, dismiss, results (404 before, 200 after, csv,
 * 410 after retention), metrics, /api, CORS preflight, settings (table-driven flags, environment,
 * config file).
 */
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "log.h"
#include "lo_test.h"
#include "routes.h"
#include "test_server_engine.h"

static lo_server srv;
static char tokens_path[600];

#define ALICE "Bearer alice-token-0123456789"
#define BOB   "Bearer bob-token-0123456789ab"
#define ADMIN "Bearer admin-token-0123456789"

/* mkdir -p of the test's scratch directory ($LANDOPT_TEST_TMP may not exist yet). */
static void mkdirs(const char *path)
{
    char p[512];
    snprintf(p, sizeof p, "%s", path);
    for (char *s = p + 1; *s; s++)
        if (*s == '/') {
            *s = 0;
            mkdir(p, 0755);
            *s = '/';
        }
    mkdir(p, 0755);
}

static json_t *call(const char *method, const char *path, const char *auth, const char *body,
                    int *status, lo_response *keep)
{
    lo_request rq;
    memset(&rq, 0, sizeof rq);
    char pathbuf[512];
    snprintf(pathbuf, sizeof pathbuf, "%s", path);
    char *q = strchr(pathbuf, '?');
    if (q) {
        *q++ = 0;
        while (q && *q && rq.nquery < LO_QUERY_MAX) {
            char *amp = strchr(q, '&');
            if (amp) *amp = 0;
            char *eq = strchr(q, '=');
            if (eq) *eq = 0;
            rq.query_key[rq.nquery] = q;
            rq.query_value[rq.nquery++] = eq ? eq + 1 : "";
            q = amp ? amp + 1 : NULL;
        }
    }
    rq.method = method;
    rq.path = pathbuf;
    rq.authorization = auth;
    rq.body = body;
    rq.body_len = body ? strlen(body) : 0;
    rq.content_type = body ? "application/json" : NULL;
    lo_response rs;
    lo_routes_handle(&srv, &rq, &rs);
    *status = rs.status;
    json_t *doc = rs.body ? json_loadb(rs.body, rs.len, 0, NULL) : NULL;
    if (keep)
        *keep = rs;
    else
        lo_response_cleanup(&rs);
    return doc;
}

static long njobs(void)
{
    long c[5];
    lo_store_counts(srv.store, c, NULL);
    return c[0] + c[1] + c[2] + c[3] + c[4];
}

static const char *header(const lo_response *rs, const char *name)
{
    for (int i = 0; i < rs->nheaders; i++)
        if (!strcasecmp(rs->header_name[i], name)) return rs->header_value[i];
    return NULL;
}

static void submit_ok(const char *auth, const char *body, char id[LO_JOB_ID_MAX])
{
    int st;
    lo_response rs;
    json_t *d = call("POST", "/processes/selftest/execution", auth, body, &st, &rs);
    EXPECT_INT_EQ(st, 201);
    const char *loc = header(&rs, "Location");
    EXPECT_TRUE(loc && !strncmp(loc, "/jobs/", 6));
    const char *jid = json_string_value(json_object_get(d, "jobID"));
    EXPECT_TRUE(jid && loc && !strcmp(loc + 6, jid));
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "status")), "accepted");
    snprintf(id, LO_JOB_ID_MAX, "%s", jid ? jid : "");
    json_decref(d);
    lo_response_cleanup(&rs);
}

static void test_submit_status_list(void)
{
    char a[LO_JOB_ID_MAX], b[LO_JOB_ID_MAX];
    submit_ok(ALICE, "{\"inputs\": {\"steps\": 2}}", a);
    submit_ok(ALICE, "{\"inputs\": {}}", b);
    int st;
    char path[128];
    snprintf(path, sizeof path, "/jobs/%s", b);
    json_t *d = call("GET", path, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "processID")), "selftest");
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "owner")), "alice");
    EXPECT_INT_EQ(json_integer_value(json_object_get(d, "queuePosition")), 2);
    EXPECT_INT_EQ(json_integer_value(json_object_get(d, "progress")), 0);
    EXPECT_TRUE(json_is_string(json_object_get(d, "created")));
    EXPECT_TRUE(json_is_null(json_object_get(d, "started")));
    json_decref(d);
    d = call("GET", "/jobs?limit=1", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_INT_EQ(json_array_size(json_object_get(d, "jobs")), 1);
    EXPECT_TRUE(json_integer_value(json_object_get(d, "numberMatched")) >= 2);
    json_t *links = json_object_get(d, "links");
    int has_next = 0;
    for (size_t i = 0; i < json_array_size(links); i++)
        if (!strcmp(json_string_value(json_object_get(json_array_get(links, i), "rel")), "next"))
            has_next = 1;
    EXPECT_INT_EQ(has_next, 1);
    json_decref(d);
    /* bob sees none of alice's jobs; the admin sees them */
    d = call("GET", "/jobs", BOB, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_INT_EQ(json_integer_value(json_object_get(d, "numberMatched")), 0);
    json_decref(d);
    d = call("GET", "/jobs?owner=alice&status=accepted", ADMIN, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_TRUE(json_integer_value(json_object_get(d, "numberMatched")) >= 2);
    json_decref(d);
    d = call("GET", "/jobs?owner=alice", BOB, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 403);
    json_decref(d);
    d = call("GET", "/jobs?status=done", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 422);
    json_decref(d);
    d = call("GET", "/jobs?limit=0", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 422);
    json_decref(d);
}

typedef struct bad_case {
    const char *path, *auth, *body;
    int status;
    const char *pointer;
} bad_case;

static void test_bad_inputs_change_nothing(void)
{
    static char deep[4096], huge[1 << 16];
    int k = snprintf(deep, sizeof deep, "{\"inputs\": {\"steps\": ");
    for (int i = 0; i < 40; i++)
        deep[k++] = '[';
    for (int i = 0; i < 40; i++)
        deep[k++] = ']';
    snprintf(deep + k, sizeof deep - (size_t)k, "}}");
    k = snprintf(huge, sizeof huge, "{\"inputs\": {\"steps\": [");
    for (int i = 0; i < 30; i++)
        k += snprintf(huge + k, sizeof huge - (size_t)k, "%d,", i);
    snprintf(huge + k - 1, sizeof huge - (size_t)k + 1, "]}}");
    bad_case cases[] = {
        {"/processes/selftest/execution", ALICE, "{\"inputs\": {", 400, ""},
        {"/processes/selftest/execution", ALICE, "not json", 400, ""},
        {"/processes/selftest/execution", ALICE, "", 400, ""},
        {"/processes/selftest/execution", ALICE, "{\"inputs\": 1, \"inputs\": 2}", 400, ""},
        {"/processes/selftest/execution", ALICE, "[1, 2]", 422, ""},
        {"/processes/selftest/execution", ALICE, "{\"inputs\": {\"steps\": \"many\"}}", 422,
         "/inputs/steps"},
        {"/processes/selftest/execution", ALICE, "{\"inputs\": {\"steps\": -4}}", 422,
         "/inputs/steps"},
        {"/processes/selftest/execution", ALICE, "{\"inputs\": {\"stepz\": 4}}", 422,
         "/inputs/stepz"},
        {"/processes/selftest/execution", ALICE, "{}", 422, "/inputs"},
        {"/processes/selftest/execution", ALICE, deep, 413,
         "/inputs/steps/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0/0"},
        {"/processes/selftest/execution", ALICE, huge, 413, "/inputs/steps"},
        {"/processes/selftest/execution", ALICE,
         "{\"inputs\": {\"warm_start\": {\"job\": \"00000000-0000-4000-8000-000000000000\"}}}", 422,
         "/inputs/warm_start/job"},
        {"/processes/nosuch/execution", ALICE, "{\"inputs\": {}}", 404, ""},
        {"/processes/selftest/execution", NULL, "{\"inputs\": {}}", 401, ""},
        {"/processes/selftest/execution", "Bearer wrong-token-000000000000", "{\"inputs\": {}}",
         401, ""},
        {"/processes/selftest/execution", "Basic abc", "{\"inputs\": {}}", 401, ""},
    };
    long before = njobs();
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int st;
        json_t *d = call("POST", cases[i].path, cases[i].auth, cases[i].body, &st, NULL);
        EXPECT_INT_EQ(st, cases[i].status);
        EXPECT_INT_EQ(json_integer_value(json_object_get(d, "status")), cases[i].status);
        EXPECT_STR_EQ(json_string_value(json_object_get(d, "pointer")), cases[i].pointer);
        EXPECT_TRUE(json_is_string(json_object_get(d, "type")));
        EXPECT_TRUE(json_is_string(json_object_get(d, "title")));
        EXPECT_TRUE(json_string_length(json_object_get(d, "detail")) > 5);
        if (st != cases[i].status) fprintf(stderr, "  case %zu: %s\n", i, cases[i].body);
        json_decref(d);
    }
    EXPECT_INT_EQ(njobs(), before);
    /* unknown ids and routes */
    int st;
    json_t *d = call("GET", "/jobs/00000000-0000-4000-8000-000000000000", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    json_decref(d);
    d = call("GET", "/jobs/..%2f..", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    json_decref(d);
    d = call("GET", "/jobs/x/y/z/w/v", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    json_decref(d);
    d = call("PUT", "/jobs", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 405);
    json_decref(d);
    /* 405 comes from the error list (LO_EMETHOD) and Allow names the path's own methods */
    lo_response rs;
    d = call("POST", "/jobs/00000000-0000-4000-8000-000000000000", ALICE, NULL, &st, &rs);
    fprintf(stderr, "POST /jobs/{id}: %d %s, Allow: %s\n", st,
            json_string_value(json_object_get(d, "code")), header(&rs, "Allow"));
    EXPECT_INT_EQ(st, 405);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "code")), "LO_EMETHOD");
    EXPECT_STR_EQ(header(&rs, "Allow"), "GET, HEAD, DELETE, OPTIONS");
    json_decref(d);
    lo_response_cleanup(&rs);
    d = call("DELETE", "/processes/track/execution", ALICE, NULL, &st, &rs);
    EXPECT_INT_EQ(st, 405);
    EXPECT_STR_EQ(header(&rs, "Allow"), "POST, OPTIONS");
    json_decref(d);
    lo_response_cleanup(&rs);
    d = call("GET", "/processes/track/execution/more", ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    json_decref(d);
    /* 503 while shutting down, also from the error list (LO_EUNAVAILABLE) */
    srv.stopping = 1;
    d = call("POST", "/processes/selftest/execution", ALICE, "{\"inputs\": {}}", &st, &rs);
    fprintf(stderr, "submit while stopping: %d %s, Retry-After: %s\n", st,
            json_string_value(json_object_get(d, "code")), header(&rs, "Retry-After"));
    EXPECT_INT_EQ(st, 503);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "code")), "LO_EUNAVAILABLE");
    EXPECT_STR_EQ(header(&rs, "Retry-After"), "30");
    json_decref(d);
    lo_response_cleanup(&rs);
    srv.stopping = 0;
    d = call("GET", "/processes/nosuch", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    json_decref(d);
    d = call("GET", "/jobs", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 401);
    json_decref(d);
}

static void test_ownership_results_dismiss(void)
{
    char a[LO_JOB_ID_MAX], b[LO_JOB_ID_MAX];
    submit_ok(ALICE, "{\"inputs\": {}}", a);
    submit_ok(ALICE, "{\"inputs\": {}}", b);
    int st;
    char path[160];
    snprintf(path, sizeof path, "/jobs/%s", a);
    /* another owner's job answers as a missing one, so ids cannot be probed (issue 16) */
    json_t *d = call("GET", path, BOB, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    char want[160];
    snprintf(want, sizeof want, "no job with id '%s'", a);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "detail")), want);
    json_decref(d);
    d = call("DELETE", path, BOB, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "detail")), want);
    json_decref(d);
    snprintf(path, sizeof path, "/jobs/%s/results", a);
    d = call("GET", path, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404); /* not ready */
    json_decref(d);
    /* bob may not warm-start from alice's job */
    char body[200];
    snprintf(body, sizeof body, "{\"inputs\": {\"warm_start\": {\"job\": \"%s\"}}}", a);
    long before = njobs();
    d = call("POST", "/processes/selftest/execution", BOB, body, &st, NULL);
    EXPECT_INT_EQ(st, 422);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "pointer")), "/inputs/warm_start/job");
    EXPECT_TRUE(strstr(json_string_value(json_object_get(d, "detail")), "does not exist") != NULL);
    json_decref(d);
    /* alice may not either, until a has a result */
    d = call("POST", "/processes/selftest/execution", ALICE, body, &st, NULL);
    EXPECT_INT_EQ(st, 409);
    json_decref(d);
    EXPECT_INT_EQ(njobs(), before);
    /* finish a by hand as the pool would */
    lo_job_row row;
    for (;;) { /* claim until a is running (fair order may hand out other jobs first) */
        ASSERT_INT_EQ(lo_store_claim(srv.store, &row, NULL), 1);
        int mine = !strcmp(row.id, a);
        lo_job_row_cleanup(&row);
        if (mine) break;
    }
    ASSERT_INT_EQ(lo_store_finish(srv.store, a, "successful", "ok", "{\"status\":\"optimal\"}",
                                  "optimal", NULL),
                  0);
    d = call("GET", path, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "status")), "optimal");
    json_decref(d);
    snprintf(path, sizeof path, "/jobs/%s/results?format=csv", a);
    lo_response rs;
    call("GET", path, ALICE, NULL, &st, &rs);
    EXPECT_INT_EQ(st, 200);
    EXPECT_TRUE(rs.body && !strncmp(rs.body, "time,", 5));
    EXPECT_TRUE(strstr(rs.content_type, "text/csv") != NULL);
    lo_response_cleanup(&rs);
    snprintf(path, sizeof path, "/jobs/%s/results?format=xlsx", a);
    d = call("GET", path, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 422);
    json_decref(d);
    d = call("POST", "/processes/selftest/execution", ALICE, body, &st, NULL);
    EXPECT_INT_EQ(st, 201); /* now the reference is good */
    json_decref(d);
    /* dismiss a queued job; a finished one cannot be dismissed */
    snprintf(path, sizeof path, "/jobs/%s", b);
    d = call("DELETE", path, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_STR_EQ(json_string_value(json_object_get(d, "status")), "dismissed");
    json_decref(d);
    snprintf(path, sizeof path, "/jobs/%s", a);
    d = call("DELETE", path, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 409);
    json_decref(d);
    /* retention: the result goes, the job stays */
    lo_store_expire(srv.store, 1e12, NULL, NULL);
    snprintf(path, sizeof path, "/jobs/%s/results", a);
    d = call("GET", path, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 410);
    json_decref(d);
}

static void test_queue_limit_idempotency(void)
{
    int st;
    lo_response rs;
    long before = njobs();
    json_t *d = NULL;
    /* bob may queue 5 (srv.cfg.max_queued_per_owner) */
    for (int i = 0; i < 5; i++) {
        d = call("POST", "/processes/track/execution", BOB, "{\"inputs\": {}}", &st, NULL);
        EXPECT_INT_EQ(st, 201);
        json_decref(d);
    }
    d = call("POST", "/processes/track/execution", BOB, "{\"inputs\": {}}", &st, &rs);
    EXPECT_INT_EQ(st, 429);
    EXPECT_TRUE(header(&rs, "Retry-After") != NULL);
    json_decref(d);
    lo_response_cleanup(&rs);
    EXPECT_INT_EQ(njobs(), before + 5);
    /* idempotency: alice's retried POST returns the first job */
    lo_request rq;
    memset(&rq, 0, sizeof rq);
    rq.method = "POST";
    rq.path = "/processes/selftest/execution";
    rq.authorization = ALICE;
    rq.idempotency_key = "retry-me-42";
    rq.content_type = "application/json; charset=utf-8";
    rq.body = "{\"inputs\": {}}";
    rq.body_len = strlen(rq.body);
    lo_response r1, r2;
    lo_routes_handle(&srv, &rq, &r1);
    lo_routes_handle(&srv, &rq, &r2);
    EXPECT_INT_EQ(r1.status, 201);
    EXPECT_INT_EQ(r2.status, 200);
    EXPECT_STR_EQ(header(&r1, "Location"), header(&r2, "Location"));
    EXPECT_STR_EQ(header(&r2, "Idempotent-Replayed"), "true");
    EXPECT_INT_EQ(njobs(), before + 6);
    lo_response_cleanup(&r1);
    lo_response_cleanup(&r2);
    /* issue 16: the same key with another body is an error, not a replay of the first job */
    rq.body = "{\"inputs\": {\"steps\": 7}}";
    rq.body_len = strlen(rq.body);
    lo_routes_handle(&srv, &rq, &r1);
    EXPECT_INT_EQ(r1.status, 422);
    EXPECT_TRUE(header(&r1, "Location") == NULL);
    EXPECT_TRUE(r1.body && strstr(r1.body, "already used for a different request"));
    EXPECT_INT_EQ(njobs(), before + 6);
    lo_response_cleanup(&r1);
    rq.path = "/processes/track/execution"; /* same document, another process */
    rq.body = "{\"inputs\": {}}";
    rq.body_len = strlen(rq.body);
    lo_routes_handle(&srv, &rq, &r1);
    EXPECT_INT_EQ(r1.status, 422);
    lo_response_cleanup(&r1);
    rq.path = "/processes/selftest/execution";
    rq.idempotency_key = "bad key with spaces";
    lo_routes_handle(&srv, &rq, &r1);
    EXPECT_INT_EQ(r1.status, 400);
    lo_response_cleanup(&r1);
}

static void test_service_documents(void)
{
    int st;
    lo_response rs;
    call("GET", "/api", NULL, NULL, &st, &rs);
    EXPECT_INT_EQ(st, 200);
    EXPECT_TRUE(rs.body && strstr(rs.body, "openapi: 3") && strstr(rs.body, "/jobs/{jobID}"));
    lo_response_cleanup(&rs);
    call("GET", "/metrics", NULL, NULL, &st, &rs);
    EXPECT_INT_EQ(st, 200);
    EXPECT_TRUE(rs.body && strstr(rs.body, "landopt_jobs{state=\"accepted\"}"));
    EXPECT_TRUE(rs.body && strstr(rs.body, "landopt_queue_length"));
    EXPECT_TRUE(rs.body && strstr(rs.body, "landopt_solve_duration_seconds_bucket"));
    lo_response_cleanup(&rs);
    json_t *d = call("GET", "/healthz", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    json_decref(d);
    srv.ready = 0;
    d = call("GET", "/readyz", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 503);
    json_decref(d);
    srv.ready = 1;
    d = call("GET", "/readyz", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    json_decref(d);
    d = call("GET", "/processes", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_INT_EQ(json_array_size(json_object_get(d, "processes")), 2);
    json_decref(d);
    d = call("GET", "/?f=json", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 200);
    EXPECT_TRUE(json_is_array(json_object_get(d, "links")));
    json_decref(d);
    /* CORS */
    lo_request rq;
    memset(&rq, 0, sizeof rq);
    rq.method = "OPTIONS";
    rq.path = "/jobs";
    rq.origin = "http://lab.example:3000";
    lo_routes_handle(&srv, &rq, &rs);
    EXPECT_INT_EQ(rs.status, 204);
    EXPECT_STR_EQ(header(&rs, "Access-Control-Allow-Origin"), "http://lab.example:3000");
    EXPECT_TRUE(header(&rs, "Access-Control-Allow-Headers") != NULL);
    lo_response_cleanup(&rs);
    rq.origin = "http://evil.example";
    lo_routes_handle(&srv, &rq, &rs);
    EXPECT_TRUE(header(&rs, "Access-Control-Allow-Origin") == NULL);
    lo_response_cleanup(&rs);
    /* static files never leave the directory */
    d = call("GET", "/../../etc/passwd", NULL, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 404);
    json_decref(d);
}

/* issue 16 item 1: a result held as files is answered with the file (the daemon streams it with
 * sendfile), for every format, with its length; a format the worker did not render is 404 */
static void test_result_files(void)
{
    char a[LO_JOB_ID_MAX];
    submit_ok(ALICE, "{\"inputs\": {}}", a);
    char part[600], path[700];
    lo_store_result_part(srv.store, a, 1, part, sizeof part);
    const char *body = "{\"status\":\"optimal\",\"time\":[0,1]}";
    snprintf(path, sizeof path, "%s.json", part);
    FILE *f = fopen(path, "w");
    ASSERT_TRUE(f);
    fputs(body, f);
    fclose(f);
    snprintf(path, sizeof path, "%s.csv", part);
    f = fopen(path, "w");
    ASSERT_TRUE(f);
    fputs("time,x\ns,m\n0,1\n", f);
    fclose(f);
    ASSERT_INT_EQ(lo_store_finish_files(srv.store, a, "successful", "ok", part,
                                        (long long)strlen(body), "optimal", NULL),
                  0);
    snprintf(path, sizeof path, "%s.json", part);
    EXPECT_TRUE(access(path, F_OK) != 0); /* renamed into place */
    int st;
    lo_response rs;
    char url[160];
    snprintf(url, sizeof url, "/jobs/%s/results", a);
    call("GET", url, ALICE, NULL, &st, &rs);
    EXPECT_INT_EQ(st, 200);
    EXPECT_INT_EQ(rs.has_file, 1);
    EXPECT_INT_EQ((int)rs.file_len, (int)strlen(body));
    char got[128] = "";
    EXPECT_INT_EQ((int)read(rs.file_fd, got, sizeof got - 1), (int)strlen(body));
    EXPECT_STR_EQ(got, body);
    EXPECT_STR_EQ(rs.content_type, "application/json");
    lo_response_cleanup(&rs);
    snprintf(url, sizeof url, "/jobs/%s/results?format=csv", a);
    call("GET", url, ALICE, NULL, &st, &rs);
    EXPECT_INT_EQ(st, 200);
    EXPECT_INT_EQ(rs.has_file, 1);
    EXPECT_INT_EQ((int)rs.file_len, 15); /* "time,x\ns,m\n0,1\n" */
    EXPECT_TRUE(header(&rs, "Content-Disposition") != NULL);
    lo_response_cleanup(&rs);
    snprintf(url, sizeof url, "/jobs/%s/results?format=sto", a);
    call("GET", url, ALICE, NULL, &st, &rs); /* not rendered by the worker: rendered here */
    EXPECT_INT_EQ(st, 200);
    EXPECT_INT_EQ(rs.has_file, 0);
    EXPECT_TRUE(rs.body && !strncmp(rs.body, "sto", 3));
    lo_response_cleanup(&rs);
    json_t *d = NULL;
    /* retention removes the files too */
    lo_store_expire(srv.store, 1e12, NULL, NULL);
    snprintf(path, sizeof path, "%s/%s.json", lo_store_results_dir(srv.store), a);
    EXPECT_TRUE(access(path, F_OK) != 0);
    snprintf(url, sizeof url, "/jobs/%s/results", a);
    d = call("GET", url, ALICE, NULL, &st, NULL);
    EXPECT_INT_EQ(st, 410);
    json_decref(d);
}

static void test_settings_table(void)
{
    lo_settings s;
    lo_settings_defaults(&s);
    EXPECT_STR_EQ(s.host, "127.0.0.1");
    EXPECT_INT_EQ(s.port, 8080);
    EXPECT_INT_EQ(s.workers, 2);
    EXPECT_STR_EQ(s.data, "./landopt-data");
    lo_error err;
    EXPECT_INT_EQ(lo_settings_set(&s, "workers", "0", &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "out of range") != NULL);
    EXPECT_INT_EQ(lo_settings_set(&s, "workers", "2.5", &err), LO_EINVAL);
    EXPECT_INT_EQ(lo_settings_set(&s, "no-such", "1", &err), LO_ENOTFOUND);
    EXPECT_INT_EQ(lo_settings_set(&s, "max-wall-s", "12.5", &err), 0);
    EXPECT_NEAR(s.max_wall_s, 12.5, 0);
    const char *tmp = getenv("LANDOPT_TEST_TMP");
    char path[600];
    snprintf(path, sizeof path, "%s/landoptd.conf", tmp ? tmp : "/tmp");
    FILE *f = fopen(path, "w");
    ASSERT_TRUE(f);
    fprintf(f, "# test\nport = 9001\nworkers=3\ndata = \"/tmp/x y\"\n");
    fclose(f);
    setenv("LANDOPT_WORKERS", "4", 1);
    char a0[] = "landoptd", a1[] = "--config", a3[] = "--port=9002";
    char *argv[] = {a0, a1, path, a3, NULL};
    int help = 0;
    ASSERT_INT_EQ(lo_settings_load(&s, 4, argv, &help, &err), 0);
    EXPECT_INT_EQ(s.port, 9002); /* flag over file */
    EXPECT_INT_EQ(s.workers, 4); /* environment over file */
    EXPECT_STR_EQ(s.data, "/tmp/x y");
    unsetenv("LANDOPT_WORKERS");
    f = fopen(path, "w");
    fprintf(f, "port = 70000\n");
    fclose(f);
    EXPECT_INT_EQ(lo_settings_load(&s, 3, argv, &help, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, ":1:") != NULL);
    size_t n = 0;
    const lo_option *t = lo_settings_table(&n);
    EXPECT_TRUE(n >= 25);
    for (size_t i = 0; i < n; i++)
        EXPECT_TRUE(t[i].doc && strlen(t[i].doc) > 8);
}

int main(void)
{
    lo_log_set_level("error");
    const char *tmp = getenv("LANDOPT_TEST_TMP");
    char dir[512];
    snprintf(dir, sizeof dir, "%s", tmp ? tmp : "/tmp");
    mkdirs(dir);
    snprintf(tokens_path, sizeof tokens_path, "%s/tokens", dir);
    FILE *f = fopen(tokens_path, "w");
    if (!f) {
        fprintf(stderr, "cannot write %s\n", tokens_path);
        return 1;
    }
    fprintf(f, "# lab tokens\nalice-token-0123456789 alice user\nbob-token-0123456789ab bob user\n"
               "admin-token-0123456789 root admin\n");
    fclose(f);
    lo_settings_defaults(&srv.cfg);
    srv.cfg.max_queued_per_owner = 5;
    srv.cfg.max_json_depth = 32;
    srv.cfg.max_array_len = 20;
    snprintf(srv.cfg.cors_origins, sizeof srv.cfg.cors_origins, "http://lab.example:3000");
    lo_server_limits(&srv);
    srv.engine = &te_engine;
    lo_error err;
    if (lo_store_open(":memory:", &srv.store, &err) || lo_auth_load(tokens_path, &srv.auth, &err)) {
        fprintf(stderr, "setup: %s\n", err.text);
        return 1;
    }
    srv.metrics = lo_metrics_create();
    srv.ready = 1;
    TEST_RUN(test_submit_status_list);
    TEST_RUN(test_bad_inputs_change_nothing);
    TEST_RUN(test_ownership_results_dismiss);
    TEST_RUN(test_queue_limit_idempotency);
    TEST_RUN(test_service_documents);
    TEST_RUN(test_result_files);
    TEST_RUN(test_settings_table);
    lo_metrics_destroy(srv.metrics);
    lo_auth_destroy(srv.auth);
    lo_store_close(srv.store);
    return TEST_DONE();
}
