/*
 * http.c: the libmicrohttpd adapter (see http.h). Per request it collects the method, the
 * decoded path, up to LO_QUERY_MAX query arguments, the headers routes.c reads and the body,
 * calls lo_routes_handle, and turns the lo_response into an MHD response (a result file is sent
 * with sendfile). Every request is logged as one JSON line (method, path, status, duration,
 * owner) and counted in the metrics by status code.
 *
 * Threads (issue 16, item 3): a small pool of event-loop threads (epoll) serves every connection,
 * so an idle, slow or streaming client costs a socket, not a thread. Whatever would wait is
 * suspended (MHD_suspend_connection) and resumed by one pump thread:
 *  - an event stream with nothing to send: resumed when its job publishes, when a heartbeat is
 *    due, or when the client hangs up (POLLRDHUP on the suspended socket);
 *  - a DELETE of a running job: resumed when the job is final or kill_grace_s + 1 s passed.
 * The pump also enforces deadlines that libmicrohttpd's idle timeout cannot: a request's headers
 * must be complete header_timeout_s after the connection opened (or after the previous response
 * on a keep-alive connection), and its body body_timeout_s after the headers; a connection past
 * its deadline is shut down (shutdown(2): libmicrohttpd then closes it as a client error).
 */
#define _GNU_SOURCE
#include "http.h"

#include <arpa/inet.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "log.h"
#include "routes.h"
#include "textbuf.h"

typedef struct lo_sse lo_sse;
typedef struct lo_conn lo_conn;

/* One TCP connection, for the deadlines (MHD_OPTION_NOTIFY_CONNECTION). */
typedef struct lo_tconn {
    int fd;
    double deadline; /* monotonic [s]; 0 = none (a response is being sent or streamed) */
    int phase;       /* enum set_phase */
    struct lo_tconn *prev, *next;
} lo_tconn;

enum set_phase { LO_PHASE_HEADERS, LO_PHASE_BODY, LO_PHASE_ACTIVE };

struct lo_http {
    struct MHD_Daemon *d;
    lo_server *srv;
    pthread_t pump;
    int pump_started;
    pthread_mutex_t mu; /* the lists below, stopping */
    lo_sse *sse;        /* suspended event streams */
    lo_conn *waiting;   /* suspended dismiss answers */
    lo_tconn *conns;    /* every open connection */
    int stopping;
    int streams; /* open event streams */
    long reaped; /* connections shut down at a deadline */
};

struct lo_conn {
    double t0;
    lo_textbuf body; /* the request body, capped at max_body_bytes (api/textbuf.h) */
    int too_big;
    int responded;
    /* a dismiss waiting for its job (suspended) */
    struct MHD_Connection *c;
    char wait_job[64];
    double wait_until; /* monotonic [s] */
    int waiting, resumed;
    char method[8], url[160], owner[64];
    lo_conn *wprev, *wnext;
};

static enum MHD_Result collect_arg(void *cls, enum MHD_ValueKind kind, const char *key,
                                   const char *value)
{
    lo_request *rq = cls;
    (void)kind;
    if (rq->nquery >= LO_QUERY_MAX) return MHD_NO;
    rq->query_key[rq->nquery] = key;
    rq->query_value[rq->nquery] = value ? value : "";
    rq->nquery++;
    return MHD_YES;
}

static void log_request(lo_server *srv, const char *method, const char *url, int status, double t0,
                        const char *owner)
{
    lo_metrics_http(srv->metrics, status);
    json_t *f = json_pack("{s:s, s:s, s:i, s:f}", "method", method, "path", url, "status", status,
                          "duration_ms", 1000.0 * (lo_mono() - t0));
    if (f && owner && *owner) json_object_set_new(f, "owner", json_string(owner));
    lo_log(status >= 500 ? LO_LOG_WARN : LO_LOG_INFO, "request", f);
}

/* ---- event streams ---- */

