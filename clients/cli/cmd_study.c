/*
 * cmd_study.c: `landopt study`, the paper's study in one command, solved in this process.
 *
 * Heinrich et al. (2020) compare two landings of the same skier: the baseline (J1 tracking +
 * J2 effort, eqs. 2-5) and the ACL-minimising landing (J1 + J2 + w J_acl, eqs. 9-10, w = 1),
 * which starts from the baseline's solution and holds the baseline's initial posture. This
 * command builds that job (process "study" of api/runner.h) on the bundled reference landing
 * (data/reference_landing.csv with the noise levels of data/reference_landing_sigma.json as the
 * sigma_i) or on the user's tracking data, solves it with lo_job_run, writes both results
 * (JSON, CSV, OpenSim .sto), prints the paper's section-3 comparison next to the paper's own
 * numbers, and draws the figures with scripts/plot_study.sh. With --sweep it then runs the
 * paper's parameter study: a "sweep" job over the given weights, warm-started from the baseline
 * and holding the baseline's initial posture, each weight starting from its neighbour; it
 * writes the table of peak ACL force against w and its figure.
 *
 * Numbers printed: the comparison table is the one of `landopt summary` (summary.h), every peak
 * from the results' summaries (api/result.c: node values of knee_<r|l>/F_acl_bw and
 * snow/total_normal_bw over all nodes but the first), "at peak ACL" is the node of the
 * baseline's right-knee peak (the paper's instant), angles in the paper's reporting convention
 * (angle/ series), moments in the paper's signs (moment/ series, N m/kg). Kinematic change between
 * the two landings: RMSD over time of each angle/ series (lo_result_rmsd_over_time). A muscle "changed" at the peak when
 * its activation differs by more than MUSCLE_DELTA. The paper's values are printed for comparison
 * only; nothing here is fitted to them.
 */
#include "args.h"
#include "cli.h"
#include "file.h"
#include "lo_error.h"
#include "model.h"
#include "result.h"
#include "runner.h"
#include "summary.h"
#include "tracking.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define MAX_SWEEP    32          /* weights in --sweep */
#define FILE_MAX     (16L << 20) /* bytes of a tracking, sigma or model file */
#define MUSCLE_DELTA 0.05        /* activation change that counts as "changed" [-] */
#define PATH_MAX_LEN 1024

/* Heinrich et al. 2020, section 3 (for the side-by-side table only). */
static const double paper_acl_base[2] = {1.13, 0.32}, paper_acl_min[2] = {0.13, 0.12}; /* BW */
static const double paper_peak_time_ms = 33, paper_grf_bw = 6.92;
static const double paper_trunk_lean = 54.9;
static const double paper_angles[2][3] = {{58.4, 40.1, 10.3}, {61.5, 47.3, 13.1}};   /* deg */
static const double paper_moments[2][3] = {{0.90, 1.62, -0.85}, {0.61, 0.62, 0.51}}; /* N m/kg */

typedef struct study_opts {
    const char *tracking, *sigma, *model, *outdir, *job_out, *warm, *solver_json;
    int nodes, max_iter, plots, quiet, nsweep, cold, mesh_check;
    int muscle_envelope; /* constraints.initial_muscle_envelope (job default off) */
    double t0, t1, refine, refine_before, refine_after, tol, acl_weight, max_wall_s;
    const char *acl_form; /* "mean" | "integral" | NULL (the job default, mean) */
    const char *scheme;   /* "backward_euler" | "midpoint" | NULL (the job default) */
    double sweep[MAX_SWEEP];
} study_opts;

static void usage(FILE *out)
{
    fprintf(out,
            "usage: landopt study [options]\n"
            "\n"
            "Solves the paper's pair of landings in this process: the baseline (tracking +\n"
            "effort) and the ACL-minimising landing (+ w J_acl, warm-started from the baseline,\n"
            "holding its initial posture); prints the comparison with the paper's numbers,\n"
            "writes both results and draws the figures.\n"
            "\n"
            "  --tracking FILE   tracking data (.csv .mot .sto .json; api/FORMATS.md); default\n"
            "                    the bundled reference landing (data/reference_landing.csv)\n"
            "  --sigma FILE      JSON {\"<signal>\": sigma} (deg for angles, m for positions);\n"
            "                    default data/reference_landing_sigma.json for the reference,\n"
            "                    the job defaults for other data\n"
            "  --model FILE      model file overriding the default skier (landopt model describe)\n"
            "  --nodes N         collocation nodes (default: the job default, 60)\n"
            "  --t0 T, --t1 T    first and last node time [s] (default -0.1, 0.27)\n"
            "  --scheme S        collocation rule: backward_euler (the job default) or midpoint\n"
            "  --refine F        node density factor around touchdown (default: the job default, 4;\n"
            "                    1 is uniform)\n"
            "  --refine-before S, --refine-after S\n"
            "                    the dense window runs from S seconds before touchdown to S\n"
            "                    after it (default: the job defaults, grid.refine_before_s\n"
            "                    and grid.refine_after_s)\n"
            "  --tol X           IPOPT tolerance (default: the job default, 1e-4; constr_viol_tol\n"
            "                    1e-4 in BW, BW m, rad/s, 1/s, Fmax: api/FORMATS.md)\n"
            "  --max-iter N      IPOPT iterations per solve (default 3000)\n"
            "  --max-wall S      wall-time limit per solve [s] (default 900)\n"
            "  --acl-weight W    w of the ACL term in the minimising landing (default 1)\n"
            "  --acl-form F      mean (default: eq. 10 divided by the window, a mean like J1\n"
            "                    and J2) or integral (eq. 10 as printed, 20x smaller)\n"
            "  --solver JSON     more IPOPT options as a JSON object, e.g.\n"
            "                    '{\"constr_viol_tol\": 1e-3, \"mu_strategy\": \"monotone\"}'\n"
            "  --warm-start FILE start the baseline from this result (e.g. an earlier\n"
            "                    baseline.json; adds IPOPT warm_start 1, mu_init 1e-4); by\n"
            "                    default it starts cold, from the tracking data\n"
            "  --cold            the default (kept for scripts): start from the tracking data\n"
            "  --sweep W1,W2,..  also run the weight study over these w (e.g. 0,0.1,0.3,1,3,10)\n"
            "  -o DIR            write study.json, baseline.{json,csv,sto,mot},\n"
            "                    baseline_{controls,derived}.sto, the same for minimize_acl\n"
            "                    (OpenSim files: api/FORMATS.md), figures (fig*.png), and with\n"
            "                    --sweep sweep.json and sweep.csv (default: ./study)\n"
            "  --job FILE        also write the job document(s) that were run (FILE, and\n"
            "                    FILE.sweep.json, FILE.mesh.json) for `landopt submit` or a\n"
            "                    batch system\n"
            "  --no-plots        do not draw the figures\n"
            "  --initial-muscle-envelope\n"
            "                    node 0's muscle states within the force-velocity envelope\n"
            "                    (constraints.initial_muscle_envelope; off by default: the\n"
            "                    mesh check's fine solve then takes ~3x the iterations)\n"
            "  --no-mesh-check   skip the mesh check (the baseline re-solved on twice the\n"
            "                    nodes, warm-started from it; the change of the peak snow and\n"
            "                    ACL forces is printed and written to mesh_check.json)\n"
            "  -q, --quiet       no progress lines on stderr\n"
            "\n"
            "exit status: 0 both landings converged (and every sweep weight), 1 a solve failed\n"
            "or did not converge, 2 usage, 3 invalid input, 7 internal or I/O error.\n");
}

