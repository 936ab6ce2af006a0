/*
 * http.c: libcurl requests and a Server-Sent Events reader for the CLI's daemon commands.
 *
 * Every transfer is a fresh easy handle (the CLI makes a handful of requests; connection reuse
 * would save nothing worth the state). Bodies grow by doubling up to LO_HTTP_MAX_BODY. The SSE
 * reader keeps one partial line and one event (event name + data) of at most LO_SSE_EVENT_MAX
 * bytes; a longer event is a protocol error and stops the stream. Contract in http.h.
 */
#include "http.h"
#include "lo_clock.h"
#include "textbuf.h"

#include <curl/curl.h>
#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define LO_SSE_EVENT_MAX (4L * 1024 * 1024) /* one event's data [bytes] */

static void http_global_init(void)
{
    static int done;
    if (!done) {
        curl_global_init(CURL_GLOBAL_DEFAULT);
        done = 1;
    }
}

int lo_http_client_init(lo_http_client *c, const char *url, const char *token, lo_error *err)
{
    memset(c, 0, sizeof *c);
    if (!url) url = getenv("LANDOPT_URL");
    if (!url || !*url) url = "http://127.0.0.1:8080";
    if (!token) token = getenv("LANDOPT_TOKEN");
    if (!token) token = "";
    if (strncmp(url, "http://", 7) && strncmp(url, "https://", 8))
        return lo_error_set(err, LO_EINVAL, "",
                            "the daemon URL '%s' must start with http:// or https://", url);
    size_t n = strlen(url);
    while (n > 0 && url[n - 1] == '/')
        n--;
    if (n >= sizeof c->base - 256)
        return lo_error_set(err, LO_EINVAL, "", "the daemon URL is longer than %zu bytes",
                            sizeof c->base - 256);
    if (strlen(token) >= sizeof c->token)
        return lo_error_set(err, LO_EINVAL, "", "the token is longer than %zu bytes",
                            sizeof c->token - 1);
    memcpy(c->base, url, n);
    c->base[n] = '\0';
    snprintf(c->token, sizeof c->token, "%s", token);
    c->timeout_s = 300;
    c->connect_timeout_s = 10;
    return 0;
}

int lo_http_escape(const char *s, char *out, size_t n)
{
    static const char hex[] = "0123456789ABCDEF";
    size_t j = 0;
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (isalnum(ch) || ch == '-' || ch == '_' || ch == '.' || ch == '~') {
            if (j + 1 >= n) return LO_ELIMIT;
            out[j++] = (char)ch;
        } else {
            if (j + 3 >= n) return LO_ELIMIT;
            out[j++] = '%';
            out[j++] = hex[ch >> 4];
            out[j++] = hex[ch & 15];
        }
    }
    if (j >= n) return LO_ELIMIT;
    out[j] = '\0';
    return 0;
}

static size_t http_write_body(char *data, size_t size, size_t nmemb, void *userp)
{
    size_t n = size * nmemb;
    return lo_textbuf_append(userp, data, n) ? 0 : n; /* 0 stops the transfer */
}

/* Copies the value of header `name` (case-insensitive) from one header line into out. */
static void http_take_header(const char *line, size_t len, const char *name, char *out, size_t outn)
{
    size_t k = strlen(name);
    if (len <= k || strncasecmp(line, name, k) || line[k] != ':') return;
    const char *v = line + k + 1;
    const char *end = line + len;
    while (v < end && (*v == ' ' || *v == '\t'))
        v++;
    while (end > v && (end[-1] == '\r' || end[-1] == '\n' || end[-1] == ' '))
        end--;
    size_t n = (size_t)(end - v);
    if (n >= outn) n = outn - 1;
    memcpy(out, v, n);
    out[n] = '\0';
}

static size_t http_write_header(char *data, size_t size, size_t nmemb, void *userp)
{
    lo_http_response *r = userp;
    size_t n = size * nmemb;
    http_take_header(data, n, "Content-Type", r->content_type, sizeof r->content_type);
    http_take_header(data, n, "Location", r->location, sizeof r->location);
    return n;
}

static struct curl_slist *http_headers(const lo_http_client *c, const char *content_type,
                                       const char *accept)
{
    char line[700];
    struct curl_slist *h = NULL;
    snprintf(line, sizeof line, "Accept: %s", accept);
    h = curl_slist_append(h, line);
    if (c->token[0]) {
        snprintf(line, sizeof line, "Authorization: Bearer %s", c->token);
        h = curl_slist_append(h, line);
    }
    if (content_type) {
        snprintf(line, sizeof line, "Content-Type: %s", content_type);
        h = curl_slist_append(h, line);
    }
    h = curl_slist_append(h, "Expect:"); /* no 100-continue round trip for job bodies */
    return h;
}

static int http_transport_error(CURLcode rc, const char *url, const char *errbuf, lo_error *err)
{
    return lo_error_set(err, LO_EIO, "", "could not reach the daemon at %s: %s", url,
                        errbuf[0] ? errbuf : curl_easy_strerror(rc));
}

/* The URL of path on c's daemon into url, and a new transfer: NULL with *code and err set when
 * the URL is too long or libcurl cannot start one. */
