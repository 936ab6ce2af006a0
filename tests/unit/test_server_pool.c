/*
 * test_server_pool.c: the worker pool with real processes (fork, pipes, signals, rlimits) over
 * the test engine (test_server_engine.h): two solves run at once and a third waits; the result
 * is stored with the final status; progress reaches the store and the event channel; a crash
 * becomes a failed job naming the signal; the memory limit and the wall-time limit fail a job;
 * a cancel dismisses a running job through the cancel hook; the resolve hook hands a referenced
 * job's result to the child; shutdown re-queues what is still running.
 */
#include <dirent.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "log.h"
#include "lo_test.h"
#include "jobdoc.h"
#include "pool.h"
#include "test_server_engine.h"

static lo_store *st;
static lo_events *ev;
static lo_metrics *me;

static int max_attempts;          /* for the next make_pool (0: the pool's default of 1) */
static long max_result = 1 << 20; /* max_result_bytes of the next make_pool */

static lo_pool *make_pool(int workers, double wall, long mem)
{
    lo_pool_config c;
    memset(&c, 0, sizeof c);
    c.workers = workers;
    c.memory_mb = mem;
    c.max_wall_s = wall;
    c.kill_grace_s = 0.5;
    c.progress_store_s = 0;
    c.max_result_bytes = max_result;
    c.max_attempts = max_attempts;
    lo_job_limits_default(&c.limits);
    lo_pool *p = NULL;
    lo_error err;
    if (lo_pool_create(&c, &te_engine, st, ev, me, &p, &err) || lo_pool_start(p, &err)) {
        fprintf(stderr, "pool: %s\n", err.text);
        return NULL;
    }
    return p;
}

/* The fork gate. GCC 12's AddressSanitizer has no fork handlers for its allocator (LLVM added
 * them in version 18, llvm-project pull request 75290): a fork while another thread is inside
 * malloc can leave the child waiting forever on a lock nobody will release. glibc's malloc, the
 * daemon's, has such handlers. This test's own thread polls the store (which allocates) while
 * the pool's thread forks, so its polling and submitting hold this gate, and pthread_atfork
 * takes it around every fork of the process. The gate is only ever held in those leaf calls,
 * never while waiting for the pool. */
static pthread_mutex_t fork_gate = PTHREAD_MUTEX_INITIALIZER;
static void gate_lock(void)
{
    pthread_mutex_lock(&fork_gate);
}
static void gate_unlock(void)
{
    pthread_mutex_unlock(&fork_gate);
}

static void submit(const char *inputs, char id[LO_JOB_ID_MAX])
{
    gate_lock();
    lo_job_row row;
    memset(&row, 0, sizeof row);
    lo_store_new_id(row.id);
    snprintf(row.process, sizeof row.process, "selftest");
    snprintf(row.owner, sizeof row.owner, "alice");
    size_t n = strlen(inputs) + 16;
    row.inputs = malloc(n);
    snprintf(row.inputs, n, "{\"inputs\":%s}", inputs);
    int ex;
    lo_store_insert(st, &row, NULL, 100, &ex, NULL);
    snprintf(id, LO_JOB_ID_MAX, "%s", row.id);
    lo_job_row_cleanup(&row);
    gate_unlock();
}

static const char *status_of(const char *id, lo_job_row *row)
{
    static lo_job_row tmp;
    lo_job_row *r = row ? row : &tmp;
    gate_lock();
    int rc = lo_store_get(st, id, 0, r, NULL);
    gate_unlock();
    return rc ? "?" : r->status;
}

/* On a wait that timed out: what each child of this process is doing (its state and kernel
 * wait channel from /proc, and its stack from gdb where gdb is installed), so that a hang seen
 * once in CI can be told from a slow solve without reproducing it. */