/* ---------------------------------------------------------------- small helpers */

static int parse_int(const char *s, int *out)
{
    long v;
    if (lo_cli_parse_long(s, 1, 1000000, &v)) return -1;
    *out = (int)v;
    return 0;
}

static int parse_weights(const char *s, double *w, int *n)
{
    char buf[1024];
    if (strlen(s) >= sizeof buf) return -1;
    strcpy(buf, s);
    *n = 0;
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        if (*n >= MAX_SWEEP || lo_cli_parse_double(tok, &w[*n]) || w[*n] < 0) return -1;
        (*n)++;
    }
    return *n > 0 ? 0 : -1;
}

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

static const json_t *series(const json_t *res, const char *name)
{
    return json_object_get(json_object_get(res, "series"), name);
}

static double at(const json_t *arr, int k)
{
    const json_t *v = json_array_get(arr, (size_t)k);
    return v && json_is_number(v) ? json_number_value(v) : NAN;
}

/* The node of a result whose time is t (the summary's peak times are node times), or -1. */
static int node_of_time(const json_t *res, double t)
{
    const json_t *time = json_object_get(res, "time");
    for (size_t k = 0; isfinite(t) && k < json_array_size(time); k++)
        if (at(time, (int)k) == t) return (int)k;
    return -1;
}

/* A number of a result's summary (summary.h), or NAN. */
static double summary_num(const json_t *res, const char *a, const char *b)
{
    return lo_summary_num(json_object_get(res, "summary"), a, b);
}

static double time_at(const json_t *res, int k)
{
    return k >= 0 ? at(json_object_get(res, "time"), k) : NAN;
}

static const char *status_of(const json_t *res)
{
    const char *s = json_string_value(json_object_get(res, "status"));
    return s ? s : "?";
}

static int converged(const json_t *res)
{
    return lo_result_status_ok(status_of(res));
}

/* ---------------------------------------------------------------- progress */

typedef struct progress_ctx {
    int quiet;
    char stage[64];
} progress_ctx;

static void on_progress(void *ctx, const lo_progress *p)
{
    progress_ctx *c = ctx;
    if (c->quiet) return;
    int new_stage = strcmp(c->stage, p->stage ? p->stage : "") != 0;
    if (new_stage) snprintf(c->stage, sizeof c->stage, "%s", p->stage ? p->stage : "");
    if (new_stage || p->iteration % 25 == 0)
        fprintf(stderr, "[%s %d/%d] iter %4d  objective %.6g  inf_pr %.2e  inf_du %.2e  %.1f s\n",
                c->stage, p->stage_index + 1, p->stage_count, p->iteration, p->objective, p->inf_pr,
                p->inf_du, p->elapsed_s);
}

/* ---------------------------------------------------------------- the job */