static CURL *http_start(const lo_http_client *c, const char *path, char *url, size_t size,
                        int *code, lo_error *err)
{
    http_global_init();
    if ((size_t)snprintf(url, size, "%s%s", c->base, path) >= size) {
        *code = lo_error_set(err, LO_ELIMIT, "", "the request URL is too long");
        return NULL;
    }
    CURL *h = curl_easy_init();
    if (!h) *code = lo_error_set(err, LO_ENOMEM, "", "libcurl could not start a transfer");
    return h;
}

int lo_http_request(const lo_http_client *c, const char *method, const char *path, const char *body,
                    const char *content_type, lo_http_response *resp, lo_error *err)
{
    memset(resp, 0, sizeof *resp);
    char url[LO_HTTP_URL_MAX + 1024];
    int code;
    CURL *h = http_start(c, path, url, sizeof url, &code, err);
    if (!h) return code;
    char errbuf[CURL_ERROR_SIZE] = "";
    lo_textbuf b = LO_TEXTBUF_CAPPED((size_t)LO_HTTP_MAX_BODY - 1);
    struct curl_slist *hdr = http_headers(c, body ? content_type : NULL, "application/json");
    curl_easy_setopt(h, CURLOPT_URL, url);
    curl_easy_setopt(h, CURLOPT_CUSTOMREQUEST, method);
    curl_easy_setopt(h, CURLOPT_HTTPHEADER, hdr);
    curl_easy_setopt(h, CURLOPT_ERRORBUFFER, errbuf);
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, http_write_body);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, &b);
    curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, http_write_header);
    curl_easy_setopt(h, CURLOPT_HEADERDATA, resp);
    curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, (long)(c->connect_timeout_s * 1000));
    if (c->timeout_s > 0) curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, (long)(c->timeout_s * 1000));
    curl_easy_setopt(h, CURLOPT_ACCEPT_ENCODING, ""); /* whatever libcurl can decode */
    if (body) {
        curl_easy_setopt(h, CURLOPT_POSTFIELDS, body);
        curl_easy_setopt(h, CURLOPT_POSTFIELDSIZE_LARGE, (curl_off_t)strlen(body));
    } else if (!strcmp(method, "GET")) {
        curl_easy_setopt(h, CURLOPT_HTTPGET, 1L);
        curl_easy_setopt(h, CURLOPT_CUSTOMREQUEST, NULL);
    }
    CURLcode rc = curl_easy_perform(h);
    curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &resp->status);
    curl_easy_cleanup(h);
    curl_slist_free_all(hdr);
    resp->body = b.p;
    resp->len = b.len;
    if (!resp->body) {
        resp->body = calloc(1, 1);
        if (!resp->body) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    }
    if (b.full)
        return lo_error_set(err, LO_ELIMIT, "", "the response from %s exceeded %ld bytes", url,
                            LO_HTTP_MAX_BODY);
    if (rc != CURLE_OK) return http_transport_error(rc, c->base, errbuf, err);
    return 0;
}

void lo_http_response_cleanup(lo_http_response *resp)
{
    if (!resp) return;
    free(resp->body);
    resp->body = NULL;
    resp->len = 0;
}

/* SSE parsing state for one stream. */
typedef struct lo_sse {
    lo_sse_handler on_event;
    void *ctx;
    lo_textbuf line;        /* partial line */
    lo_textbuf data;        /* data lines of the current event, joined with '\n' */
    char event[64];         /* current event name */
    char id[LO_SSE_ID_MAX]; /* id: of the current event ("" = none yet) */
    char *last_id;          /* the caller's: the id of the last dispatched event, or NULL */
    int stopped;            /* handler asked to stop, or protocol error */
    int too_big;
    double deadline; /* CLOCK_MONOTONIC seconds, 0 = none */
    long status;     /* the stream's HTTP status, once known */
    CURL *h;
} lo_sse;

static void sse_line(lo_sse *s, char *line, size_t n)
{
    if (n > 0 && line[n - 1] == '\r') line[--n] = '\0';
    if (n == 0) { /* dispatch */
        if (s->data.len || s->event[0]) {
            if (s->data.len && s->data.p[s->data.len - 1] == '\n') s->data.p[--s->data.len] = 0;
            if (s->last_id && s->id[0]) snprintf(s->last_id, LO_SSE_ID_MAX, "%s", s->id);
            if (s->on_event(s->ctx, s->event[0] ? s->event : "message", s->data.p ? s->data.p : ""))
                s->stopped = 1;
        }
        s->data.len = 0;
        if (s->data.p) s->data.p[0] = '\0';
        s->event[0] = '\0';
        return;
    }
    if (line[0] == ':') return; /* comment / keep-alive */
    char *colon = memchr(line, ':', n);
    size_t fl = colon ? (size_t)(colon - line) : n;
    const char *val = colon ? colon + 1 : line + n;
    if (*val == ' ') val++;
    size_t vl = (size_t)(line + n - val);
    if (fl == 5 && !strncmp(line, "event", 5)) {
        snprintf(s->event, sizeof s->event, "%.*s", (int)vl, val);
    } else if (fl == 4 && !strncmp(line, "data", 4)) {
        if (lo_textbuf_append(&s->data, val, vl) || lo_textbuf_append(&s->data, "\n", 1)) {
            s->too_big = 1;
            s->stopped = 1;
        }
    } else if (fl == 2 && !strncmp(line, "id", 2) && vl < sizeof s->id) {
        for (size_t i = 0; i < vl; i++) /* it goes back into a header: visible ASCII only */
            if (val[i] < 0x21 || val[i] > 0x7e) return;
        snprintf(s->id, sizeof s->id, "%.*s", (int)vl, val);
    } /* retry: is not used by the CLI (the caller paces reconnects) */
}

