/*
 * cmd_remote.c: `landopt submit | status | results | cancel | list | summary`, the CLI's client
 * of landoptd's HTTP API (OGC API - Processes style, server/ and api/openapi.yaml); `wait` is in
 * cmd_wait.c, what they all share (options, requests, exit codes) in remote.c, the comparison
 * table of `summary` in summary.c.
 *
 *   submit JOB.json | --reference   POST /processes/{process}/execution {"inputs": {...}}
 *   status JOB                      GET /jobs/{id}
 *   wait JOB                        GET /jobs/{id}/events (Server-Sent Events), polling
 *                                   GET /jobs/{id} when the stream is refused or breaks; an
 *                                   unreachable daemon (a restart) is retried for --reconnect
 *                                   seconds and the stream resumed with Last-Event-ID
 *   results JOB [--format F]        GET /jobs/{id}/results[?format=csv|sto|controls|mot|derived]
 *   cancel JOB                      DELETE /jobs/{id}
 *   list [--status S]               GET /jobs?status=S&limit=N
 *   summary JOB                     GET /jobs/{id}/results: the comparison table (peak ACL
 *                                   force of both knees, snow force, RMSD) per solve
 *   summary FILE [FILE ...]         the same table for result files on disk (no daemon)
 *
 * The daemon is --url or $LANDOPT_URL (default http://127.0.0.1:8080), the bearer token --token
 * or $LANDOPT_TOKEN. Exit codes (cli.h) are what CI pipelines branch on: 0 success; 1 the job
 * failed, or finished with a result whose status is not optimal/acceptable (resultStatus in the
 * status document), or `wait` gave up at --timeout; 3 the daemon rejected the job or id
 * (400/404/409/413/422); 4 the job was cancelled (dismissed); 5 the daemon could not be reached; 6
 * the token was refused (401/403); 7 anything else. Errors are printed from the daemon's
 * problem+json document (title, detail, and the JSON pointer to the offending field).
 *
 * Output: human text by default; with --json exactly one JSON document on stdout (the status
 * document, the job list, ...) so scripts can pipe it to jq. `wait` draws a progress bar on
 * stderr when stderr is a terminal, and plain progress lines otherwise.
 */
#include "cli.h"
#include "file.h"
#include "remote.h"
#include "result.h"
#include "summary.h"
#include "tracking.h"

#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define REMOTE_MAX_JOB_BYTES (64L * 1024 * 1024) /* job or tracking file read limit [bytes] */

/* ---- submit ---------------------------------------------------------------------------- */

/* The file at path ("-": stdin) through the one capped reader (api/file.h); NULL with the
 * reason printed. */
static char *read_input(const char *path, size_t *len)
{
    char *text = NULL;
    lo_error err;
    lo_error_clear(&err);
    if (lo_file_read(path, REMOTE_MAX_JOB_BYTES, NULL, &text, len, &err))
        fprintf(stderr, "landopt submit: %s\n", err.text);
    return text;
}

static void submit_help(void *ctx, FILE *out)
{
    (void)ctx;
    fputs(
        "usage: landopt submit [JOB.json | -] [options]\n"
        "Sends a job to the daemon and prints its job id (with --json, the status document).\n"
        "  JOB.json         a job document {\"process\": ..., \"inputs\": {...}} (api/FORMATS.md)\n"
        "  --reference      the bundled reference study: process study, tracking\n"
        "                   {\"reference\": \"reference_landing\"}, the job's solver defaults\n"
        "  --process ID     track | minimize_acl | study | sweep | selftest (default: the\n"
        "                   file's \"process\", else study with --reference, else track)\n"
        "  --tracking FILE  use FILE (.csv, .mot, .sto or .json) as the tracking data\n"
        "  --nodes N        override inputs.grid.nodes\n"
        "  --wait           wait for the job to finish (as `landopt wait`) and exit with its\n"
        "                   outcome\n"
        "  --quiet          with --wait: no progress output, only the final status\n",
        out);
}

enum {
    KEY_REFERENCE = 256,
    KEY_WAIT,
    KEY_PROCESS,
    KEY_TRACKING,
    KEY_NODES,
    KEY_FORMAT,
    KEY_STATUS,
    KEY_LIMIT,
    KEY_OFFSET
};

