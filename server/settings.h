/*
 * settings.h: every knob of landoptd in one flat struct, and the one table that drives the
 * command-line flags, the LANDOPT_* environment variables, the config file, range checks and
 * `landoptd --help` (Redis static_configs[] style: no second list to keep in step).
 *
 * Precedence, lowest first: the defaults in the table, the config file (`--config FILE` or
 * LANDOPT_CONFIG), the environment (LANDOPT_<NAME> with the name upper-cased), the flags
 * (`--name VALUE` or `--name=VALUE`, underscores or dashes). The config file holds
 * `name = value` lines; `#` starts a comment; values may be double-quoted.
 */
#ifndef LO_SETTINGS_H
#define LO_SETTINGS_H

#include <stddef.h>
#include <stdio.h>

#include "lo_error.h"
#include "lo_option.h"

#define LO_SETTING_STR_MAX 1024

typedef struct lo_settings {
    char host[LO_SETTING_STR_MAX];         /* listen address (IPv4 literal) */
    int port;                              /* listen port */
    char data[LO_SETTING_STR_MAX];         /* data directory: the SQLite store */
    int workers;                           /* solves at once (worker processes) */
    char model[LO_SETTING_STR_MAX];        /* model file ("" = built-in defaults) */
    char tokens[LO_SETTING_STR_MAX];       /* tokens file ("" = no auth, loopback only) */
    char cors_origins[LO_SETTING_STR_MAX]; /* comma-separated allowed origins, or "*" */
    char dashboard[LO_SETTING_STR_MAX];    /* directory of the dashboard files ("" = built copy) */
    char log_level[16];                    /* debug | info | warn | error */
    long max_body_bytes;                   /* request body [bytes] */
    int max_json_depth;                    /* nesting of a job document */
    long max_array_len;                    /* elements of any JSON array in a job */
    int max_nodes;                         /* grid nodes per solve */
    int max_iter;                          /* IPOPT iterations per solve */
    double max_wall_s;                     /* wall time per job [s] */
    int max_samples;                       /* samples per tracking signal */
    int max_sweep;                         /* weights in a sweep */
    long max_content_bytes;                /* inline tracking-file content [bytes] */
    long job_memory_mb;                    /* address space per solve (RLIMIT_AS) [MiB], 0 = none */
    int job_nice;                          /* scheduling niceness of a solve (0..19) */
    int max_queued_per_owner;              /* accepted, not yet running jobs per owner */
    double retention_s;                    /* results kept for [s] */
    int conn_timeout_s;                    /* idle HTTP connection timeout [s] */
    int max_connections;                   /* HTTP connections at once */
    int max_connections_per_ip;            /* HTTP connections per client address */
    double sse_heartbeat_s;                /* SSE comment line interval [s] */
    double kill_grace_s;                   /* after a cancel or timeout, SIGKILL after [s] */
    double shutdown_grace_s;               /* on SIGTERM, running solves may finish within [s] */
    double progress_store_s;               /* progress written to the store at most every [s] */
    long max_result_bytes;                 /* result document from a worker [bytes] */
    /* the executor (server/executor.h) and the Slurm executor's settings (executor_slurm.h) */
    char executor[16];                             /* local | slurm */
    char slurm_dir[LO_SETTING_STR_MAX];            /* directory shared by landoptd and the nodes */
    char slurm_landopt[LO_SETTING_STR_MAX];        /* the landopt binary, as the nodes see it */
    char slurm_partition[128];                     /* sbatch --partition ("" = the default) */
    char slurm_account[128];                       /* sbatch --account ("" = none) */
    char slurm_qos[128];                           /* sbatch --qos ("" = none) */
    char slurm_sbatch_options[LO_SETTING_STR_MAX]; /* more sbatch options, space-separated */
    char slurm_bin[LO_SETTING_STR_MAX]; /* directory of sbatch/squeue/scancel ("" = PATH) */
    int slurm_max_jobs;                 /* landoptd's jobs in Slurm at once */
    int slurm_cpus;                     /* --cpus-per-task of a job */
    double slurm_poll_s;                /* squeue and the shared files read every [s] */
    double slurm_result_grace_s;        /* a job Slurm ended may leave its result within [s] */
    int max_attempts;                      /* starts of a job whose attempts are lost */
    double header_timeout_s;               /* request headers complete within [s] */
    double body_timeout_s;                 /* request body complete within [s] of its headers */
    int http_threads;                      /* HTTP event-loop threads */
    int max_streams;                       /* event streams open at once */
    double progress_event_s;               /* progress events per job at most every [s] */
} lo_settings;

/* The table (static: one lo_option row per field of lo_settings) and its length. */
const lo_option *lo_settings_table(size_t *count);

/* Fills s with the table's defaults. */
void lo_settings_defaults(lo_settings *s);

/* Sets one setting from text (name with '_' or '-'), range-checked. LO_ENOTFOUND for an unknown
 * name, LO_EINVAL for a bad value; err says which and what is allowed. */
int lo_settings_set(lo_settings *s, const char *name, const char *value, lo_error *err);

/* Reads a `name = value` file. */
int lo_settings_load_file(lo_settings *s, const char *path, lo_error *err);

/* Applies LANDOPT_<NAME> environment variables. */
int lo_settings_load_env(lo_settings *s, lo_error *err);

/* The whole chain: defaults, config file, environment, flags (argv[1..]). *help is set when
 * --help/-h was given (then nothing else is checked). */
int lo_settings_load(lo_settings *s, int argc, char **argv, int *help, lo_error *err);

/* Writes the --help text generated from the table. */
void lo_settings_help(FILE *out, const char *prog);

#endif