/* The inputs common to the study and the sweep job. New reference, or NULL with a message. */
static json_t *build_inputs(const study_opts *o, lo_error *err)
{
    json_t *in = json_object();
    json_t *tracking;
    if (o->tracking) {
        const char *fmt = lo_tracking_format_of_path(o->tracking);
        if (!fmt) {
            json_decref(in);
            lo_error_set(err, LO_EINVAL, "--tracking",
                         "'%s': the file name must end in .csv, .mot, .sto or .json (the format "
                         "is taken from it)",
                         o->tracking);
            return NULL;
        }
        size_t len;
        char *text = NULL;
        if (lo_file_read(o->tracking, FILE_MAX, "--tracking", &text, &len, err)) {
            json_decref(in);
            return NULL;
        }
        if (!strcmp(fmt, "json")) {
            json_error_t je;
            tracking = json_loadb(text, len, 0, &je);
            if (!tracking) {
                free(text);
                json_decref(in);
                lo_error_set(err, LO_EINVAL, "--tracking", "%s line %d: %s", o->tracking, je.line,
                             je.text);
                return NULL;
            }
        } else {
            tracking = json_pack("{s:s,s:s%}", "format", fmt, "content", text, len);
        }
        free(text);
    } else {
        tracking = json_pack("{s:s}", "reference", "reference_landing");
    }
    json_object_set_new(in, "tracking", tracking);

    char sigma_path[PATH_MAX_LEN];
    const char *sp = o->sigma;
    if (!sp && !o->tracking) {
        snprintf(sigma_path, sizeof sigma_path, "%s/reference_landing_sigma.json",
                 lo_cli_data_dir());
        if (file_exists(sigma_path)) sp = sigma_path;
    }
    if (sp) {
        json_error_t je;
        json_t *sg = json_load_file(sp, 0, &je);
        if (!json_is_object(sg)) {
            json_decref(sg);
            json_decref(in);
            lo_error_set(err, LO_EINVAL, "--sigma", "%s: not a JSON object of sigmas (%s)", sp,
                         je.text);
            return NULL;
        }
        json_object_set_new(in, "sigma", sg);
    }
    if (o->model) {
        json_error_t je;
        json_t *m = json_load_file(o->model, 0, &je);
        if (!json_is_object(m)) {
            json_decref(m);
            json_decref(in);
            lo_error_set(err, LO_EINVAL, "--model", "%s: not a JSON model file (%s)", o->model,
                         je.text);
            return NULL;
        }
        /* a model file may be the whole describe output's "model" member or that member alone */
        json_t *inner = json_object_get(m, "model");
        json_object_set(in, "model", inner ? inner : m);
        json_decref(m);
    }
    json_t *grid = json_object();
    if (o->nodes) json_object_set_new(grid, "nodes", json_integer(o->nodes));
    if (isfinite(o->t0)) json_object_set_new(grid, "t0", json_real(o->t0));
    if (isfinite(o->t1)) json_object_set_new(grid, "t1", json_real(o->t1));
    if (isfinite(o->refine)) json_object_set_new(grid, "touchdown_refine", json_real(o->refine));
    if (isfinite(o->refine_before))
        json_object_set_new(grid, "refine_before_s", json_real(o->refine_before));
    if (isfinite(o->refine_after))
        json_object_set_new(grid, "refine_after_s", json_real(o->refine_after));
    if (o->scheme) json_object_set_new(grid, "scheme", json_string(o->scheme));
    json_object_set_new(in, "grid", grid);
    /* the job's solver defaults (cli.h); --tol and --solver override */
    json_t *solver = json_object();
    if (isfinite(o->tol)) json_object_set_new(solver, "tol", json_real(o->tol));
    if (o->warm) { /* close to the solution: IPOPT warm-start pushes and a small barrier */
        json_object_set_new(solver, "warm_start", json_integer(1));
        json_object_set_new(solver, "mu_init", json_real(1e-4));
    }
    if (o->max_iter) json_object_set_new(solver, "max_iter", json_integer(o->max_iter));
    if (isfinite(o->max_wall_s))
        json_object_set_new(solver, "max_wall_s", json_real(o->max_wall_s));
    if (o->solver_json) {
        json_error_t je;
        json_t *extra = json_loads(o->solver_json, 0, &je);
        if (!json_is_object(extra)) {
            json_decref(extra);
            json_decref(solver);
            json_decref(in);
            lo_error_set(err, LO_EINVAL, "--solver", "not a JSON object of solver options (%s)",
                         je.text);
            return NULL;
        }
        json_object_update(solver, extra);
        json_decref(extra);
    }
    json_object_set_new(in, "solver", solver);
    if (isfinite(o->acl_weight))
        json_object_set_new(in, "weights", json_pack("{s:f}", "acl", o->acl_weight));
    if (o->acl_form) json_object_set_new(in, "acl", json_pack("{s:s}", "form", o->acl_form));
    if (o->muscle_envelope)
        json_object_set_new(in, "constraints", json_pack("{s:b}", "initial_muscle_envelope", 1));
    return in;
}

/* Parses and runs one job document; *result receives the result. Returns a CLI exit code. */
static int run_job(json_t *doc, progress_ctx *pc, json_t **result)
{
    lo_job_limits lim;
    lo_job_limits_default(&lim);
    lo_job *job = NULL;
    lo_error err;
    lo_error_clear(&err);
    if (lo_job_parse(NULL, doc, &lim, &job, &err)) {
        fprintf(stderr, "landopt study: invalid job: %s%s%s\n", err.pointer,
                err.pointer[0] ? ": " : "", err.text);
        return LO_EXIT_INVALID;
    }
    lo_run_hooks hooks = {pc, on_progress, NULL, NULL};
    int rc = lo_job_run(job, &hooks, result, &err);
    lo_job_destroy(job);
    if (rc) {
        fprintf(stderr, "landopt study: the job could not run: %s%s%s\n", err.pointer,
                err.pointer[0] ? ": " : "", err.text);
        return rc == LO_EINVAL ? LO_EXIT_INVALID : LO_EXIT_INTERNAL;
    }
    return LO_EXIT_OK;
}

/* ---------------------------------------------------------------- output */

/* <name>.json, <name>.csv and the OpenSim files <name>.sto (states), <name>_controls.sto,
 * <name>.mot (degrees), <name>_derived.sto (api/FORMATS.md, "OpenSim files"). */
