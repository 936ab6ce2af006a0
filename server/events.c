/*
 * events.c: channels of job events (see events.h). One mutex and one condition variable for the
 * whole hub: a lab daemon has tens of subscribers, and broadcast wake-ups cost microseconds.
 * A channel is freed when it is closed (final event) and nobody listens, when its last
 * subscriber leaves and it holds no events, or, past LO_EVENTS_MAX_CHANNELS, when it is the
 * oldest one nobody listens to (closed ones first).
 */
#include "events.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lo_clock.h"

#define LO_EVENTS_MAX_CHANNELS 4096

typedef struct lo_event {
    char *name, *data;
} lo_event;

typedef struct lo_channel {
    char id[64];
    lo_event ring[LO_EVENTS_KEEP];
    long first, next; /* sequence numbers kept: [first, next) */
    int closed, subs;
    struct lo_channel *prev_ch, *next_ch;
} lo_channel;

struct lo_events {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    lo_channel *head;
    int nchannels, nsubs, shutdown;
    unsigned long gen; /* bumped by every publish and by shutdown */
};

struct lo_events_sub {
    lo_events *h;
    lo_channel *ch;
    long next;
};

lo_events *lo_events_create(void)
{
    lo_events *h = calloc(1, sizeof *h);
    if (!h) return NULL;
    pthread_mutex_init(&h->mu, NULL);
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_cond_init(&h->cv, &ca);
    pthread_condattr_destroy(&ca);
    return h;
}

static void channel_free(lo_events *h, lo_channel *c)
{
    if (c->prev_ch)
        c->prev_ch->next_ch = c->next_ch;
    else
        h->head = c->next_ch;
    if (c->next_ch) c->next_ch->prev_ch = c->prev_ch;
    for (long s = c->first; s < c->next; s++) {
        lo_event *e = &c->ring[s % LO_EVENTS_KEEP];
        free(e->name);
        free(e->data);
    }
    free(c);
    h->nchannels--;
}

void lo_events_destroy(lo_events *h)
{
    if (!h) return;
    while (h->head)
        channel_free(h, h->head);
    pthread_cond_destroy(&h->cv);
    pthread_mutex_destroy(&h->mu);
    free(h);
}

static lo_channel *channel_get(lo_events *h, const char *id)
{
    for (lo_channel *c = h->head; c; c = c->next_ch)
        if (!strcmp(c->id, id)) return c;
    if (h->nchannels >= LO_EVENTS_MAX_CHANNELS) {
        /* drop the oldest channel nobody listens to, a closed one first (the list is newest
         * first, so the last match is the oldest) */
        lo_channel *closed = NULL, *idle = NULL;
        for (lo_channel *c = h->head; c; c = c->next_ch) {
            if (c->subs) continue;
            idle = c;
            if (c->closed) closed = c;
        }
        lo_channel *victim = closed ? closed : idle;
        if (!victim) return NULL;
        channel_free(h, victim);
    }
    lo_channel *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    snprintf(c->id, sizeof c->id, "%s", id);
    c->first = c->next = 1;
    c->next_ch = h->head;
    if (h->head) h->head->prev_ch = c;
    h->head = c;
    h->nchannels++;
    return c;
}

void lo_events_publish(lo_events *h, const char *job_id, const char *name, const char *data,
                       int final)
{
    pthread_mutex_lock(&h->mu);
    lo_channel *c = channel_get(h, job_id);
    if (c) {
        if (c->closed) { /* a job that runs again (re-queued) reopens its channel */
            c->closed = 0;
        }
        if (c->next - c->first == LO_EVENTS_KEEP) {
            lo_event *old = &c->ring[c->first % LO_EVENTS_KEEP];
            free(old->name);
            free(old->data);
            c->first++;
        }
        lo_event *e = &c->ring[c->next % LO_EVENTS_KEEP];
        e->name = strdup(name);
        e->data = strdup(data);
        c->next++;
        if (final) c->closed = 1;
        if (final && !c->subs) channel_free(h, c);
    }
    h->gen++;
    pthread_cond_broadcast(&h->cv);
    pthread_mutex_unlock(&h->mu);
}