struct lo_sse {
    lo_http *h;
    lo_server *srv;
    struct MHD_Connection *c;
    int fd; /* the connection's socket, to see a hang-up while suspended */
    lo_events_sub *sub;
    char id[64];
    char *pending;
    size_t plen, poff;
    int sent_status, done;
    int suspended, hangup;
    double next_beat; /* monotonic [s] */
    lo_sse *prev, *next;
};

static void sse_queue(lo_sse *s, const char *text)
{
    size_t n = strlen(text);
    if (s->poff == s->plen) {
        free(s->pending);
        s->pending = NULL;
        s->plen = s->poff = 0;
    }
    char *q = realloc(s->pending, s->plen + n + 1);
    if (!q) return;
    memcpy(q + s->plen, text, n + 1);
    s->pending = q;
    s->plen += n;
}

static void sse_event(lo_sse *s, long seq, const char *name, const char *data)
{
    size_t n = strlen(name) + strlen(data) + 64;
    char *t = malloc(n);
    if (!t) return;
    if (seq > 0)
        snprintf(t, n, "id: %ld\nevent: %s\ndata: %s\n\n", seq, name, data);
    else
        snprintf(t, n, "event: %s\ndata: %s\n\n", name, data);
    sse_queue(s, t);
    free(t);
}

/* Fills s->pending with what is ready, without waiting. 1 if there is something to send or the
 * stream ended, 0 if the stream must wait. */
static int sse_fill(lo_sse *s)
{
    while (s->poff == s->plen) {
        if (s->done) return 1;
        if (!s->sent_status) {
            int final = 1;
            char *t = lo_routes_status_text(s->srv, s->id, &final);
            s->sent_status = 1;
            if (!t) {
                s->done = 1;
                continue;
            }
            sse_event(s, 0, "status", t);
            free(t);
            if (final) s->done = 1;
            continue;
        }
        if (!s->sub) {
            s->done = 1;
            continue;
        }
        char *name = NULL, *data = NULL;
        long seq = 0;
        int r = lo_events_next(s->sub, 0, &name, &data, &seq);
        if (r > 0) {
            sse_event(s, seq, name, data);
        } else if (r < 0) {
            /* closed channel (final event delivered) or daemon shutdown: end with the state */
            int final = 1;
            char *t = lo_routes_status_text(s->srv, s->id, &final);
            if (t && !final) sse_event(s, 0, "status", t);
            free(t);
            s->done = 1;
        } else if (lo_mono() >= s->next_beat) {
            sse_queue(s, ": heartbeat\n\n");
        } else {
            free(name);
            free(data);
            return 0;
        }
        free(name);
        free(data);
    }
    return 1;
}

static ssize_t sse_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    lo_sse *s = cls;
    (void)pos;
    if (s->hangup) return MHD_CONTENT_READER_END_WITH_ERROR;
    if (!sse_fill(s)) {
        /* nothing to send: hand the connection to the pump instead of holding this thread */
        lo_http *h = s->h;
        pthread_mutex_lock(&h->mu);
        if (h->stopping) {
            s->done = 1;
            pthread_mutex_unlock(&h->mu);
            return MHD_CONTENT_READER_END_OF_STREAM;
        }
        s->suspended = 1;
        s->prev = NULL;
        s->next = h->sse;
        if (h->sse) h->sse->prev = s;
        h->sse = s;
        MHD_suspend_connection(s->c);
        pthread_mutex_unlock(&h->mu);
        return 0;
    }
    if (s->poff == s->plen) return MHD_CONTENT_READER_END_OF_STREAM;
    size_t n = s->plen - s->poff;
    if (n > max) n = max;
    memcpy(buf, s->pending + s->poff, n);
    s->poff += n;
    s->next_beat = lo_mono() + s->srv->cfg.sse_heartbeat_s;
    return (ssize_t)n;
}

/* Takes s off the suspended list (h->mu held). */
static void sse_unlink(lo_http *h, lo_sse *s)
{
    if (!s->suspended) return;
    if (s->prev)
        s->prev->next = s->next;
    else
        h->sse = s->next;
    if (s->next) s->next->prev = s->prev;
    s->prev = s->next = NULL;
    s->suspended = 0;
}

