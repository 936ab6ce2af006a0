/*
 * tracking.c: readers of tracking data (JSON arrays, CSV, OpenSim .mot), their
 * validation, and the resampling onto the collocation grid (tracking.h).
 *
 * Every value that comes in is checked here, once, before a job is queued:
 * finite numbers, strictly increasing time, at least LO_TRACKING_MIN_SAMPLES
 * samples, at most max_samples, a known name for every column, no column twice.
 * Units: the JSON form says "angle_unit"; a CSV file may carry a units row
 * (second line: s, m, deg or rad per column), else angles are taken in the
 * job's "angle_unit" (default deg); a .mot file says inDegrees=yes|no in its
 * header (OpenSim Storage format). Positions are always metres, times seconds.
 *
 * Resampling: natural cubic spline (second derivative zero at both ends),
 * solved with the tridiagonal (Thomas) algorithm at read time; piecewise linear
 * as the alternative. Both are exact for straight lines, which the unit test
 * uses; the spline is also O(h^4) accurate for smooth signals away from the
 * ends.
 */
#include "tracking.h"

#include "file.h"
#include "lo_hash.h"
#include "opensim_names.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define LO_PI 3.14159265358979323846

static lo_tracking *tracking_alloc(int n)
{
    lo_tracking *tr = calloc(1, sizeof *tr);
    if (!tr) return NULL;
    tr->n = n;
    tr->t = calloc((size_t)(n > 0 ? n : 1), sizeof(double));
    if (!tr->t) {
        free(tr);
        return NULL;
    }
    return tr;
}

void lo_tracking_destroy(lo_tracking *tr)
{
    if (!tr) return;
    for (int i = 0; i < LO_NQ; i++) {
        free(tr->v[i]);
        free(tr->m2[i]);
    }
    free(tr->t);
    free(tr);
}

static int is_angle(int coord)
{
    const char *u = lo_coord_unit(coord);
    return u && !strcmp(u, "rad");
}

/* Natural cubic spline second derivatives (Thomas algorithm); work has n
 * entries. */
static void spline_m2(const double *t, const double *y, int n, double *m2, double *work)
{
    m2[0] = m2[n - 1] = 0.0;
    if (n < 3) return;
    /* rows i = 1..n-2: h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6
     * (s_i - s_{i-1}) */
    double *c = work; /* modified super-diagonal */
    for (int i = 1; i < n - 1; i++) {
        double hl = t[i] - t[i - 1], hr = t[i + 1] - t[i];
        double rhs = 6.0 * ((y[i + 1] - y[i]) / hr - (y[i] - y[i - 1]) / hl);
        double diag = 2.0 * (hl + hr);
        if (i > 1) {
            diag -= hl * c[i - 1];
            rhs -= hl * m2[i - 1];
        }
        c[i] = hr / diag;
        m2[i] = rhs / diag;
    }
    c[n - 2] = 0.0; /* m2[n-1] = 0 */
    for (int i = n - 3; i >= 1; i--)
        m2[i] -= c[i] * m2[i + 1];
}

static void rehash(lo_tracking *tr)
{
    uint64_t h = LO_FNV64_OFFSET;
    h = lo_fnv1a(h, tr->t, (size_t)tr->n * sizeof(double));
    for (int i = 0; i < LO_NQ; i++) {
        if (!tr->v[i]) continue;
        h = lo_fnv1a(h, &i, sizeof i);
        h = lo_fnv1a(h, tr->v[i], (size_t)tr->n * sizeof(double));
    }
    tr->hash = h;
}

static int finish(lo_tracking *tr, lo_error *err)
{
    double *work = malloc((size_t)tr->n * sizeof(double));
    if (!work) return lo_error_set(err, LO_ENOMEM, "", "out of memory reading tracking data");
    for (int i = 0; i < LO_NQ; i++) {
        if (!tr->v[i]) continue;
        tr->m2[i] = calloc((size_t)tr->n, sizeof(double));
        if (!tr->m2[i]) {
            free(work);
            return lo_error_set(err, LO_ENOMEM, "", "out of memory reading tracking data");
        }
        spline_m2(tr->t, tr->v[i], tr->n, tr->m2[i], work);
    }
    rehash(tr);
    free(work);
    return 0;
}