static int write_stage(const json_t *st, const char *dir, const char *name)
{
    static const int fmt[2] = {LO_FMT_JSON, LO_FMT_CSV};
    char path[PATH_MAX_LEN];
    lo_error err;
    lo_error_clear(&err);
    for (int i = 0; i < 2; i++) {
        snprintf(path, sizeof path, "%s/%s%s", dir, name, lo_result_file_suffix(fmt[i]));
        if (lo_result_write_file(st, fmt[i], path, &err)) {
            fprintf(stderr, "landopt study: cannot write %s: %s\n", path, err.text);
            return -1;
        }
    }
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (lo_result_write_opensim(st, NULL, path, &err)) {
        fprintf(stderr, "landopt study: cannot write the OpenSim files %s.*: %s\n", path, err.text);
        return -1;
    }
    return 0;
}

static int write_json(const json_t *doc, const char *path)
{
    if (json_dump_file(doc, path, JSON_INDENT(1) | JSON_REAL_PRECISION(10))) {
        fprintf(stderr, "landopt study: cannot write %s\n", path);
        return -1;
    }
    return 0;
}

static void row3(const char *what, double a, double b, const char *paper)
{
    printf("  %-34s %10.3f %12.3f   %s\n", what, a, b, paper);
}

/* RMSD over the nodes between one series of two results on the same grid. */
static double rmsd(const json_t *a, const json_t *b, const char *name)
{
    return lo_result_rmsd_over_time(json_object_get(a, "time"), series(a, name), series(b, name));
}

/* The paper's column of the comparison table (lo_summary_note): its section-3 numbers for the
 * lines it reports; the tracking RMSD's range beside the first RMSD line. */
typedef struct paper_ctx {
    char buf[96];
    int rmsd_shown;
} paper_ctx;

static const char *paper_note(void *ctx, const char *id)
{
    paper_ctx *pc = ctx;
    char *buf = pc->buf;
    if (!strcmp(id, "peak_acl_r") || !strcmp(id, "peak_acl_l")) {
        int sd = id[9] == 'l';
        snprintf(buf, 96, "%.2f -> %.2f", paper_acl_base[sd], paper_acl_min[sd]);
        return buf;
    }
    if (!strcmp(id, "peak_acl_time_r")) {
        snprintf(buf, 96, "%.0f", paper_peak_time_ms);
        return buf;
    }
    if (!strcmp(id, "peak_grf")) {
        snprintf(buf, 96, "%.2f at %.0f ms (baseline)", paper_grf_bw, paper_peak_time_ms);
        return buf;
    }
    if (!strncmp(id, "rmsd_deg/", 9) && !pc->rmsd_shown++) return "2.4..5.0 over the angles (baseline)";
    return NULL;
}

/* res: the study's result (its summary.stages are the table's columns); base, mini: its
 * stages. */
static void print_comparison(const json_t *res, const json_t *base, const json_t *mini)
{
    static const char *const side[2] = {"r", "l"};
    static const char *const sidename[2] = {"right", "left"};
    char paper[96];
    printf("\nHeinrich et al. 2020, section 3, on this landing\n");
    json_t *solves = lo_summary_solves(res);
    paper_ctx pc = {"", 0};
    lo_summary_print(stdout, solves, "paper (baseline -> minimised)", paper_note, &pc);
    json_decref(solves);

    /* the model's own first contact (api/result.h: total normal force above 0.1 BW): the
     * times above count from the data's time 0, which it may precede */
    printf("  first snow contact [ms]        %10.0f %12.0f   0 (its times count from it)\n",
           summary_num(base, "touchdown_detected_s", NULL) * 1000,
           summary_num(mini, "touchdown_detected_s", NULL) * 1000);

    /* posture and moments at the baseline's right-knee peak (the paper's instant) */
    int k = node_of_time(base, summary_num(base, "peak_acl_time_s", "r"));
    if (k < 0) return;
    printf("  at the baseline's peak right ACL force, t = %.1f ms:\n", time_at(base, k) * 1000);
    double lean[2] = {at(series(base, "angle/trunk_lean_deg"), k),
                      at(series(mini, "angle/trunk_lean_deg"), k)};
    snprintf(paper, sizeof paper, "%.1f", paper_trunk_lean);
    row3("  trunk lean to the vertical [deg]", lean[0], lean[1], paper);
    static const char *const ang[3] = {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"};
    static const char *const jn[3] = {"hip", "knee", "ankle"};
    for (int sd = 0; sd < 2; sd++)
        for (int j = 0; j < 3; j++) {
            char nm[64], what[64];
            snprintf(nm, sizeof nm, "angle/%s_%s_deg", ang[j], side[sd]);
            snprintf(what, sizeof what, "  %s %s [deg]", sidename[sd], ang[j]);
            snprintf(paper, sizeof paper, "%.1f", paper_angles[sd][j]);
            row3(what, at(series(base, nm), k), at(series(mini, nm), k), paper);
        }
    for (int sd = 0; sd < 2; sd++)
        for (int j = 0; j < 3; j++) {
            char nm[64], what[64];
            snprintf(nm, sizeof nm, "moment/%s_%s_nm_per_kg", jn[j], side[sd]);
            snprintf(what, sizeof what, "  %s %s moment [N m/kg]", sidename[sd], jn[j]);
            snprintf(paper, sizeof paper, "%.2f", paper_moments[sd][j]);
            row3(what, at(series(base, nm), k), at(series(mini, nm), k), paper);
        }
    /* what the ski hands to the binding (core/derived.h): the knee moment's part from the ski */
    row3("  of the right knee's, from the ski", at(series(base, "moment/knee_r_ski_nm_per_kg"), k),
         at(series(mini, "moment/knee_r_ski_nm_per_kg"), k), "");

    /* the kinematic change between the two landings */
    static const char *const an[7] = {
        "angle/trunk_lean_deg",           "angle/hip_flexion_r_deg", "angle/knee_flexion_r_deg",
        "angle/ankle_dorsiflexion_r_deg", "angle/hip_flexion_l_deg", "angle/knee_flexion_l_deg",
        "angle/ankle_dorsiflexion_l_deg"};
    double mx = 0;
    for (int j = 0; j < 7; j++) {
        double d = rmsd(base, mini, an[j]);
        if (d > mx) mx = d;
    }
    printf("  %-34s %23.2f   < 1\n", "kinematic change, max RMSD [deg]", mx);

    /* muscles at the baseline's peak */
    printf("  activations at t = %.1f ms that changed by more than %.2f:\n",
           time_at(base, k) * 1000, MUSCLE_DELTA);
    int any = 0;
    for (int j = 0; j < LO_NMUS; j++) {
        char nm[64];
        snprintf(nm, sizeof nm, "a/%s", lo_muscle_name(j));
        double a0 = at(series(base, nm), k), a1 = at(series(mini, nm), k);
        if (isfinite(a0) && isfinite(a1) && fabs(a1 - a0) > MUSCLE_DELTA) {
            printf("    %-22s %.3f -> %.3f (%s)\n", lo_muscle_name(j), a0, a1,
                   a1 > a0 ? "higher" : "lower");
            any = 1;
        }
    }
    if (!any) printf("    none\n");
    printf("  paper: right hamstrings and soleus higher, vasti lower (peak delayed); iliopsoas\n"
           "  higher before contact; left vasti, hamstrings, soleus and iliopsoas higher.\n");
}

/* Runs scripts/plot_study.sh (next to the data directory) on two CSVs; failures only warn. */
static void draw(const char *dir, const char *a, const char *b, const char *sweep_csv, int quiet)
{
    char script[PATH_MAX_LEN];
    const char *env = getenv("LANDOPT_PLOT_SCRIPT");
    if (env)
        snprintf(script, sizeof script, "%s", env);
    else
        snprintf(script, sizeof script, "%s/../scripts/plot_study.sh", lo_cli_data_dir());
    if (!file_exists(script)) {
        fprintf(stderr, "landopt study: no figures: %s not found (set LANDOPT_PLOT_SCRIPT)\n",
                script);
        return;
    }
    char pa[PATH_MAX_LEN], pb[PATH_MAX_LEN];
    snprintf(pa, sizeof pa, "%s/%s", dir, a);
    snprintf(pb, sizeof pb, "%s/%s", dir, b);
    fflush(stdout); /* or the child's freopen would write the buffered table a second time */
    fflush(stderr);
    pid_t pid = fork();
    if (pid == 0) {
        /* the script lists the files it wrote on stdout: keep the table clean */
        if (!freopen("/dev/null", "w", stdout)) _exit(127);
        if (sweep_csv)
            execlp("bash", "bash", script, "--sweep", sweep_csv, pa, pb, dir, (char *)NULL);
        else
            execlp("bash", "bash", script, pa, pb, dir, (char *)NULL);
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status)) {
        fprintf(stderr, "landopt study: drawing the figures failed (%s)\n", script);
        return;
    }
    if (!quiet) fprintf(stderr, "figures: %s/fig*.png\n", dir);
}