static void sse_free(void *cls)
{
    lo_sse *s = cls;
    lo_http *h = s->h;
    pthread_mutex_lock(&h->mu);
    sse_unlink(h, s);
    h->streams--;
    pthread_mutex_unlock(&h->mu);
    lo_events_unsubscribe(s->sub);
    free(s->pending);
    free(s);
}

/* ---- the pump: resumes suspended connections, enforces deadlines ---- */

static void wait_unlink(lo_http *h, lo_conn *cx)
{
    if (!cx->waiting) return;
    if (cx->wprev)
        cx->wprev->wnext = cx->wnext;
    else
        h->waiting = cx->wnext;
    if (cx->wnext) cx->wnext->wprev = cx->wprev;
    cx->wprev = cx->wnext = NULL;
    cx->waiting = 0;
}

static void *pump_main(void *arg)
{
    lo_http *h = arg;
    unsigned long gen = 0;
    for (;;) {
        pthread_mutex_lock(&h->mu);
        int stop = h->stopping;
        double tick = h->waiting ? 0.05 : 0.25;
        pthread_mutex_unlock(&h->mu);
        if (!stop && h->srv->events)
            gen = lo_events_wait_change(h->srv->events, gen, tick);
        else if (!stop) {
            struct timespec ts = {0, (long)(tick * 1e9)};
            nanosleep(&ts, NULL);
        }
        double now = lo_mono();
        pthread_mutex_lock(&h->mu);
        /* event streams: an event, a heartbeat due, a hang-up, or the end */
        for (lo_sse *s = h->sse, *nx; s; s = nx) {
            nx = s->next;
            int go = h->stopping || now >= s->next_beat || (s->sub && lo_events_ready(s->sub));
            if (!go && s->fd >= 0) {
                struct pollfd pf = {s->fd, POLLRDHUP, 0};
                if (poll(&pf, 1, 0) > 0 && (pf.revents & (POLLRDHUP | POLLHUP | POLLERR))) {
                    s->hangup = 1;
                    go = 1;
                }
            }
            if (go) {
                sse_unlink(h, s);
                MHD_resume_connection(s->c);
            }
        }
        /* dismiss answers: the job is final, or the wait is over */
        for (lo_conn *cx = h->waiting, *nx; cx; cx = nx) {
            nx = cx->wnext;
            lo_job_row row;
            int final = !lo_store_get(h->srv->store, cx->wait_job, 0, &row, NULL) &&
                        (!strcmp(row.status, "successful") || !strcmp(row.status, "failed") ||
                         !strcmp(row.status, "dismissed"));
            if (final || h->stopping || now >= cx->wait_until) {
                wait_unlink(h, cx);
                cx->resumed = 1;
                MHD_resume_connection(cx->c);
            }
        }
        /* deadlines for headers and bodies */
        for (lo_tconn *t = h->conns; t; t = t->next) {
            if (t->deadline > 0 && now >= t->deadline) {
                shutdown(t->fd, SHUT_RDWR);
                t->deadline = 0;
                h->reaped++;
                lo_log(
                    LO_LOG_WARN, "connection closed at a deadline",
                    json_pack("{s:s}", "waiting_for",
                              t->phase == LO_PHASE_HEADERS ? "request headers" : "request body"));
            }
        }
        int done = h->stopping && !h->sse && !h->waiting;
        pthread_mutex_unlock(&h->mu);
        if (done) break;
    }
    return NULL;
}