int lo_tracking_eval(const lo_tracking *tr, int i, double t, double *value, double *deriv)
{
    if (i < 0 || i >= LO_NQ || !tr->v[i]) return LO_ENOTFOUND;
    const double *x = tr->t, *y = tr->v[i];
    int n = tr->n;
    if (t <= x[0] || t >= x[n - 1]) {
        int k = t <= x[0] ? 0 : n - 1;
        if (value) *value = y[k];
        if (deriv) *deriv = 0.0;
        return 0;
    }
    int lo = 0, hi = n - 1; /* x[lo] <= t < x[hi] */
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (x[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    double h = x[hi] - x[lo], a = (x[hi] - t) / h, b = (t - x[lo]) / h;
    if (tr->interp == LO_INTERP_LINEAR || !tr->m2[i]) {
        if (value) *value = a * y[lo] + b * y[hi];
        if (deriv) *deriv = (y[hi] - y[lo]) / h;
        return 0;
    }
    const double *m = tr->m2[i];
    if (value)
        *value = a * y[lo] + b * y[hi] +
                 ((a * a * a - a) * m[lo] + (b * b * b - b) * m[hi]) * h * h / 6.0;
    if (deriv)
        *deriv = (y[hi] - y[lo]) / h - (3.0 * a * a - 1.0) / 6.0 * h * m[lo] +
                 (3.0 * b * b - 1.0) / 6.0 * h * m[hi];
    return 0;
}

int lo_tracking_smooth_eval(const lo_tracking *tr, int i, double t, double width_s, double *value,
                            double *deriv)
{
    if (i < 0 || i >= LO_NQ || !tr->v[i]) return LO_ENOTFOUND;
    double sw = 0, st = 0, stt = 0, sy = 0, sty = 0;
    for (int k = 0; k < tr->n; k++) {
        double d = tr->t[k] - t;
        if (fabs(d) > 4.0 * width_s) continue;
        double w = exp(-0.5 * (d / width_s) * (d / width_s));
        sw += w;
        st += w * d;
        stt += w * d * d;
        sy += w * tr->v[i][k];
        sty += w * d * tr->v[i][k];
    }
    double det = sw * stt - st * st;
    if (sw <= 0 || !(det > 1e-12 * sw * stt)) /* too few samples nearby: the spline */
        return lo_tracking_eval(tr, i, t, value, deriv);
    if (value) *value = (stt * sy - st * sty) / det;
    if (deriv) *deriv = (sw * sty - st * sy) / det;
    return 0;
}

/* What the data were read from, for the sentences of the errors below: "; read as OpenSim 4
 * state paths; columns not used: ..." (empty for inline arrays). */
static const char *what_was_read(const lo_tracking *tr, char *buf, size_t size)
{
    buf[0] = 0;
    if (tr->style[0])
        snprintf(buf, size, " (the file's labels are %s%s%s)", tr->style,
                 tr->ignored[0] ? "; columns not used: " : "", tr->ignored);
    return buf;
}

/* How a column for coordinate i may be labelled. */
static const char *label_hint(int i, char *buf, size_t size)
{
    static const char *const pelvis[3] = {"pelvis_tx", "pelvis_ty", "pelvis_tilt"};
    char path[128];
    lo_opensim_coord_path(i, 0, path, sizeof path);
    snprintf(buf, size, "'%s'%s%s%s, '%s' or a job \"columns\" entry", lo_coord_name(i),
             i <= LO_Q_TRUNK_TILT ? ", '" : "", i <= LO_Q_TRUNK_TILT ? pelvis[i] : "",
             i <= LO_Q_TRUNK_TILT ? "'" : "", path);
    return buf;
}

static int copy_signal(lo_tracking *tr, int to, int from, lo_error *err)
{
    tr->v[to] = malloc((size_t)tr->n * sizeof(double));
    tr->m2[to] = malloc((size_t)tr->n * sizeof(double));
    if (!tr->v[to] || !tr->m2[to]) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    memcpy(tr->v[to], tr->v[from], (size_t)tr->n * sizeof(double));
    if (tr->m2[from])
        memcpy(tr->m2[to], tr->m2[from], (size_t)tr->n * sizeof(double));
    else
        memset(tr->m2[to], 0, (size_t)tr->n * sizeof(double));
    return 0;
}

int lo_tracking_complete(lo_tracking *tr, const double *sigma, const char *pointer, lo_error *err)
{
    char what[400], hint[200];
    what_was_read(tr, what, sizeof what);
    int copied = 0;
    for (int i = 0; i < LO_NQ; i++) {
        if (tr->v[i]) continue;
        int body = i < LO_Q_SKI_R_J1;
        if (sigma[i] > 0)
            return lo_error_set(err, LO_EINVAL, pointer,
                                "the tracking data have no signal '%s'%s; it is tracked: add a "
                                "column for it (%s), or set \"sigma\": {\"%s\": null} to not "
                                "track it",
                                lo_coord_name(i), what, label_hint(i, hint, sizeof hint),
                                lo_coord_name(i));
        if (!body) continue; /* untracked ski joints: 0 in the guess */
        if (i <= LO_Q_TRUNK_TILT)
            return lo_error_set(err, LO_EINVAL, pointer,
                                "the tracking data have no signal '%s'%s; it is needed even when "
                                "not tracked: the initial hip position (eq. 3c) and the initial "
                                "guess's posture come from the trunk's three coordinates; add a "
                                "column for it (%s)",
                                lo_coord_name(i), what, label_hint(i, hint, sizeof hint));
        int other = i < LO_Q_HIP_L ? i + 3 : i - 3; /* the same joint of the other leg */
        if (!tr->v[other])
            return lo_error_set(err, LO_EINVAL, pointer,
                                "the tracking data have neither '%s' nor '%s'%s; the initial guess "
                                "needs one of them (the untracked leg copies the other): add a "
                                "column (%s)",
                                lo_coord_name(i), lo_coord_name(other), what,
                                label_hint(i, hint, sizeof hint));
        int rc = copy_signal(tr, i, other, err);
        if (rc) return rc;
        copied |= i < LO_Q_HIP_L ? 1 : 2;
    }
    if (copied) {
        size_t l = strlen(tr->origin);
        snprintf(tr->origin + l, sizeof tr->origin - l, "%s%s", copied & 2 ? "+left=right" : "",
                 copied & 1 ? "+right=left" : "");
        rehash(tr);
    }
    return 0;
}

int lo_tracking_check(const lo_tracking *tr, const int *need, int nneed, double t0, double t1,
                      const char *pointer, lo_error *err)
{
    char what[400], hint[200];
    for (int k = 0; k < nneed; k++)
        if (!tr->v[need[k]])
            return lo_error_set(err, LO_EINVAL, pointer,
                                "the tracking data have no signal '%s'%s; it is needed (tracked, "
                                "or for the initial guess): add a column for it (%s), or set "
                                "\"sigma\": {\"%s\": null} to not track it",
                                lo_coord_name(need[k]), what_was_read(tr, what, sizeof what),
                                label_hint(need[k], hint, sizeof hint), lo_coord_name(need[k]));
    const double tol = 1e-9;
    if (t0 < tr->t[0] - tol || t1 > tr->t[tr->n - 1] + tol)
        return lo_error_set(err, LO_EINVAL, pointer,
                            "the tracking data cover %.6g..%.6g s but the grid needs %.6g..%.6g s: "
                            "supply data over the whole grid, or shorten /inputs/grid",
                            tr->t[0], tr->t[tr->n - 1], t0, t1);
    return 0;
}

/* ---------------------------------------------------------------- checks
 * shared by the readers */

static int check_time(const lo_tracking *tr, int k, const char *where, lo_error *err,
                      const char *pointer, int line)
{
    if (k > 0 && !(tr->t[k] > tr->t[k - 1])) {
        if (line > 0)
            return lo_error_set(err, LO_EINVAL, pointer,
                                "line %d: time %.9g s does not increase (previous %.9g s); times "
                                "must be strictly increasing",
                                line, tr->t[k], tr->t[k - 1]);
        return lo_error_set(err, LO_EINVAL, where,
                            "time %.9g s does not increase (previous %.9g s); times must be "
                            "strictly increasing",
                            tr->t[k], tr->t[k - 1]);
    }
    return 0;
}

static const char *doc_ptr(char *buf, size_t size, const char *base, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static const char *doc_ptr(char *buf, size_t size, const char *base, const char *fmt, ...)
{
    int n = snprintf(buf, size, "%s", base);
    if (n < 0 || (size_t)n >= size) return buf;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf + n, size - (size_t)n, fmt, ap);
    va_end(ap);
    return buf;
}

/* The optional "angle_unit" member of a tracking object: *deg = 1 for "deg" (the default),
 * 0 for "rad"; anything else is an error at pointer + "/angle_unit". */
static int parse_angle_unit(const json_t *obj, const char *pointer, int *deg, lo_error *err)
{
    char p[LO_ERROR_POINTER_MAX];
    *deg = 1;
    const json_t *au = json_object_get(obj, "angle_unit");
    if (!au) return 0;
    const char *s = json_string_value(au);
    if (!s || (strcmp(s, "deg") && strcmp(s, "rad")))
        return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/angle_unit"),
                            "'angle_unit' must be \"deg\" or \"rad\"");
    *deg = !strcmp(s, "deg");
    return 0;
}

/* --------------------------------------------------------------------- unit plausibility */

/* Hips, knees and ankles flex tens of degrees in a landing and no body angle exceeds 200 deg:
 * angles declared in degrees that all stay within LO_DEG_SMALL (and are not all zero: a straight
 * posture is the same in both units) are radians read as degrees;
 * angles declared in radians beyond LO_RAD_LARGE are degrees read as radians. Ski joints are
 * left out (small either way). */
#define LO_DEG_SMALL 3.2 /* [deg] */
#define LO_RAD_LARGE 3.5 /* [rad], 200 deg */

typedef struct unit_decl {
    int deg[LO_NQ];        /* per coordinate with data: declared in degrees */
    int col[LO_NQ];        /* its column (1-based; 0: inline arrays) */
    char label[LO_NQ][64]; /* its label in the file */
    char where_deg[160];   /* where degrees were declared, and the fix if they are rad */
    char where_rad[160];   /* where radians were declared, and the fix if they are deg */
} unit_decl;

static int body_angle(int i)
{
    return i >= LO_Q_TRUNK_TILT && i < LO_Q_SKI_R_J1;
}

static int check_units(const lo_tracking *tr, const unit_decl *d, const char *pointer,
                       lo_error *err)
{
    int small = -1, nsmall_cols = 0;
    double small_max = 0;
    for (int i = 0; i < LO_NQ; i++) {
        if (!tr->v[i] || !body_angle(i)) continue;
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < tr->n; k++) {
            double raw = d->deg[i] ? tr->v[i][k] * 180.0 / LO_PI : tr->v[i][k];
            lo = fmin(lo, raw);
            hi = fmax(hi, raw);
        }
        double amax = fmax(fabs(lo), fabs(hi));
        char colname[96];
        if (d->col[i])
            snprintf(colname, sizeof colname, "column %d (%s)", d->col[i], d->label[i]);
        else
            snprintf(colname, sizeof colname, "signal '%s'", d->label[i]);
        if (!d->deg[i] && amax > LO_RAD_LARGE)
            return lo_error_set(err, LO_EINVAL, pointer,
                                "%s holds %.4g..%.4g, implausible in radians (no body angle "
                                "exceeds 200 deg = %.1f rad) but plausible in degrees: %s",
                                colname, lo, hi, LO_RAD_LARGE, d->where_rad);
        if (d->deg[i]) {
            nsmall_cols++;
            if (amax >= small_max) small_max = amax, small = i;
        }
    }
    if (nsmall_cols && small_max > 0 && small_max < LO_DEG_SMALL) { /* zeros: either unit */
        int i = small;
        char colname[96];
        if (d->col[i])
            snprintf(colname, sizeof colname, "column %d (%s)", d->col[i], d->label[i]);
        else
            snprintf(colname, sizeof colname, "signal '%s'", d->label[i]);
        return lo_error_set(err, LO_EINVAL, pointer,
                            "every angle stays within +-%.3g, which is implausible in degrees for "
                            "a landing (hips and knees flex tens of degrees) and plausible in "
                            "radians (the largest: %s, %.4g = %.0f deg if radians): %s",
                            small_max, colname, small_max, small_max * 180.0 / LO_PI, d->where_deg);
    }
    return 0;
}