/* The sweep: one job over the weights, starting with w = 0 (the baseline; prepended when the
 * list lacks it) warm-started from the study's converged baseline, so it re-converges at once
 * instead of retracing the whole solve; every later weight starts from its neighbour's solution
 * (with IPOPT's multipliers when the solver options ask for warm starts) and holds the w = 0
 * solution's initial posture (the runner's rule for multi-stage jobs). Starting a weight > 0
 * afresh from a stored result, without multipliers, was much less reliable (data/STUDY.md).
 * warm: the study's baseline result (or NULL: the sweep's w = 0 starts from the data). */
static int run_sweep(const study_opts *o, const json_t *warm, progress_ctx *pc, int *all_ok)
{
    lo_error err;
    lo_error_clear(&err);
    json_t *in = build_inputs(o, &err);
    if (!in) {
        fprintf(stderr, "landopt study: %s: %s\n", err.pointer, err.text);
        return LO_EXIT_INVALID;
    }
    json_t *w = json_array();
    double ws[MAX_SWEEP + 1];
    int nw = 0;
    if (o->sweep[0] != 0) ws[nw++] = 0;
    for (int i = 0; i < o->nsweep; i++)
        ws[nw++] = o->sweep[i];
    for (int i = 0; i < nw; i++)
        json_array_append_new(w, json_real(ws[i]));
    json_object_set_new(in, "sweep", json_pack("{s:o}", "weights", w));
    if (warm) {
        json_object_set_new(in, "warm_start", json_pack("{s:O}", "result", warm));
        json_t *solver = json_object_get(in, "solver"); /* close to a solution: a small barrier */
        if (solver && !json_object_get(solver, "warm_start"))
            json_object_set_new(solver, "warm_start", json_integer(1));
        if (solver && !json_object_get(solver, "mu_init"))
            json_object_set_new(solver, "mu_init", json_real(1e-4));
    }
    json_t *doc = json_pack("{s:s,s:o}", "process", "sweep", "inputs", in);
    if (o->job_out) {
        char path[PATH_MAX_LEN];
        snprintf(path, sizeof path, "%s.sweep.json", o->job_out);
        write_json(doc, path);
    }
    json_t *res = NULL;
    int rc = run_job(doc, pc, &res);
    json_decref(doc);
    if (rc) return rc;

    char path[PATH_MAX_LEN];
    snprintf(path, sizeof path, "%s/sweep.json", o->outdir);
    if (write_json(res, path)) rc = LO_EXIT_INTERNAL;
    snprintf(path, sizeof path, "%s/sweep.csv", o->outdir);
    FILE *f = fopen(path, "w");
    if (!f) {
        fprintf(stderr, "landopt study: cannot write %s\n", path);
        json_decref(res);
        return LO_EXIT_INTERNAL;
    }
    fprintf(f, "w,peak_acl_r_bw,peak_acl_l_bw,peak_grf_bw,status,iterations\n");
    printf("\nweight study (w = 0 is the baseline; each w starts from its neighbour and holds "
           "the w = 0 initial posture)\n");
    printf("  %8s %14s %14s %12s %14s %6s\n", "w", "peak ACL R", "peak ACL L", "peak GRF", "status",
           "iter");
    const json_t *stages = json_object_get(res, "stages");
    for (size_t i = 0; i < json_array_size(stages); i++) {
        const json_t *st = json_array_get(stages, i);
        double wv = json_number_value(json_object_get(st, "weight"));
        double pr = summary_num(st, "peak_acl_bw", "r"), pl = summary_num(st, "peak_acl_bw", "l");
        double pg = summary_num(st, "peak_grf_bw", NULL);
        long it =
            (long)json_integer_value(json_object_get(json_object_get(st, "solver"), "iterations"));
        fprintf(f, "%g,%.6g,%.6g,%.6g,%s,%ld\n", wv, pr, pl, pg, status_of(st), it);
        printf("  %8g %11.3f BW %11.3f BW %9.2f BW %14s %6ld\n", wv, pr, pl, pg, status_of(st), it);
        if (!converged(st)) *all_ok = 0;
    }
    if ((int)json_array_size(stages) < nw) {
        printf("  (stopped after %zu of %d weights: a stage failed)\n", json_array_size(stages),
               nw);
        *all_ok = 0;
    }
    printf("  paper: for w > 1 the ACL forces did not decrease further\n");
    fclose(f);
    json_decref(res);
    return rc;
}