static void notify_conn(void *cls, struct MHD_Connection *c, void **socket_context,
                        enum MHD_ConnectionNotificationCode toe)
{
    lo_http *h = cls;
    if (toe == MHD_CONNECTION_NOTIFY_STARTED) {
        lo_tconn *t = calloc(1, sizeof *t);
        if (!t) return;
        const union MHD_ConnectionInfo *ci =
            MHD_get_connection_info(c, MHD_CONNECTION_INFO_CONNECTION_FD);
        t->fd = ci ? (int)ci->connect_fd : -1;
        t->phase = LO_PHASE_HEADERS;
        t->deadline = t->fd >= 0 ? lo_mono() + h->srv->cfg.header_timeout_s : 0;
        pthread_mutex_lock(&h->mu);
        t->next = h->conns;
        if (h->conns) h->conns->prev = t;
        h->conns = t;
        pthread_mutex_unlock(&h->mu);
        *socket_context = t;
    } else if (toe == MHD_CONNECTION_NOTIFY_CLOSED) {
        lo_tconn *t = *socket_context;
        if (!t) return;
        /* unlinked before libmicrohttpd closes the socket, so the pump never shuts down a
         * descriptor number that was reused */
        pthread_mutex_lock(&h->mu);
        if (t->prev)
            t->prev->next = t->next;
        else
            h->conns = t->next;
        if (t->next) t->next->prev = t->prev;
        pthread_mutex_unlock(&h->mu);
        free(t);
        *socket_context = NULL;
    }
}

/* Sets the deadline phase of c's connection. */
static void set_phase(lo_http *h, struct MHD_Connection *c, int phase)
{
    const union MHD_ConnectionInfo *ci =
        MHD_get_connection_info(c, MHD_CONNECTION_INFO_SOCKET_CONTEXT);
    lo_tconn *t = ci ? (lo_tconn *)ci->socket_context : NULL;
    if (!t) return;
    pthread_mutex_lock(&h->mu);
    t->phase = phase;
    t->deadline = phase == LO_PHASE_HEADERS ? lo_mono() + h->srv->cfg.header_timeout_s
                  : phase == LO_PHASE_BODY  ? lo_mono() + h->srv->cfg.body_timeout_s
                                            : 0;
    pthread_mutex_unlock(&h->mu);
}

/* ---- the access handler ---- */

static enum MHD_Result queue_problem(struct MHD_Connection *c, lo_server *srv, int code,
                                     const char *text, lo_response *rs)
{
    lo_error e;
    lo_error_set(&e, code, "", "%s", text);
    lo_response_problem(rs, code, &e);
    struct MHD_Response *r =
        MHD_create_response_from_buffer(rs->len, rs->body, MHD_RESPMEM_MUST_COPY);
    MHD_add_response_header(r, "Content-Type", rs->content_type);
    MHD_add_response_header(r, "Connection", "close");
    enum MHD_Result q = MHD_queue_response(c, (unsigned)rs->status, r);
    MHD_destroy_response(r);
    (void)srv;
    return q;
}

static enum MHD_Result queue(struct MHD_Connection *c, lo_server *srv, lo_response *rs,
                             const char *method, const char *url, double t0)
{
    struct MHD_Response *r = NULL;
    if (rs->has_file) {
        /* sendfile from the result file: no copy of the result in the daemon */
        r = MHD_create_response_from_fd64((uint64_t)rs->file_len, rs->file_fd);
        if (r) rs->has_file = 0; /* MHD owns (and closes) the fd now */
    }
    if (!r && !rs->has_file) {
        r = MHD_create_response_from_buffer(rs->len, rs->body, MHD_RESPMEM_MUST_FREE);
        if (r) rs->body = NULL; /* MHD owns it now */
    }
    if (!r) {
        lo_response_cleanup(rs);
        return MHD_NO;
    }
    if (rs->content_type) MHD_add_response_header(r, "Content-Type", rs->content_type);
    for (int i = 0; i < rs->nheaders; i++)
        MHD_add_response_header(r, rs->header_name[i], rs->header_value[i]);
    enum MHD_Result q = MHD_queue_response(c, (unsigned)rs->status, r);
    MHD_destroy_response(r);
    log_request(srv, method, url, rs->status, t0, rs->owner);
    lo_response_cleanup(rs);
    return q;
}