static void dump_children(const char *why)
{
    fprintf(stderr, "  %s: this process's children:\n", why);
    DIR *proc = opendir("/proc");
    struct dirent *de;
    while (proc && (de = readdir(proc))) {
        int pid = atoi(de->d_name);
        if (pid <= 0) continue;
        char path[96], line[512];
        snprintf(path, sizeof path, "/proc/%d/stat", pid);
        FILE *f = fopen(path, "r");
        if (!f) continue;
        int ppid = 0;
        char state = '?';
        if (fgets(line, sizeof line, f)) {
            const char *close_paren = strrchr(line, ')'); /* the name may hold spaces */
            if (close_paren) sscanf(close_paren + 1, " %c %d", &state, &ppid);
        }
        fclose(f);
        if (ppid != (int)getpid()) continue;
        char wchan[128] = "";
        snprintf(path, sizeof path, "/proc/%d/wchan", pid);
        if ((f = fopen(path, "r"))) {
            if (!fgets(wchan, sizeof wchan, f)) wchan[0] = 0;
            fclose(f);
        }
        fprintf(stderr, "  pid %d state %c wchan %s\n", pid, state, wchan);
        char cmd[160];
        snprintf(cmd, sizeof cmd,
                 "command -v gdb >/dev/null && gdb -batch -nx -p %d -ex 'thread apply all bt 30' "
                 "2>/dev/null | grep -E '^(#|Thread)' >&2",
                 pid);
        if (system(cmd) != 0) fprintf(stderr, "  (no stack: gdb missing or not allowed)\n");
    }
    if (proc) closedir(proc);
}

/* Waits until the job is final; returns seconds waited (or -1 on timeout). */
static double wait_final(const char *id, double timeout)
{
    double t0 = lo_mono();
    while (lo_mono() - t0 < timeout) {
        const char *s = status_of(id, NULL);
        if (!strcmp(s, "successful") || !strcmp(s, "failed") || !strcmp(s, "dismissed"))
            return lo_mono() - t0;
        usleep(10000);
    }
    char why[160];
    snprintf(why, sizeof why, "job %s still %s after %.0f s", id, status_of(id, NULL), timeout);
    dump_children(why);
    return -1;
}

static void test_two_at_once_third_waits(void)
{
    lo_pool *p = make_pool(2, 60, 0);
    ASSERT_TRUE(p);
    char a[LO_JOB_ID_MAX], b[LO_JOB_ID_MAX], c[LO_JOB_ID_MAX];
    submit("{\"steps\": 30, \"step_ms\": 40}", a);
    submit("{\"steps\": 30, \"step_ms\": 40}", b);
    submit("{\"steps\": 30, \"step_ms\": 40}", c);
    double t0 = lo_mono();
    lo_pool_kick(p);
    usleep(250000);
    EXPECT_STR_EQ(status_of(a, NULL), "running");
    EXPECT_STR_EQ(status_of(b, NULL), "running");
    EXPECT_STR_EQ(status_of(c, NULL), "accepted");
    EXPECT_INT_EQ(lo_pool_busy(p), 2);
    lo_job_row row;
    status_of(a, &row);
    EXPECT_RANGE(row.progress, 1, 99); /* progress reached the store */
    ASSERT_TRUE(wait_final(c, 10) >= 0);
    double total = lo_mono() - t0;
    /* a and b in parallel (1.2 s), then c (1.2 s): well under the 3.6 s of a serial run */
    EXPECT_RANGE(total, 2.3, 3.3);
    EXPECT_STR_EQ(status_of(a, &row), "successful");
    EXPECT_INT_EQ(row.has_result, 1);
    EXPECT_STR_EQ(row.result_status, "optimal");
    char *text = NULL;
    ASSERT_INT_EQ(lo_store_result(st, c, &text, NULL), 0);
    json_t *r = json_loads(text, 0, NULL);
    free(text);
    EXPECT_INT_EQ(json_integer_value(json_object_get(r, "iterations")), 30);
    json_decref(r);
    lo_pool_destroy(p);
}

/* AddressSanitizer reserves terabytes of address space at start, so RLIMIT_AS cannot be tested
 * under it (every allocation after the limit would fail, not just the big one). */
#if defined(__SANITIZE_ADDRESS__)
#define LO_TEST_RLIMIT 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define LO_TEST_RLIMIT 0
#endif
#endif
#ifndef LO_TEST_RLIMIT
#define LO_TEST_RLIMIT 1
#endif