/* The largest value of a result's series at the node times t >= from (NAN when none); *when its
 * time. */
static double peak_from(const json_t *res, const char *name, double from, double *when)
{
    const json_t *v = series(res, name), *time = json_object_get(res, "time");
    double best = NAN;
    *when = NAN;
    for (size_t k = 0; k < json_array_size(v); k++) {
        double t = at(time, (int)k), x = at(v, (int)k);
        if (t >= from && isfinite(x) && !(x <= best)) best = x, *when = t;
    }
    return best;
}

/* The mesh check (issue 11): the baseline solved again on twice the nodes of its grid (the same
 * ends and refinement), warm-started from it, and the relative change of the peak normal snow
 * force and of each knee's peak ACL force **of the landing**: over the nodes from the earlier of
 * the two solves' first snow contacts (summary.touchdown_detected_s) on. The flight before it is
 * left out because the first nodes carry the free initial state's transient (node 0's fibre lengths
 * are free unless the job sets constraints.initial_muscle_envelope, off by default: a fine solve
 * started with a 123 kN vasti force there, and its left ACL force at node 1, in the air, 0.62
 * BW, exceeded the landing's 0.53; data/STUDY.md "Node 0's muscle states"), which is not the impact
 * whose resolution is checked; a global maximum that lies there is printed beside the table. A
 * discretisation that resolves the impact changes the peaks by less than MESH_TOL. Prints the
 * table, writes DIR/mesh_check.json; *ok is cleared when the fine solve fails or a change exceeds
 * MESH_TOL. Returns a CLI exit code. */
#define MESH_TOL 0.05
static int run_mesh_check(const study_opts *o, const json_t *base, progress_ctx *pc, int *ok)
{
    lo_error err;
    lo_error_clear(&err);
    study_opts fine = *o;
    fine.acl_weight = NAN; /* a track job: J_acl stays 0 */
    int n = (int)json_integer_value(
        json_object_get(json_object_get(json_object_get(base, "provenance"), "grid"), "nodes"));
    if (n < 3) {
        fprintf(stderr, "landopt study: the baseline names no grid; mesh check skipped\n");
        return LO_EXIT_OK;
    }
    fine.nodes = 2 * n;
    json_t *in = build_inputs(&fine, &err);
    if (!in) {
        fprintf(stderr, "landopt study: %s: %s\n", err.pointer, err.text);
        return LO_EXIT_INVALID;
    }
    json_object_set_new(in, "warm_start", json_pack("{s:O}", "result", base));
    json_t *doc = json_pack("{s:s,s:o}", "process", "track", "inputs", in);
    if (o->job_out) { /* the fine solve's job too, as --job says */
        char path[1100];
        snprintf(path, sizeof path, "%s.mesh.json", o->job_out);
        if (write_json(doc, path)) fprintf(stderr, "landopt study: cannot write %s\n", path);
    }
    snprintf(pc->stage, sizeof pc->stage, "mesh check %d nodes", 2 * n);
    json_t *res = NULL;
    int rc = run_job(doc, pc, &res);
    json_decref(doc);
    if (rc) return rc;
    const json_t *st = json_array_get(json_object_get(res, "stages"), 0);
    if (!st) st = res;
    static const char *const names[3] = {"snow/total_normal_bw", "knee_r/F_acl_bw",
                                         "knee_l/F_acl_bw"};
    static const char *const labels[3] = {"peak normal snow force", "peak ACL force, right",
                                          "peak ACL force, left"};
    json_t *rows = json_object();
    double tc = summary_num(base, "touchdown_detected_s", NULL),
           tf = summary_num(st, "touchdown_detected_s", NULL);
    double from = isfinite(tc) && isfinite(tf) ? fmin(tc, tf)
                  : isfinite(tc)               ? tc
                                               : time_at(base, 0);
    printf("\nmesh check: the baseline on %d nodes against %d (same ends and refinement), the "
           "landing's peaks (from the first snow contact, %.0f ms)\n",
           n, 2 * n, 1000 * from);
    int conv = converged(st);
    if (!conv) *ok = 0;
    for (int k = 0; k < 3; k++) {
        double ta, tb, ga, gb;
        double a = peak_from(base, names[k], from, &ta), b = peak_from(st, names[k], from, &tb);
        double ma = peak_from(base, names[k], -INFINITY, &ga),
               mb = peak_from(st, names[k], -INFINITY, &gb);
        double rel = fabs(b - a) / fmax(fabs(b), 1e-9);
        printf("  %-26s %8.3f BW -> %8.3f BW  change %5.1f %%%s\n", labels[k], a, b, 100 * rel,
               rel < MESH_TOL ? "" : "  (above 5 %: refine the grid)");
        for (int s2 = 0; s2 < 2; s2++) {
            double m = s2 ? mb : ma, g = s2 ? gb : ga, p = s2 ? b : a;
            if (m > p)
                printf("    (the %s solve's largest, %.3f BW at %.0f ms, is in the flight before "
                       "the landing: not compared)\n",
                       s2 ? "fine" : "coarse", m, 1000 * g);
        }
        if (!(rel < MESH_TOL)) *ok = 0;
        json_object_set_new(rows, names[k],
                            json_pack("{s:f,s:f,s:f,s:f,s:f}", "coarse", a, "fine", b,
                                      "relative_change", rel, "coarse_time_s", ta, "fine_time_s",
                                      tb));
    }
    printf("  fine solve: %s; mesh check %s\n", status_of(st),
           *ok ? "passed (every change < 5 %)" : "NOT passed: the grid does not resolve the impact");
    json_t *doc2 =
        json_pack("{s:i,s:i,s:s,s:f,s:f,s:o}", "nodes", n, "fine_nodes", 2 * n, "fine_status",
                  status_of(st), "tolerance", MESH_TOL, "from_s", from, "peaks", rows);
    char path[PATH_MAX_LEN];
    snprintf(path, sizeof path, "%s/mesh_check.json", o->outdir);
    int io = write_json(doc2, path);
    if (!io) io = write_stage(st, o->outdir, "baseline_fine");
    json_decref(doc2);
    json_decref(res);
    return io ? LO_EXIT_INTERNAL : LO_EXIT_OK;
}