static enum MHD_Result on_access(void *cls, struct MHD_Connection *c, const char *url,
                                 const char *method, const char *version, const char *upload_data,
                                 size_t *upload_data_size, void **con_cls)
{
    lo_http *h = cls;
    lo_server *srv = h->srv;
    lo_conn *cx = *con_cls;
    (void)version;
    if (!cx) {
        cx = calloc(1, sizeof *cx);
        if (!cx) return MHD_NO;
        cx->t0 = lo_mono();
        *con_cls = cx;
        int upload = !strcmp(method, "POST") || !strcmp(method, "PUT") || !strcmp(method, "PATCH");
        set_phase(h, c, upload ? LO_PHASE_BODY : LO_PHASE_ACTIVE);
        const char *cl = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Content-Length");
        if (cl && strtoll(cl, NULL, 10) > srv->cfg.max_body_bytes) {
            lo_response rs;
            memset(&rs, 0, sizeof rs);
            char msg[160];
            snprintf(msg, sizeof msg, "the body has %.20s bytes; the limit is %ld", cl,
                     srv->cfg.max_body_bytes);
            enum MHD_Result q = queue_problem(c, srv, LO_ELIMIT, msg, &rs);
            log_request(srv, method, url, rs.status, cx->t0, "");
            lo_response_cleanup(&rs);
            cx->responded = 1;
            set_phase(h, c, LO_PHASE_ACTIVE);
            return q;
        }
        return MHD_YES;
    }
    if (*upload_data_size) {
        size_t n = *upload_data_size;
        *upload_data_size = 0;
        if (cx->too_big || cx->responded) return MHD_YES;
        cx->body.max = (size_t)srv->cfg.max_body_bytes;
        int rc = lo_textbuf_append(&cx->body, upload_data, n);
        if (rc == LO_ELIMIT) {
            /* a chunked (or understated) body passed the limit: refuse it now, at the byte that
             * passed it, not after reading the rest; libmicrohttpd 0.9.75 cannot send a response
             * in the middle of a body, so the refusal is closing the connection */
            log_request(srv, method, url, 413, cx->t0, "");
            lo_log(LO_LOG_WARN, "body over the limit: connection closed",
                   json_pack("{s:I, s:I}", "received", (json_int_t)(cx->body.len + n), "limit",
                             (json_int_t)srv->cfg.max_body_bytes));
            cx->too_big = 1;
            return MHD_NO;
        }
        return rc ? MHD_NO : MHD_YES; /* LO_ENOMEM: close the connection */
    }
    if (cx->resumed) {
        /* a dismiss that waited for its job: answer with the job as it is now */
        cx->resumed = 0;
        lo_response rs;
        memset(&rs, 0, sizeof rs);
        lo_routes_job_now(srv, cx->wait_job, &rs);
        snprintf(rs.owner, sizeof rs.owner, "%s", cx->owner);
        cx->responded = 1;
        return queue(c, srv, &rs, cx->method, cx->url, cx->t0);
    }
    if (cx->responded || cx->waiting) return MHD_YES;
    set_phase(h, c, LO_PHASE_ACTIVE);
    lo_response rs;
    memset(&rs, 0, sizeof rs);
    lo_request rq;
    memset(&rq, 0, sizeof rq);
    rq.method = method;
    rq.path = url;
    MHD_get_connection_values(c, MHD_GET_ARGUMENT_KIND, collect_arg, &rq);
    rq.authorization = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Authorization");
    rq.idempotency_key = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Idempotency-Key");
    rq.origin = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Origin");
    rq.accept = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Accept");
    rq.content_type = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Content-Type");
    rq.host = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Host");
    rq.body = cx->body.p;
    rq.body_len = cx->body.len;
    lo_routes_handle(srv, &rq, &rs);
    if (rs.wait_job[0]) {
        /* suspend until the job is final (the pump resumes it); no thread waits */
        snprintf(cx->wait_job, sizeof cx->wait_job, "%s", rs.wait_job);
        snprintf(cx->method, sizeof cx->method, "%s", method);
        snprintf(cx->url, sizeof cx->url, "%s", url);
        snprintf(cx->owner, sizeof cx->owner, "%s", rs.owner);
        cx->c = c;
        cx->wait_until = lo_mono() + rs.wait_s;
        lo_response_cleanup(&rs);
        pthread_mutex_lock(&h->mu);
        if (!h->stopping) {
            cx->waiting = 1;
            cx->wprev = NULL;
            cx->wnext = h->waiting;
            if (h->waiting) h->waiting->wprev = cx;
            h->waiting = cx;
            MHD_suspend_connection(c);
            pthread_mutex_unlock(&h->mu);
            return MHD_YES;
        }
        pthread_mutex_unlock(&h->mu);
        lo_routes_job_now(srv, cx->wait_job, &rs);
    }
    struct MHD_Response *r = NULL;
    if (rs.stream_job[0] && srv->events) {
        pthread_mutex_lock(&h->mu);
        int full = h->streams >= srv->cfg.max_streams;
        if (!full) h->streams++;
        pthread_mutex_unlock(&h->mu);
        lo_sse *s = full ? NULL : calloc(1, sizeof *s);
        if (full) {
            char owner[64];
            snprintf(owner, sizeof owner, "%s", rs.owner);
            lo_response_cleanup(&rs);
            lo_response_problemf(&rs, LO_EBUSY, "",
                                 "%d event streams are open, the limit (max_streams); close one, "
                                 "or poll GET /jobs/{id}",
                                 srv->cfg.max_streams);
            lo_response_header(&rs, "Retry-After", "10");
            snprintf(rs.owner, sizeof rs.owner, "%s", owner);
        } else if (s) {
            s->h = h;
            s->srv = srv;
            s->c = c;
            const union MHD_ConnectionInfo *ci =
                MHD_get_connection_info(c, MHD_CONNECTION_INFO_CONNECTION_FD);
            s->fd = ci ? (int)ci->connect_fd : -1;
            s->next_beat = lo_mono() + srv->cfg.sse_heartbeat_s;
            snprintf(s->id, sizeof s->id, "%s", rs.stream_job);
            /* a reconnecting EventSource sends the last id it saw: resume after it */
            const char *last = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Last-Event-ID");
            char *end = NULL;
            long after = last ? strtol(last, &end, 10) : -1;
            if (last && end && !*end && after >= 0)
                s->sub = lo_events_subscribe_after(srv->events, s->id, after);
            else
                s->sub = lo_events_subscribe(srv->events, s->id, 1);
            r = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 4096, sse_read, s, sse_free);
            if (!r) sse_free(s);
        } else {
            pthread_mutex_lock(&h->mu);
            h->streams--;
            pthread_mutex_unlock(&h->mu);
        }
    } else if (rs.stream_job[0]) {
        lo_error e;
        lo_error_set(&e, LO_ENOTFOUND, "", "this daemon has no event streams");
        lo_response_cleanup(&rs);
        lo_response_problem(&rs, LO_ENOTFOUND, &e);
    }
    cx->responded = 1;
    if (!r) return queue(c, srv, &rs, method, url, cx->t0);
    if (rs.content_type) MHD_add_response_header(r, "Content-Type", rs.content_type);
    for (int i = 0; i < rs.nheaders; i++)
        MHD_add_response_header(r, rs.header_name[i], rs.header_value[i]);
    enum MHD_Result q = MHD_queue_response(c, (unsigned)rs.status, r);
    MHD_destroy_response(r);
    log_request(srv, method, url, rs.status, cx->t0, rs.owner);
    lo_response_cleanup(&rs);
    return q;
}