static void decl_columns(unit_decl *d, char *const *names, const int *cols, const double *scale,
                         int nf)
{
    for (int j = 1; j < nf; j++) {
        int i = cols[j];
        if (i < 0) continue;
        d->deg[i] = is_angle(i) && scale[j] != 1.0;
        d->col[i] = j + 1;
        snprintf(d->label[i], sizeof d->label[i], "%s", names[j]);
    }
}

/* ------------------------------------------------------------------------ JSON
 * inline arrays */

static int parse_arrays(const json_t *obj, const char *pointer, int max_samples, lo_tracking **out,
                        lo_error *err)
{
    char p[LO_ERROR_POINTER_MAX];
    const json_t *time = json_object_get(obj, "time"), *signals = json_object_get(obj, "signals");
    if (!json_is_array(time))
        return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/time"),
                            "'time' must be an array of sample times in seconds");
    int n = (int)json_array_size(time);
    if (n < LO_TRACKING_MIN_SAMPLES)
        return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/time"),
                            "%d samples are too few: give at least %d", n, LO_TRACKING_MIN_SAMPLES);
    if (n > max_samples)
        return lo_error_set(err, LO_ELIMIT, doc_ptr(p, sizeof p, pointer, "/time"),
                            "%d samples exceed the limit of %d per signal", n, max_samples);
    if (!json_is_object(signals) || json_object_size(signals) == 0)
        return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/signals"),
                            "'signals' must be an object of arrays named as model coordinates "
                            "(e.g. \"knee_angle_r\": [...])");
    int deg, rc_unit = parse_angle_unit(obj, pointer, &deg, err);
    if (rc_unit) return rc_unit;
    lo_tracking *tr = tracking_alloc(n);
    if (!tr) return lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    snprintf(tr->origin, sizeof tr->origin, "arrays");
    int rc = 0;
    for (int k = 0; k < n && !rc; k++) {
        const json_t *e = json_array_get(time, (size_t)k);
        double v = json_is_number(e) ? json_number_value(e) : NAN;
        if (!json_is_number(e) || !isfinite(v))
            rc = lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/time/%d", k),
                              "each time must be a finite number in seconds");
        else {
            tr->t[k] = v;
            rc = check_time(tr, k, doc_ptr(p, sizeof p, pointer, "/time/%d", k), err, pointer, 0);
        }
    }
    const char *name;
    const json_t *arr;
    json_object_foreach((json_t *)signals, name, arr)
    {
        if (rc) break;
        int c = lo_coord_index(name);
        if (c < 0) {
            rc = lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/signals/%s", name),
                              "'%s' is not a model coordinate; signals are named as the model's "
                              "coordinates (trunk_tx, trunk_ty, trunk_tilt, hip_flexion_r, "
                              "knee_angle_r, ankle_angle_r, ..._l, ski_r_joint1..8)",
                              name);
            break;
        }
        if (!json_is_array(arr) || (int)json_array_size(arr) != n) {
            rc = lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/signals/%s", name),
                              "signal '%s' must be an array of %d numbers, one per time", name, n);
            break;
        }
        tr->v[c] = malloc((size_t)n * sizeof(double));
        if (!tr->v[c]) {
            rc = lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
            break;
        }
        double scale = is_angle(c) && deg ? LO_PI / 180.0 : 1.0;
        for (int k = 0; k < n; k++) {
            const json_t *e = json_array_get(arr, (size_t)k);
            double v = json_is_number(e) ? json_number_value(e) : NAN;
            if (!isfinite(v)) {
                rc = lo_error_set(err, LO_EINVAL,
                                  doc_ptr(p, sizeof p, pointer, "/signals/%s/%d", name, k),
                                  "sample %d of '%s' is not a finite number (NaN, infinity or "
                                  "not a number): fill or cut the gap",
                                  k, name);
                break;
            }
            tr->v[c][k] = v * scale;
        }
    }
    if (!rc) rc = finish(tr, err);
    if (!rc) {
        unit_decl *d = calloc(1, sizeof *d);
        if (!d) rc = lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
        for (int i = 0; d && i < LO_NQ; i++) {
            d->deg[i] = is_angle(i) && deg;
            snprintf(d->label[i], sizeof d->label[i], "%s", lo_coord_name(i));
        }
        if (d) {
            snprintf(d->where_deg, sizeof d->where_deg,
                     "angles are in degrees (\"angle_unit\" %s); if they are radians, set "
                     "\"angle_unit\": \"rad\"",
                     json_object_get(obj, "angle_unit") ? "\"deg\"" : "absent: the default");
            snprintf(d->where_rad, sizeof d->where_rad,
                     "\"angle_unit\" is \"rad\"; if the angles are degrees, set \"angle_unit\": "
                     "\"deg\"");
            char up[LO_ERROR_POINTER_MAX];
            rc = check_units(tr, d, doc_ptr(up, sizeof up, pointer, "/angle_unit"), err);
            free(d);
        }
    }
    if (rc) {
        lo_tracking_destroy(tr);
        return rc;
    }
    *out = tr;
    return 0;
}

