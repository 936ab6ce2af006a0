/*
 * result.c: summary, trajectory read-back and writers of the result document (result.h,
 * api/FORMATS.md). Works on the JSON alone: no model, no solver, so the daemon can convert a
 * stored result to CSV or .sto on request.
 *
 * Summary conventions (Heinrich et al. 2020, section 2.5): the peak ACL force per knee and its
 * time (node values, in body weights), the peak total snow normal force (the paper's "peak
 * normal ground reaction force", BW) and its time, and at the time of the right knee's peak ACL
 * force the trunk lean to the vertical, hip and knee flexion and ankle dorsiflexion of both legs
 * (deg) and the joint moments in the paper's signs (hip extension, knee extension, ankle
 * plantarflexion positive; N m/kg). RMSD per tracked coordinate over the nodes.
 */
#include "textbuf.h"
#include "result.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "opensim_sto.h"

#define LO_PI 3.14159265358979323846

int lo_result_format_parse(const char *name)
{
    if (!name) return -1;
    if (!strcmp(name, "json")) return LO_FMT_JSON;
    if (!strcmp(name, "csv")) return LO_FMT_CSV;
    if (!strcmp(name, "sto") || !strcmp(name, "states")) return LO_FMT_STO;
    if (!strcmp(name, "controls")) return LO_FMT_CONTROLS;
    if (!strcmp(name, "mot") || !strcmp(name, "motion")) return LO_FMT_MOT;
    if (!strcmp(name, "derived")) return LO_FMT_DERIVED;
    return -1;
}

const char *lo_result_file_suffix(int format)
{
    switch (format) {
    case LO_FMT_CSV:
        return ".csv";
    case LO_FMT_STO:
        return ".sto";
    case LO_FMT_CONTROLS:
        return "_controls.sto";
    case LO_FMT_MOT:
        return ".mot";
    case LO_FMT_DERIVED:
        return "_derived.sto";
    default:
        return ".json";
    }
}

const char *lo_result_content_type(int format)
{
    switch (format) {
    case LO_FMT_CSV:
        return "text/csv";
    case LO_FMT_STO:
    case LO_FMT_CONTROLS:
    case LO_FMT_MOT:
    case LO_FMT_DERIVED:
        return "text/plain";
    default:
        return "application/json";
    }
}

/* --------------------------------------------------------------------------------- buffers */

/* ------------------------------------------------------------------------- column gathering */

typedef struct column {
    char label[160];
    const char *unit;
    const json_t *values; /* array, n long */
} column;

/* Appends the columns of one single-solve result (prefix "" or "<stage>:"). */
static int gather(const json_t *res, const char *prefix, const char *pointer, int n, column **cols,
                  int *ncol, int *cap, lo_error *err)
{
    const json_t *series = json_object_get(res, "series");
    const json_t *units = json_object_get(res, "units");
    char p[LO_ERROR_POINTER_MAX];
    if (!json_is_object(series))
        return lo_error_set(err, LO_EINVAL, pointer, "the result has no \"series\" object");
    const char *name;
    const json_t *arr;
    json_object_foreach((json_t *)series, name, arr)
    {
        snprintf(p, sizeof p, "%s/series/%s", pointer, name);
        if (!json_is_array(arr) || (int)json_array_size(arr) != n)
            return lo_error_set(err, LO_EINVAL, p, "series '%s' must have one number per node (%d)",
                                name, n);
        if (*ncol == *cap) {
            int nc = *cap ? 2 * *cap : 256;
            column *c = realloc(*cols, (size_t)nc * sizeof *c);
            if (!c) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
            *cols = c;
            *cap = nc;
        }
        column *c = &(*cols)[(*ncol)++];
        snprintf(c->label, sizeof c->label, "%s%s", prefix, name);
        c->unit = json_string_value(json_object_get(units, name));
        if (!c->unit) c->unit = "";
        c->values = arr;
    }
    return 0;
}