static void completed(void *cls, struct MHD_Connection *c, void **con_cls,
                      enum MHD_RequestTerminationCode toe)
{
    lo_http *h = cls;
    (void)toe;
    lo_conn *cx = *con_cls;
    if (cx) {
        if (cx->waiting) {
            pthread_mutex_lock(&h->mu);
            wait_unlink(h, cx);
            pthread_mutex_unlock(&h->mu);
        }
        lo_textbuf_free(&cx->body);
        free(cx);
        *con_cls = NULL;
    }
    /* the next request on a keep-alive connection must send its headers in time */
    if (c) set_phase(h, c, LO_PHASE_HEADERS);
}

static void mhd_log(void *cls, const char *fmt, va_list ap)
{
    (void)cls;
    char msg[512];
    vsnprintf(msg, sizeof msg, fmt, ap);
    size_t n = strlen(msg);
    while (n && (msg[n - 1] == '\n' || msg[n - 1] == '\r'))
        msg[--n] = 0;
    lo_log(LO_LOG_WARN, "libmicrohttpd", json_pack("{s:s}", "detail", msg));
}

int lo_http_start(lo_server *srv, lo_http **out, lo_error *err)
{
    struct sockaddr_in sa;
    memset(&sa, 0, sizeof sa);
    sa.sin_family = AF_INET;
    sa.sin_port = htons((uint16_t)srv->cfg.port);
    if (inet_pton(AF_INET, srv->cfg.host, &sa.sin_addr) != 1)
        return lo_error_set(err, LO_EINVAL, "host",
                            "host must be an IPv4 address such as 127.0.0.1, not '%s'",
                            srv->cfg.host);
    lo_http *h = calloc(1, sizeof *h);
    if (!h) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    h->srv = srv;
    pthread_mutex_init(&h->mu, NULL);
    unsigned flags = MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_EPOLL | MHD_ALLOW_SUSPEND_RESUME |
                     MHD_USE_ERROR_LOG | MHD_USE_ITC;
    h->d = MHD_start_daemon(
        flags, (uint16_t)srv->cfg.port, NULL, NULL, on_access, h, MHD_OPTION_SOCK_ADDR, &sa,
        MHD_OPTION_THREAD_POOL_SIZE, (unsigned)srv->cfg.http_threads, MHD_OPTION_CONNECTION_TIMEOUT,
        (unsigned)srv->cfg.conn_timeout_s, MHD_OPTION_CONNECTION_LIMIT,
        (unsigned)srv->cfg.max_connections, MHD_OPTION_PER_IP_CONNECTION_LIMIT,
        (unsigned)srv->cfg.max_connections_per_ip, MHD_OPTION_CONNECTION_MEMORY_LIMIT,
        (size_t)(64 * 1024), MHD_OPTION_NOTIFY_COMPLETED, completed, h,
        MHD_OPTION_NOTIFY_CONNECTION, notify_conn, h, MHD_OPTION_EXTERNAL_LOGGER, mhd_log, NULL,
        MHD_OPTION_LISTENING_ADDRESS_REUSE, (unsigned)1, MHD_OPTION_END);
    if (!h->d) {
        pthread_mutex_destroy(&h->mu);
        free(h);
        return lo_error_set(err, LO_EIO, "port",
                            "cannot listen on %s:%d (in use, or not permitted)", srv->cfg.host,
                            srv->cfg.port);
    }
    if (pthread_create(&h->pump, NULL, pump_main, h) != 0) {
        MHD_stop_daemon(h->d);
        pthread_mutex_destroy(&h->mu);
        free(h);
        return lo_error_set(err, LO_EINTERNAL, "", "cannot start the HTTP pump thread");
    }
    h->pump_started = 1;
    *out = h;
    return 0;
}

void lo_http_stop(lo_http *h)
{
    if (!h) return;
    /* resume every suspended connection (streams end, dismisses answer), then stop */
    pthread_mutex_lock(&h->mu);
    h->stopping = 1;
    pthread_mutex_unlock(&h->mu);
    if (h->srv->events) lo_events_shutdown(h->srv->events);
    if (h->pump_started) pthread_join(h->pump, NULL);
    if (h->d) MHD_stop_daemon(h->d);
    pthread_mutex_destroy(&h->mu);
    free(h);
}