static size_t sse_write(char *data, size_t size, size_t nmemb, void *userp)
{
    lo_sse *s = userp;
    size_t n = size * nmemb;
    if (!s->status) curl_easy_getinfo(s->h, CURLINFO_RESPONSE_CODE, &s->status);
    if (s->status != 200) return n; /* an error document: drop it, the caller sees the status */
    for (size_t i = 0; i < n && !s->stopped; i++) {
        if (data[i] == '\n') {
            if (s->line.len == 0) {
                char empty[1] = "";
                sse_line(s, empty, 0);
            } else {
                sse_line(s, s->line.p, s->line.len);
            }
            s->line.len = 0;
        } else if (lo_textbuf_append(&s->line, data + i, 1)) {
            s->too_big = 1;
            s->stopped = 1;
        }
    }
    return s->stopped ? 0 : n;
}

static int sse_progress(void *userp, curl_off_t dt, curl_off_t dn, curl_off_t ut, curl_off_t un)
{
    lo_sse *s = userp;
    return (s->deadline > 0 && lo_mono() > s->deadline) ? 1 : 0;
}

int lo_http_sse(const lo_http_client *c, const char *path, lo_sse_handler on_event, void *ctx,
                double deadline_s, char *last_id, long *http_status, lo_error *err)
{
    *http_status = 0;
    char url[LO_HTTP_URL_MAX + 1024];
    int code;
    CURL *h = http_start(c, path, url, sizeof url, &code, err);
    if (!h) return code;
    lo_sse s = {.on_event = on_event,
                .ctx = ctx,
                .h = h,
                .last_id = last_id,
                .line = {.max = (size_t)LO_SSE_EVENT_MAX - 1},
                .data = {.max = (size_t)LO_SSE_EVENT_MAX - 1}};
    if (deadline_s > 0) s.deadline = lo_mono() + deadline_s;
    char errbuf[CURL_ERROR_SIZE] = "";
    struct curl_slist *hdr = http_headers(c, NULL, "text/event-stream");
    if (last_id && last_id[0]) {
        char line[32 + LO_SSE_ID_MAX];
        snprintf(line, sizeof line, "Last-Event-ID: %s", last_id);
        hdr = curl_slist_append(hdr, line);
    }
    curl_easy_setopt(h, CURLOPT_URL, url);
    curl_easy_setopt(h, CURLOPT_HTTPGET, 1L);
    curl_easy_setopt(h, CURLOPT_HTTPHEADER, hdr);
    curl_easy_setopt(h, CURLOPT_ERRORBUFFER, errbuf);
    curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, sse_write);
    curl_easy_setopt(h, CURLOPT_WRITEDATA, &s);
    curl_easy_setopt(h, CURLOPT_NOSIGNAL, 1L);
    curl_easy_setopt(h, CURLOPT_CONNECTTIMEOUT_MS, (long)(c->connect_timeout_s * 1000));
    /* the daemon sends a heartbeat comment every few seconds: two quiet minutes mean a dead
     * stream, which the caller replaces by re-checking the job */
    curl_easy_setopt(h, CURLOPT_LOW_SPEED_LIMIT, 1L);
    curl_easy_setopt(h, CURLOPT_LOW_SPEED_TIME, 120L);
    curl_easy_setopt(h, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(h, CURLOPT_XFERINFOFUNCTION, sse_progress);
    curl_easy_setopt(h, CURLOPT_XFERINFODATA, &s);
    CURLcode rc = curl_easy_perform(h);
    if (!s.status) curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &s.status);
    *http_status = s.status;
    curl_easy_cleanup(h);
    curl_slist_free_all(hdr);
    lo_textbuf_free(&s.line);
    lo_textbuf_free(&s.data);
    if (s.too_big)
        return lo_error_set(err, LO_ELIMIT, "", "an event from %s exceeded %ld bytes", url,
                            LO_SSE_EVENT_MAX);
    if (s.stopped || rc == CURLE_OK || rc == CURLE_ABORTED_BY_CALLBACK) return 0;
    if (rc == CURLE_PARTIAL_FILE || rc == CURLE_RECV_ERROR || rc == CURLE_GOT_NOTHING ||
        rc == CURLE_OPERATION_TIMEDOUT) {
        /* the server closed a chunked stream abruptly: the caller re-checks the job */
        return s.status ? 0 : http_transport_error(rc, c->base, errbuf, err);
    }
    return http_transport_error(rc, c->base, errbuf, err);
}
