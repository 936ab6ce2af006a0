/*
 * settings.c: the settings table of landoptd and the loaders that read it from flags, the
 * environment and a config file. Every value passes the same parser and range check whatever its
 * source, so a bad LANDOPT_WORKERS and a bad --workers fail with the same sentence. Units are in
 * the table (seconds, bytes, MiB); a limit of the table is a hard limit of the daemon
 * (STYLE.md: every input from outside has one).
 */
#include "settings.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "runner.h" /* LO_LIMIT_*: the defaults of the job limits, shared with the CLI */

#define OFF(f) offsetof(lo_settings, f)
#define SZ(f)  sizeof(((lo_settings *)0)->f)
#define S(n, d, text)                                                                              \
    {                                                                                              \
        .name = #n, .type = LO_OPT_STR, .offset = OFF(n), .size = SZ(n), .def_str = d, .unit = "", \
        .doc = text                                                                                \
    }
#define NUM(n, t, d, lo, hi, u, text)                                                              \
    {                                                                                              \
        .name = #n, .type = t, .offset = OFF(n), .def = d, .min = lo, .max = hi, .unit = u,        \
        .doc = text                                                                                \
    }
#define I(n, d, lo, hi, u, doc) NUM(n, LO_OPT_INT, d, lo, hi, u, doc)
#define L(n, d, lo, hi, u, doc) NUM(n, LO_OPT_LONG, d, lo, hi, u, doc)
#define D(n, d, lo, hi, u, doc) NUM(n, LO_OPT_DOUBLE, d, lo, hi, u, doc)

static const lo_option lo_settings_defs[] = {
    S(host, "127.0.0.1", "Listen address (IPv4). A non-loopback address needs a tokens file."),
    I(port, 8080, 1, 65535, "", "Listen port."),
    S(data, "./landopt-data", "Data directory; holds the SQLite job store landopt.db."),
    I(workers, 2, 1, 64, "processes", "Worker processes: solves at once."),
    S(model, "", "Model file (JSON) loaded once at start; empty for the built-in model."),
    S(tokens, "",
      "Tokens file: lines 'TOKEN OWNER ROLE' (role user|admin). Empty: no auth, loopback only."),
    S(cors_origins, "", "Comma-separated origins allowed by CORS, or '*'; empty: no CORS headers."),
    S(dashboard, "", "Directory of the dashboard files served at /; empty: the built copy."),
    S(log_level, "info", "Lowest log level written: debug, info, warn or error."),
    L(max_body_bytes, 8388608, 1024, 1073741824, "bytes", "Largest request body."),
    I(max_json_depth, 32, 2, 1000, "levels", "Deepest nesting of a job document."),
    L(max_array_len, 200000, 1, 100000000, "elements", "Longest JSON array in a job."),
    I(max_nodes, LO_LIMIT_NODES, 2, 100000, "nodes", "Grid nodes per solve."),
    I(max_iter, LO_LIMIT_ITER, 1, 1000000, "iterations", "IPOPT iterations per solve."),
    D(max_wall_s, LO_LIMIT_WALL_S, 0.1, 604800, "s",
      "Wall time per job; then cancel, then SIGKILL."),
    I(max_samples, LO_LIMIT_SAMPLES, 2, 100000000, "samples", "Samples per tracking signal."),
    I(max_sweep, LO_LIMIT_SWEEP, 1, 10000, "weights", "Weights in one sweep job."),
    L(max_content_bytes, LO_LIMIT_CONTENT_BYTES, 0, 1073741824, "bytes",
      "Inline tracking-file content."),
    L(job_memory_mb, 4096, 0, 1048576, "MiB",
      "Address space a solve may add to the daemon's (RLIMIT_AS); 0: none, else at least 256 "
      "(OpenBLAS alone reserves 128 MiB and spins when it cannot)."),
    I(job_nice, 10, 0, 19, "",
      "Niceness of a solve, so HTTP requests stay fast while every worker solves."),
    I(max_queued_per_owner, 100, 1, 1000000, "jobs",
      "Queued (accepted) jobs per owner; more get 429."),
    D(retention_s, 2592000, 1, 3153600000.0, "s", "Results kept for; then 410 Gone."),
    I(conn_timeout_s, 30, 1, 3600, "s", "Idle HTTP connection timeout."),
    I(max_connections, 2048, 1, 100000, "connections", "HTTP connections at once."),
    I(max_connections_per_ip, 1536, 1, 100000, "connections",
      "HTTP connections per client address (every local client shares 127.0.0.1)."),
    D(sse_heartbeat_s, 10, 0.05, 3600, "s", "Event-stream heartbeat interval."),
    D(kill_grace_s, 5, 0, 3600, "s", "After a cancel or timeout, SIGKILL the solve after."),
    D(shutdown_grace_s, 30, 0, 86400, "s", "On SIGTERM, running solves may finish within."),
    D(progress_store_s, 1, 0, 3600, "s", "Progress written to the store at most every."),
    L(max_result_bytes, 268435456, 1024, 4294967296.0, "bytes", "Largest result of a worker."),
    S(executor, "local",
      "Where jobs run: local (worker processes of this daemon) or slurm (one sbatch job per "
      "landoptd job; the slurm_* settings)."),
    S(slurm_dir, "",
      "Slurm: directory that this host and every node see at the same path (job documents, "
      "progress lines, results); required with executor = slurm."),
    S(slurm_landopt, "landopt", "Slurm: the landopt binary as the nodes run it (path or name)."),
    S(slurm_partition, "", "Slurm: sbatch --partition; empty: the cluster's default."),
    S(slurm_account, "", "Slurm: sbatch --account; empty: none."),
    S(slurm_qos, "", "Slurm: sbatch --qos; empty: none."),
    S(slurm_sbatch_options, "",
      "Slurm: more sbatch options, space-separated (e.g. '--constraint=avx2 --nice=10')."),
    S(slurm_bin, "", "Slurm: directory of sbatch, squeue and scancel; empty: PATH."),
    I(slurm_max_jobs, 64, 1, 100000, "jobs", "Slurm: landoptd's jobs in Slurm at once."),
    I(slurm_cpus, 1, 1, 1024, "CPUs", "Slurm: sbatch --cpus-per-task of a job."),
    D(slurm_poll_s, 2, 0.05, 600, "s", "Slurm: squeue and the shared files are read every."),
    D(slurm_result_grace_s, 30, 0, 3600, "s",
      "Slurm: after Slurm ends a job, its result file may take this long to appear (NFS)."),
    I(max_attempts, 3, 1, 10, "attempts",
      "Starts of a job whose attempt is lost (its worker killed by a signal, or the daemon gone "
      "while it ran); then it fails with the reasons in its attempt log."),
    D(header_timeout_s, 10, 0.1, 3600, "s",
      "A request's headers must be complete within this after the connection opened or the "
      "previous response; then the connection is closed (slow-header clients)."),
    D(body_timeout_s, 60, 0.1, 86400, "s",
      "A request's body must be complete within this after its headers (slow-body clients)."),
    I(http_threads, 4, 1, 64, "threads",
      "HTTP event-loop threads; connections (and event streams) do not hold a thread."),
    I(max_streams, 1024, 1, 100000, "streams", "Event streams open at once; more get 429."),
    D(progress_event_s, 0.1, 0, 3600, "s",
      "Progress events of a job to its event streams at most every (the store: progress_store_s)."),
};