typedef struct submit_args {
    const char *process, *tracking;
    int reference, wait, nodes, quiet;
} submit_args;

static int on_submit_opt(void *ctx, int key, const char *v)
{
    submit_args *a = ctx;
    long n;
    switch (key) {
    case KEY_REFERENCE:
        a->reference = 1;
        break;
    case KEY_WAIT:
        a->wait = 1;
        break;
    case 'q':
        a->quiet = 1;
        break;
    case KEY_PROCESS:
        a->process = v;
        break;
    case KEY_TRACKING:
        a->tracking = v;
        break;
    case KEY_NODES:
        if (lo_cli_parse_long(v, 2, 100000, &n)) {
            fprintf(stderr, "landopt submit: --nodes needs an integer >= 2\n");
            return -1;
        }
        a->nodes = (int)n;
        break;
    }
    return 0;
}

int lo_cmd_submit(int argc, char **argv)
{
    static const lo_cli_opt opts[] = {{"reference", KEY_REFERENCE, 0},
                                      {"wait", KEY_WAIT, 0},
                                      {"quiet", 'q', 0},
                                      {"process", KEY_PROCESS, 1},
                                      {"tracking", KEY_TRACKING, 1},
                                      {"nodes", KEY_NODES, 1},
                                      {NULL, 0, 0}};
    lo_remote_opts o = {0};
    submit_args sa = {0};
    const char *file = NULL;
    int npos = 0;
    int code =
        lo_remote_args(argc, argv, opts, on_submit_opt, &sa, submit_help, &file, 1, &npos, &o);
    if (code >= 0) return code;
    const char *process = sa.process, *tracking = sa.tracking;
    int reference = sa.reference, wait = sa.wait, nodes = sa.nodes, quiet = sa.quiet;
    if (!file && !reference && !tracking && !(process && !strcmp(process, "selftest"))) {
        fprintf(stderr, "landopt submit: give a job file, --tracking FILE or --reference\n");
        submit_help(NULL, stderr);
        fputs(lo_remote_common_help, stderr);
        return LO_EXIT_USAGE;
    }
    lo_http_client c;
    if ((code = lo_remote_client(&o, &c))) return code;

    json_t *doc = NULL;
    if (file) {
        size_t len;
        char *text = read_input(file, &len);
        if (!text) return LO_EXIT_INVALID;
        json_error_t je;
        doc = json_loadb(text, len, 0, &je);
        free(text);
        if (!json_is_object(doc)) {
            fprintf(stderr, "landopt submit: %s:%d:%d: not a JSON object: %s\n", file, je.line,
                    je.column, je.text);
            json_decref(doc);
            return LO_EXIT_INVALID;
        }
    } else {
        doc = json_object();
    }
    json_t *inputs = json_object_get(doc, "inputs");
    if (!inputs) {
        inputs = json_object();
        json_object_set_new(doc, "inputs", inputs);
    }
    if (!json_is_object(inputs)) {
        fprintf(stderr, "landopt submit: /inputs must be an object\n");
        json_decref(doc);
        return LO_EXIT_INVALID;
    }
    if (!process) process = lo_remote_str(doc, "process", NULL);
    if (!process) process = reference ? "study" : "track";
    char proc[128];
    snprintf(proc, sizeof proc, "%s", process);
    if (reference) {
        json_t *t = json_object();
        json_object_set_new(t, "reference", json_string("reference_landing"));
        json_object_set_new(inputs, "tracking", t);
        /* the reference landing's own noise levels as the sigma_i (as `landopt study` uses
         * them), where the job file gives none: the daemon reads its bundled copy */
        if (!json_object_get(inputs, "sigma"))
            json_object_set_new(inputs, "sigma",
                                json_pack("{s:s}", "reference", "reference_landing"));
    }
    if (tracking && !lo_tracking_format_of_path(tracking)) {
        fprintf(stderr,
                "landopt submit: --tracking %s: the file name must end in .csv, .mot, .sto or "
                ".json (the format is taken from it; api/FORMATS.md, \"Tracking data\")\n",
                tracking);
        json_decref(doc);
        return LO_EXIT_INVALID;
    }
    if (tracking) {
        size_t len;
        char *text = read_input(tracking, &len);
        if (!text) {
            json_decref(doc);
            return LO_EXIT_INVALID;
        }
        json_t *t = json_object();
        json_object_set_new(t, "format", json_string(lo_tracking_format_of_path(tracking)));
        json_t *content = json_stringn(text, len);
        free(text);
        if (!content) {
            fprintf(stderr, "landopt submit: %s is not UTF-8 text\n", tracking);
            json_decref(t);
            json_decref(doc);
            return LO_EXIT_INVALID;
        }
        json_object_set_new(t, "content", content);
        json_object_set_new(inputs, "tracking", t);
    }
    if (nodes) {
        json_t *g = json_object_get(inputs, "grid");
        if (!json_is_object(g)) {
            g = json_object();
            json_object_set_new(inputs, "grid", g);
        }
        json_object_set_new(g, "nodes", json_integer(nodes));
    }
    json_t *body = json_object();
    json_object_set(body, "inputs", inputs);
    char *text = json_dumps(body, JSON_COMPACT);
    json_decref(body);
    json_decref(doc);
    if (!text) return LO_EXIT_INTERNAL;

    char esc[256], path[400];
    if (lo_http_escape(proc, esc, sizeof esc)) {
        free(text);
        return LO_EXIT_USAGE;
    }
    snprintf(path, sizeof path, "/processes/%s/execution", esc);
    lo_http_response r;
    code = lo_remote_call(&c, "POST", path, text, "application/json", "submit", &r);
    free(text);
    if (code) {
        lo_http_response_cleanup(&r);
        return code;
    }
    json_t *st = json_loadb(r.body, r.len, 0, NULL);
    char job[256] = "";
    const char *id = lo_remote_str(st, "jobID", NULL);
    if (id) {
        snprintf(job, sizeof job, "%.255s", id);
    } else if (r.location[0]) { /* .../jobs/{id} */
        const char *slash = strrchr(r.location, '/');
        snprintf(job, sizeof job, "%.255s", slash ? slash + 1 : r.location);
    }
    lo_http_response_cleanup(&r);
    if (!job[0]) {
        fprintf(stderr, "landopt submit: the daemon answered %ld without a job id\n", r.status);
        json_decref(st);
        return LO_EXIT_INTERNAL;
    }
    if (wait) {
        fprintf(stderr, "submitted %s (process %s)\n", job, proc);
        json_decref(st);
        return lo_cmd_wait_job(&c, job, 0, o.json, quiet);
    }
    if (o.json && st)
        lo_remote_print_json(st);
    else
        printf("%s\n", job);
    json_decref(st);
    return LO_EXIT_OK;
}

