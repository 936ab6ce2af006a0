/*
 * campaigns.c: the coordinator of landoptd's campaigns (campaigns.h says what it does and why).
 *
 * Threads: the HTTP threads add campaigns and set the cancel flag under cs->mu; the coordinator
 * thread owns everything else of a running campaign (its sample ids, the last status seen of
 * each, the summaries) and is the only one that writes a campaign's row after it was adopted.
 * Memory per campaign: the sample ids and one small summary per finished sample; a sample's
 * result is read from the store once, summarised and dropped.
 */
#include "campaigns.h"

#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "jobdoc.h"
#include "lo_clock.h"
#include "log.h"

#define LO_CAMPAIGN_TICK_S   0.5 /* coordinator poll period [s] */
#define LO_CAMPAIGN_BATCH    32  /* samples created per tick and campaign */
#define LO_CAMPAIGN_STORE_S  1.0 /* campaign progress to the store at most every [s] */
#define LO_CAMPAIGN_IDEM_FMT "campaign:%s:%d"

typedef struct crun {
    char id[LO_JOB_ID_MAX];
    char owner[LO_OWNER_MAX];
    lo_campaign *c; /* owned */
    int n;          /* samples */
    int created;    /* samples 0..created-1 have a job (or failed to get one) */
    char (*job)[LO_JOB_ID_MAX];
    char (*seen)[LO_STATUS_MAX]; /* last status seen of each sample, "" before */
    int *seen_progress;          /* last progress seen [%] */
    unsigned char *final;        /* 1: summary taken */
    unsigned char *cancel_sent;
    json_t *sums; /* one per sample: null until final */
    int nfinal, nconv;
    int cancelling; /* written under cs->mu by the routes */
    double last_store;
    struct crun *next;
} crun;

struct lo_campaigns {
    lo_server *srv;
    pthread_t th;
    int started;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int stop, kicked;
    crun *runs;
};

static void crun_destroy(const lo_engine *e, crun *r)
{
    if (!r) return;
    if (r->c) e->campaign_destroy(r->c);
    free(r->job);
    free(r->seen);
    free(r->seen_progress);
    free(r->final);
    free(r->cancel_sent);
    json_decref(r->sums);
    free(r);
}

static crun *crun_create(const lo_engine *e, const char *id, const char *owner, lo_campaign *c)
{
    crun *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    snprintf(r->id, sizeof r->id, "%s", id);
    snprintf(r->owner, sizeof r->owner, "%s", owner);
    r->c = c;
    r->n = e->campaign_samples(c);
    size_t n = (size_t)r->n;
    r->job = calloc(n, sizeof *r->job);
    r->seen = calloc(n, sizeof *r->seen);
    r->seen_progress = calloc(n, sizeof *r->seen_progress);
    r->final = calloc(n, 1);
    r->cancel_sent = calloc(n, 1);
    r->sums = json_array();
    for (size_t i = 0; r->sums && i < n; i++)
        json_array_append_new(r->sums, json_null());
    if (!r->job || !r->seen || !r->seen_progress || !r->final || !r->cancel_sent || !r->sums) {
        r->c = NULL; /* the caller still owns c */
        crun_destroy(e, r);
        return NULL;
    }
    return r;
}

static void publish_status(lo_server *srv, const char *id)
{
    if (!srv->events) return;
    lo_job_row row;
    if (lo_store_get(srv->store, id, 0, &row, NULL)) return;
    json_t *d = lo_jobdoc_status(&row, 0);
    char *t = json_dumps(d, JSON_COMPACT);
    json_decref(d);
    if (t) lo_events_publish(srv->events, id, "status", t, lo_jobdoc_final(row.status));
    free(t);
}

static void kick_executor(lo_server *srv)
{
    if (srv->executor)
        lo_executor_kick(srv->executor);
    else if (srv->pool)
        lo_pool_kick(srv->pool);
}

static void add_run(lo_campaigns *cs, crun *r)
{
    pthread_mutex_lock(&cs->mu);
    r->next = cs->runs;
    cs->runs = r;
    cs->kicked = 1;
    pthread_cond_signal(&cs->cv);
    pthread_mutex_unlock(&cs->mu);
}