#define NDEFS ((int)(sizeof lo_settings_defs / sizeof lo_settings_defs[0]))

const lo_option *lo_settings_table(size_t *count)
{
    if (count) *count = (size_t)NDEFS;
    return lo_settings_defs;
}

void lo_settings_defaults(lo_settings *s)
{
    memset(s, 0, sizeof *s);
    lo_option_defaults(lo_settings_defs, NDEFS, s);
}

int lo_settings_set(lo_settings *s, const char *name, const char *value, lo_error *err)
{
    const lo_option *d = lo_option_find(lo_settings_defs, NDEFS, NULL, name);
    if (!d)
        return lo_error_set(err, LO_ENOTFOUND, name,
                            "unknown setting '%s'; see landoptd --help for the list", name);
    return lo_option_set_text(d, s, value, d->name, err);
}

/* LANDOPT_<NAME> of a row */
static const char *env_name(const lo_option *d, char *env, size_t size)
{
    size_t k = (size_t)snprintf(env, size, "LANDOPT_");
    for (const char *c = d->name; *c && k + 1 < size; c++)
        env[k++] = (char)toupper((unsigned char)*c);
    env[k] = 0;
    return env;
}

/* "<where>: <err's sentence>": where the value came from (a config-file line, a variable) */
static void prefix_error(lo_error *err, const char *where)
{
    if (!err) return;
    char tmp[LO_ERROR_TEXT_MAX];
    memcpy(tmp, err->text, sizeof tmp);
    size_t w = strnlen(where, 200), t = strnlen(tmp, sizeof tmp - 1);
    if (w + 2 + t >= sizeof err->text) t = sizeof err->text - w - 3;
    memcpy(err->text, where, w);
    memcpy(err->text + w, ": ", 2);
    memcpy(err->text + w + 2, tmp, t);
    err->text[w + 2 + t] = 0;
}

static char *trim(char *t)
{
    while (isspace((unsigned char)*t))
        t++;
    size_t n = strlen(t);
    while (n && isspace((unsigned char)t[n - 1]))
        t[--n] = 0;
    return t;
}