/* ----------------------------------------------------------------------------
 * text readers */

typedef struct line_reader {
    const char *p, *end;
    int line; /* 1-based number of the line last returned */
} line_reader;

/* Next line into buf (without the newline, trailing \r removed); returns its
 * length or -1 at the end; -2 when the line is longer than size - 1. */
static int next_line(line_reader *r, char *buf, size_t size)
{
    if (r->p >= r->end) return -1;
    const char *nl = memchr(r->p, '\n', (size_t)(r->end - r->p));
    const char *e = nl ? nl : r->end;
    size_t len = (size_t)(e - r->p);
    r->line++;
    const char *s = r->p;
    r->p = nl ? nl + 1 : r->end;
    if (len && s[len - 1] == '\r') len--;
    if (len >= size) return -2;
    memcpy(buf, s, len);
    buf[len] = 0;
    return (int)len;
}

/* Spreadsheets write a UTF-8 byte-order mark before the first header. */
static const char *skip_bom(const char *text, size_t len)
{
    return len >= 3 && !memcmp(text, "\xEF\xBB\xBF", 3) ? text + 3 : text;
}

static int blank(const char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    return !*s;
}

static char *trim(char *s)
{
    while (*s && isspace((unsigned char)*s))
        s++;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1]))
        *--e = 0;
    if (*s == '"' && e > s + 1 && e[-1] == '"') {
        e[-1] = 0;
        s++;
    }
    return s;
}

/* Splits s in place at delim (whitespace runs when delim == ' '); returns the
 * field count or -1 when more than max fields. */