static void test_crash_memory_wall(void)
{
    lo_pool *p = make_pool(2, 0.5, LO_TEST_RLIMIT ? 256 : 0);
    ASSERT_TRUE(p);
    char crash[LO_JOB_ID_MAX], mem[LO_JOB_ID_MAX], slow[LO_JOB_ID_MAX], err[LO_JOB_ID_MAX];
    submit("{\"crash\": true}", crash);
    if (LO_TEST_RLIMIT) submit("{\"alloc_mb\": 1024}", mem);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(crash, 10) >= 0);
    lo_job_row row;
    EXPECT_STR_EQ(status_of(crash, &row), "failed");
    EXPECT_TRUE(strstr(row.message, "SIGSEGV") != NULL);
    if (LO_TEST_RLIMIT) {
        ASSERT_TRUE(wait_final(mem, 10) >= 0);
        EXPECT_STR_EQ(status_of(mem, &row), "failed");
        EXPECT_TRUE(strstr(row.message, "SIGABRT") != NULL);
        EXPECT_TRUE(strstr(row.message, "memory limit") != NULL);
    }
    submit("{\"steps\": 1000, \"step_ms\": 10}", slow);
    submit("{\"error\": true}", err);
    lo_pool_kick(p);
    double waited = wait_final(slow, 10);
    EXPECT_RANGE(waited, 0.3, 2.0);
    EXPECT_STR_EQ(status_of(slow, &row), "failed");
    EXPECT_TRUE(strstr(row.message, "wall-time limit") != NULL);
    ASSERT_TRUE(wait_final(err, 10) >= 0);
    EXPECT_STR_EQ(status_of(err, &row), "failed");
    EXPECT_TRUE(strstr(row.message, "asked to fail") != NULL);
    lo_pool_destroy(p);
}

static void test_cancel_events_resolve(void)
{
    lo_pool *p = make_pool(1, 60, 0);
    ASSERT_TRUE(p);
    char a[LO_JOB_ID_MAX], b[LO_JOB_ID_MAX];
    submit("{\"steps\": 2}", a);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(a, 10) >= 0);
    char inputs[200];
    snprintf(inputs, sizeof inputs,
             "{\"steps\": 5000, \"step_ms\": 2, \"warm_start\": "
             "{\"job\": \"%s\"}}",
             a);
    submit(inputs, b);
    lo_events_sub *sub = lo_events_subscribe(ev, b, 0);
    ASSERT_TRUE(sub);
    lo_pool_kick(p);
    int progress = 0, status = 0, final_seen = 0, cancelled = 0;
    double t0 = lo_mono();
    while (lo_mono() - t0 < 10) {
        char *name = NULL, *data = NULL;
        long seq;
        int r = lo_events_next(sub, 0.5, &name, &data, &seq);
        if (r < 0) break;
        if (r > 0) {
            if (!strcmp(name, "progress")) progress++;
            if (!strcmp(name, "status")) {
                status++;
                if (strstr(data, "\"dismissed\"")) final_seen = 1;
            }
        }
        free(name);
        free(data);
        if (progress >= 20 && !cancelled) {
            EXPECT_INT_EQ(lo_pool_cancel(p, b), 1);
            cancelled = 1;
        }
    }
    lo_events_unsubscribe(sub);
    EXPECT_TRUE(progress >= 20);
    EXPECT_TRUE(status >= 2); /* running, dismissed */
    EXPECT_INT_EQ(final_seen, 1);
    lo_job_row row;
    EXPECT_STR_EQ(status_of(b, &row), "dismissed");
    EXPECT_INT_EQ(row.has_result, 0);
    EXPECT_INT_EQ(lo_pool_cancel(p, b), 0);
    /* the resolve hook: a job that references a finished job gets its result */
    char c[LO_JOB_ID_MAX];
    snprintf(inputs, sizeof inputs, "{\"steps\": 1, \"warm_start\": {\"job\": \"%s\"}}", a);
    submit(inputs, c);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(c, 10) >= 0);
    char *text = NULL;
    ASSERT_INT_EQ(lo_store_result(st, c, &text, NULL), 0);
    json_t *r = json_loads(text, 0, NULL);
    free(text);
    EXPECT_INT_EQ(json_integer_value(json_object_get(json_object_get(r, "warm"), "iterations")), 2);
    json_decref(r);
    lo_pool_destroy(p);
}