static void study_help(void *ctx, FILE *out)
{
    (void)ctx;
    usage(out);
}

enum {
    KEY_NO_PLOTS = 256,
    KEY_NO_MESH,
    KEY_ENVELOPE,
    KEY_COLD,
    KEY_TRACKING,
    KEY_SIGMA,
    KEY_MODEL,
    KEY_JOB,
    KEY_WARM,
    KEY_SOLVER,
    KEY_NODES,
    KEY_MAX_ITER,
    KEY_T0,
    KEY_T1,
    KEY_REFINE,
    KEY_REFINE_BEFORE,
    KEY_REFINE_AFTER,
    KEY_TOL,
    KEY_MAX_WALL,
    KEY_ACL_WEIGHT,
    KEY_ACL_FORM,
    KEY_SCHEME,
    KEY_SWEEP
};

static const lo_cli_opt study_options[] = {{"no-plots", KEY_NO_PLOTS, 0},
                                           {"no-mesh-check", KEY_NO_MESH, 0},
                                           {"initial-muscle-envelope", KEY_ENVELOPE, 0},
                                           {"cold", KEY_COLD, 0},
                                           {"quiet", 'q', 0},
                                           {"tracking", KEY_TRACKING, 1},
                                           {"sigma", KEY_SIGMA, 1},
                                           {"model", KEY_MODEL, 1},
                                           {"output", 'o', 1},
                                           {"job", KEY_JOB, 1},
                                           {"warm-start", KEY_WARM, 1},
                                           {"solver", KEY_SOLVER, 1},
                                           {"nodes", KEY_NODES, 1},
                                           {"max-iter", KEY_MAX_ITER, 1},
                                           {"t0", KEY_T0, 1},
                                           {"t1", KEY_T1, 1},
                                           {"refine", KEY_REFINE, 1},
                                           {"refine-before", KEY_REFINE_BEFORE, 1},
                                           {"refine-after", KEY_REFINE_AFTER, 1},
                                           {"tol", KEY_TOL, 1},
                                           {"max-wall", KEY_MAX_WALL, 1},
                                           {"acl-weight", KEY_ACL_WEIGHT, 1},
                                           {"acl-form", KEY_ACL_FORM, 1},
                                           {"scheme", KEY_SCHEME, 1},
                                           {"sweep", KEY_SWEEP, 1},
                                           {NULL, 0, 0}};

