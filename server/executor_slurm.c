/*
 * executor_slurm.c: the Slurm executor (see executor_slurm.h for what it does and why).
 *
 * Threads: the supervisor thread alone adds and removes tracked jobs and runs sbatch, squeue and
 * scancel (each a child process with a deadline, so a hung slurmctld cannot stop the loop for
 * longer than LO_SLURM_CMD_S); the HTTP threads only set a job's cancel flag and read counts,
 * under the mutex. The sqlite3 handle of the slurm_jobs table has its own mutex.
 *
 * A job's life here: claimed from the store (running) -> directory written -> record
 * (slurm_id 0) -> sbatch -> record (slurm_id) -> followed by squeue and its files -> result
 * file or a final Slurm state -> lo_store_finish -> record deleted (the directory too, unless
 * the job failed: then it is kept for the operator and the message names it).
 */
#define _GNU_SOURCE
#include "executor_slurm.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sqlite3.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "jobdoc.h"
#include "file.h"
#include "log.h"
#include "result.h"
#include "textbuf.h"

#define LO_SLURM_CMD_S   30.0 /* deadline of one sbatch/squeue/scancel [s] */
#define LO_SLURM_PATH    (LO_SETTING_STR_MAX + 128)
#define LO_SLURM_ARGV    64
#define LO_SLURM_OUT_MAX (256L << 20) /* squeue output [bytes] */

typedef struct lo_sjob {
    char id[LO_JOB_ID_MAX];
    long slurm_id;           /* 0 = sbatch has not answered (find it by name) */
    char dir[LO_SLURM_PATH]; /* slurm_dir/jobs/<id> */
    double submitted;        /* wall clock [s since the epoch] */
    double t_mono;           /* monotonic start here [s] */
    long progress_off;       /* bytes of progress.jsonl consumed */
    double progress;         /* last [0, 100] */
    double last_store;       /* monotonic time of the last progress write */
    int cancel;              /* 1 asked (HTTP thread), 2 scancel sent */
    char state[32];          /* last Slurm job_state seen ("" = not seen) */
    char reason[64];         /* its state_reason */
    int exit_code;           /* Slurm's exit_code (status << 8 | signal) */
    long time_limit;         /* [min], 0 = unknown */
    char nodes[128];
    double end_seen;       /* monotonic: first seen final or gone, 0 = not */
    int told_unreachable;  /* the store message says the cluster does not answer */
    int store_pending;     /* progress read but not yet stored (progress_store_s) */
    char pending_msg[400]; /* its store message */
} lo_sjob;

typedef struct lo_sq_job { /* one job of squeue --json */
    long id;
    const char *name, *state, *reason, *nodes;
    int exit_code;
    long time_limit;
} lo_sq_job;

typedef struct lo_slurm {
    lo_settings cfg;
    lo_job_limits limits;
    const lo_engine *engine;
    lo_store *store;
    lo_events *events;
    lo_metrics *metrics;
    sqlite3 *db;
    pthread_mutex_t db_mu;
    pthread_mutex_t mu;
    pthread_t thread;
    int started;
    int stopping;
    int wake[2];
    char sbatch[LO_SLURM_PATH], squeue[LO_SLURM_PATH], scancel[LO_SLURM_PATH];
    lo_sjob *jobs;
    int njobs, capjobs;
    char submitting[LO_JOB_ID_MAX]; /* claimed, not yet in jobs (sbatch running) */
    int submitting_cancel;          /* a cancel arrived meanwhile */
    /* the cluster as last seen (under mu) */
    int polled;    /* squeue answered at least once */
    int reachable; /* the last squeue answered */
    int pending, running;
    long squeue_failures, sbatch_failures, submitted_total;
    double last_ok, last_fail; /* wall clock */
    char last_error[512];
} lo_slurm;

/* snprintf that may cut: every text here is bounded on purpose (a message, a path checked at
 * start) and a cut message is still a message */
static void format_into(char *out, size_t cap, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void format_into(char *out, size_t cap, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(out, cap, fmt, ap);
    va_end(ap);
}

/* ---- child processes ---- */

/* Runs argv[0] (a path, or a name looked up in PATH) with a deadline. *out: its stdout (new,
 * NUL-terminated, may be NULL); errtext: its stderr's last line. Returns the exit status, 128 +
 * the signal, or -1 when it could not be run or passed the deadline (errtext says which). */
static int run_command(char *const argv[], char **out, char *errtext, size_t errcap)
{
    int po[2], pe[2];
    if (out) *out = NULL;
    errtext[0] = 0;
    if (pipe2(po, O_CLOEXEC)) {
        format_into(errtext, errcap, "pipe: %s", strerror(errno));
        return -1;
    }
    if (pipe2(pe, O_CLOEXEC)) {
        close(po[0]);
        close(po[1]);
        format_into(errtext, errcap, "pipe: %s", strerror(errno));
        return -1;
    }
    pid_t pid = fork();
    if (pid == 0) {
        /* only async-signal-safe calls until exec */
        dup2(po[1], 1);
        dup2(pe[1], 2);
        int devnull = open("/dev/null", O_RDONLY);
        if (devnull >= 0) dup2(devnull, 0);
        for (int fd = 3; fd < 1024; fd++)
            close(fd);
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, NULL);
        execvp(argv[0], argv);
        _exit(127);
    }
    close(po[1]);
    close(pe[1]);
    if (pid < 0) {
        close(po[0]);
        close(pe[0]);
        format_into(errtext, errcap, "fork: %s", strerror(errno));
        return -1;
    }
    lo_textbuf ob = LO_TEXTBUF_CAPPED((size_t)LO_SLURM_OUT_MAX - 1);
    char eb[4096];
    size_t en = 0;
    int open_o = 1, open_e = 1, late = 0;
    double deadline = lo_mono() + LO_SLURM_CMD_S;
    while (open_o || open_e) {
        struct pollfd pf[2] = {{open_o ? po[0] : -1, POLLIN, 0}, {open_e ? pe[0] : -1, POLLIN, 0}};
        double left = deadline - lo_mono();
        if (left <= 0) {
            late = 1;
            kill(pid, SIGKILL);
            break;
        }
        int r = poll(pf, 2, (int)(left * 1000) + 1);
        if (r < 0 && errno == EINTR) continue;
        if (r < 0) break;
        char chunk[65536];
        if (open_o && pf[0].revents) {
            ssize_t k = read(po[0], chunk, sizeof chunk);
            if (k <= 0) {
                open_o = 0;
            } else if (out && lo_textbuf_append(&ob, chunk, (size_t)k) == LO_ENOMEM) {
                open_o = 0; /* output past the cap is read and dropped */
            }
        }
        if (open_e && pf[1].revents) {
            ssize_t k = read(pe[0], chunk, sizeof chunk);
            if (k <= 0) {
                open_e = 0;
            } else {
                /* keep the tail: the last complete line is the message */
                if ((size_t)k >= sizeof eb) {
                    memcpy(eb, chunk + k - (sizeof eb - 1), sizeof eb - 1);
                    en = sizeof eb - 1;
                } else {
                    if (en + (size_t)k >= sizeof eb) {
                        size_t drop = en + (size_t)k - (sizeof eb - 1);
                        memmove(eb, eb + drop, en - drop);
                        en -= drop;
                    }
                    memcpy(eb + en, chunk, (size_t)k);
                    en += (size_t)k;
                }
            }
        }
    }
    close(po[0]);
    close(pe[0]);
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {
    }
    eb[en] = 0;
    while (en && (eb[en - 1] == '\n' || eb[en - 1] == ' '))
        eb[--en] = 0;
    char *last = strrchr(eb, '\n');
    format_into(errtext, errcap, "%s", last ? last + 1 : eb);
    if (late) {
        format_into(errtext, errcap, "%s did not answer within %.0f s", argv[0], LO_SLURM_CMD_S);
        lo_textbuf_free(&ob);
        return -1;
    }
    if (out)
        *out = ob.p;
    else
        lo_textbuf_free(&ob);
    if (WIFEXITED(st)) {
        if (WEXITSTATUS(st) == 127 && !errtext[0])
            format_into(errtext, errcap, "cannot run %s (not found?)", argv[0]);
        return WEXITSTATUS(st);
    }
    return 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
}