/* The CSV table: every series of every stage. */
static int emit_csv(const json_t *result, char **text, size_t *len, lo_error *err)
{
    const json_t *stages = json_object_get(result, "stages");
    const json_t *first = json_is_array(stages) ? json_array_get(stages, 0) : result;
    const json_t *time = json_object_get(first, "time");
    if (!json_is_array(time) || json_array_size(time) < 1)
        return lo_error_set(err, LO_EINVAL, json_is_array(stages) ? "/stages/0/time" : "/time",
                            "the result has no \"time\" array (it may be a failed job)");
    int n = (int)json_array_size(time);
    column *cols = NULL;
    int ncol = 0, cap = 0, rc = 0;
    if (json_is_array(stages)) {
        for (size_t s = 0; s < json_array_size(stages) && !rc; s++) {
            const json_t *st = json_array_get(stages, s);
            char prefix[64], pointer[64];
            const char *nm = json_string_value(json_object_get(st, "name"));
            snprintf(prefix, sizeof prefix, "%s:", nm ? nm : "stage");
            snprintf(pointer, sizeof pointer, "/stages/%zu", s);
            const json_t *t2 = json_object_get(st, "time");
            if (!json_is_array(t2) || (int)json_array_size(t2) != n)
                rc = lo_error_set(err, LO_EINVAL, pointer,
                                  "the stages of a result must share one grid to be written as "
                                  "a table");
            else
                rc = gather(st, prefix, pointer, n, &cols, &ncol, &cap, err);
        }
    } else {
        rc = gather(result, "", "", n, &cols, &ncol, &cap, err);
    }
    if (rc) {
        free(cols);
        return rc;
    }
    lo_textbuf b = {0};
    lo_textbuf_printf(&b, "time");
    for (int j = 0; j < ncol; j++)
        lo_textbuf_printf(&b, ",%s", cols[j].label);
    lo_textbuf_printf(&b, "\ns");
    for (int j = 0; j < ncol; j++)
        lo_textbuf_printf(&b, ",%s", cols[j].unit);
    lo_textbuf_printf(&b, "\n");
    for (int k = 0; k < n; k++) {
        lo_textbuf_printf(&b, "%.10g", json_number_value(json_array_get(time, (size_t)k)));
        for (int j = 0; j < ncol; j++) {
            const json_t *e = json_array_get(cols[j].values, (size_t)k);
            if (json_is_number(e))
                lo_textbuf_printf(&b, ",%.10g", json_number_value(e));
            else
                lo_textbuf_printf(&b, ",nan"); /* null: a value the solve could not produce */
        }
        lo_textbuf_printf(&b, "\n");
    }
    free(cols);
    if (b.oom) {
        free(b.p);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    }
    *text = b.p;
    *len = b.len;
    return 0;
}

int lo_result_emit_stage(const json_t *result, int format, const char *stage, char **text,
                         size_t *len, lo_error *err)
{
    *text = NULL;
    *len = 0;
    if (!json_is_object(result))
        return lo_error_set(err, LO_EINVAL, "", "a result document is a JSON object");
    if (format == LO_FMT_JSON) {
        /* 17 significant digits: every double reads back as itself (the daemon's store keeps
         * jansson's full precision too), so a warm start from a file starts at the solution */
        char *s = json_dumps(result, JSON_INDENT(1) | JSON_REAL_PRECISION(17));
        if (!s) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
        *len = strlen(s);
        *text = s;
        return 0;
    }
    if (format == LO_FMT_CSV) return emit_csv(result, text, len, err);
    if (format < LO_FMT_STO || format > LO_FMT_DERIVED)
        return lo_error_set(err, LO_EINVAL, "",
                            "unknown format: json, csv, sto (states), controls, mot or derived");
    /* an OpenSim file holds one solve: a multi-stage result gives the named or the last stage */
    const json_t *res = result;
    const json_t *stages = json_object_get(result, "stages");
    const char *stage_name = json_string_value(json_object_get(result, "name"));
    if (json_is_array(stages)) {
        size_t ns = json_array_size(stages), pick = ns;
        char names[256] = "";
        for (size_t s = 0; s < ns; s++) {
            const char *nm = json_string_value(json_object_get(json_array_get(stages, s), "name"));
            if (stage ? (nm && !strcmp(nm, stage)) : s + 1 == ns) pick = s;
            snprintf(names + strlen(names), sizeof names - strlen(names), "%s%s", s ? ", " : "",
                     nm ? nm : "?");
        }
        if (pick == ns)
            return lo_error_set(err, LO_EINVAL, "/stages",
                                ns ? "the result has no stage '%s'; its stages: %s"
                                   : "the result has no stages%s%s",
                                ns ? stage : "", names);
        res = json_array_get(stages, pick);
        stage_name = json_string_value(json_object_get(res, "name"));
    } else if (stage && (!stage_name || strcmp(stage_name, stage))) {
        return lo_error_set(err, LO_EINVAL, "/name",
                            "the result is the single solve '%s', not '%s'",
                            stage_name ? stage_name : "?", stage);
    }
    static const char *const kind[] = {"states", "controls", "motion", "derived"};
    const char *proc = json_string_value(json_object_get(result, "process"));
    char title[160];
    snprintf(title, sizeof title, "landopt %s %s %s", proc ? proc : "result",
             stage_name ? stage_name : "solve", kind[format - LO_FMT_STO]);
    for (char *c = title; *c; c++)
        if (*c == '=' || *c == '\t') *c = '_'; /* a sweep's "w=0.3": no key=value name line */
    return lo_opensim_emit(res, format, title, text, len, err);
}