static int split(char *s, char delim, char **fields, int max)
{
    int n = 0;
    if (delim == ' ') {
        char *save = NULL;
        for (char *tok = strtok_r(s, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
            if (n >= max) return -1;
            fields[n++] = tok;
        }
        return n;
    }
    char *f = s;
    for (;;) {
        if (n >= max) return -1;
        char *d = strchr(f, delim);
        if (d) *d = 0;
        fields[n++] = trim(f);
        if (!d) break;
        f = d + 1;
    }
    return n;
}

static int parse_number(const char *s, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    if (end == s) return -1;
    while (*end && isspace((unsigned char)*end))
        end++;
    return *end ? -1 : 0;
}

#define LO_LINE_MAX 65536

/* Reads the table part shared by CSV and .mot: the header fields have been
 * split already. cols[j] = coordinate index of column j (-1: time for j = 0;
 * -2: ignored column). scale[j]: factor to SI. Reads data rows until the end.
 */
static int read_rows(line_reader *r, char *buf, char delim, int ncol, const int *cols,
                     const double *scale, const char *const *names, const char *pointer,
                     int max_samples, const char *origin, lo_tracking **out, lo_error *err)
{
    /* first pass: count rows */
    line_reader scan = *r;
    int rows = 0, len;
    while ((len = next_line(&scan, buf, LO_LINE_MAX)) != -1) {
        if (len == -2)
            return lo_error_set(err, LO_ELIMIT, pointer, "line %d is longer than %d bytes",
                                scan.line, LO_LINE_MAX - 1);
        if (blank(buf) || buf[0] == '#') continue;
        rows++;
        if (rows > max_samples)
            return lo_error_set(
                err, LO_ELIMIT, pointer,
                "more than %d samples (line %d): the limit is %d samples per signal", max_samples,
                scan.line, max_samples);
    }
    if (rows < LO_TRACKING_MIN_SAMPLES)
        return lo_error_set(err, LO_EINVAL, pointer,
                            "%d data rows are too few: give at least %d samples", rows,
                            LO_TRACKING_MIN_SAMPLES);
    lo_tracking *tr = tracking_alloc(rows);
    if (!tr) return lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    snprintf(tr->origin, sizeof tr->origin, "%s", origin);
    int rc = 0;
    for (int j = 1; j < ncol && !rc; j++) {
        if (cols[j] < 0) continue;
        tr->v[cols[j]] = malloc((size_t)rows * sizeof(double));
        if (!tr->v[cols[j]]) rc = lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    }
    char *fields[LO_TRACKING_MAX_COLUMNS + 1];
    int k = 0;
    while (!rc && (len = next_line(r, buf, LO_LINE_MAX)) != -1) {
        if (blank(buf) || buf[0] == '#') continue;
        int nf = split(buf, delim, fields, LO_TRACKING_MAX_COLUMNS + 1);
        if (nf != ncol) {
            rc = lo_error_set(err, LO_EINVAL, pointer,
                              "line %d has %d columns but the header has %d", r->line, nf, ncol);
            break;
        }
        for (int j = 0; j < ncol; j++) {
            if (j > 0 && cols[j] == -2) continue;
            double v;
            if (parse_number(fields[j], &v)) {
                rc = lo_error_set(err, LO_EINVAL, pointer,
                                  "line %d, column %d (%s): '%.40s' is not a number", r->line,
                                  j + 1, names[j], fields[j]);
                break;
            }
            if (!isfinite(v)) {
                rc = lo_error_set(err, LO_EINVAL, pointer,
                                  "line %d, column %d (%s): the value is not finite (NaN or "
                                  "infinity): fill or cut the gap",
                                  r->line, j + 1, names[j]);
                break;
            }
            if (j == 0)
                tr->t[k] = v;
            else
                tr->v[cols[j]][k] = v * scale[j];
        }
        if (!rc) rc = check_time(tr, k, pointer, err, pointer, r->line);
        k++;
    }
    if (!rc) rc = finish(tr, err);
    if (rc) {
        lo_tracking_destroy(tr);
        return rc;
    }
    *out = tr;
    return 0;
}

/* --------------------------------------------------------------------- column labels */

/* How a header is read: .mot/.sto files come from other programs and carry columns landopt has
 * no use for (muscle states, speeds, a 3D model's other coordinates), which are ignored and
 * listed; a CSV is written for landopt, so an unknown name there is a typo and an error. The
 * job's "columns" object maps labels to coordinates (or to null: ignore) before either. */
typedef struct header_map {
    int lenient;
    const json_t *columns; /* {"<label>": "<coordinate>" | null}, or NULL */
    char style[64];        /* out: the label style */
    char ignored[200];     /* out: labels not used, comma-separated (truncated with ...) */
} header_map;

static void note_ignored(header_map *hm, const char *label)
{
    size_t l = strlen(hm->ignored);
    if (l + 4 >= sizeof hm->ignored) return;
    if (l && !strcmp(hm->ignored + l - 3, "...")) return;
    int n = snprintf(hm->ignored + l, sizeof hm->ignored - l, "%s%s", l ? ", " : "", label);
    if (n < 0 || (size_t)n >= sizeof hm->ignored - l)
        snprintf(hm->ignored + (l ? l : 0), sizeof hm->ignored - l, "%s...", l ? ", " : "");
}

/* Maps header names to coordinates (cols[j]: coordinate, -1 time, -2 ignored); rejects
 * duplicates, unknown names (CSV), a "columns" entry for a label the file lacks, and a header
 * where nothing is a coordinate. */
static int map_header(char **fields, int nf, int line, header_map *hm, const char *pointer,
                      int *cols, lo_error *err)
{
    if (nf < 2)
        return lo_error_set(err, LO_EINVAL, pointer,
                            "line %d: the header needs 'time' and at least one coordinate column",
                            line);
    if (strcmp(fields[0], "time") && strcmp(fields[0], "t") && strcmp(fields[0], "time_s"))
        return lo_error_set(err, LO_EINVAL, pointer,
                            "line %d: the first column must be 'time', not '%.40s'", line,
                            fields[0]);
    snprintf(hm->style, sizeof hm->style, "%s", lo_opensim_label_style(fields + 1, nf - 1));
    hm->ignored[0] = 0;
    const char *key;
    const json_t *val;
    json_object_foreach((json_t *)hm->columns, key, val)
    {
        int found = 0;
        for (int j = 1; j < nf && !found; j++)
            found = !strcmp(fields[j], key);
        if (!found)
            return lo_error_set(err, LO_EINVAL, pointer,
                                "\"columns\" maps '%.60s' but the file has no such column (line %d "
                                "has %d labels, %s)",
                                key, line, nf, hm->style);
    }
    cols[0] = -1;
    int matched = 0;
    for (int j = 1; j < nf; j++) {
        int c = -1, kind;
        const json_t *m = json_object_get(hm->columns, fields[j]);
        if (m) {
            kind = json_is_null(m) ? LO_LABEL_OTHER : LO_LABEL_COORD;
            if (!json_is_null(m))
                c = lo_coord_index(json_string_value(m) ? json_string_value(m) : "");
            if (!json_is_null(m) && c < 0)
                return lo_error_set(err, LO_EINVAL, pointer,
                                    "\"columns\" maps '%.60s' to something that is not a model "
                                    "coordinate: give a name such as \"knee_angle_r\", or null to "
                                    "ignore the column",
                                    fields[j]);
        } else {
            kind = lo_opensim_label(fields[j], &c);
        }
        if (kind != LO_LABEL_COORD) {
            if (kind == LO_LABEL_UNKNOWN && !hm->lenient)
                return lo_error_set(
                    err, LO_EINVAL, pointer,
                    "line %d, column %d: '%.60s' is not a model coordinate; columns "
                    "are named as the model's coordinates (trunk_tx, trunk_ty, "
                    "trunk_tilt, hip_flexion_r, knee_angle_r, ankle_angle_r, ..._l), "
                    "as OpenSim 4 state paths (/jointset/<joint>/<coordinate>/value) "
                    "or mapped by the job's tracking \"columns\" object",
                    line, j + 1, fields[j]);
            if (kind == LO_LABEL_UNKNOWN || kind == LO_LABEL_OUT_OF_PLANE)
                note_ignored(hm, fields[j]);
            cols[j] = -2;
            continue;
        }
        for (int i = 1; i < j; i++)
            if (cols[i] == c)
                return lo_error_set(err, LO_EINVAL, pointer,
                                    "line %d, column %d: '%s' appears twice (columns %d and %d)",
                                    line, j + 1, lo_coord_name(c), i + 1, j + 1);
        cols[j] = c;
        matched++;
    }
    if (!matched) {
        char found[200] = "";
        for (int j = 1; j < nf && strlen(found) < 120; j++)
            snprintf(found + strlen(found), sizeof found - strlen(found), "%s%.60s",
                     j > 1 ? ", " : "", fields[j]);
        return lo_error_set(err, LO_EINVAL, pointer,
                            "line %d: none of the %d columns is a model coordinate; found %s%s "
                            "(%s). Name them as landopt's coordinates (knee_angle_r, ...; "
                            "pelvis_tx/ty/tilt for the trunk) or OpenSim 4 paths "
                            "/jointset/<joint>/<coordinate>/value, or map them with the tracking "
                            "\"columns\" object {\"<label>\": \"<coordinate>\"}",
                            line, nf - 1, found, strlen(found) >= 120 ? ", ..." : "", hm->style);
    }
    return 0;
}

/* The last step of a file reader: the data's units against what the file declares (decl), and
 * the header's style and ignored columns into the result; frees *out on a units error. rc is
 * the reader's status so far (returned as it is when nonzero). */
static int finish_read(int rc, lo_tracking **out, const unit_decl *decl, const header_map *hm,
                       const char *pointer, lo_error *err)
{
    if (rc) return rc;
    if ((rc = check_units(*out, decl, pointer, err))) {
        lo_tracking_destroy(*out);
        *out = NULL;
        return rc;
    }
    snprintf((*out)->style, sizeof(*out)->style, "%s", hm->style);
    snprintf((*out)->ignored, sizeof(*out)->ignored, "%s", hm->ignored);
    return 0;
}


/* -------------------------------------------------------------------------- CSV and .mot */

int lo_tracking_parse_csv_ex(const char *text, size_t len, int angle_unit_deg, int unit_given,
                             const json_t *columns, const char *pointer, int max_samples,
                             lo_tracking **out, lo_error *err)
{
    char *buf = malloc(LO_LINE_MAX), *units = malloc(LO_LINE_MAX);
    unit_decl *decl = calloc(1, sizeof *decl);
    if (!buf || !units || !decl) {
        free(buf);
        free(units);
        free(decl);
        return lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    }
    line_reader r = {skip_bom(text, len), text + len, 0};
    int n, rc = 0;
    do
        n = next_line(&r, buf, LO_LINE_MAX);
    while (n >= 0 && (blank(buf) || buf[0] == '#'));
    char *fields[LO_TRACKING_MAX_COLUMNS + 1];
    int cols[LO_TRACKING_MAX_COLUMNS + 1];
    double scale[LO_TRACKING_MAX_COLUMNS + 1];
    char *names[LO_TRACKING_MAX_COLUMNS + 1];
    int nf = 0, units_line = 0;
    char delim = ',';
    header_map hm = {0, columns, "", ""};
    if (n == -2)
        rc = lo_error_set(err, LO_ELIMIT, pointer, "line %d is longer than %d bytes", r.line,
                          LO_LINE_MAX - 1);
    else if (n < 0)
        rc = lo_error_set(err, LO_EINVAL, pointer,
                          "the CSV text is empty: it needs a header row (time, coordinate names) "
                          "and data rows");
    if (!rc) {
        if (!strchr(buf, ',') && strchr(buf, '\t'))
            delim = '\t';
        else if (!strchr(buf, ',') && strchr(buf, ';'))
            delim = ';';
        nf = split(buf, delim, fields, LO_TRACKING_MAX_COLUMNS + 1);
        if (nf < 0)
            rc = lo_error_set(err, LO_ELIMIT, pointer, "line %d has more than %d columns", r.line,
                              LO_TRACKING_MAX_COLUMNS);
        else
            rc = map_header(fields, nf, r.line, &hm, pointer, cols, err);
    }
    for (int j = 0; !rc && j < nf; j++) {
        names[j] = fields[j];
        scale[j] =
            j > 0 && cols[j] >= 0 && is_angle(cols[j]) && angle_unit_deg ? LO_PI / 180.0 : 1.0;
    }
    /* optional units row: the first field is not a number */
    if (!rc) {
        line_reader peek = r;
        int m;
        do
            m = next_line(&peek, units, LO_LINE_MAX);
        while (m >= 0 && (blank(units) || units[0] == '#'));
        double first_value; /* only whether the units row's first field parses as a number */
        char *ufields[LO_TRACKING_MAX_COLUMNS + 1];
        if (m >= 0) {
            int nu = split(units, delim, ufields, LO_TRACKING_MAX_COLUMNS + 1);
            if (nu > 0 && parse_number(ufields[0], &first_value) != 0) {
                r = peek;
                units_line = r.line;
                if (nu != nf)
                    rc = lo_error_set(err, LO_EINVAL, pointer,
                                      "line %d: the units row has %d columns but the header has %d",
                                      r.line, nu, nf);
                for (int j = 0; !rc && j < nf; j++) {
                    const char *u = ufields[j];
                    if (j == 0) {
                        if (strcmp(u, "s"))
                            rc = lo_error_set(err, LO_EINVAL, pointer,
                                              "line %d, column 1: time must be in s, not '%.20s'",
                                              r.line, u);
                        continue;
                    }
                    if (cols[j] < 0) continue;
                    if (is_angle(cols[j])) {
                        if (!strcmp(u, "deg"))
                            scale[j] = LO_PI / 180.0;
                        else if (!strcmp(u, "rad"))
                            scale[j] = 1.0;
                        else
                            rc = lo_error_set(err, LO_EINVAL, pointer,
                                              "line %d, column %d (%s): an angle's unit must be "
                                              "deg or rad, not '%.20s'",
                                              r.line, j + 1, names[j], u);
                    } else if (strcmp(u, "m")) {
                        rc = lo_error_set(err, LO_EINVAL, pointer,
                                          "line %d, column %d (%s): a position's unit must be m, "
                                          "not '%.20s'",
                                          r.line, j + 1, names[j], u);
                    }
                }
            }
        }
    }
    if (!rc) {
        decl_columns(decl, names, cols, scale, nf);
        if (units_line) {
            snprintf(decl->where_deg, sizeof decl->where_deg,
                     "the units row (line %d) says deg; if the column holds radians, write rad "
                     "for it there",
                     units_line);
            snprintf(decl->where_rad, sizeof decl->where_rad,
                     "the units row (line %d) says rad; if the column holds degrees, write deg "
                     "for it there",
                     units_line);
        } else {
            snprintf(decl->where_deg, sizeof decl->where_deg,
                     "the file has no units row, so angles are in %s (deg); add a units row "
                     "(s, m, rad per column) or set \"angle_unit\": \"rad\"",
                     unit_given ? "the job's \"angle_unit\"" : "the default unit");
            snprintf(decl->where_rad, sizeof decl->where_rad,
                     "the file has no units row, so angles are in %s (rad); add a units row "
                     "(s, m, deg per column) or set \"angle_unit\": \"deg\"",
                     unit_given ? "the job's \"angle_unit\"" : "the default unit");
        }
    }
    /* names[] point into buf, which read_rows reuses: copy them first */
    char(*namebuf)[96] = malloc((LO_TRACKING_MAX_COLUMNS + 1) * sizeof *namebuf);
    const char *cnames[LO_TRACKING_MAX_COLUMNS + 1];
    if (!rc && !namebuf) rc = lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    for (int j = 0; !rc && j < nf; j++) {
        snprintf(namebuf[j], sizeof namebuf[j], "%s", names[j]);
        cnames[j] = namebuf[j];
    }
    if (!rc)
        rc = read_rows(&r, buf, delim, nf, cols, scale, cnames, pointer, max_samples, "csv", out,
                       err);
    rc = finish_read(rc, out, decl, &hm, pointer, err);
    free(namebuf);
    free(buf);
    free(units);
    free(decl);
    return rc;
}

int lo_tracking_parse_csv(const char *text, size_t len, int angle_unit_deg, const char *pointer,
                          int max_samples, lo_tracking **out, lo_error *err)
{
    return lo_tracking_parse_csv_ex(text, len, angle_unit_deg, 0, NULL, pointer, max_samples, out,
                                    err);
}

static int strieq(const char *a, const char *b)
{
    return strcasecmp(a, b) == 0;
}

int lo_tracking_parse_mot_ex(const char *text, size_t len, const json_t *columns,
                             const char *pointer, int max_samples, lo_tracking **out, lo_error *err)
{
    char *buf = malloc(LO_LINE_MAX);
    unit_decl *decl = calloc(1, sizeof *decl);
    if (!buf || !decl) {
        free(buf);
        free(decl);
        return lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    }
    line_reader r = {skip_bom(text, len), text + len, 0};
    int n, rc = 0, in_degrees = -1, seen_end = 0, deg_line = 0;
    while (!rc && (n = next_line(&r, buf, LO_LINE_MAX)) != -1) {
        if (n == -2) {
            rc = lo_error_set(err, LO_ELIMIT, pointer, "line %d is longer than %d bytes", r.line,
                              LO_LINE_MAX - 1);
            break;
        }
        char *s = trim(buf);
        if (strieq(s, "endheader")) {
            seen_end = 1;
            break;
        }
        char *eq = strchr(s, '=');
        if (eq) {
            *eq = 0;
            char *key = trim(s), *val = trim(eq + 1);
            if (strieq(key, "inDegrees")) {
                deg_line = r.line;
                if (strieq(val, "yes"))
                    in_degrees = 1;
                else if (strieq(val, "no"))
                    in_degrees = 0;
                else
                    rc = lo_error_set(err, LO_EINVAL, pointer,
                                      "line %d: inDegrees must be yes or no, not '%.20s'", r.line,
                                      val);
            }
        }
    }
    if (!rc && !seen_end)
        rc = lo_error_set(err, LO_EINVAL, pointer,
                          "no 'endheader' line: an OpenSim .mot/.sto file has a header ending in "
                          "'endheader', then a row of column labels");
    if (!rc && in_degrees < 0)
        rc = lo_error_set(err, LO_EINVAL, pointer,
                          "the header does not say inDegrees=yes or inDegrees=no: add the line "
                          "(OpenSim writes states in radians, inDegrees=no, and motions from its "
                          "tools in degrees, inDegrees=yes)");
    char *fields[LO_TRACKING_MAX_COLUMNS + 1];
    int cols[LO_TRACKING_MAX_COLUMNS + 1], nf = 0;
    double scale[LO_TRACKING_MAX_COLUMNS + 1];
    char(*namebuf)[96] = malloc((LO_TRACKING_MAX_COLUMNS + 1) * sizeof *namebuf);
    const char *cnames[LO_TRACKING_MAX_COLUMNS + 1];
    header_map hm = {1, columns, "", ""};
    if (!rc && !namebuf) rc = lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    if (!rc) {
        do
            n = next_line(&r, buf, LO_LINE_MAX);
        while (n >= 0 && blank(buf));
        if (n < 0)
            rc = lo_error_set(err, LO_EINVAL, pointer,
                              "no column labels after 'endheader' (time, then coordinate names)");
    }
    if (!rc) {
        nf = split(buf, strchr(buf, '\t') ? '\t' : ' ', fields, LO_TRACKING_MAX_COLUMNS + 1);
        for (int j = 0; nf > 0 && j < nf; j++)
            fields[j] = trim(fields[j]);
        if (nf < 0)
            rc = lo_error_set(err, LO_ELIMIT, pointer, "line %d has more than %d columns", r.line,
                              LO_TRACKING_MAX_COLUMNS);
        else
            rc = map_header(fields, nf, r.line, &hm, pointer, cols, err);
    }
    for (int j = 0; !rc && j < nf; j++) {
        snprintf(namebuf[j], sizeof namebuf[j], "%s", fields[j]);
        cnames[j] = namebuf[j];
        scale[j] = j > 0 && cols[j] >= 0 && is_angle(cols[j]) && in_degrees ? LO_PI / 180.0 : 1.0;
    }
    if (!rc) {
        decl_columns(decl, fields, cols, scale, nf);
        snprintf(decl->where_deg, sizeof decl->where_deg,
                 "line %d says inDegrees=yes; if the file holds radians, write inDegrees=no there",
                 deg_line);
        snprintf(decl->where_rad, sizeof decl->where_rad,
                 "line %d says inDegrees=no; if the file holds degrees, write inDegrees=yes there",
                 deg_line);
        rc = read_rows(&r, buf, strchr(text, '\t') ? '\t' : ' ', nf, cols, scale, cnames, pointer,
                       max_samples, "mot", out, err);
    }
    rc = finish_read(rc, out, decl, &hm, pointer, err);
    free(namebuf);
    free(buf);
    free(decl);
    return rc;
}

int lo_tracking_parse_mot(const char *text, size_t len, const char *pointer, int max_samples,
                          lo_tracking **out, lo_error *err)
{
    return lo_tracking_parse_mot_ex(text, len, NULL, pointer, max_samples, out, err);
}

/* ------------------------------------------------------------------------------
 * the dispatcher */

/* The bundled data sets: data/<file> compiled into the library (api/CMakeLists.txt), so the
 * process that runs a job has them wherever it runs. An operator's $LANDOPT_DATA_DIR/<file>
 * comes first (a data set of their own, or a corrected one). */
#define LO_BUNDLED(sym)                                                                            \
    extern const unsigned char sym[];                                                              \
    extern const size_t sym##_len;
LO_BUNDLED(lo_data_reference_landing_csv)
LO_BUNDLED(lo_data_reference_landing_noisy_csv)
LO_BUNDLED(lo_data_reference_landing_sigma_json)
#undef LO_BUNDLED
static const struct {
    const char *file;
    const unsigned char *bytes;
    const size_t *len;
} bundled[] = {
    {"reference_landing.csv", lo_data_reference_landing_csv, &lo_data_reference_landing_csv_len},
    {"reference_landing_noisy.csv", lo_data_reference_landing_noisy_csv,
     &lo_data_reference_landing_noisy_csv_len},
    {"reference_landing_sigma.json", lo_data_reference_landing_sigma_json,
     &lo_data_reference_landing_sigma_json_len},
};
#define LO_BUNDLED_SETS "reference_landing, reference_landing_noisy"

const char *lo_tracking_data_dir(void)
{
    const char *d = getenv("LANDOPT_DATA_DIR");
    return d && *d ? d : NULL;
}

/* The text of data file `file` of data set `name`: $LANDOPT_DATA_DIR/file, else the bundled
 * copy. *text new (free), NUL-terminated. LO_EINVAL naming pointer when neither has it. */
static int data_file(const char *file, const char *name, long max_bytes, char **text, size_t *len,
                     const char *pointer, lo_error *err)
{
    const char *dir = lo_tracking_data_dir();
    char path[1024];
    if (dir && snprintf(path, sizeof path, "%s/%s", dir, file) < (int)sizeof path) {
        FILE *f = fopen(path, "rb");
        if (f) {
            fclose(f);
            return lo_file_read(path, max_bytes, pointer, text, len, err);
        }
    }
    for (size_t k = 0; k < sizeof bundled / sizeof bundled[0]; k++) {
        if (strcmp(bundled[k].file, file)) continue;
        if ((long)*bundled[k].len > max_bytes)
            return lo_error_set(err, LO_ELIMIT, pointer, "%s is larger than %ld bytes", file,
                                max_bytes);
        *text = malloc(*bundled[k].len + 1);
        if (!*text) return lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
        memcpy(*text, bundled[k].bytes, *bundled[k].len + 1);
        *len = *bundled[k].len;
        return 0;
    }
    if (dir)
        return lo_error_set(err, LO_EINVAL, pointer,
                            "there is no data set '%s' (%s): the bundled ones are " LO_BUNDLED_SETS
                            ", or put %s into %s",
                            name, file, file, dir);
    return lo_error_set(err, LO_EINVAL, pointer,
                        "there is no data set '%s' (%s): the bundled ones are " LO_BUNDLED_SETS
                        ", or set LANDOPT_DATA_DIR to a directory holding %s",
                        name, file, file);
}

int lo_tracking_reference_sigma(const char *name, const char *pointer, json_t **out, lo_error *err)
{
    char file[128];
    snprintf(file, sizeof file, "%.64s_sigma.json", name ? name : "");
    char *text = NULL;
    size_t len = 0;
    int rc = data_file(file, name ? name : "", 1L << 20, &text, &len, pointer, err);
    if (rc) return rc;
    json_error_t je;
    json_t *obj = json_loadb(text, len, 0, &je);
    free(text);
    if (!json_is_object(obj)) {
        json_decref(obj);
        return lo_error_set(err, LO_EINVAL, pointer, "%s is not a JSON object of sigmas (%s)", file,
                            je.text);
    }
    *out = obj;
    return 0;
}

static int check_keys(const json_t *obj, const char *const *allowed, const char *pointer,
                      lo_error *err)
{
    const char *key;
    const json_t *v;
    json_object_foreach((json_t *)obj, key, v)
    {
        int ok = 0;
        for (int k = 0; allowed[k]; k++)
            ok |= !strcmp(key, allowed[k]);
        if (!ok) {
            char p[LO_ERROR_POINTER_MAX];
            char list[200] = "";
            for (int k = 0; allowed[k]; k++) {
                strncat(list, k ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, allowed[k], sizeof list - strlen(list) - 1);
            }
            return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/%s", key),
                                "unknown field '%s' in this form of tracking data; allowed: %s",
                                key, list);
        }
    }
    return 0;
}