int lo_settings_load_file(lo_settings *s, const char *path, lo_error *err)
{
    FILE *f = fopen(path, "r");
    if (!f) return lo_error_set(err, LO_EIO, "", "cannot open config file %s", path);
    char line[2 * LO_SETTING_STR_MAX];
    int lineno = 0, rc = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char *t = trim(line);
        if (!*t || *t == '#') continue;
        char *eq = strchr(t, '=');
        if (!eq) {
            rc = lo_error_set(err, LO_EINVAL, "", "%s:%d: expected 'name = value'", path, lineno);
            break;
        }
        *eq = 0;
        char *name = trim(t), *value = trim(eq + 1);
        size_t vn = strlen(value);
        if (vn >= 2 && value[0] == '"' && value[vn - 1] == '"') {
            value[vn - 1] = 0;
            value++;
        }
        if ((rc = lo_settings_set(s, name, value, err)) != 0) {
            char where[LO_SETTING_STR_MAX + 16];
            snprintf(where, sizeof where, "%s:%d", path, lineno);
            prefix_error(err, where);
            break;
        }
    }
    fclose(f);
    return rc;
}

int lo_settings_load_env(lo_settings *s, lo_error *err)
{
    for (const lo_option *d = lo_settings_defs; d < lo_settings_defs + NDEFS; d++) {
        char env[80];
        const char *v = getenv(env_name(d, env, sizeof env));
        if (!v) continue;
        int rc = lo_option_set_text(d, s, v, d->name, err);
        if (rc) {
            prefix_error(err, env);
            return rc;
        }
    }
    return 0;
}

int lo_settings_load(lo_settings *s, int argc, char **argv, int *help, lo_error *err)
{
    *help = 0;
    lo_settings_defaults(s);
    const char *config = getenv("LANDOPT_CONFIG");
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            *help = 1;
            return 0;
        }
        if (!strcmp(argv[i], "--config") && i + 1 < argc)
            config = argv[i + 1];
        else if (!strncmp(argv[i], "--config=", 9))
            config = argv[i] + 9;
    }
    int rc;
    if (config && *config && (rc = lo_settings_load_file(s, config, err)) != 0) return rc;
    if ((rc = lo_settings_load_env(s, err)) != 0) return rc;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strncmp(a, "--", 2) != 0)
            return lo_error_set(err, LO_EINVAL, "", "unexpected argument '%s'", a);
        char name[128];
        const char *value;
        const char *eq = strchr(a, '=');
        if (eq) {
            snprintf(name, sizeof name, "%.*s", (int)(eq - a - 2), a + 2);
            value = eq + 1;
        } else {
            snprintf(name, sizeof name, "%s", a + 2);
            if (i + 1 >= argc) return lo_error_set(err, LO_EINVAL, "", "flag %s needs a value", a);
            value = argv[++i];
        }
        if (!strcmp(name, "config")) continue;
        if ((rc = lo_settings_set(s, name, value, err)) != 0) return rc;
    }
    return 0;
}

void lo_settings_help(FILE *out, const char *prog)
{
    fprintf(out,
            "Usage: %s [--config FILE] [--NAME VALUE]...\n\n"
            "landoptd, the landopt job service (HTTP API after OGC API - Processes; see /api).\n"
            "Starts with no configuration at all: http://127.0.0.1:8080, data in ./landopt-data,\n"
            "2 worker processes, no authentication (loopback only).\n\n"
            "Every setting is a flag --NAME VALUE (or --NAME=VALUE; '-' or '_' in names), an\n"
            "environment variable"
            " LANDOPT_NAME and a line 'name = value' of the config file given by --config\n"
            "FILE or LANDOPT_CONFIG ('#' comments, values may be double-quoted). Flags override\n"
            "the environment, which overrides the file, which overrides the defaults.\n\n"
            "Settings:\n",
            prog);
    for (const lo_option *d = lo_settings_defs; d < lo_settings_defs + NDEFS; d++) {
        char env[80], def[LO_SETTING_STR_MAX + 8];
        env_name(d, env, sizeof env);
        lo_option_default_text(d, d->def, def, sizeof def);
        char flag[64];
        size_t f = 0;
        for (const char *c = d->name; *c && f + 1 < sizeof flag; c++)
            flag[f++] = *c == '_' ? '-' : *c;
        flag[f] = 0;
        fprintf(out, "  --%-24s %s\n", flag, d->doc);
        if (d->type == LO_OPT_STR)
            fprintf(out, "  %-26s env %s, default \"%s\"\n", "", env, def);
        else
            fprintf(out, "  %-26s env %s, default %s, range %.15g..%.15g%s%s\n", "", env, def,
                    d->min, d->max, *d->unit ? " " : "", d->unit);
    }
    fprintf(out, "\nSignals: SIGTERM/SIGINT stop accepting, let running solves finish within\n"
                 "shutdown_grace_s, re-queue the rest and exit 0.\n"
                 "Logs: one JSON object per line on stderr.\n");
}
