/*
 * metrics.c: Prometheus counters and the solve-duration histogram. Buckets [s]: a selftest takes
 * seconds, a paper-sized solve minutes, a sweep up to an hour. HTTP status codes are counted in a
 * table indexed by code (100..599).
 */
#include "metrics.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "store.h"
#include "textbuf.h"

static const double lo_buckets[] = {0.5, 1, 2, 5, 10, 30, 60, 120, 300, 600, 1800, 3600};
#define LO_NB    (sizeof lo_buckets / sizeof lo_buckets[0])
#define LO_NSTAT 3 /* successful, failed, dismissed */

struct lo_metrics {
    pthread_mutex_t mu;
    unsigned long long http[600];
    unsigned long long hist[LO_NSTAT][LO_NB + 1];
    double sum[LO_NSTAT];
    unsigned long long count[LO_NSTAT];
};

lo_metrics *lo_metrics_create(void)
{
    lo_metrics *m = calloc(1, sizeof *m);
    if (m) pthread_mutex_init(&m->mu, NULL);
    return m;
}

void lo_metrics_destroy(lo_metrics *m)
{
    if (!m) return;
    pthread_mutex_destroy(&m->mu);
    free(m);
}

void lo_metrics_http(lo_metrics *m, int status)
{
    if (!m || status < 100 || status > 599) return;
    pthread_mutex_lock(&m->mu);
    m->http[status]++;
    pthread_mutex_unlock(&m->mu);
}

void lo_metrics_solve(lo_metrics *m, double seconds, const char *final_status)
{
    if (!m) return;
    int k = !strcmp(final_status, "successful") ? 0 : !strcmp(final_status, "failed") ? 1 : 2;
    pthread_mutex_lock(&m->mu);
    size_t b = 0;
    while (b < LO_NB && seconds > lo_buckets[b])
        b++;
    m->hist[k][b]++;
    m->sum[k] += seconds;
    m->count[k]++;
    pthread_mutex_unlock(&m->mu);
}

char *lo_metrics_render(lo_metrics *m, const lo_metrics_gauges *g)
{
    static const char *const stat_names[LO_NSTAT] = {"successful", "failed", "dismissed"};
    lo_textbuf b = {0};
    lo_textbuf_printf(
        &b, "# HELP landopt_jobs Jobs in the store by state.\n# TYPE landopt_jobs gauge\n");
    for (int i = 0; i < 5; i++)
        lo_textbuf_printf(&b, "landopt_jobs{state=\"%s\"} %ld\n", lo_job_statuses[i], g->jobs[i]);
    lo_textbuf_printf(&b,
                      "# HELP landopt_queue_length Accepted jobs waiting for a worker.\n"
                      "# TYPE landopt_queue_length gauge\nlandopt_queue_length %ld\n",
                      g->jobs[0]);
    lo_textbuf_printf(&b,
                      "# HELP landopt_workers Worker processes (solves at once).\n"
                      "# TYPE landopt_workers gauge\nlandopt_workers %d\n",
                      g->workers);
    lo_textbuf_printf(&b,
                      "# HELP landopt_workers_busy Solves running now.\n"
                      "# TYPE landopt_workers_busy gauge\nlandopt_workers_busy %d\n",
                      g->busy);
    lo_textbuf_printf(&b,
                      "# HELP landopt_event_streams Open event streams.\n"
                      "# TYPE landopt_event_streams gauge\nlandopt_event_streams %d\n",
                      g->subscribers);
    lo_textbuf_printf(&b,
                      "# HELP landopt_uptime_seconds Seconds since the daemon started.\n"
                      "# TYPE landopt_uptime_seconds gauge\nlandopt_uptime_seconds %.3f\n",
                      g->uptime_s);
    pthread_mutex_lock(&m->mu);
    lo_textbuf_printf(&b, "# HELP landopt_http_requests_total HTTP requests by status code.\n"
                          "# TYPE landopt_http_requests_total counter\n");
    for (int c = 100; c < 600; c++)
        if (m->http[c])
            lo_textbuf_printf(&b, "landopt_http_requests_total{code=\"%d\"} %llu\n", c, m->http[c]);
    lo_textbuf_printf(&b, "# HELP landopt_solve_duration_seconds Wall time of finished solves.\n"
                          "# TYPE landopt_solve_duration_seconds histogram\n");
    for (int k = 0; k < LO_NSTAT; k++) {
        unsigned long long cum = 0;
        for (size_t i = 0; i < LO_NB; i++) {
            cum += m->hist[k][i];
            lo_textbuf_printf(
                &b, "landopt_solve_duration_seconds_bucket{status=\"%s\",le=\"%g\"} %llu\n",
                stat_names[k], lo_buckets[i], cum);
        }
        cum += m->hist[k][LO_NB];
        lo_textbuf_printf(&b,
                          "landopt_solve_duration_seconds_bucket{status=\"%s\",le=\"+Inf\"} %llu\n",
                          stat_names[k], cum);
        lo_textbuf_printf(&b, "landopt_solve_duration_seconds_sum{status=\"%s\"} %.6f\n",
                          stat_names[k], m->sum[k]);
        lo_textbuf_printf(&b, "landopt_solve_duration_seconds_count{status=\"%s\"} %llu\n",
                          stat_names[k], m->count[k]);
    }
    pthread_mutex_unlock(&m->mu);
    if (b.oom) {
        free(b.p);
        return NULL;
    }
    return b.p;
}