int lo_result_emit(const json_t *result, int format, char **text, size_t *len, lo_error *err)
{
    return lo_result_emit_stage(result, format, NULL, text, len, err);
}

int lo_result_write_file(const json_t *result, int format, const char *path, lo_error *err)
{
    char *text;
    size_t len;
    int rc = lo_result_emit(result, format, &text, &len, err);
    if (rc) return rc;
    FILE *f = strcmp(path, "-") ? fopen(path, "wb") : stdout;
    if (!f) {
        free(text);
        return lo_error_set(err, LO_EIO, "", "cannot open %s for writing", path);
    }
    size_t w = fwrite(text, 1, len, f);
    int bad = w != len;
    if (f != stdout)
        bad |= fclose(f) != 0;
    else
        bad |= fflush(f) != 0;
    free(text);
    if (bad) return lo_error_set(err, LO_EIO, "", "cannot write %s", path);
    return 0;
}

int lo_result_write_opensim(const json_t *result, const char *stage, const char *base,
                            lo_error *err)
{
    static const int fmts[4] = {LO_FMT_STO, LO_FMT_CONTROLS, LO_FMT_MOT, LO_FMT_DERIVED};
    char b[1024];
    snprintf(b, sizeof b, "%s", base);
    char *dot = strrchr(b, '.');
    if (dot && !strchr(dot, '/') && (!strcmp(dot, ".sto") || !strcmp(dot, ".mot"))) *dot = 0;
    for (int k = 0; k < 4; k++) {
        char *text;
        size_t len;
        int rc = lo_result_emit_stage(result, fmts[k], stage, &text, &len, err);
        if (rc) return rc;
        char path[1100];
        snprintf(path, sizeof path, "%s%s", b, lo_result_file_suffix(fmts[k]));
        FILE *f = fopen(path, "wb");
        int bad = !f || fwrite(text, 1, len, f) != len;
        if (f) bad |= fclose(f) != 0;
        free(text);
        if (bad) return lo_error_set(err, LO_EIO, "", "cannot write %s", path);
    }
    return 0;
}

/* ---------------------------------------------------------------------------------- summary */

static const json_t *series_of(const json_t *res, const char *name)
{
    const json_t *a = json_object_get(json_object_get(res, "series"), name);
    return json_is_array(a) ? a : NULL;
}

static double val(const json_t *arr, int k)
{
    const json_t *e = json_array_get(arr, (size_t)k);
    return json_is_number(e) ? json_number_value(e) : NAN;
}

/* Index of the maximum over the nodes from LO_RESULT_PEAK_FROM on (NaN skipped), or -1. */
static int argmax(const json_t *arr)
{
    int best = -1;
    double bv = -INFINITY;
    for (int k = LO_RESULT_PEAK_FROM; k < (int)json_array_size(arr); k++) {
        double v = val(arr, k);
        if (v > bv) bv = v, best = k;
    }
    return best;
}

static void set_at(json_t *obj, const char *key, const json_t *arr, int k)
{
    if (arr && k >= 0 && isfinite(val(arr, k)))
        json_object_set_new(obj, key, json_real(val(arr, k)));
}

int lo_result_status_ok(const char *status)
{
    return status && (!strcmp(status, "optimal") || !strcmp(status, "acceptable"));
}