static int on_study_opt(void *ctx, int key, const char *v)
{
    study_opts *o = ctx;
    int bad = 0;
    switch (key) {
    case KEY_NO_PLOTS:
        o->plots = 0;
        break;
    case KEY_NO_MESH:
        o->mesh_check = 0;
        break;
    case KEY_ENVELOPE:
        o->muscle_envelope = 1;
        break;
    case KEY_COLD:
        o->cold = 1;
        break;
    case 'q':
        o->quiet = 1;
        break;
    case KEY_TRACKING:
        o->tracking = v;
        break;
    case KEY_SIGMA:
        o->sigma = v;
        break;
    case KEY_MODEL:
        o->model = v;
        break;
    case 'o':
        o->outdir = v;
        break;
    case KEY_JOB:
        o->job_out = v;
        break;
    case KEY_WARM:
        o->warm = v;
        break;
    case KEY_SOLVER:
        o->solver_json = v;
        break;
    case KEY_NODES:
        bad = parse_int(v, &o->nodes);
        break;
    case KEY_MAX_ITER:
        bad = parse_int(v, &o->max_iter);
        break;
    case KEY_T0:
        bad = lo_cli_parse_double(v, &o->t0);
        break;
    case KEY_T1:
        bad = lo_cli_parse_double(v, &o->t1);
        break;
    case KEY_REFINE:
        bad = lo_cli_parse_double(v, &o->refine);
        break;
    case KEY_REFINE_BEFORE:
        bad = lo_cli_parse_double(v, &o->refine_before);
        break;
    case KEY_REFINE_AFTER:
        bad = lo_cli_parse_double(v, &o->refine_after);
        break;
    case KEY_TOL:
        bad = lo_cli_parse_double(v, &o->tol);
        break;
    case KEY_MAX_WALL:
        bad = lo_cli_parse_double(v, &o->max_wall_s);
        break;
    case KEY_ACL_WEIGHT:
        bad = lo_cli_parse_double(v, &o->acl_weight);
        break;
    case KEY_ACL_FORM:
        o->acl_form = v;
        break;
    case KEY_SCHEME:
        o->scheme = v;
        break;
    case KEY_SWEEP:
        bad = parse_weights(v, o->sweep, &o->nsweep);
        break;
    }
    if (bad)
        fprintf(stderr, "landopt study: option needs a valid value: '%s' (landopt study --help)\n",
                v);
    return bad;
}

int lo_cmd_study(int argc, char **argv)
{
    study_opts o = {0};
    o.t0 = o.t1 = o.refine = o.refine_before = o.refine_after = o.tol = o.acl_weight =
        o.max_wall_s = NAN;
    o.plots = 1;
    o.mesh_check = 1;
    o.outdir = "study";
    int npos = 0;
    int code = lo_cli_args(argc, argv, study_options, on_study_opt, &o, study_help, NULL, 0, &npos);
    if (code >= 0) return code;

    /* the baseline starts cold from the tracking data unless --warm-start names a result: no
     * shipped guess, which would go stale with every model change (issue 11) */
    if (o.warm && o.cold) {
        fprintf(stderr, "landopt study: --cold and --warm-start exclude each other\n");
        return LO_EXIT_USAGE;
    }
    if (!o.quiet)
        fprintf(stderr, "baseline starts from %s\n", o.warm ? o.warm : "the tracking data");
    lo_error err;
    lo_error_clear(&err);
    json_t *in = build_inputs(&o, &err);
    if (!in) {
        fprintf(stderr, "landopt study: %s: %s\n", err.pointer, err.text);
        return LO_EXIT_INVALID;
    }
    if (o.warm) {
        json_error_t je;
        json_t *w = json_load_file(o.warm, 0, &je);
        if (!json_is_object(w)) {
            json_decref(w);
            json_decref(in);
            fprintf(stderr, "landopt study: --warm-start %s: not a result document (%s)\n", o.warm,
                    je.text);
            return LO_EXIT_INVALID;
        }
        /* a study result: start from its baseline stage */
        const json_t *st = json_array_get(json_object_get(w, "stages"), 0);
        json_object_set_new(in, "warm_start", json_pack("{s:O}", "result", st ? st : w));
        json_decref(w);
    }
    json_t *doc = json_pack("{s:s,s:O}", "process", "study", "inputs", in);
    if (mkdir(o.outdir, 0777) && errno != EEXIST) {
        fprintf(stderr, "landopt study: cannot create %s: %s\n", o.outdir, strerror(errno));
        json_decref(doc);
        json_decref(in);
        return LO_EXIT_INTERNAL;
    }
    if (o.job_out && write_json(doc, o.job_out)) {
        json_decref(doc);
        json_decref(in);
        return LO_EXIT_INTERNAL;
    }
    progress_ctx pc = {o.quiet, ""};
    json_t *res = NULL;
    int rc = run_job(doc, &pc, &res);
    json_decref(doc);
    if (rc) {
        json_decref(in);
        return rc;
    }

    const json_t *stages = json_object_get(res, "stages");
    const json_t *base = json_array_get(stages, 0), *mini = json_array_get(stages, 1);
    char path[PATH_MAX_LEN];
    snprintf(path, sizeof path, "%s/study.json", o.outdir);
    int io = write_json(res, path);
    if (base) io |= write_stage(base, o.outdir, "baseline");
    if (mini) io |= write_stage(mini, o.outdir, "minimize_acl");
    int all_ok = base && mini && converged(base) && converged(mini);
    if (base && mini) {
        print_comparison(res, base, mini);
    } else {
        printf("study stopped: baseline %s%s\n", base ? status_of(base) : "missing",
               base ? "; the ACL-minimising landing was not run" : "");
    }
    if (!o.quiet) fprintf(stderr, "results: %s/{study.json,baseline.*,minimize_acl.*}\n", o.outdir);

    int src = 0;
    if (base && converged(base) && o.nsweep > 0)
        src = run_sweep(&o, base, &pc, &all_ok); /* w = 0 starts from the study's baseline */
    int mrc = 0, mesh_ok = 1; /* a failed mesh check is printed, not the study's exit status */
    if (o.mesh_check && base && converged(base)) mrc = run_mesh_check(&o, base, &pc, &mesh_ok);
    if (o.plots && base && mini) {
        char sw[PATH_MAX_LEN];
        snprintf(sw, sizeof sw, "%s/sweep.csv", o.outdir);
        draw(o.outdir, "baseline.csv", "minimize_acl.csv",
             o.nsweep > 0 && file_exists(sw) ? sw : NULL, o.quiet);
    }
    json_decref(res);
    json_decref(in);
    if (io) return LO_EXIT_INTERNAL;
    if (src) return src;
    if (mrc) return mrc;
    return all_ok ? LO_EXIT_OK : LO_EXIT_FAILED;
}