/* The summary of sample i when it could not even be created. */
static void sample_failed(lo_campaigns *cs, crun *r, int i, const char *why)
{
    json_t *s = cs->srv->engine->campaign_sample_summary(r->c, i, NULL, "failed", why, NULL);
    json_array_set_new(r->sums, (size_t)i, s ? s : json_null());
    snprintf(r->seen[i], sizeof r->seen[i], "failed");
    r->final[i] = 1;
    r->nfinal++;
}

/* Creates (or, after a restart, finds again) up to LO_CAMPAIGN_BATCH samples. */
static void create_samples(lo_campaigns *cs, crun *r)
{
    lo_server *srv = cs->srv;
    int made = 0;
    while (made < LO_CAMPAIGN_BATCH && r->created < r->n) {
        int i = r->created;
        lo_error err;
        lo_error_clear(&err);
        json_t *job = NULL;
        if (srv->engine->campaign_sample_job(r->c, i, &job, &err)) {
            sample_failed(cs, r, i, err.text);
            r->created++;
            continue;
        }
        lo_job_row row;
        memset(&row, 0, sizeof row);
        lo_store_new_id(row.id);
        snprintf(row.process, sizeof row.process, "%s", srv->engine->campaign_sample_process(r->c));
        snprintf(row.owner, sizeof row.owner, "%s", r->owner);
        json_object_del(job, "process");
        row.inputs = json_dumps(
            job, JSON_COMPACT); /* full precision: the same data as `landopt campaign` solves */
        json_decref(job);
        if (!row.inputs) break; /* out of memory: try again at the next tick */
        char idem[LO_IDEM_MAX];
        snprintf(idem, sizeof idem, LO_CAMPAIGN_IDEM_FMT, r->id, i);
        int existing = 0;
        int rc = lo_store_insert(srv->store, &row, idem, INT_MAX, &existing, &err);
        free(row.inputs);
        row.inputs = NULL;
        if (rc == LO_EINVAL) { /* the key names another document: this binary samples otherwise */
            sample_failed(cs, r, i,
                          "the stored sample job differs from the one this daemon makes "
                          "for the same seed (a different landopt version?)");
            r->created++;
            continue;
        }
        if (rc) {
            lo_log(LO_LOG_WARN, "campaign sample not stored; retrying",
                   json_pack("{s:s, s:i, s:s}", "campaign", r->id, "sample", i, "error", err.text));
            break;
        }
        snprintf(r->job[i], sizeof r->job[i], "%s", row.id);
        r->created++;
        made++;
    }
    if (made) kick_executor(srv);
}

/* One look at every unfinished sample: events for changes, summaries of finished ones, cancels. */
static void poll_samples(lo_campaigns *cs, crun *r, int cancelling)
{
    lo_server *srv = cs->srv;
    for (int i = 0; i < r->created; i++) {
        if (r->final[i]) continue;
        lo_job_row row;
        lo_error err;
        lo_error_clear(&err);
        if (lo_store_get(srv->store, r->job[i], 0, &row, &err)) {
            if (err.code == LO_ENOTFOUND) sample_failed(cs, r, i, "the sample's job is gone");
            continue;
        }
        int p = (int)(row.progress + 0.5);
        int fin = lo_jobdoc_final(row.status);
        if (strcmp(row.status, r->seen[i]) || p != r->seen_progress[i] || fin) {
            snprintf(r->seen[i], sizeof r->seen[i], "%s", row.status);
            r->seen_progress[i] = p;
            if (fin) {
                json_t *result = NULL;
                char *text = NULL;
                if (row.has_result && !row.result_expired &&
                    !lo_store_result(srv->store, r->job[i], &text, NULL))
                    result = json_loads(text, 0, NULL);
                free(text);
                json_t *s = srv->engine->campaign_sample_summary(r->c, i, r->job[i], row.status,
                                                                 row.message, result);
                json_decref(result);
                if (json_is_true(json_object_get(s, "converged"))) r->nconv++;
                json_array_set_new(r->sums, (size_t)i, s ? s : json_null());
                r->final[i] = 1;
                r->nfinal++;
            }
            if (srv->events) {
                json_t *ev = json_pack(
                    "{s:s, s:s, s:f, s:{s:i, s:s, s:s, s:i, s:s}, s:i, s:i, s:i}", "jobID", r->id,
                    "status", "running", "progress", r->n ? 100.0 * r->nfinal / r->n : 100.0,
                    "sample", "index", i, "job", r->job[i], "status", row.status, "progress", p,
                    "message", row.message, "samples", r->n, "final", r->nfinal, "converged",
                    r->nconv);
                char *t = ev ? json_dumps(ev, JSON_COMPACT) : NULL;
                if (t) lo_events_publish(srv->events, r->id, "progress", t, 0);
                free(t);
                json_decref(ev);
            }
        }
        if (cancelling && !fin) {
            if (!strcmp(row.status, "accepted")) {
                char was[LO_STATUS_MAX];
                lo_store_dismiss(srv->store, r->job[i], was, NULL);
                if (!strcmp(was, "accepted")) publish_status(srv, r->job[i]);
            } else if (!strcmp(row.status, "running") && !r->cancel_sent[i]) {
                if (srv->executor)
                    lo_executor_cancel(srv->executor, r->job[i]);
                else if (srv->pool)
                    lo_pool_cancel(srv->pool, r->job[i]);
                r->cancel_sent[i] = 1;
            }
        }
    }
}

