/*
 * metrics.h: counters of landoptd for GET /metrics (Prometheus text exposition format 0.0.4):
 * HTTP requests by status code, solve durations as a histogram (seconds, by final status), jobs
 * by state and the queue length (read from the store at scrape time), workers busy, event-stream
 * subscribers. Thread-safe; updating a counter costs one mutex.
 */
#ifndef LO_METRICS_H
#define LO_METRICS_H

#include <stddef.h>

typedef struct lo_metrics lo_metrics;

lo_metrics *lo_metrics_create(void);
void lo_metrics_destroy(lo_metrics *m);

void lo_metrics_http(lo_metrics *m, int status);
void lo_metrics_solve(lo_metrics *m, double seconds, const char *final_status);

/* Live gauges passed in at scrape time. */
typedef struct lo_metrics_gauges {
    long jobs[5];      /* by state: accepted, running, successful, failed, dismissed */
    int workers, busy; /* pool size, solves running */
    int subscribers;   /* SSE streams */
    double uptime_s;
} lo_metrics_gauges;

/* The exposition text (new malloc'd, NUL-terminated). */
char *lo_metrics_render(lo_metrics *m, const lo_metrics_gauges *g);

#endif