static void test_shutdown_requeues(void)
{
    lo_pool *p = make_pool(1, 60, 0);
    ASSERT_TRUE(p);
    char a[LO_JOB_ID_MAX], b[LO_JOB_ID_MAX];
    submit("{\"steps\": 5, \"step_ms\": 20}", a);
    submit("{\"steps\": 100000, \"step_ms\": 10}", b);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(a, 10) >= 0);
    usleep(200000);
    EXPECT_STR_EQ(status_of(b, NULL), "running");
    double t0 = lo_mono();
    lo_pool_shutdown(p, 0.3);
    EXPECT_RANGE(lo_mono() - t0, 0.25, 2.0);
    lo_job_row row;
    EXPECT_STR_EQ(status_of(b, &row), "accepted");
    EXPECT_INT_EQ(row.attempts, 0); /* a shutdown gives the attempt back */
    EXPECT_STR_EQ(row.attempt_log, "[]");
    EXPECT_STR_EQ(status_of(a, NULL), "successful");
    lo_pool_destroy(p);
}

/* issue 16 item 5: a worker killed by a signal is retried, but at most max_attempts times, and
 * every lost attempt's reason is in the job's attempt log and status document */
static void test_crash_bounded_retries(void)
{
    max_attempts = 3;
    lo_pool *p = make_pool(1, 60, 0);
    max_attempts = 0;
    ASSERT_TRUE(p);
    char crash[LO_JOB_ID_MAX], ok[LO_JOB_ID_MAX];
    submit("{\"crash\": true}", crash);
    submit("{\"steps\": 1}", ok);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(crash, 20) >= 0);
    ASSERT_TRUE(wait_final(ok, 20) >= 0);
    lo_job_row row;
    EXPECT_STR_EQ(status_of(crash, &row), "failed");
    EXPECT_INT_EQ(row.attempts, 3);
    fprintf(stderr, "  message: %s\n  log: %s\n", row.message, row.attempt_log);
    EXPECT_TRUE(strstr(row.message, "failed after 3 attempts") != NULL);
    EXPECT_TRUE(strstr(row.message, "SIGSEGV") != NULL);
    json_t *log = json_loads(row.attempt_log, 0, NULL);
    EXPECT_INT_EQ(json_array_size(log), 3);
    for (size_t i = 0; i < json_array_size(log); i++) {
        json_t *e = json_array_get(log, i);
        EXPECT_INT_EQ(json_integer_value(json_object_get(e, "attempt")), (long)i + 1);
        EXPECT_TRUE(strstr(json_string_value(json_object_get(e, "reason")), "SIGSEGV") != NULL);
    }
    json_decref(log);
    json_t *doc = lo_jobdoc_status(&row, 0);
    EXPECT_INT_EQ(json_array_size(json_object_get(doc, "attemptLog")), 3);
    EXPECT_INT_EQ(json_integer_value(json_object_get(doc, "attempts")), 3);
    json_decref(doc);
    EXPECT_STR_EQ(status_of(ok, &row), "successful"); /* the queue went on between the attempts */
    EXPECT_INT_EQ(row.attempts, 1);
    lo_pool_destroy(p);
}

/* VmHWM (peak resident set) of this process [kB]. */
static long vm_hwm_kb(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "VmHWM:", 6)) kb = strtol(line + 6, NULL, 10);
    if (f) fclose(f);
    return kb;
}

/* issue 16 item 1: a 64 MiB result goes from the worker to a file and never through the
 * supervisor's memory: this process (the daemon's side of the pool) does not grow with it; the
 * result, its renderings and a job that references it are served from files */