/* ---- status ---------------------------------------------------------------------------- */

int lo_cmd_status(int argc, char **argv)
{
    lo_remote_opts o = {0};
    const char *job = NULL;
    int code = lo_remote_job_args(
        argc, argv, "Prints the job's status document (exit 0 when the daemon answered).", &o,
        &job);
    if (code >= 0) return code;
    lo_http_client c;
    char path[700];
    code = lo_remote_open_job(&o, job, "", &c, path, sizeof path);
    if (code) return code;
    json_t *st = NULL;
    if ((code = lo_remote_get_json(&c, path, "status", 0, &st))) return code;
    if (o.json) {
        lo_remote_print_json(st);
    } else {
        lo_remote_print_status_line(st, stdout);
        const char *keys[] = {"created", "started", "finished", "updated"};
        for (int i = 0; i < 4; i++) {
            const char *v = lo_remote_str(st, keys[i], NULL);
            if (v) printf("  %-9s %s\n", keys[i], v);
        }
    }
    json_decref(st);
    return LO_EXIT_OK;
}

/* ---- wait ------------------------------------------------------------------------------ */
/* ---- results --------------------------------------------------------------------------- */

/* GET /jobs/{job}/results[?format=] into outfile (NULL: stdout). Returns an exit code. */
static int results_fetch(const lo_http_client *c, const char *job, const char *format,
                         const char *outfile)
{
    char path[760], suffix[40];
    snprintf(suffix, sizeof suffix, "/results%s%s", strcmp(format, "json") ? "?format=" : "",
             strcmp(format, "json") ? format : "");
    int code;
    if ((code = lo_remote_job_path(job, suffix, path, sizeof path))) return code;
    lo_http_response r;
    if ((code = lo_remote_call(c, "GET", path, NULL, NULL, "results", &r))) {
        lo_http_response_cleanup(&r);
        return code;
    }
    FILE *f = outfile ? fopen(outfile, "wb") : stdout;
    if (!f) {
        fprintf(stderr, "landopt results: cannot write %s: %s\n", outfile, strerror(errno));
        lo_http_response_cleanup(&r);
        return LO_EXIT_INTERNAL;
    }
    size_t n = fwrite(r.body, 1, r.len, f);
    if (r.len && r.body[r.len - 1] != '\n' && !outfile) fputc('\n', f);
    int bad = n != r.len || (outfile ? fclose(f) : fflush(f));
    if (bad) {
        fprintf(stderr, "landopt results: writing %s failed\n", outfile ? outfile : "stdout");
        code = LO_EXIT_INTERNAL;
    } else if (outfile) {
        fprintf(stderr, "wrote %s (%zu bytes, %s)\n", outfile, r.len, format);
    }
    lo_http_response_cleanup(&r);
    return code;
}