lo_events_sub *lo_events_subscribe(lo_events *h, const char *job_id, int from_now)
{
    lo_events_sub *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    pthread_mutex_lock(&h->mu);
    s->h = h;
    s->ch = channel_get(h, job_id);
    if (!s->ch) {
        pthread_mutex_unlock(&h->mu);
        free(s);
        return NULL;
    }
    s->ch->subs++;
    h->nsubs++;
    s->next = from_now ? s->ch->next : s->ch->first;
    pthread_mutex_unlock(&h->mu);
    return s;
}

lo_events_sub *lo_events_subscribe_after(lo_events *h, const char *job_id, long after)
{
    lo_events_sub *s = lo_events_subscribe(h, job_id, 0);
    if (!s) return NULL;
    pthread_mutex_lock(&h->mu);
    long want = after + 1;
    if (want < s->ch->first) want = s->ch->first;
    if (want > s->ch->next) want = s->ch->next;
    s->next = want;
    pthread_mutex_unlock(&h->mu);
    return s;
}

void lo_events_unsubscribe(lo_events_sub *s)
{
    if (!s) return;
    lo_events *h = s->h;
    pthread_mutex_lock(&h->mu);
    s->ch->subs--;
    h->nsubs--;
    /* a channel nobody listens to is kept only while it holds events of a live job */
    if (!s->ch->subs && (s->ch->closed || s->ch->next == s->ch->first)) channel_free(h, s->ch);
    pthread_mutex_unlock(&h->mu);
    free(s);
}

int lo_events_next(lo_events_sub *s, double timeout_s, char **name, char **data, long *seq)
{
    lo_events *h = s->h;
    struct timespec dl = lo_clock_deadline(CLOCK_MONOTONIC, timeout_s);
    pthread_mutex_lock(&h->mu);
    int rc = 0;
    for (;;) {
        lo_channel *c = s->ch;
        if (s->next < c->first) s->next = c->first; /* fell behind: skip what was dropped */
        if (s->next < c->next) {
            lo_event *e = &c->ring[s->next % LO_EVENTS_KEEP];
            *name = strdup(e->name);
            *data = strdup(e->data);
            *seq = s->next++;
            rc = 1;
            break;
        }
        if (c->closed || h->shutdown) {
            rc = -1;
            break;
        }
        if (pthread_cond_timedwait(&h->cv, &h->mu, &dl) == ETIMEDOUT) {
            rc = 0;
            break;
        }
    }
    pthread_mutex_unlock(&h->mu);
    return rc;
}

int lo_events_ready(lo_events_sub *s)
{
    lo_events *h = s->h;
    pthread_mutex_lock(&h->mu);
    lo_channel *c = s->ch;
    int r = h->shutdown || c->closed || (s->next < c->first ? c->first : s->next) < c->next;
    pthread_mutex_unlock(&h->mu);
    return r;
}

unsigned long lo_events_wait_change(lo_events *h, unsigned long seen, double timeout_s)
{
    struct timespec dl = lo_clock_deadline(CLOCK_MONOTONIC, timeout_s);
    pthread_mutex_lock(&h->mu);
    while (h->gen == seen && !h->shutdown)
        if (pthread_cond_timedwait(&h->cv, &h->mu, &dl) == ETIMEDOUT) break;
    unsigned long g = h->gen;
    pthread_mutex_unlock(&h->mu);
    return g;
}

void lo_events_shutdown(lo_events *h)
{
    pthread_mutex_lock(&h->mu);
    h->shutdown = 1;
    h->gen++;
    pthread_cond_broadcast(&h->cv);
    pthread_mutex_unlock(&h->mu);
}

int lo_events_subscribers(lo_events *h)
{
    pthread_mutex_lock(&h->mu);
    int n = h->nsubs;
    pthread_mutex_unlock(&h->mu);
    return n;
}