static void test_big_result_through_files(void)
{
    max_result = 256L << 20;
    /* the jobs' wall limit as long as the liveness bounds below (60 s killed the referencing
     * job, which loads the 64 MiB result, under ASan beside the parallel suite) */
    lo_pool *p = make_pool(1, 300, 0);
    max_result = 1 << 20;
    ASSERT_TRUE(p);
    char big[LO_JOB_ID_MAX], ref[LO_JOB_ID_MAX], small[LO_JOB_ID_MAX];
    long hwm0 = vm_hwm_kb();
    /* 64 MiB where the memory figures are checked; under AddressSanitizer (no figures) 8 MiB,
     * which exercises the same file path without the sanitizer's cost on 64 MiB strings */
    const int pad_mb = LO_TEST_RLIMIT ? 64 : 8;
    char big_inputs[64];
    snprintf(big_inputs, sizeof big_inputs, "{\"steps\": 1, \"pad_mb\": %d}", pad_mb);
    submit(big_inputs, big);
    lo_pool_kick(p);
    /* (300 s: a liveness bound, not the oracle; writing and re-reading 64 MiB under ASan beside
     * a parallel suite took over 60 s) */
    ASSERT_TRUE(wait_final(big, 300) >= 0);
    long hwm1 = vm_hwm_kb();
    lo_job_row row;
    EXPECT_STR_EQ(status_of(big, &row), "successful");
    fprintf(stderr, "  VmHWM %ld kB -> %ld kB with a %d MiB result\n", hwm0, hwm1, pad_mb);
    /* (not under AddressSanitizer: its shadow memory and quarantine are not this program's) */
    if (LO_TEST_RLIMIT) EXPECT_RANGE(hwm1 - hwm0, 0, 16 * 1024); /* the old pipe buffer: 128 MiB */
    int fd = -1;
    long long bytes = 0;
    ASSERT_INT_EQ(lo_store_result_open(st, big, "json", &fd, &bytes, NULL), 0);
    EXPECT_RANGE((double)bytes, pad_mb * 1048576.0, (pad_mb + 1) * 1048576.0);
    char head[64] = "";
    EXPECT_TRUE(read(fd, head, 20) == 20);
    close(fd);
    EXPECT_TRUE(!strncmp(head, "{\"format\":", 10));
    ASSERT_INT_EQ(lo_store_result_open(st, big, "csv", &fd, &bytes, NULL), 0);
    char csv[32] = "";
    EXPECT_TRUE(read(fd, csv, 5) == 5);
    close(fd);
    EXPECT_TRUE(!strncmp(csv, "time,", 5));
    /* a job referencing it: the child loads the file itself */
    char inputs[200];
    snprintf(inputs, sizeof inputs, "{\"steps\": 1, \"warm_start\": {\"job\": \"%s\"}}", big);
    submit(inputs, ref);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(ref, 300) >= 0);
    EXPECT_STR_EQ(status_of(ref, NULL), "successful");
    long hwm2 = vm_hwm_kb(); /* before this test reads the result into its own memory */
    if (LO_TEST_RLIMIT) EXPECT_RANGE(hwm2 - hwm0, 0, 16 * 1024);
    char *text = NULL;
    ASSERT_INT_EQ(lo_store_result(st, ref, &text, NULL), 0);
    json_t *r = json_loads(text, 0, NULL);
    free(text);
    EXPECT_INT_EQ(json_string_length(json_object_get(json_object_get(r, "warm"), "pad")),
                  (long)pad_mb << 20);
    json_decref(r);
    /* over max_result_bytes: failed, no result, no files left behind */
    submit("{\"steps\": 1, \"pad_mb\": 2}", small);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(small, 60) >= 0);
    lo_pool_destroy(p);
    p = make_pool(1, 60, 0); /* max_result_bytes 1 MiB */
    ASSERT_TRUE(p);
    submit("{\"steps\": 1, \"pad_mb\": 2}", small);
    lo_pool_kick(p);
    ASSERT_TRUE(wait_final(small, 60) >= 0);
    EXPECT_STR_EQ(status_of(small, &row), "failed");
    EXPECT_TRUE(strstr(row.message, "max_result_bytes") != NULL);
    EXPECT_INT_EQ(row.has_result, 0);
    char cmd[PATH_MAX + 64];
    snprintf(cmd, sizeof cmd, "ls -a '%s' | grep -c '^\\.[0-9a-f]' > /dev/null",
             lo_store_results_dir(st));
    EXPECT_TRUE(system(cmd) != 0); /* no part file left */
    lo_pool_destroy(p);
}

int main(void)
{
    lo_log_set_level("error");
    pthread_atfork(gate_lock, gate_unlock, gate_unlock);
    lo_store_open(":memory:", &st, NULL);
    ev = lo_events_create();
    me = lo_metrics_create();
    TEST_RUN(test_two_at_once_third_waits);
    TEST_RUN(test_crash_memory_wall);
    TEST_RUN(test_crash_bounded_retries);
    TEST_RUN(test_big_result_through_files);
    TEST_RUN(test_cancel_events_resolve);
    TEST_RUN(test_shutdown_requeues);
    lo_events_destroy(ev);
    lo_metrics_destroy(me);
    lo_store_close(st);
    return TEST_DONE();
}