/* One step of a campaign; returns 1 when it ended (stored and published). */
static int campaign_step(lo_campaigns *cs, crun *r, int cancelling)
{
    lo_server *srv = cs->srv;
    if (!cancelling) create_samples(cs, r);
    poll_samples(cs, r, cancelling);
    int running = 0;
    for (int i = 0; i < r->created; i++)
        running += !strcmp(r->seen[i], "running");
    char msg[256];
    snprintf(msg, sizeof msg, "%s%d of %d samples final (%d converged), %d running, %d queued",
             cancelling ? "cancelling: " : "", r->nfinal, r->n, r->nconv, running,
             r->created - r->nfinal - running);
    if (r->nfinal < r->created || (!cancelling && r->created < r->n)) {
        double now = lo_mono();
        if (now - r->last_store >= LO_CAMPAIGN_STORE_S) {
            lo_store_progress(srv->store, r->id, r->n ? 100.0 * r->nfinal / r->n : 0, msg, NULL);
            r->last_store = now;
        }
        return 0;
    }
    lo_error err;
    lo_error_clear(&err);
    json_t *report = NULL;
    int rc = srv->engine->campaign_report(r->c, r->sums, cancelling, &report, &err);
    char *text = rc ? NULL : json_dumps(report, JSON_COMPACT | JSON_REAL_PRECISION(12));
    const char *rstatus = json_string_value(json_object_get(report, "status"));
    const char *rmsg = json_string_value(json_object_get(report, "message"));
    if (text) {
        rc = lo_store_finish(srv->store, r->id, cancelling ? "dismissed" : "successful",
                             rmsg ? rmsg : "", text, rstatus ? rstatus : "", &err);
    } else {
        lo_store_finish(srv->store, r->id, "failed", rc ? err.text : "out of memory", NULL, NULL,
                        NULL);
    }
    free(text);
    json_decref(report);
    if (rc && text == NULL) return 0;
    lo_log(LO_LOG_INFO, "campaign finished",
           json_pack("{s:s, s:i, s:i, s:i, s:b}", "campaign", r->id, "samples", r->n, "final",
                     r->nfinal, "converged", r->nconv, "cancelled", cancelling));
    publish_status(srv, r->id);
    return 1;
}

static void *coordinator(void *arg)
{
    lo_campaigns *cs = arg;
    pthread_mutex_lock(&cs->mu);
    while (!cs->stop) {
        if (!cs->kicked) {
            struct timespec ts = lo_clock_deadline(CLOCK_REALTIME, LO_CAMPAIGN_TICK_S);
            pthread_cond_timedwait(&cs->cv, &cs->mu, &ts);
        }
        cs->kicked = 0;
        if (cs->stop) break;
        /* the list is only shortened here, so walking it unlocked is safe; new runs go on the
         * front and are taken at the next tick */
        crun *head = cs->runs;
        pthread_mutex_unlock(&cs->mu);
        for (crun *r = head; r; r = r->next) {
            pthread_mutex_lock(&cs->mu);
            int cancelling = r->cancelling;
            pthread_mutex_unlock(&cs->mu);
            if (r->c && campaign_step(cs, r, cancelling)) {
                cs->srv->engine->campaign_destroy(r->c);
                r->c = NULL; /* ended: unlinked below */
            }
        }
        pthread_mutex_lock(&cs->mu);
        for (crun **pp = &cs->runs; *pp;) {
            if (!(*pp)->c) {
                crun *dead = *pp;
                *pp = dead->next;
                crun_destroy(cs->srv->engine, dead);
            } else {
                pp = &(*pp)->next;
            }
        }
    }
    pthread_mutex_unlock(&cs->mu);
    return NULL;
}