/* ---- the slurm_jobs table ---- */

static int db_exec(lo_slurm *s, const char *sql, const char *id, long slurm_id, int cancel,
                   const char *dir, double submitted)
{
    pthread_mutex_lock(&s->db_mu);
    sqlite3_stmt *st = NULL;
    int rc = sqlite3_prepare_v2(s->db, sql, -1, &st, NULL);
    if (rc == SQLITE_OK) {
        int n = sqlite3_bind_parameter_count(st);
        if (n >= 1) sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
        if (n >= 2) sqlite3_bind_int64(st, 2, slurm_id);
        if (n >= 3) sqlite3_bind_int(st, 3, cancel);
        if (n >= 4) sqlite3_bind_text(st, 4, dir ? dir : "", -1, SQLITE_TRANSIENT);
        if (n >= 5) sqlite3_bind_double(st, 5, submitted);
        rc = sqlite3_step(st);
    }
    if (rc != SQLITE_DONE)
        lo_log(LO_LOG_ERROR, "slurm_jobs table",
               json_pack("{s:s, s:s}", "job", id ? id : "", "error", sqlite3_errmsg(s->db)));
    sqlite3_finalize(st);
    pthread_mutex_unlock(&s->db_mu);
    return rc == SQLITE_DONE ? 0 : -1;
}

static int db_record(lo_slurm *s, const lo_sjob *j)
{
    return db_exec(s,
                   "INSERT OR REPLACE INTO slurm_jobs(job_id, slurm_id, cancel, dir, submitted)"
                   " VALUES (?1, ?2, ?3, ?4, ?5)",
                   j->id, j->slurm_id, j->cancel ? 1 : 0, j->dir, j->submitted);
}

static void db_forget(lo_slurm *s, const char *id)
{
    db_exec(s, "DELETE FROM slurm_jobs WHERE job_id=?1", id, 0, 0, NULL, 0);
}

/* ---- files of a job ---- */

static int write_file(const char *path, const char *text, mode_t mode)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
    if (fd < 0) return -1;
    size_t n = strlen(text);
    const char *p = text;
    while (n) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            close(fd);
            return -1;
        }
        p += w;
        n -= (size_t)w;
    }
    return close(fd);
}

static void remove_dir(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d) return;
    struct dirent *e;
    char p[LO_SLURM_PATH + 300];
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        format_into(p, sizeof p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    closedir(d);
    rmdir(dir);
}

/* The last non-empty line of slurm.out (what landopt solve or Slurm said last). */
static void last_line(const lo_sjob *j, char *out, size_t cap)
{
    out[0] = 0;
    char path[LO_SLURM_PATH + 16];
    format_into(path, sizeof path, "%s/slurm.out", j->dir);
    FILE *f = fopen(path, "rb");
    if (!f) return;
    char buf[4096];
    if (fseek(f, 0, SEEK_END) == 0) {
        long sz = ftell(f);
        fseek(f, sz > (long)sizeof buf - 1 ? sz - (long)sizeof buf + 1 : 0, SEEK_SET);
    }
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    while (n && (buf[n - 1] == '\n' || buf[n - 1] == ' ' || buf[n - 1] == '\r'))
        buf[--n] = 0;
    char *last = strrchr(buf, '\n');
    format_into(out, cap, "%s", last ? last + 1 : buf);
}

/* ---- events and the store ---- */

static void publish_status(lo_slurm *s, const char *id)
{
    if (!s->events) return;
    lo_job_row row;
    if (lo_store_get(s->store, id, 0, &row, NULL)) return;
    json_t *doc = lo_jobdoc_status(&row, 0);
    char *text = json_dumps(doc, JSON_COMPACT);
    json_decref(doc);
    if (text) lo_events_publish(s->events, id, "status", text, lo_jobdoc_final(row.status));
    free(text);
}