double lo_result_rmsd_over_time(const json_t *time, const json_t *a, const json_t *b)
{
    size_t n = json_array_size(time);
    if (n < 2 || json_array_size(a) != n || (b && json_array_size(b) != n)) return NAN;
    double integral = 0, duration = 0, e_prev = NAN;
    for (size_t k = 0; k < n; k++) {
        double e = val(a, (int)k) - (b ? val(b, (int)k) : 0.0);
        if (k > 0 && isfinite(e) && isfinite(e_prev)) {
            double dt = val(time, (int)k) - val(time, (int)k - 1);
            if (isfinite(dt) && dt > 0) {
                integral += 0.5 * dt * (e * e + e_prev * e_prev);
                duration += dt;
            }
        }
        e_prev = e;
    }
    return duration > 0 ? sqrt(integral / duration) : NAN;
}

int lo_result_summarize(json_t *result, lo_error *err)
{
    const json_t *time = json_object_get(result, "time");
    if (!json_is_array(time))
        return lo_error_set(err, LO_EINVAL, "/time", "the result has no \"time\" array");
    int n = (int)json_array_size(time);
    json_t *s = json_object();
    const json_t *st = json_object_get(result, "status");
    if (json_is_string(st)) json_object_set(s, "status", (json_t *)st);

    const json_t *acl[2] = {series_of(result, "knee_r/F_acl_bw"),
                            series_of(result, "knee_l/F_acl_bw")};
    const char *side[2] = {"r", "l"};
    json_t *pk = json_object(), *pt = json_object();
    int kr = -1;
    for (int sd = 0; sd < 2; sd++) {
        if (!acl[sd]) continue;
        int k = argmax(acl[sd]);
        if (sd == 0) kr = k;
        set_at(pk, side[sd], acl[sd], k);
        set_at(pt, side[sd], time, k);
    }
    if (json_object_size(pk)) {
        json_object_set_new(s, "peak_acl_bw", pk);
        json_object_set_new(s, "peak_acl_time_s", pt);
    } else {
        json_decref(pk);
        json_decref(pt);
    }
    const json_t *grf = series_of(result, "snow/total_normal_bw");
    if (grf) {
        int k = argmax(grf);
        set_at(s, "peak_grf_bw", grf, k);
        set_at(s, "peak_grf_time_s", time, k);
        for (int i = 0; i < n; i++)
            if (val(grf, i) > LO_RESULT_TOUCHDOWN_BW) {
                double tt = val(time, i);
                if (i > 0 && isfinite(val(grf, i - 1))) {
                    double g0 = val(grf, i - 1), g1 = val(grf, i);
                    double t0 = val(time, i - 1);
                    tt = t0 + (LO_RESULT_TOUCHDOWN_BW - g0) / (g1 - g0) * (tt - t0);
                }
                json_object_set_new(s, "touchdown_detected_s", json_real(tt));
                break;
            }
    }
    /* RMSD over time per coordinate that has data */
    json_t *rd = json_object(), *rm = json_object();
    const json_t *units = json_object_get(result, "units");
    const json_t *tracked = json_object_get(result, "tracked"); /* when given: RMSD of these */
    for (int i = 0; i < LO_NQ; i++) {
        char qn[80], dn[80];
        snprintf(qn, sizeof qn, "q/%s", lo_coord_name(i));
        snprintf(dn, sizeof dn, "data/%s", lo_coord_name(i));
        const json_t *q = series_of(result, qn), *d = series_of(result, dn);
        if (!q || !d || n == 0) continue;
        if (json_is_object(tracked) && !json_object_get(tracked, lo_coord_name(i))) continue;
        double r = lo_result_rmsd_over_time(time, q, d);
        if (!isfinite(r)) continue;
        const char *u = json_string_value(json_object_get(units, qn));
        int ang = u ? !strcmp(u, "rad") : !strcmp(lo_coord_unit(i), "rad");
        if (ang)
            json_object_set_new(rd, lo_coord_name(i), json_real(r * 180.0 / LO_PI));
        else
            json_object_set_new(rm, lo_coord_name(i), json_real(r));
    }
    json_object_set_new(s, "rmsd_deg", rd);
    json_object_set_new(s, "rmsd_m", rm);
    /* posture and moments at the right knee's peak ACL force */
    if (kr >= 0) {
        json_t *at = json_object();
        set_at(at, "time_s", time, kr);
        set_at(at, "trunk_lean_deg", series_of(result, "angle/trunk_lean_deg"), kr);
        static const char *const ang[] = {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"};
        for (int a = 0; a < 3; a++) {
            json_t *o = json_object();
            for (int sd = 0; sd < 2; sd++) {
                char nm[80];
                snprintf(nm, sizeof nm, "angle/%s_%s_deg", ang[a], side[sd]);
                set_at(o, side[sd], series_of(result, nm), kr);
            }
            char key[64];
            snprintf(key, sizeof key, "%s_deg", ang[a]);
            json_object_set_new(at, key, o);
        }
        json_t *mo = json_object();
        static const char *const joints[] = {"hip_r", "knee_r", "ankle_r",
                                             "hip_l", "knee_l", "ankle_l"};
        for (int j = 0; j < 6; j++) {
            char nm[80];
            snprintf(nm, sizeof nm, "moment/%s_nm_per_kg", joints[j]);
            set_at(mo, joints[j], series_of(result, nm), kr);
        }
        json_object_set_new(at, "moments_nm_per_kg", mo);
        /* muscle forces and activations at that instant (section 2.5) */
        json_t *mf = json_object(), *ac = json_object();
        for (int j = 0; j < LO_NMUS; j++) {
            char nm[80];
            snprintf(nm, sizeof nm, "muscle_force/%s", lo_muscle_name(j));
            set_at(mf, lo_muscle_name(j), series_of(result, nm), kr);
            snprintf(nm, sizeof nm, "a/%s", lo_muscle_name(j));
            set_at(ac, lo_muscle_name(j), series_of(result, nm), kr);
        }
        json_object_set_new(at, "muscle_force_n", mf);
        json_object_set_new(at, "activation", ac);
        json_object_set_new(s, "at_peak_acl_r", at);
    }
    const json_t *solver = json_object_get(result, "solver");
    const json_t *it = json_object_get(solver, "iterations");
    const json_t *ws = json_object_get(solver, "wall_s");
    if (it) json_object_set(s, "iterations", (json_t *)it);
    if (ws) json_object_set(s, "solve_seconds", (json_t *)ws);
    json_object_set_new(result, "summary", s);
    return 0;
}

/* ------------------------------------------------------------------------------ trajectory */

void lo_result_traj_cleanup(lo_result_traj *tr)
{
    free(tr->t);
    free(tr->x);
    free(tr->u);
    free(tr->lambda);
    free(tr->zl);
    free(tr->zu);
    memset(tr, 0, sizeof *tr);
}

/* A finite array of exactly len numbers as new doubles, or NULL. */
static double *finite_array(const json_t *a, long len)
{
    if (!json_is_array(a) || (long)json_array_size(a) != len || len <= 0) return NULL;
    double *v = malloc((size_t)len * sizeof(double));
    for (long k = 0; v && k < len; k++) {
        v[k] = val(a, (int)k);
        if (!isfinite(v[k])) {
            free(v);
            return NULL;
        }
    }
    return v;
}

/* The multipliers of the stage res into out (a trajectory of n nodes), when they are there
 * and consistent with it: nvar = n (nx + nu), every array finite and of its length. */
static void read_multipliers(const json_t *res, lo_result_traj *out)
{
    const json_t *m = json_object_get(res, "multipliers");
    const char *rows = json_string_value(json_object_get(m, "rows"));
    const char *scheme = json_string_value(json_object_get(m, "scheme"));
    long nvar = (long)json_integer_value(json_object_get(m, "nvar"));
    long ncon = (long)json_integer_value(json_object_get(m, "ncon"));
    if (!json_is_object(m) || !rows || !scheme || nvar != (long)out->n * (out->nx + out->nu) ||
        ncon <= 0)
        return;
    out->lambda = finite_array(json_object_get(m, "lambda"), ncon);
    out->zl = finite_array(json_object_get(m, "z_L"), nvar);
    out->zu = finite_array(json_object_get(m, "z_U"), nvar);
    if (!out->lambda || !out->zl || !out->zu) {
        free(out->lambda);
        free(out->zl);
        free(out->zu);
        out->lambda = out->zl = out->zu = NULL;
        return;
    }
    out->ncon = (int)ncon;
    out->nvar = (int)nvar;
    /* "initial_envelope_rows" (node 0's envelope rows, core/ocp.h) since round 7; absent: an
     * older layout (round 6's, or the first form's "initial_rows" equations at node 0), -1 */
    const json_t *ir = json_object_get(m, "initial_envelope_rows");
    out->n_initial_rows = -1;
    if (json_is_array(ir) && json_array_size(ir) <= LO_RESULT_MAX_INITIAL_ROWS &&
        2 * json_array_size(ir) <= (size_t)ncon) {
        out->n_initial_rows = (int)json_array_size(ir);
        for (size_t k = 0; k < json_array_size(ir); k++) {
            const json_t *v = json_array_get(ir, k);
            if (!json_is_integer(v)) {
                out->n_initial_rows = -1;
                break;
            }
            out->initial_rows[k] = (int)json_integer_value(v);
        }
    }
    snprintf(out->rows, sizeof out->rows, "%s", rows);
    snprintf(out->scheme, sizeof out->scheme, "%s", scheme);
}

int lo_result_read_trajectory(const json_t *result, const char *pointer, lo_result_traj *out,
                              lo_error *err)
{
    memset(out, 0, sizeof *out);
    char p[LO_ERROR_POINTER_MAX];
    const json_t *res = result;
    const json_t *stages = json_object_get(result, "stages");
    char base[LO_ERROR_POINTER_MAX];
    snprintf(base, sizeof base, "%s", pointer);
    if (json_is_array(stages) && json_array_size(stages)) {
        size_t last = json_array_size(stages) - 1;
        res = json_array_get(stages, last);
        snprintf(base, sizeof base, "%.200s/stages/%zu", pointer, last);
    }
    const json_t *time = json_object_get(res, "time");
    snprintf(p, sizeof p, "%.200s/time", base);
    if (!json_is_array(time) || json_array_size(time) < 2)
        return lo_error_set(err, LO_EINVAL, p,
                            "the result has no usable trajectory (\"time\" with at least 2 "
                            "nodes); was its solve successful?");
    int n = (int)json_array_size(time);
    out->n = n;
    out->nx = LO_NX;
    out->nu = LO_NU;
    out->t = malloc((size_t)n * sizeof(double));
    out->x = malloc((size_t)n * LO_NX * sizeof(double));
    out->u = malloc((size_t)n * LO_NU * sizeof(double));
    if (!out->t || !out->x || !out->u) {
        lo_result_traj_cleanup(out);
        return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    }
    for (int k = 0; k < n; k++) {
        out->t[k] = val(time, k);
        if (!isfinite(out->t[k]) || (k > 0 && !(out->t[k] > out->t[k - 1]))) {
            snprintf(p, sizeof p, "%.200s/time/%d", base, k);
            lo_result_traj_cleanup(out);
            return lo_error_set(err, LO_EINVAL, p, "times must be finite and increasing");
        }
    }
    for (int v = 0; v < LO_NX + LO_NU; v++) {
        char name[80];
        if (v < LO_NX)
            snprintf(name, sizeof name, "%s", lo_state_name(v));
        else
            snprintf(name, sizeof name, "u/%s", lo_muscle_name(v - LO_NX));
        const json_t *a = series_of(res, name);
        snprintf(p, sizeof p, "%.120s/series/%.60s", base, name);
        if (!a || (int)json_array_size(a) != n) {
            lo_result_traj_cleanup(out);
            return lo_error_set(err, LO_EINVAL, p,
                                "the result lacks series '%s' with one value per node", name);
        }
        for (int k = 0; k < n; k++) {
            double d = val(a, k);
            if (!isfinite(d)) {
                snprintf(p, sizeof p, "%.120s/series/%.60s/%d", base, name, k);
                lo_result_traj_cleanup(out);
                return lo_error_set(err, LO_EINVAL, p, "the value is not a finite number");
            }
            if (v < LO_NX)
                out->x[k * LO_NX + v] = d;
            else
                out->u[k * LO_NU + v - LO_NX] = d;
        }
    }
    read_multipliers(res, out);
    return 0;
}

void lo_result_traj_eval(const lo_result_traj *tr, double t, double *x, double *u)
{
    int n = tr->n, lo = 0, hi = n - 1;
    double w = 0.0;
    if (t <= tr->t[0]) {
        hi = 0;
    } else if (t >= tr->t[n - 1]) {
        lo = hi = n - 1;
    } else {
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;
            if (tr->t[mid] <= t)
                lo = mid;
            else
                hi = mid;
        }
        w = (t - tr->t[lo]) / (tr->t[hi] - tr->t[lo]);
    }
    for (int v = 0; v < tr->nx; v++)
        x[v] = (1 - w) * tr->x[lo * tr->nx + v] + w * tr->x[hi * tr->nx + v];
    for (int v = 0; v < tr->nu; v++)
        u[v] = (1 - w) * tr->u[lo * tr->nu + v] + w * tr->u[hi * tr->nu + v];
}