int lo_tracking_from_json(const json_t *tracking, const char *pointer, int max_samples,
                          long max_bytes, lo_tracking **out, lo_error *err)
{
    char p[LO_ERROR_POINTER_MAX];
    if (!json_is_object(tracking))
        return lo_error_set(err, LO_EINVAL, pointer,
                            "'tracking' must be an object: {\"reference\": name}, {\"format\": "
                            "\"csv\"|\"mot\"|\"sto\"|\"json\", \"content\": text}, or "
                            "{\"time\": [..], \"signals\": {..}}");
    int interp = LO_INTERP_CUBIC;
    const json_t *ji = json_object_get(tracking, "interpolation");
    if (ji) {
        const char *s = json_string_value(ji);
        if (!s || (strcmp(s, "cubic") && strcmp(s, "linear")))
            return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/interpolation"),
                                "'interpolation' must be \"cubic\" or \"linear\"");
        interp = !strcmp(s, "linear") ? LO_INTERP_LINEAR : LO_INTERP_CUBIC;
    }
    lo_tracking *tr = NULL;
    int rc;
    const json_t *ref = json_object_get(tracking, "reference");
    const json_t *fmt = json_object_get(tracking, "format");
    if (ref) {
        static const char *const allowed[] = {"reference", "interpolation", NULL};
        if ((rc = check_keys(tracking, allowed, pointer, err))) return rc;
        const char *name = json_string_value(ref);
        size_t nl = name ? strlen(name) : 0;
        int ok = nl > 0 && nl <= 64;
        for (size_t k = 0; ok && k < nl; k++)
            ok = isalnum((unsigned char)name[k]) || name[k] == '_' || name[k] == '-';
        if (!ok)
            return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/reference"),
                                "'reference' must name a bundled data set (letters, digits, _ "
                                "and -, at most 64), e.g. \"reference_landing\"");
        char file[80];
        snprintf(file, sizeof file, "%s.csv", name);
        char *text = NULL;
        size_t len = 0;
        if ((rc = data_file(file, name, max_bytes, &text, &len,
                            doc_ptr(p, sizeof p, pointer, "/reference"), err)))
            return rc;
        rc = lo_tracking_parse_csv(text, len, 1, doc_ptr(p, sizeof p, pointer, "/reference"),
                                   max_samples, &tr, err);
        free(text);
        if (rc) return rc;
        snprintf(tr->origin, sizeof tr->origin, "reference:%s", name);
    } else if (fmt) {
        static const char *const allowed[] = {"format",        "content", "angle_unit",
                                              "interpolation", "columns", NULL};
        if ((rc = check_keys(tracking, allowed, pointer, err))) return rc;
        const char *f = json_string_value(fmt);
        if (!f || (strcmp(f, "csv") && strcmp(f, "mot") && strcmp(f, "sto") && strcmp(f, "json")))
            return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/format"),
                                "'format' must be \"csv\", \"mot\", \"sto\" or \"json\"");
        const json_t *columns = json_object_get(tracking, "columns");
        if (columns) {
            char colp[LO_ERROR_POINTER_MAX];
            doc_ptr(colp, sizeof colp, pointer, "/columns");
            if (!json_is_object(columns) || !strcmp(f, "json"))
                return lo_error_set(err, LO_EINVAL, colp,
                                    "'columns' maps a CSV, .mot or .sto file's labels to model "
                                    "coordinates: an object {\"<label>\": \"<coordinate>\" | "
                                    "null}");
            const char *key;
            const json_t *v;
            json_object_foreach((json_t *)columns, key, v)
            {
                if (json_is_null(v) ||
                    (json_is_string(v) && lo_coord_index(json_string_value(v)) >= 0))
                    continue;
                return lo_error_set(err, LO_EINVAL,
                                    doc_ptr(colp, sizeof colp, pointer, "/columns/%s", key),
                                    "'%.60s' must map to a model coordinate (trunk_tx, ..., "
                                    "knee_angle_r, ...) or to null to ignore the column",
                                    key);
            }
        }
        const json_t *content = json_object_get(tracking, "content");
        char cp[LO_ERROR_POINTER_MAX];
        doc_ptr(cp, sizeof cp, pointer, "/content");
        if (!json_is_string(content))
            return lo_error_set(err, LO_EINVAL, cp,
                                "'content' must be the file's text as a JSON string");
        size_t len = json_string_length(content);
        if ((long)len > max_bytes)
            return lo_error_set(err, LO_ELIMIT, cp,
                                "the content has %zu bytes; the limit is %ld bytes", len,
                                max_bytes);
        const char *text = json_string_value(content);
        int deg, rc_unit = parse_angle_unit(tracking, pointer, &deg, err);
        if (rc_unit) return rc_unit;
        if (!strcmp(f, "csv"))
            rc = lo_tracking_parse_csv_ex(text, len, deg,
                                          json_object_get(tracking, "angle_unit") != NULL, columns,
                                          cp, max_samples, &tr, err);
        else if (!strcmp(f, "mot") || !strcmp(f, "sto")) {
            rc = lo_tracking_parse_mot_ex(text, len, columns, cp, max_samples, &tr, err);
            if (!rc) snprintf(tr->origin, sizeof tr->origin, "%s", f);
        } else {
            json_error_t je;
            json_t *doc = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
            if (!doc)
                return lo_error_set(err, LO_EPARSE, cp, "line %d, column %d: %s", je.line,
                                    je.column, je.text);
            const json_t *au = json_object_get(tracking, "angle_unit");
            if (au && json_is_object(doc) && !json_object_get(doc, "angle_unit"))
                json_object_set(doc, "angle_unit", (json_t *)au);
            /* errors inside point at the content; name the element in the sentence */
            rc = parse_arrays(doc, "", max_samples, &tr, err);
            if (rc && err) {
                char inner[LO_ERROR_POINTER_MAX], text2[LO_ERROR_TEXT_MAX];
                snprintf(inner, sizeof inner, "%s", err->pointer);
                snprintf(text2, sizeof text2, "%s", err->text);
                lo_error_set(err, rc, cp, "in the JSON content at %s: %s", inner[0] ? inner : "/",
                             text2);
            }
            json_decref(doc);
            if (!rc) snprintf(tr->origin, sizeof tr->origin, "json");
        }
        if (rc) return rc;
    } else if (json_object_get(tracking, "time") || json_object_get(tracking, "signals")) {
        static const char *const allowed[] = {"time", "signals", "angle_unit", "interpolation",
                                              NULL};
        if ((rc = check_keys(tracking, allowed, pointer, err))) return rc;
        if ((rc = parse_arrays(tracking, pointer, max_samples, &tr, err))) return rc;
    } else {
        return lo_error_set(err, LO_EINVAL, pointer,
                            "'tracking' needs \"reference\", \"format\" + \"content\", or "
                            "\"time\" + \"signals\"");
    }
    tr->interp = interp;
    *out = tr;
    return 0;
}

const char *lo_tracking_format_of_path(const char *path)
{
    const char *dot = strrchr(path, '.');
    if (!dot || strchr(dot, '/')) return NULL;
    if (!strcasecmp(dot, ".csv")) return "csv";
    if (!strcasecmp(dot, ".mot")) return "mot";
    if (!strcasecmp(dot, ".sto")) return "sto";
    if (!strcasecmp(dot, ".json")) return "json";
    return NULL;
}