/* Takes over a stored campaign (restart): parse, adopt, run. */
static void resume_campaign(lo_campaigns *cs, const char *id)
{
    lo_server *srv = cs->srv;
    lo_job_row row;
    memset(&row, 0, sizeof row);
    lo_error err;
    lo_error_clear(&err);
    if (lo_store_get(srv->store, id, 1, &row, &err)) return;
    json_t *doc = json_loads(row.inputs ? row.inputs : "", 0, NULL);
    lo_campaign *c = NULL;
    int rc = doc ? srv->engine->campaign_parse(doc, &srv->limits, &c, &err)
                 : lo_error_set(&err, LO_EPARSE, "", "the stored document is not JSON");
    json_decref(doc);
    if (!strcmp(row.status, "accepted")) lo_store_adopt(srv->store, id, NULL);
    if (rc) {
        char msg[LO_ERROR_TEXT_MAX + 64];
        snprintf(msg, sizeof msg, "the stored campaign no longer parses: %s", err.text);
        lo_store_finish(srv->store, id, "failed", msg, NULL, NULL, NULL);
        publish_status(srv, id);
        lo_job_row_cleanup(&row);
        return;
    }
    crun *r = crun_create(srv->engine, id, row.owner, c);
    if (!r) {
        srv->engine->campaign_destroy(c);
        lo_job_row_cleanup(&row);
        return;
    }
    r->cancelling = !strncmp(row.message, "cancelling", 10);
    lo_log(
        LO_LOG_INFO, "campaign resumed",
        json_pack("{s:s, s:i, s:b}", "campaign", id, "samples", r->n, "cancelling", r->cancelling));
    lo_job_row_cleanup(&row);
    add_run(cs, r);
}

int lo_campaigns_start(lo_server *srv, lo_campaigns **out, lo_error *err)
{
    lo_campaigns *cs = calloc(1, sizeof *cs);
    if (!cs) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    cs->srv = srv;
    pthread_mutex_init(&cs->mu, NULL);
    pthread_cond_init(&cs->cv, NULL);
    if (srv->engine->campaign_parse) {
        static const char *const states[] = {"running", "accepted"};
        enum { PAGE = 64 };
        lo_job_row rows[PAGE];
        for (int s = 0; s < 2; s++) {
            /* collect the ids first: resuming adopts accepted ones, which moves the pages */
            char(*ids)[LO_JOB_ID_MAX] = NULL;
            int nids = 0, cap = 0;
            for (int off = 0;; off += PAGE) {
                int n = 0, total = 0;
                if (lo_store_list(srv->store, states[s], NULL, PAGE, off, rows, &n, &total, err))
                    break;
                for (int k = 0; k < n; k++) {
                    if (strcmp(rows[k].process, "campaign")) continue;
                    if (nids == cap) {
                        cap = cap ? 2 * cap : 16;
                        void *q = realloc(ids, (size_t)cap * sizeof *ids);
                        if (!q) break;
                        ids = q;
                    }
                    snprintf(ids[nids++], LO_JOB_ID_MAX, "%s", rows[k].id);
                }
                if (n < PAGE) break;
            }
            for (int k = 0; k < nids; k++)
                resume_campaign(cs, ids[k]);
            free(ids);
        }
    }
    if (pthread_create(&cs->th, NULL, coordinator, cs)) {
        lo_campaigns_stop(cs);
        return lo_error_set(err, LO_EIO, "", "cannot start the campaign thread");
    }
    cs->started = 1;
    *out = cs;
    return 0;
}

void lo_campaigns_stop(lo_campaigns *cs)
{
    if (!cs) return;
    pthread_mutex_lock(&cs->mu);
    cs->stop = 1;
    pthread_cond_signal(&cs->cv);
    pthread_mutex_unlock(&cs->mu);
    if (cs->started) pthread_join(cs->th, NULL);
    while (cs->runs) {
        crun *r = cs->runs;
        cs->runs = r->next;
        crun_destroy(cs->srv->engine, r);
    }
    pthread_cond_destroy(&cs->cv);
    pthread_mutex_destroy(&cs->mu);
    free(cs);
}