static void results_help(void *ctx, FILE *out)
{
    (void)ctx;
    fputs("usage: landopt results JOB [--format F] [-o FILE] [options]\n"
          "Downloads the job's result (default: JSON to stdout). F: json, csv, sto (OpenSim\n"
          "states), controls, mot (motion in degrees), derived (loads, units in the\n"
          "labels), opensim (those four: -o BASE writes BASE.sto, BASE_controls.sto,\n"
          "BASE.mot, BASE_derived.sto). A study's OpenSim files are its last stage's.\n",
          out);
}

typedef struct results_args {
    const char *format, *outfile;
} results_args;

static int on_results_opt(void *ctx, int key, const char *v)
{
    results_args *a = ctx;
    if (key == KEY_FORMAT) a->format = v;
    if (key == 'o') a->outfile = v;
    return 0;
}

int lo_cmd_results(int argc, char **argv)
{
    static const lo_cli_opt opts[] = {{"format", KEY_FORMAT, 1}, {"output", 'o', 1}, {NULL, 0, 0}};
    lo_remote_opts o = {0};
    results_args ra = {"json", NULL};
    const char *job = NULL;
    int npos = 0;
    int code =
        lo_remote_args(argc, argv, opts, on_results_opt, &ra, results_help, &job, 1, &npos, &o);
    if (code >= 0) return code;
    const char *format = ra.format, *outfile = ra.outfile;
    if (!job) {
        fprintf(stderr, "usage: landopt results JOB [--format json|csv|sto|controls|mot|derived|"
                        "opensim] [-o FILE]\n");
        return LO_EXIT_USAGE;
    }
    int fmt = strcmp(format, "opensim") ? lo_result_format_parse(format) : -2;
    if (fmt == -1) {
        fprintf(stderr, "landopt results: --format is json, csv, sto (OpenSim states), controls, "
                        "mot, derived or opensim (the four OpenSim files)\n");
        return LO_EXIT_USAGE;
    }
    if (fmt == -2 && !outfile) {
        fprintf(stderr, "landopt results: --format opensim writes four files: give -o BASE "
                        "(BASE.sto, BASE_controls.sto, BASE.mot, BASE_derived.sto)\n");
        return LO_EXIT_USAGE;
    }
    lo_http_client c;
    if ((code = lo_remote_client(&o, &c))) return code;
    if (fmt != -2) return results_fetch(&c, job, format, outfile);
    /* the OpenSim set: BASE without a .sto/.mot ending, then each file's own ending */
    static const char *const names[4] = {"sto", "controls", "mot", "derived"};
    char base[600];
    snprintf(base, sizeof base, "%s", outfile);
    char *dot = strrchr(base, '.');
    if (dot && !strchr(dot, '/') && (!strcmp(dot, ".sto") || !strcmp(dot, ".mot"))) *dot = 0;
    for (int k = 0; k < 4 && !code; k++) {
        char path[700];
        snprintf(path, sizeof path, "%s%s", base,
                 lo_result_file_suffix(lo_result_format_parse(names[k])));
        code = results_fetch(&c, job, names[k], path);
    }
    return code;
}