static void set_message(lo_slurm *s, lo_sjob *j, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void set_message(lo_slurm *s, lo_sjob *j, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    lo_store_progress(s->store, j->id, j->progress, msg, NULL);
    publish_status(s, j->id);
}

/* New complete lines of progress.jsonl -> progress events, and the store now and then. */
static void read_progress(lo_slurm *s, lo_sjob *j)
{
    char path[LO_SLURM_PATH + 32];
    format_into(path, sizeof path, "%s/progress.jsonl", j->dir);
    FILE *f = fopen(path, "rb");
    if (!f) return;
    if (fseek(f, j->progress_off, SEEK_SET)) {
        fclose(f);
        return;
    }
    char line[8192];
    json_t *last = NULL;
    while (fgets(line, sizeof line, f)) {
        size_t n = strlen(line);
        if (!n || line[n - 1] != '\n') break; /* a line still being written */
        j->progress_off += (long)n;
        json_t *d = json_loads(line, 0, NULL);
        if (!json_is_object(d)) {
            json_decref(d);
            continue;
        }
        double frac = json_number_value(json_object_get(d, "fraction"));
        frac = frac < 0 ? 0 : frac > 1 ? 1 : frac;
        json_object_set_new(d, "jobID", json_string(j->id));
        json_object_set_new(d, "status", json_string("running"));
        json_object_set_new(d, "progress", json_real(100.0 * frac));
        json_object_set_new(d, "slurm_job", json_integer(j->slurm_id));
        char *out = json_dumps(d, JSON_COMPACT);
        if (out && s->events) lo_events_publish(s->events, j->id, "progress", out, 0);
        free(out);
        j->progress = 100.0 * frac;
        json_decref(last);
        last = d;
    }
    fclose(f);
    if (last) {
        /* while squeue fails the message keeps saying so: the solve goes on, Slurm is silent */
        const char *stage = json_string_value(json_object_get(last, "stage"));
        format_into(j->pending_msg, sizeof j->pending_msg,
                    "Slurm job %ld%s: %s%siteration %lld, objective %.6g", j->slurm_id,
                    j->told_unreachable ? " (Slurm does not answer; followed by its files)" : "",
                    stage ? stage : "", stage && *stage ? ": " : "",
                    (long long)json_integer_value(json_object_get(last, "iteration")),
                    json_number_value(json_object_get(last, "objective")));
        j->store_pending = 1;
    }
    json_decref(last);
    /* at most every progress_store_s, and the last line read is stored even if no other follows */
    double now = lo_mono();
    if (j->store_pending && now - j->last_store >= s->cfg.progress_store_s) {
        lo_store_progress(s->store, j->id, j->progress, j->pending_msg, NULL);
        j->last_store = now;
        j->store_pending = 0;
    }
}

/* The job's final state: store, metrics, log, event; the record and (unless failed) the
 * directory go. Returns 0, or -1 if the store refused (the job stays tracked, tried again). */
static int finish_job(lo_slurm *s, lo_sjob *j, const char *status, const char *msg,
                      const char *result, const char *result_status)
{
    lo_error err;
    lo_error_clear(&err);
    char full[1200];
    int keep = !strcmp(status, "failed");
    format_into(full, sizeof full, "%s%s%s", msg, keep ? "; its files are in " : "",
                keep ? j->dir : "");
    if (lo_store_finish(s->store, j->id, status, full, result, result_status, &err)) {
        if (err.code == LO_ENOTFOUND || err.code == LO_ECONFLICT) {
            /* the row is no longer running (finished by an earlier daemon): forget it */
        } else {
            lo_log(LO_LOG_ERROR, "store finish failed; tried again",
                   json_pack("{s:s, s:s}", "job", j->id, "error", err.text));
            return -1;
        }
    }
    double secs = lo_mono() - j->t_mono;
    lo_metrics_solve(s->metrics, secs, status);
    lo_log(keep ? LO_LOG_WARN : LO_LOG_INFO, "job finished",
           json_pack("{s:s, s:I, s:s, s:s, s:f}", "job", j->id, "slurm_job",
                     (json_int_t)j->slurm_id, "status", status, "message", full, "seconds", secs));
    publish_status(s, j->id);
    db_forget(s, j->id);
    if (!keep) remove_dir(j->dir);
    return 0;
}

static int final_state(const char *st)
{
    static const char *const fin[] = {"COMPLETED",     "FAILED",    "TIMEOUT",     "CANCELLED",
                                      "NODE_FAIL",     "PREEMPTED", "BOOT_FAIL",   "DEADLINE",
                                      "OUT_OF_MEMORY", "REVOKED",   "SPECIAL_EXIT"};
    for (size_t i = 0; i < sizeof fin / sizeof fin[0]; i++)
        if (!strcmp(st, fin[i])) return 1;
    return 0;
}

/* Slurm's own account of why a job ended without a (usable) result. */
static void slurm_reason(lo_slurm *s, const lo_sjob *j, char *msg, size_t cap)
{
    const char *st = j->state;
    char tail[512];
    last_line(j, tail, sizeof tail);
    if (!strcmp(st, "TIMEOUT"))
        format_into(msg, cap, "Slurm stopped job %ld at its time limit (TIMEOUT, --time=%ld min)",
                    j->slurm_id, j->time_limit);
    else if (!strcmp(st, "OUT_OF_MEMORY"))
        format_into(msg, cap,
                    "Slurm job %ld ran out of memory (OUT_OF_MEMORY; --mem=%ld MiB from "
                    "job_memory_mb)",
                    j->slurm_id, s->cfg.job_memory_mb);
    else if (!strcmp(st, "NODE_FAIL"))
        format_into(msg, cap, "Slurm job %ld failed with its node %s (NODE_FAIL)", j->slurm_id,
                    j->nodes);
    else if (!strcmp(st, "PREEMPTED"))
        format_into(msg, cap, "Slurm preempted job %ld (PREEMPTED)", j->slurm_id);
    else if (!strcmp(st, "CANCELLED"))
        format_into(msg, cap, "Slurm job %ld was cancelled outside landoptd (CANCELLED, reason %s)",
                    j->slurm_id, j->reason);
    else if (!strcmp(st, "COMPLETED"))
        format_into(msg, cap,
                    "Slurm job %ld completed but no result reached %s/result.json within "
                    "slurm_result_grace_s (%g s): is slurm_dir the same shared directory on the "
                    "nodes?%s%s",
                    j->slurm_id, j->dir, s->cfg.slurm_result_grace_s, *tail ? " slurm.out: " : "",
                    tail);
    else if (!*st)
        format_into(msg, cap,
                    "Slurm no longer knows job %ld (it ended more than MinJobAge ago, or slurmctld "
                    "lost its state) and it left no result in %s%s%s",
                    j->slurm_id, j->dir, *tail ? "; slurm.out: " : "", tail);
    else {
        int sig = j->exit_code & 0x7f;
        char sigs[32] = "";
        if (sig) format_into(sigs, sizeof sigs, ", signal %d", sig);
        format_into(msg, cap, "Slurm job %ld ended %s (reason %s, exit code %d%s)%s%s", j->slurm_id,
                    st, j->reason, (j->exit_code >> 8) & 0xff, sigs, *tail ? ": " : "", tail);
    }
}

/* Looks at one job after a poll (sq: squeue's jobs, or NULL when squeue failed). Returns 1
 * when the job reached its final state here (remove it from tracking). */
static int follow(lo_slurm *s, lo_sjob *j, const lo_sq_job *sq, int nsq)
{
    double now = lo_mono();

    /* Slurm's view of the job (its state message first: progress lines then refine it) */
    const lo_sq_job *q = NULL;
    if (sq) {
        char name[LO_JOB_ID_MAX + 16];
        format_into(name, sizeof name, "landopt-%s", j->id);
        for (int i = 0; i < nsq && !q; i++)
            if (j->slurm_id ? sq[i].id == j->slurm_id : (sq[i].name && !strcmp(sq[i].name, name)))
                q = &sq[i];
        if (q && !j->slurm_id) { /* sbatch answered a daemon that died before it kept the id */
            j->slurm_id = q->id;
            db_record(s, j);
            lo_log(LO_LOG_INFO, "slurm job found by name",
                   json_pack("{s:s, s:I}", "job", j->id, "slurm_job", (json_int_t)q->id));
        }
        char prev[32];
        format_into(prev, sizeof prev, "%s", j->state);
        if (q) {
            format_into(j->state, sizeof j->state, "%s", q->state ? q->state : "?");
            format_into(j->reason, sizeof j->reason, "%s", q->reason ? q->reason : "");
            format_into(j->nodes, sizeof j->nodes, "%s", q->nodes ? q->nodes : "");
            j->exit_code = q->exit_code;
            if (q->time_limit > 0) j->time_limit = q->time_limit;
        } else {
            j->state[0] = 0;
        }
        if (j->told_unreachable || strcmp(prev, j->state)) {
            j->told_unreachable = 0;
            if (!strcmp(j->state, "PENDING"))
                set_message(s, j, "pending in Slurm as job %ld (%s)", j->slurm_id, j->reason);
            else if (!strcmp(j->state, "RUNNING"))
                set_message(s, j, "running in Slurm as job %ld on %s", j->slurm_id, j->nodes);
        }
        if ((!q || final_state(j->state)) && !j->end_seen) j->end_seen = now;
        if (q && !final_state(j->state)) j->end_seen = 0;
    } else if (!j->told_unreachable) {
        j->told_unreachable = 1;
        set_message(s, j,
                    "Slurm does not answer (%s); job %ld is kept and followed again when "
                    "slurmctld answers",
                    s->last_error, j->slurm_id);
    }

    read_progress(s, j);

    /* a result: the solve ended (converged, failed, or stopped by a signal) */
    char path[LO_SLURM_PATH + 16];
    format_into(path, sizeof path, "%s/result.json", j->dir);
    char *text = NULL;
    lo_error rerr;
    int big = lo_file_read(path, s->cfg.max_result_bytes, NULL, &text, NULL, &rerr) == LO_ELIMIT;
    if (big) {
        char msg[256];
        format_into(msg, sizeof msg, "the result is larger than max_result_bytes (%ld)",
                    s->cfg.max_result_bytes);
        return finish_job(s, j, "failed", msg, NULL, NULL) == 0;
    }
    if (text) {
        read_progress(s, j);
        json_t *r = json_loads(text, 0, NULL);
        const char *rs = json_string_value(json_object_get(r, "status"));
        char rstat[LO_STATUS_MAX];
        format_into(rstat, sizeof rstat, "%s", rs ? rs : "unknown");
        json_decref(r);
        char msg[900];
        const char *status = "failed";
        int store = 1, done = 1;
        if (j->cancel) {
            status = "dismissed";
            store = 0;
            format_into(msg, sizeof msg, "dismissed while running in Slurm (job %ld, after %.1f s)",
                        j->slurm_id, now - j->t_mono);
        } else if (lo_result_status_ok(rstat)) {
            status = "successful";
            format_into(msg, sizeof msg, "result status: %s (Slurm job %ld)", rstat, j->slurm_id);
        } else if (!strcmp(rstat, "cancelled")) {
            /* stopped by a signal that was not ours: Slurm says which (TIMEOUT, PREEMPTED,
             * an operator's scancel) once it has ended the job; until then, wait */
            if (!sq || (q && !final_state(j->state)))
                done = 0;
            else if (q && strcmp(j->state, "COMPLETED"))
                slurm_reason(s, j, msg, sizeof msg);
            else
                format_into(msg, sizeof msg,
                            "the solve in Slurm job %ld was stopped by a signal (Slurm state %s)",
                            j->slurm_id, *j->state ? j->state : "unknown");
        } else {
            format_into(msg, sizeof msg, "result status: %s (Slurm job %ld)", rstat, j->slurm_id);
        }
        if (!done) {
            free(text);
            return 0;
        }
        int rc = finish_job(s, j, status, msg, store ? text : NULL, store ? rstat : NULL);
        free(text);
        return rc == 0;
    }

    /* no result (yet) */
    if (!sq || !j->end_seen) return 0;
    if (j->cancel && (!q || final_state(j->state))) {
        char msg[200];
        format_into(msg, sizeof msg, "dismissed in Slurm (job %ld, %s, after %.1f s)", j->slurm_id,
                    *j->state ? j->state : "gone", now - j->t_mono);
        return finish_job(s, j, "dismissed", msg, NULL, NULL) == 0;
    }
    if (!j->slurm_id) {
        /* never reached Slurm (the daemon died before or inside sbatch): run it now */
        if (now - j->end_seen < s->cfg.slurm_result_grace_s) return 0;
        lo_store_requeue(s->store, j->id, NULL);
        lo_log(LO_LOG_INFO, "job re-queued: Slurm never had it", json_pack("{s:s}", "job", j->id));
        db_forget(s, j->id);
        remove_dir(j->dir);
        publish_status(s, j->id);
        return 1;
    }
    /* a final state without a result: the nodes' file may lag (NFS); then Slurm's reason */
    double grace = !strcmp(j->state, "COMPLETED") || !*j->state || !strcmp(j->state, "FAILED")
                       ? s->cfg.slurm_result_grace_s
                       : 2 * s->cfg.slurm_poll_s;
    if (now - j->end_seen < grace) return 0;
    char msg[900];
    slurm_reason(s, j, msg, sizeof msg);
    return finish_job(s, j, "failed", msg, NULL, NULL) == 0;
}

/* ---- squeue ---- */

static const char *jstr(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    if (json_is_array(v)) v = json_array_get(v, 0); /* job_state is a list in Slurm >= 23.02 */
    return json_string_value(v);
}

static long jint(json_t *o, const char *k)
{
    json_t *v = json_object_get(o, k);
    if (json_is_object(v)) /* {"set": true, "number": N} in Slurm >= 23.02 */
        v = json_is_true(json_object_get(v, "set")) ? json_object_get(v, "number") : NULL;
    return json_is_integer(v) ? (long)json_integer_value(v) : 0;
}

/* One squeue --json: *doc (keeps the strings alive) and the jobs; 0, or -1 (last_error set). */
static int run_squeue(lo_slurm *s, json_t **doc, lo_sq_job **jobs, int *n)
{
    *doc = NULL;
    *jobs = NULL;
    *n = 0;
    char *argv[] = {s->squeue, "--json", NULL};
    char *out = NULL, errtext[512];
    int rc = run_command(argv, &out, errtext, sizeof errtext);
    json_error_t je;
    memset(&je, 0, sizeof je);
    json_t *d = rc == 0 && out ? json_loads(out, 0, &je) : NULL;
    free(out);
    json_t *arr = json_object_get(d, "jobs");
    /* with slurmctld down, squeue --json of 22.05 exits 0 with an empty job list and the
     * failure in "errors": that is not "no jobs" */
    json_t *errs = json_object_get(d, "errors");
    if (json_array_size(errs) > 0) {
        json_t *e0 = json_array_get(errs, 0);
        const char *src = jstr(e0, "source"), *desc = jstr(e0, "description");
        char both[512];
        format_into(both, sizeof both, "%s: %s%s%s", src ? src : "squeue", desc ? desc : "error",
                    *errtext ? "; " : "", errtext);
        memcpy(errtext, both, sizeof errtext);
        arr = NULL;
    }
    if (!json_is_array(arr)) {
        pthread_mutex_lock(&s->mu);
        if (json_array_size(errs) > 0)
            format_into(s->last_error, sizeof s->last_error, "squeue --json: %s", errtext);
        else if (rc == 0)
            format_into(s->last_error, sizeof s->last_error,
                        "squeue --json printed no job list%s%s", d ? "" : ": ", d ? "" : je.text);
        else
            format_into(s->last_error, sizeof s->last_error, "squeue exited %d: %s", rc,
                        *errtext ? errtext : "no message");
        s->squeue_failures++;
        s->last_fail = lo_now();
        int was = s->reachable || !s->polled;
        s->reachable = 0;
        s->polled = 1;
        pthread_mutex_unlock(&s->mu);
        if (was)
            lo_log(LO_LOG_WARN, "slurm unreachable", json_pack("{s:s}", "error", s->last_error));
        json_decref(d);
        return -1;
    }
    size_t m = json_array_size(arr);
    lo_sq_job *v = calloc(m ? m : 1, sizeof *v);
    if (!v) {
        json_decref(d);
        return -1;
    }
    int k = 0;
    for (size_t i = 0; i < m; i++) {
        json_t *o = json_array_get(arr, i);
        v[k].id = jint(o, "job_id");
        v[k].name = jstr(o, "name");
        v[k].state = jstr(o, "job_state");
        v[k].reason = jstr(o, "state_reason");
        v[k].nodes = jstr(o, "nodes");
        v[k].exit_code = (int)jint(o, "exit_code");
        v[k].time_limit = jint(o, "time_limit");
        if (v[k].id > 0) k++;
    }
    pthread_mutex_lock(&s->mu);
    int was = s->reachable;
    s->reachable = 1;
    s->polled = 1;
    s->last_ok = lo_now();
    pthread_mutex_unlock(&s->mu);
    if (!was) lo_log(LO_LOG_INFO, "slurm reachable", json_pack("{s:i}", "jobs", k));
    *doc = d;
    *jobs = v;
    *n = k;
    return 0;
}

/* ---- submission ---- */

static int push(lo_slurm *s, const lo_sjob *j)
{
    pthread_mutex_lock(&s->mu);
    if (s->njobs == s->capjobs) {
        int cap = s->capjobs ? 2 * s->capjobs : 16;
        lo_sjob *nj = realloc(s->jobs, (size_t)cap * sizeof *nj);
        if (!nj) {
            pthread_mutex_unlock(&s->mu);
            return -1;
        }
        s->jobs = nj;
        s->capjobs = cap;
    }
    s->jobs[s->njobs++] = *j;
    pthread_mutex_unlock(&s->mu);
    return 0;
}

static void shell_quote(char *out, size_t cap, const char *in)
{
    size_t k = 0;
    if (k + 1 < cap) out[k++] = '\'';
    for (; *in && k + 5 < cap; in++) {
        if (*in == '\'') {
            memcpy(out + k, "'\\''", 4);
            k += 4;
        } else {
            out[k++] = *in;
        }
    }
    if (k + 1 < cap) out[k++] = '\'';
    out[k] = 0;
}

/* Writes the job's directory. 0, or -1 with msg. */
static int prepare(lo_slurm *s, const lo_job_row *row, lo_sjob *j, char *msg, size_t cap)
{
    json_error_t je;
    json_t *doc = json_loads(row->inputs ? row->inputs : "{}", 0, &je);
    lo_job *job = NULL;
    lo_error err;
    lo_error_clear(&err);
    if (!doc || s->engine->job_parse(row->process, doc, &s->limits, &job, &err)) {
        format_into(msg, cap, "the stored job is no longer valid: %s%s%s", doc ? err.text : je.text,
                    *err.pointer ? " at " : "", err.pointer);
        json_decref(doc);
        return -1;
    }
    if (mkdir(j->dir, 0750) && errno != EEXIST) {
        format_into(msg, cap, "cannot create %s (slurm_dir): %s", j->dir, strerror(errno));
        s->engine->job_destroy(job);
        json_decref(doc);
        return -1;
    }
    char path[LO_SLURM_PATH + 64];
    int bad = 0;
    /* the results of referenced jobs, where landopt solve looks for them */
    const char *const *ids = s->engine->job_references ? s->engine->job_references(job) : NULL;
    for (int i = 0; ids && ids[i] && !bad; i++) {
        char *text = NULL;
        if (lo_store_result(s->store, ids[i], &text, NULL) == 0) {
            format_into(path, sizeof path, "%s/%s.json", j->dir, ids[i]);
            bad = write_file(path, text, 0640);
        }
        free(text);
    }
    s->engine->job_destroy(job);
    json_object_set_new(doc, "process", json_string(row->process));
    char *text = json_dumps(doc, JSON_COMPACT | JSON_PRESERVE_ORDER);
    json_decref(doc);
    format_into(path, sizeof path, "%s/job.json", j->dir);
    bad = bad || !text || write_file(path, text, 0640);
    free(text);
    json_t *lim = json_pack("{s:i, s:i, s:f, s:i, s:i, s:I}", "max_nodes", s->limits.max_nodes,
                            "max_iter", s->limits.max_iter, "max_wall_s", s->limits.max_wall_s,
                            "max_samples", s->limits.max_samples, "max_sweep", s->limits.max_sweep,
                            "max_content_bytes", (json_int_t)s->limits.max_content_bytes);
    text = lim ? json_dumps(lim, JSON_COMPACT) : NULL;
    json_decref(lim);
    format_into(path, sizeof path, "%s/limits.json", j->dir);
    bad = bad || !text || write_file(path, text, 0640);
    free(text);
    /* the batch script: exec, so Slurm's signals (scancel, the time limit) reach the solve,
     * which stops at its next iteration and still writes its partial result */
    char bin[2 * LO_SETTING_STR_MAX + 8], model[2 * LO_SETTING_STR_MAX + 16] = "";
    shell_quote(bin, sizeof bin, s->cfg.slurm_landopt);
    if (*s->cfg.model) {
        char q[2 * LO_SETTING_STR_MAX + 8];
        shell_quote(q, sizeof q, s->cfg.model);
        format_into(model, sizeof model, " --model %s", q);
    }
    char nice[32] = ""; /* job_nice, as for a local solve */
    if (s->cfg.job_nice > 0) format_into(nice, sizeof nice, "nice -n %d ", s->cfg.job_nice);
    char script[6 * LO_SETTING_STR_MAX];
    format_into(script, sizeof script,
                "#!/bin/sh\n"
                "# landoptd job %s (server/executor_slurm.c); the daemon follows this directory\n"
                "export OPENBLAS_NUM_THREADS=%d OMP_NUM_THREADS=%d\n"
                "exec %s%s solve job.json -o result.json --progress-json progress.jsonl "
                "--limits limits.json --exact --quiet%s\n",
                row->id, s->cfg.slurm_cpus, s->cfg.slurm_cpus, nice, bin, model);
    format_into(path, sizeof path, "%s/run.sh", j->dir);
    bad = bad || write_file(path, script, 0750);
    if (bad) {
        format_into(msg, cap, "cannot write the job's files in %s (slurm_dir): %s", j->dir,
                    strerror(errno));
        return -1;
    }
    return 0;
}

/* Is this sbatch failure the cluster's (try again later) rather than the job's? */
static int transient(const char *e)
{
    return strstr(e, "Unable to contact") || strstr(e, "connect failure") ||
           strstr(e, "timed out") || strstr(e, "Socket timed out") || strstr(e, "did not answer") ||
           strstr(e, "Zero Bytes") || strstr(e, "try again");
}

static int submit_claimed(lo_slurm *s, lo_job_row *rowp);

/* Claims one job and submits it. 1 submitted (or failed for good), 0 queue empty, -1 the
 * cluster refused for now (the job is back in the queue). */
static int submit_one(lo_slurm *s)
{
    lo_job_row row;
    lo_error err;
    lo_error_clear(&err);
    /* claim and mark under mu, so a cancel never falls between the store and the jobs list */
    pthread_mutex_lock(&s->mu);
    int c = lo_store_claim(s->store, &row, &err);
    if (c > 0) format_into(s->submitting, sizeof s->submitting, "%s", row.id);
    s->submitting_cancel = 0;
    pthread_mutex_unlock(&s->mu);
    if (c <= 0) return c < 0 ? -1 : 0;
    int rv = submit_claimed(s, &row);
    pthread_mutex_lock(&s->mu);
    s->submitting[0] = 0;
    pthread_mutex_unlock(&s->mu);
    lo_job_row_cleanup(&row);
    return rv;
}

static int submit_claimed(lo_slurm *s, lo_job_row *rowp)
{
    lo_job_row row = *rowp;
    lo_sjob j;
    memset(&j, 0, sizeof j);
    format_into(j.id, sizeof j.id, "%s", row.id);
    format_into(j.dir, sizeof j.dir, "%s/jobs/%s", s->cfg.slurm_dir, row.id);
    j.submitted = lo_now();
    j.t_mono = j.last_store = lo_mono();
    char msg[900];
    if (prepare(s, &row, &j, msg, sizeof msg)) {
        lo_store_finish(s->store, row.id, "failed", msg, NULL, NULL, NULL);
        lo_log(LO_LOG_WARN, "job failed", json_pack("{s:s, s:s}", "job", row.id, "reason", msg));
        publish_status(s, row.id);
        remove_dir(j.dir);
        return 1;
    }
    if (db_record(s, &j)) { /* without the record a restart could submit it twice */
        lo_store_requeue(s->store, row.id, NULL);
        remove_dir(j.dir);
        return -1;
    }
    /* sbatch --parsable [options] run.sh */
    char a[LO_SLURM_ARGV][LO_SLURM_PATH + 32];
    char *argv[LO_SLURM_ARGV + 1];
    int n = 0;
#define ARG(...) (format_into(a[n], sizeof a[n], __VA_ARGS__), argv[n] = a[n], n++)
    ARG("%s", s->sbatch);
    ARG("--parsable");
    ARG("--job-name=landopt-%s", row.id);
    ARG("--chdir=%s", j.dir);
    ARG("--output=%s/slurm.out", j.dir);
    ARG("--time=%ld", (long)ceil(s->cfg.max_wall_s / 60.0));
    ARG("--cpus-per-task=%d", s->cfg.slurm_cpus);
    ARG("--ntasks=1");
    if (s->cfg.job_memory_mb > 0) ARG("--mem=%ld", s->cfg.job_memory_mb);
    if (*s->cfg.slurm_partition) ARG("--partition=%s", s->cfg.slurm_partition);
    if (*s->cfg.slurm_account) ARG("--account=%s", s->cfg.slurm_account);
    if (*s->cfg.slurm_qos) ARG("--qos=%s", s->cfg.slurm_qos);
    char extra[LO_SETTING_STR_MAX];
    format_into(extra, sizeof extra, "%s", s->cfg.slurm_sbatch_options);
    char *save = NULL;
    for (char *t = strtok_r(extra, " \t", &save); t && n < LO_SLURM_ARGV - 2;
         t = strtok_r(NULL, " \t", &save))
        ARG("%s", t);
    ARG("%s/run.sh", j.dir);
#undef ARG
    argv[n] = NULL;
    char *out = NULL, errtext[512];
    int rc = run_command(argv, &out, errtext, sizeof errtext);
    long id = rc == 0 && out ? strtol(out, NULL, 10) : 0;
    free(out);
    if (id <= 0) {
        pthread_mutex_lock(&s->mu);
        s->sbatch_failures++;
        format_into(s->last_error, sizeof s->last_error, "sbatch exited %d: %s", rc, errtext);
        pthread_mutex_unlock(&s->mu);
        db_forget(s, row.id);
        remove_dir(j.dir);
        if (rc < 0 || transient(errtext)) {
            lo_store_requeue(s->store, row.id, NULL);
            lo_log(LO_LOG_WARN, "sbatch failed; job re-queued",
                   json_pack("{s:s, s:s}", "job", row.id, "error", errtext));
            return -1;
        }
        format_into(msg, sizeof msg, "Slurm refused the job: %s (sbatch exit %d)", errtext, rc);
        lo_store_finish(s->store, row.id, "failed", msg, NULL, NULL, NULL);
        lo_log(LO_LOG_WARN, "job failed", json_pack("{s:s, s:s}", "job", row.id, "reason", msg));
        publish_status(s, row.id);
        return 1;
    }
    j.slurm_id = id;
    pthread_mutex_lock(&s->mu);
    if (s->submitting_cancel) j.cancel = 1;
    s->submitted_total++;
    pthread_mutex_unlock(&s->mu);
    db_record(s, &j);
    push(s, &j);
    lo_store_progress(s->store, row.id, 0, NULL, NULL);
    char m2[128];
    format_into(m2, sizeof m2, "submitted to Slurm as job %ld", id);
    lo_store_progress(s->store, row.id, 0, m2, NULL);
    lo_log(LO_LOG_INFO, "job submitted to slurm",
           json_pack("{s:s, s:s, s:s, s:I, s:i}", "job", row.id, "process", row.process, "owner",
                     row.owner, "slurm_job", (json_int_t)id, "attempt", row.attempts));
    publish_status(s, row.id);
    return 1;
}

/* ---- the supervisor ---- */

static void run_scancel(lo_slurm *s, long id)
{
    char ids[32];
    format_into(ids, sizeof ids, "%ld", id);
    char *argv[] = {s->scancel, ids, NULL};
    char errtext[512];
    int rc = run_command(argv, NULL, errtext, sizeof errtext);
    lo_log(rc ? LO_LOG_WARN : LO_LOG_INFO, "scancel",
           json_pack("{s:I, s:i, s:s}", "slurm_job", (json_int_t)id, "exit", rc, "error", errtext));
}

static void *slurm_main(void *arg)
{
    lo_slurm *s = arg;
    for (;;) {
        pthread_mutex_lock(&s->mu);
        int stop = s->stopping;
        pthread_mutex_unlock(&s->mu);
        if (stop) break;

        json_t *doc = NULL;
        lo_sq_job *sq = NULL;
        int nsq = 0;
        int ok = run_squeue(s, &doc, &sq, &nsq) == 0;

        /* cancels asked since the last round (the jobs array changes only in this thread) */
        for (int i = 0; i < s->njobs; i++) {
            pthread_mutex_lock(&s->mu);
            /* a job re-attached without its id is cancelled once squeue has named it */
            int ask = s->jobs[i].cancel == 1 && s->jobs[i].slurm_id;
            if (ask) s->jobs[i].cancel = 2;
            pthread_mutex_unlock(&s->mu);
            if (ask) run_scancel(s, s->jobs[i].slurm_id);
        }
        int pending = 0, running = 0;
        for (int i = 0; i < s->njobs;) {
            if (follow(s, &s->jobs[i], ok ? sq : NULL, nsq)) {
                pthread_mutex_lock(&s->mu);
                s->jobs[i] = s->jobs[--s->njobs];
                pthread_mutex_unlock(&s->mu);
                continue;
            }
            pending += !strcmp(s->jobs[i].state, "PENDING");
            running += !strcmp(s->jobs[i].state, "RUNNING");
            i++;
        }
        pthread_mutex_lock(&s->mu);
        s->pending = pending;
        s->running = running;
        pthread_mutex_unlock(&s->mu);
        free(sq);
        json_decref(doc);

        /* new jobs, while the cluster answers and landoptd's share of it is not full; for at
         * most one poll interval, so a burst of submissions does not delay following the jobs
         * already in Slurm (the next round goes on at once) */
        int more = 0;
        double until = lo_mono() + s->cfg.slurm_poll_s;
        while (ok) {
            pthread_mutex_lock(&s->mu);
            int room = !s->stopping && s->njobs < s->cfg.slurm_max_jobs;
            pthread_mutex_unlock(&s->mu);
            if (!room || submit_one(s) <= 0) break;
            if (lo_mono() >= until) {
                more = 1;
                break;
            }
        }

        struct pollfd pf = {s->wake[0], POLLIN, 0};
        if (poll(&pf, 1, more ? 0 : (int)(s->cfg.slurm_poll_s * 1000.0)) > 0) {
            char drain[256];
            while (read(s->wake[0], drain, sizeof drain) > 0) {
            }
        }
    }
    return NULL;
}

/* ---- recovery ---- */

/* Re-attaches to the jobs of an earlier daemon: running jobs with a record are followed again,
 * running jobs without one never reached sbatch and go back to the queue, records of jobs that
 * are no longer running are dropped. */
static int reattach(lo_slurm *s, int *attached, int *requeued, lo_error *err)
{
    *attached = *requeued = 0;
    enum { PAGE = 100 };
    lo_job_row *rows = calloc(PAGE, sizeof *rows);
    if (!rows) return lo_error_set(err, LO_ENOMEM, "", "out of memory re-attaching");
    /* the ids first (requeue changes the list under the pages) */
    char(*ids)[LO_JOB_ID_MAX] = NULL;
    int nids = 0;
    for (int off = 0;; off += PAGE) {
        int n = 0, total = 0;
        if (lo_store_list(s->store, "running", NULL, PAGE, off, rows, &n, &total, err)) {
            free(rows);
            free(ids);
            return err->code;
        }
        void *ni = realloc(ids, (size_t)(nids + n + 1) * sizeof *ids);
        if (!ni) break;
        ids = ni;
        for (int i = 0; i < n; i++) {
            /* a campaign runs in the daemon (campaigns.c), never in Slurm: not ours to re-queue */
            if (strcmp(rows[i].process, "campaign"))
                format_into(ids[nids++], LO_JOB_ID_MAX, "%s", rows[i].id);
            lo_job_row_cleanup(&rows[i]);
        }
        if (n < PAGE) break;
    }
    free(rows);
    for (int i = 0; i < nids; i++) {
        sqlite3_stmt *st = NULL;
        lo_sjob j;
        memset(&j, 0, sizeof j);
        int found = 0;
        pthread_mutex_lock(&s->db_mu);
        if (sqlite3_prepare_v2(s->db,
                               "SELECT slurm_id, cancel, dir, submitted FROM slurm_jobs WHERE "
                               "job_id=?1",
                               -1, &st, NULL) == SQLITE_OK) {
            sqlite3_bind_text(st, 1, ids[i], -1, SQLITE_TRANSIENT);
            if (sqlite3_step(st) == SQLITE_ROW) {
                found = 1;
                j.slurm_id = (long)sqlite3_column_int64(st, 0);
                j.cancel = sqlite3_column_int(st, 1) ? 1 : 0;
                format_into(j.dir, sizeof j.dir, "%s", (const char *)sqlite3_column_text(st, 2));
                j.submitted = sqlite3_column_double(st, 3);
            }
        }
        sqlite3_finalize(st);
        pthread_mutex_unlock(&s->db_mu);
        if (!found) {
            lo_store_requeue(s->store, ids[i], NULL);
            (*requeued)++;
            continue;
        }
        format_into(j.id, sizeof j.id, "%s", ids[i]);
        j.t_mono = lo_mono() - (lo_now() - j.submitted);
        j.last_store = lo_mono();
        /* progress already stored; events resume with new lines */
        char path[LO_SLURM_PATH + 32];
        struct stat stt;
        format_into(path, sizeof path, "%s/progress.jsonl", j.dir);
        if (stat(path, &stt) == 0) j.progress_off = (long)stt.st_size;
        lo_job_row row;
        if (lo_store_get(s->store, j.id, 0, &row, NULL) == 0) j.progress = row.progress;
        if (push(s, &j)) break;
        (*attached)++;
        lo_log(LO_LOG_INFO, "re-attached to slurm job",
               json_pack("{s:s, s:I}", "job", j.id, "slurm_job", (json_int_t)j.slurm_id));
    }
    free(ids);
    /* records of jobs that are not running any more */
    pthread_mutex_lock(&s->db_mu);
    sqlite3_stmt *st = NULL;
    char(*stale)[LO_JOB_ID_MAX] = NULL;
    int nstale = 0;
    if (sqlite3_prepare_v2(s->db, "SELECT job_id FROM slurm_jobs", -1, &st, NULL) == SQLITE_OK)
        while (sqlite3_step(st) == SQLITE_ROW) {
            const char *id = (const char *)sqlite3_column_text(st, 0);
            int tracked = 0;
            for (int k = 0; k < s->njobs && !tracked; k++)
                tracked = !strcmp(s->jobs[k].id, id);
            if (tracked) continue;
            void *ns = realloc(stale, (size_t)(nstale + 1) * sizeof *stale);
            if (!ns) break;
            stale = ns;
            format_into(stale[nstale++], LO_JOB_ID_MAX, "%s", id);
        }
    sqlite3_finalize(st);
    pthread_mutex_unlock(&s->db_mu);
    for (int k = 0; k < nstale; k++)
        db_forget(s, stale[k]);
    free(stale);
    return 0;
}

/* ---- the executor table ---- */

static void slurm_kick(void *impl)
{
    lo_slurm *s = impl;
    char c = 1;
    ssize_t w = write(s->wake[1], &c, 1);
    (void)w;
}

static int slurm_cancel(void *impl, const char *id)
{
    lo_slurm *s = impl;
    int found = 0;
    pthread_mutex_lock(&s->mu);
    for (int i = 0; i < s->njobs; i++)
        if (!strcmp(s->jobs[i].id, id)) {
            if (!s->jobs[i].cancel) s->jobs[i].cancel = 1;
            found = 1;
        }
    if (!found && !strcmp(s->submitting, id)) {
        s->submitting_cancel = 1;
        found = 1;
    }
    pthread_mutex_unlock(&s->mu);
    if (found) {
        /* kept, so a daemon that dies before scancel still cancels after its restart */
        db_exec(s, "UPDATE slurm_jobs SET cancel=1 WHERE job_id=?1", id, 0, 0, NULL, 0);
        slurm_kick(s);
    }
    return found;
}

static int slurm_busy(void *impl)
{
    lo_slurm *s = impl;
    pthread_mutex_lock(&s->mu);
    int n = s->njobs;
    pthread_mutex_unlock(&s->mu);
    return n;
}

static int slurm_capacity(void *impl)
{
    return ((lo_slurm *)impl)->cfg.slurm_max_jobs;
}

static json_t *slurm_state(void *impl, int *ready)
{
    lo_slurm *s = impl;
    pthread_mutex_lock(&s->mu);
    *ready = s->polled && s->reachable;
    char ok[32] = "", fail[32] = "";
    if (s->last_ok > 0) lo_log_timestamp(s->last_ok, ok);
    if (s->last_fail > 0) lo_log_timestamp(s->last_fail, fail);
    json_t *c = json_pack("{s:b, s:i, s:i, s:i, s:i, s:I, s:I, s:s?, s:s?, s:s?}", "reachable",
                          s->polled && s->reachable, "pending", s->pending, "running", s->running,
                          "in_slurm", s->njobs, "max_jobs", s->cfg.slurm_max_jobs,
                          "squeue_failures", (json_int_t)s->squeue_failures, "submitted",
                          (json_int_t)s->submitted_total, "last_squeue_ok", *ok ? ok : NULL,
                          "last_failure", *s->last_error ? s->last_error : NULL,
                          "last_squeue_failure_at", *fail ? fail : NULL);
    pthread_mutex_unlock(&s->mu);
    return json_pack("{s:o}", "cluster", c ? c : json_object());
}

static char *slurm_metrics(void *impl)
{
    lo_slurm *s = impl;
    pthread_mutex_lock(&s->mu);
    char *out = NULL;
    int r = asprintf(
        &out,
        "# HELP landopt_slurm_up 1 when the last squeue answered.\n"
        "# TYPE landopt_slurm_up gauge\n"
        "landopt_slurm_up %d\n"
        "# HELP landopt_slurm_jobs landoptd's jobs in Slurm by Slurm state.\n"
        "# TYPE landopt_slurm_jobs gauge\n"
        "landopt_slurm_jobs{state=\"pending\"} %d\n"
        "landopt_slurm_jobs{state=\"running\"} %d\n"
        "landopt_slurm_jobs{state=\"other\"} %d\n"
        "# HELP landopt_slurm_max_jobs slurm_max_jobs.\n"
        "# TYPE landopt_slurm_max_jobs gauge\n"
        "landopt_slurm_max_jobs %d\n"
        "# HELP landopt_slurm_submitted_total Jobs submitted with sbatch.\n"
        "# TYPE landopt_slurm_submitted_total counter\n"
        "landopt_slurm_submitted_total %ld\n"
        "# HELP landopt_slurm_sbatch_failures_total sbatch calls that failed.\n"
        "# TYPE landopt_slurm_sbatch_failures_total counter\n"
        "landopt_slurm_sbatch_failures_total %ld\n"
        "# HELP landopt_slurm_squeue_failures_total squeue calls that failed.\n"
        "# TYPE landopt_slurm_squeue_failures_total counter\n"
        "landopt_slurm_squeue_failures_total %ld\n"
        "# HELP landopt_slurm_last_squeue_failure_timestamp_seconds When squeue last failed.\n"
        "# TYPE landopt_slurm_last_squeue_failure_timestamp_seconds gauge\n"
        "landopt_slurm_last_squeue_failure_timestamp_seconds %.3f\n",
        s->polled && s->reachable, s->pending, s->running, s->njobs - s->pending - s->running,
        s->cfg.slurm_max_jobs, s->submitted_total, s->sbatch_failures, s->squeue_failures,
        s->last_fail);
    pthread_mutex_unlock(&s->mu);
    return r < 0 ? NULL : out;
}

/* The Slurm jobs keep running: a restarted daemon re-attaches (no grace needed). */
static void slurm_shutdown(void *impl, double grace_s)
{
    (void)grace_s;
    lo_slurm *s = impl;
    if (!s->started) return;
    pthread_mutex_lock(&s->mu);
    s->stopping = 1;
    pthread_mutex_unlock(&s->mu);
    slurm_kick(s);
    pthread_join(s->thread, NULL);
    s->started = 0;
    lo_log(LO_LOG_INFO, "slurm executor stopped; its jobs keep running in Slurm",
           json_pack("{s:i}", "in_slurm", s->njobs));
}

static void slurm_destroy(void *impl)
{
    lo_slurm *s = impl;
    slurm_shutdown(s, 0);
    sqlite3_close(s->db);
    close(s->wake[0]);
    close(s->wake[1]);
    pthread_mutex_destroy(&s->mu);
    pthread_mutex_destroy(&s->db_mu);
    free(s->jobs);
    free(s);
}

static const lo_executor_ops slurm_ops = {"slurm",       slurm_kick,     slurm_cancel,
                                          slurm_busy,    slurm_capacity, slurm_state,
                                          slurm_metrics, slurm_shutdown, slurm_destroy};

/* A Slurm command: slurm_bin/name, or name itself (PATH). Checks that it can be run. */
static int find_cmd(const char *bin_dir, const char *name, char *out, size_t cap, lo_error *err)
{
    if (*bin_dir) {
        format_into(out, cap, "%s/%s", bin_dir, name);
        if (access(out, X_OK))
            return lo_error_set(err, LO_EINVAL, "slurm_bin",
                                "setting slurm_bin: %s is not executable (%s); set slurm_bin to "
                                "the directory of sbatch, squeue and scancel",
                                out, strerror(errno));
        return 0;
    }
    format_into(out, cap, "%s", name);
    const char *path = getenv("PATH");
    char buf[4096], cand[LO_SLURM_PATH];
    format_into(buf, sizeof buf, "%s", path ? path : "/usr/bin:/bin");
    char *save = NULL;
    for (char *d = strtok_r(buf, ":", &save); d; d = strtok_r(NULL, ":", &save)) {
        format_into(cand, sizeof cand, "%s/%s", d, name);
        if (!access(cand, X_OK)) return 0;
    }
    return lo_error_set(err, LO_EINVAL, "slurm_bin",
                        "setting executor = slurm: %s is not in PATH; install the Slurm client "
                        "(Debian: slurm-client) or set slurm_bin to its directory",
                        name);
}

int lo_executor_slurm_create(const lo_settings *cfg, const lo_job_limits *limits,
                             const char *db_path, const lo_engine *engine, lo_store *store,
                             lo_events *events, lo_metrics *metrics, lo_executor **out,
                             lo_error *err)
{
    if (!*cfg->slurm_dir || cfg->slurm_dir[0] != '/')
        return lo_error_set(err, LO_EINVAL, "slurm_dir",
                            "setting slurm_dir: executor = slurm needs the absolute path of a "
                            "directory that this host and every node see at the same path "
                            "(got '%s')",
                            cfg->slurm_dir);
    struct stat st;
    if (stat(cfg->slurm_dir, &st) || !S_ISDIR(st.st_mode) || access(cfg->slurm_dir, W_OK))
        return lo_error_set(err, LO_EINVAL, "slurm_dir",
                            "setting slurm_dir: %s is not a writable directory (%s); create it "
                            "on the shared file system",
                            cfg->slurm_dir, errno ? strerror(errno) : "not a directory");
    if (*cfg->model && cfg->model[0] != '/')
        return lo_error_set(err, LO_EINVAL, "model",
                            "setting model: with executor = slurm the nodes read the model file "
                            "too; give its absolute path on the shared file system (got '%s')",
                            cfg->model);
    if (!*cfg->slurm_landopt)
        return lo_error_set(err, LO_EINVAL, "slurm_landopt",
                            "setting slurm_landopt: the landopt binary the nodes run is empty");
    lo_slurm *s = calloc(1, sizeof *s);
    if (!s) return lo_error_set(err, LO_ENOMEM, "", "out of memory creating the Slurm executor");
    s->cfg = *cfg;
    s->limits = *limits;
    s->engine = engine;
    s->store = store;
    s->events = events;
    s->metrics = metrics;
    pthread_mutex_init(&s->mu, NULL);
    pthread_mutex_init(&s->db_mu, NULL);
    s->wake[0] = s->wake[1] = -1;
    int rc = 0;
    if ((rc = find_cmd(cfg->slurm_bin, "sbatch", s->sbatch, sizeof s->sbatch, err)) ||
        (rc = find_cmd(cfg->slurm_bin, "squeue", s->squeue, sizeof s->squeue, err)) ||
        (rc = find_cmd(cfg->slurm_bin, "scancel", s->scancel, sizeof s->scancel, err)))
        goto fail;
    char jobs[LO_SLURM_PATH];
    format_into(jobs, sizeof jobs, "%s/jobs", cfg->slurm_dir);
    if (mkdir(jobs, 0750) && errno != EEXIST) {
        rc = lo_error_set(err, LO_EIO, "slurm_dir", "cannot create %s: %s", jobs, strerror(errno));
        goto fail;
    }
    if (pipe2(s->wake, O_CLOEXEC | O_NONBLOCK)) {
        rc = lo_error_set(err, LO_EIO, "", "pipe: %s", strerror(errno));
        goto fail;
    }
    if (sqlite3_open_v2(db_path, &s->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_FULLMUTEX, NULL) !=
            SQLITE_OK ||
        sqlite3_busy_timeout(s->db, 10000) != SQLITE_OK ||
        sqlite3_exec(s->db,
                     "PRAGMA synchronous=FULL;"
                     "CREATE TABLE IF NOT EXISTS slurm_jobs(job_id TEXT PRIMARY KEY,"
                     " slurm_id INTEGER NOT NULL DEFAULT 0, cancel INTEGER NOT NULL DEFAULT 0,"
                     " dir TEXT NOT NULL, submitted REAL NOT NULL)",
                     NULL, NULL, NULL) != SQLITE_OK) {
        rc = lo_error_set(err, LO_EIO, "data", "the slurm_jobs table in %s: %s", db_path,
                          s->db ? sqlite3_errmsg(s->db) : "cannot open");
        goto fail;
    }
    int attached = 0, requeued = 0;
    if ((rc = reattach(s, &attached, &requeued, err))) goto fail;
    sigset_t all, old;
    sigfillset(&all);
    pthread_sigmask(SIG_SETMASK, &all, &old);
    int prc = pthread_create(&s->thread, NULL, slurm_main, s);
    pthread_sigmask(SIG_SETMASK, &old, NULL);
    if (prc) {
        rc = lo_error_set(err, LO_EINTERNAL, "", "pthread_create: %s", strerror(prc));
        goto fail;
    }
    s->started = 1;
    lo_executor *e = calloc(1, sizeof *e);
    if (!e) {
        slurm_destroy(s);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    }
    e->ops = &slurm_ops;
    e->impl = s;
    *out = e;
    lo_log(LO_LOG_INFO, "slurm executor",
           json_pack("{s:s, s:s, s:s, s:i, s:i, s:i}", "slurm_dir", cfg->slurm_dir, "landopt",
                     cfg->slurm_landopt, "partition",
                     *cfg->slurm_partition ? cfg->slurm_partition : "(default)", "max_jobs",
                     cfg->slurm_max_jobs, "reattached", attached, "requeued", requeued));
    return 0;
fail:
    if (s->db) sqlite3_close(s->db);
    if (s->wake[0] >= 0) close(s->wake[0]);
    if (s->wake[1] >= 0) close(s->wake[1]);
    pthread_mutex_destroy(&s->mu);
    pthread_mutex_destroy(&s->db_mu);
    free(s->jobs);
    free(s);
    return rc;
}