static void answer_status(lo_server *srv, const char *id, int status, lo_response *rs)
{
    lo_job_row row;
    lo_error err;
    lo_error_clear(&err);
    if (lo_store_get(srv->store, id, 0, &row, &err)) {
        lo_response_problem(rs, err.code, &err);
        return;
    }
    json_t *d = lo_jobdoc_status(&row, 0);
    char *t = json_dumps(d, JSON_COMPACT);
    json_decref(d);
    if (!t) {
        lo_response_problemf(rs, LO_ENOMEM, "", "out of memory");
        return;
    }
    lo_response_set_body(rs, status, "application/json", t);
}

void lo_campaign_route_execute(lo_server *srv, const char *owner, const char *idem,
                               const json_t *doc, lo_response *rs)
{
    lo_campaigns *cs = srv->campaigns;
    if (!srv->engine->campaign_parse || !cs) {
        lo_response_problemf(rs, LO_ENOTFOUND, "", "this daemon runs no campaigns");
        return;
    }
    lo_error err;
    lo_error_clear(&err);
    lo_campaign *c = NULL;
    int rc = srv->engine->campaign_parse(doc, &srv->limits, &c, &err);
    if (rc) {
        lo_response_problem(rs, rc, &err);
        return;
    }
    lo_job_row row;
    memset(&row, 0, sizeof row);
    lo_store_new_id(row.id);
    snprintf(row.process, sizeof row.process, "campaign");
    snprintf(row.owner, sizeof row.owner, "%s", owner);
    row.inputs = json_dumps(doc, JSON_COMPACT | JSON_PRESERVE_ORDER);
    if (!row.inputs) {
        srv->engine->campaign_destroy(c);
        lo_response_problemf(rs, LO_ENOMEM, "", "out of memory storing the campaign");
        return;
    }
    int existing = 0;
    rc = lo_store_insert(srv->store, &row, idem, srv->cfg.max_queued_per_owner, &existing, &err);
    lo_job_row_cleanup(&row);
    if (rc) {
        srv->engine->campaign_destroy(c);
        lo_response_problem(rs, rc, &err);
        return;
    }
    char loc[96];
    snprintf(loc, sizeof loc, "/jobs/%s", row.id);
    lo_response_header(rs, "Location", loc);
    if (existing) {
        srv->engine->campaign_destroy(c);
        lo_response_header(rs, "Idempotent-Replayed", "true");
        answer_status(srv, row.id, 200, rs);
        return;
    }
    lo_store_adopt(srv->store, row.id, NULL);
    crun *r = crun_create(srv->engine, row.id, owner, c);
    if (!r) {
        srv->engine->campaign_destroy(c);
        lo_store_finish(srv->store, row.id, "failed", "out of memory", NULL, NULL, NULL);
        lo_response_problemf(rs, LO_ENOMEM, "", "out of memory starting the campaign");
        return;
    }
    lo_log(LO_LOG_INFO, "campaign accepted",
           json_pack("{s:s, s:s, s:i}", "job", row.id, "owner", owner, "samples", r->n));
    add_run(cs, r);
    publish_status(srv, row.id);
    answer_status(srv, row.id, 201, rs);
}

void lo_campaign_route_dismiss(lo_server *srv, const lo_job_row *row, lo_response *rs)
{
    if (lo_jobdoc_final(row->status)) {
        lo_response_problemf(rs, LO_ECONFLICT, "",
                             "campaign %s is already %s; there is nothing to dismiss", row->id,
                             row->status);
        return;
    }
    lo_campaigns *cs = srv->campaigns;
    int found = 0;
    if (cs) {
        pthread_mutex_lock(&cs->mu);
        for (crun *r = cs->runs; r; r = r->next)
            if (!strcmp(r->id, row->id)) {
                r->cancelling = 1;
                found = 1;
            }
        cs->kicked = 1;
        pthread_cond_signal(&cs->cv);
        pthread_mutex_unlock(&cs->mu);
    }
    /* durable: a restart before the cancel completes finishes it (resume_campaign) */
    lo_store_progress(srv->store, row->id, row->progress,
                      "cancelling: the finished samples are kept", NULL);
    lo_log(LO_LOG_INFO, "campaign cancel requested",
           json_pack("{s:s, s:b}", "job", row->id, "running_here", found));
    answer_status(srv, row->id, 202, rs);
}