/* ---- cancel ---------------------------------------------------------------------------- */

int lo_cmd_cancel(int argc, char **argv)
{
    lo_remote_opts o = {0};
    const char *job = NULL;
    int code = lo_remote_job_args(
        argc, argv, "Dismisses the job: a queued job is dropped, a running one is stopped.", &o,
        &job);
    if (code >= 0) return code;
    lo_http_client c;
    char path[700];
    code = lo_remote_open_job(&o, job, "", &c, path, sizeof path);
    if (code) return code;
    lo_http_response r;
    if ((code = lo_remote_call(&c, "DELETE", path, NULL, NULL, "cancel", &r))) {
        lo_http_response_cleanup(&r);
        return code;
    }
    json_t *st = json_loadb(r.body, r.len, 0, NULL);
    if (o.json && st)
        lo_remote_print_json(st);
    else if (st)
        lo_remote_print_status_line(st, stdout);
    else
        printf("%s dismissed\n", job);
    json_decref(st);
    lo_http_response_cleanup(&r);
    return LO_EXIT_OK;
}

/* ---- list ------------------------------------------------------------------------------ */

static void list_help(void *ctx, FILE *out)
{
    (void)ctx;
    fputs("usage: landopt list [--status S] [--limit N] [--offset N] [options]\n"
          "Lists jobs, newest first. S: accepted | running | successful | failed |\n"
          "dismissed.\n",
          out);
}

typedef struct list_args {
    const char *status;
    long limit, offset;
} list_args;

static int on_list_opt(void *ctx, int key, const char *v)
{
    list_args *a = ctx;
    if (key == KEY_STATUS) {
        a->status = v;
        return 0;
    }
    if (lo_cli_parse_long(v, 0, 100000, key == KEY_LIMIT ? &a->limit : &a->offset)) {
        fprintf(stderr, "landopt list: --%s needs a non-negative integer\n",
                key == KEY_LIMIT ? "limit" : "offset");
        return -1;
    }
    return 0;
}

int lo_cmd_list(int argc, char **argv)
{
    static const lo_cli_opt opts[] = {{"status", KEY_STATUS, 1},
                                      {"limit", KEY_LIMIT, 1},
                                      {"offset", KEY_OFFSET, 1},
                                      {NULL, 0, 0}};
    lo_remote_opts o = {0};
    list_args la = {NULL, 50, 0};
    int npos = 0;
    int code = lo_remote_args(argc, argv, opts, on_list_opt, &la, list_help, NULL, 0, &npos, &o);
    if (code >= 0) return code;
    const char *status = la.status;
    long limit = la.limit, offset = la.offset;
    lo_http_client c;
    if ((code = lo_remote_client(&o, &c))) return code;
    char path[400], esc[128] = "";
    if (status && lo_http_escape(status, esc, sizeof esc)) return LO_EXIT_USAGE;
    snprintf(path, sizeof path, "/jobs?limit=%ld&offset=%ld%s%s", limit, offset,
             status ? "&status=" : "", esc);
    json_t *doc = NULL;
    if ((code = lo_remote_get_json(&c, path, "list", 0, &doc))) return code;
    if (o.json) {
        lo_remote_print_json(doc);
    } else {
        json_t *jobs = json_is_array(doc) ? doc : json_object_get(doc, "jobs");
        size_t i;
        json_t *st;
        json_array_foreach(jobs, i, st)
        {
            lo_remote_print_status_line(st, stdout);
        }
        if (!json_array_size(jobs)) fprintf(stderr, "no jobs\n");
    }
    json_decref(doc);
    return LO_EXIT_OK;
}

/* ---- summary --------------------------------------------------------------------------- */

/* `landopt summary FILE [FILE ...]`: the same table for result files on disk (`landopt solve
 * -o`, the JSON files of `landopt study -o DIR`, results downloaded from the daemon), one column
 * per file, named by its file name. A single-solve result is summarised again with this build's
 * definitions (lo_result_summarize), so files written by an older landopt compare on today's;
 * a study's or sweep's stored summary.stages are printed as they are. */
static int summary_of_files(int argc, char **argv, int json_out)
{
    json_t *rows = json_array();
    int code = LO_EXIT_OK;
    for (int i = 1; i < argc && code == LO_EXIT_OK; i++) {
        if (argv[i][0] == '-' && argv[i][1]) continue; /* --json */
        json_t *doc = NULL;
        lo_error err;
        lo_error_clear(&err);
        if (lo_file_read_json(argv[i], 1L << 30, "result file", &doc, &err)) {
            fprintf(stderr, "landopt summary: %s\n", err.text);
            code = LO_EXIT_INVALID;
            break;
        }
        int single = !json_is_array(json_object_get(json_object_get(doc, "summary"), "stages"));
        if (single && lo_result_summarize(doc, &err)) {
            fprintf(stderr, "landopt summary: %s is not a landopt result (%s%s%s)\n", argv[i],
                    err.text, *err.pointer ? " at " : "", err.pointer);
            code = LO_EXIT_INVALID;
        } else {
            json_t *solves = lo_summary_solves(doc);
            const char *slash = strrchr(argv[i], '/');
            char base[64];
            snprintf(base, sizeof base, "%s", slash ? slash + 1 : argv[i]);
            char *dot = strrchr(base, '.');
            if (dot && !strcmp(dot, ".json")) *dot = 0; /* the column: the file's name */
            size_t k;
            json_t *row;
            json_array_foreach(solves, k, row)
            {
                if (single) json_object_set_new(row, "name", json_string(base));
                json_array_append(rows, row);
            }
            json_decref(solves);
        }
        json_decref(doc);
    }
    if (code == LO_EXIT_OK) {
        if (json_out) {
            json_t *doc = json_pack("{s:O}", "solves", rows);
            lo_remote_print_json(doc);
            json_decref(doc);
        } else {
            lo_summary_print(stdout, rows, NULL, NULL, NULL);
        }
    }
    json_decref(rows);
    return code;
}

/* A positional argument that names a regular file: summary of files, not of a job. */
static int names_a_file(int argc, char **argv, int *json_out)
{
    int file = 0;
    *json_out = 0;
    for (int i = 1; i < argc; i++) {
        struct stat sb;
        if (!strcmp(argv[i], "--json"))
            *json_out = 1;
        else if (argv[i][0] != '-' && stat(argv[i], &sb) == 0 && S_ISREG(sb.st_mode))
            file = 1;
    }
    return file;
}

int lo_cmd_summary(int argc, char **argv)
{
    int json_out = 0;
    if (names_a_file(argc, argv, &json_out)) return summary_of_files(argc, argv, json_out);
    lo_remote_opts o = {0};
    const char *job = NULL;
    int code = lo_remote_job_args(
        argc, argv,
        "Prints the comparison table of a finished job: per solve (a study's baseline\n"
        "and ACL-minimised stages, a sweep's weights) the peak ACL force of both knees\n"
        "and when, the peak snow force, iterations, solve time and tracking RMSD; for\n"
        "two solves also the change from the first to the second.\n"
        "  landopt summary FILE [FILE ...] [--json]: the same for result files (landopt\n"
        "  solve -o, landopt study -o DIR), a column per file, summarised again.",
        &o, &job);
    if (code >= 0) return code;
    lo_http_client c;
    char path[720];
    code = lo_remote_open_job(&o, job, "/results", &c, path, sizeof path);
    if (code) return code;
    json_t *result = NULL;
    if ((code = lo_remote_get_json(&c, path, "summary", 0, &result))) return code;
    json_t *rows = lo_summary_solves(result);
    if (o.json) {
        json_t *doc = json_pack("{s:s,s:s,s:O}", "jobID", job, "status",
                                lo_remote_str(result, "status", "?"), "solves", rows);
        lo_remote_print_json(doc);
        json_decref(doc);
    } else {
        lo_summary_print(stdout, rows, NULL, NULL, NULL);
    }
    const char *st = lo_remote_str(result, "status", "");
    code = lo_remote_exit_for_job("successful", st);
    json_decref(rows);
    json_decref(result);
    return code;
}
