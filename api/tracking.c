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

/* OpenSim gait2392 names of our trunk coordinates (the pelvis carries the trunk
 * in 2D models). */
static int coord_index_any(const char *name)
{
    int i = lo_coord_index(name);
    if (i >= 0) return i;
    if (!strncmp(name, "q/", 2)) return lo_coord_index(name + 2); /* a landopt result's column */
    if (!strcmp(name, "pelvis_tx")) return LO_Q_TRUNK_TX;
    if (!strcmp(name, "pelvis_ty")) return LO_Q_TRUNK_TY;
    if (!strcmp(name, "pelvis_tilt")) return LO_Q_TRUNK_TILT;
    return -1;
}

/* gait2392 coordinates that a sagittal model does not have: ignored in .mot
 * files. */
static int opensim_out_of_plane(const char *name)
{
    static const char *const names[] = {"pelvis_list",     "pelvis_rotation",  "pelvis_tz",
                                        "hip_adduction_r", "hip_rotation_r",   "hip_adduction_l",
                                        "hip_rotation_l",  "subtalar_angle_r", "subtalar_angle_l",
                                        "mtp_angle_r",     "mtp_angle_l",      "lumbar_extension",
                                        "lumbar_bending",  "lumbar_rotation"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
        if (!strcmp(name, names[k])) return 1;
    return 0;
}

static uint64_t fnv1a(uint64_t h, const void *data, size_t len)
{
    const unsigned char *p = data;
    for (size_t k = 0; k < len; k++) {
        h ^= p[k];
        h *= 1099511628211ULL;
    }
    return h;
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

static int finish(lo_tracking *tr, lo_error *err)
{
    double *work = malloc((size_t)tr->n * sizeof(double));
    if (!work) return lo_error_set(err, LO_ENOMEM, "", "out of memory reading tracking data");
    uint64_t h = 1469598103934665603ULL;
    h = fnv1a(h, tr->t, (size_t)tr->n * sizeof(double));
    for (int i = 0; i < LO_NQ; i++) {
        if (!tr->v[i]) continue;
        h = fnv1a(h, &i, sizeof i);
        h = fnv1a(h, tr->v[i], (size_t)tr->n * sizeof(double));
        tr->m2[i] = calloc((size_t)tr->n, sizeof(double));
        if (!tr->m2[i]) {
            free(work);
            return lo_error_set(err, LO_ENOMEM, "", "out of memory reading tracking data");
        }
        spline_m2(tr->t, tr->v[i], tr->n, tr->m2[i], work);
    }
    tr->hash = h;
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

int lo_tracking_check(const lo_tracking *tr, const int *need, int nneed, double t0, double t1,
                      const char *pointer, lo_error *err)
{
    for (int k = 0; k < nneed; k++)
        if (!tr->v[need[k]])
            return lo_error_set(err, LO_EINVAL, pointer,
                                "the tracking data have no signal '%s'; it is needed (tracked, or "
                                "for the initial guess): add it, or remove it from /inputs/sigma",
                                lo_coord_name(need[k]));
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

/* Maps header names to coordinates; rejects duplicates and unknown names
 * (ignore_opensim: skip gait2392's out-of-plane coordinates). */
static int map_header(char **fields, int nf, int line, int ignore_opensim, const char *pointer,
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
    cols[0] = -1;
    for (int j = 1; j < nf; j++) {
        int c = coord_index_any(fields[j]);
        if (c < 0) {
            if ((ignore_opensim && opensim_out_of_plane(fields[j])) || strchr(fields[j], '/')) {
                cols[j] = -2; /* out of plane, or another series of a landopt result */
                continue;
            }
            return lo_error_set(err, LO_EINVAL, pointer,
                                "line %d, column %d: '%.60s' is not a model coordinate; columns "
                                "are named as the model's coordinates (trunk_tx, trunk_ty, "
                                "trunk_tilt, hip_flexion_r, knee_angle_r, ankle_angle_r, ..._l)",
                                line, j + 1, fields[j]);
        }
        for (int i = 1; i < j; i++)
            if (cols[i] == c)
                return lo_error_set(err, LO_EINVAL, pointer,
                                    "line %d, column %d: '%s' appears twice", line, j + 1,
                                    lo_coord_name(c));
        cols[j] = c;
    }
    return 0;
}

int lo_tracking_parse_csv(const char *text, size_t len, int angle_unit_deg, const char *pointer,
                          int max_samples, lo_tracking **out, lo_error *err)
{
    char *buf = malloc(LO_LINE_MAX), *units = malloc(LO_LINE_MAX);
    if (!buf || !units) {
        free(buf);
        free(units);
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
    int nf = 0;
    char delim = ',';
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
            rc = map_header(fields, nf, r.line, 0, pointer, cols, err);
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
    /* names[] point into buf, which read_rows reuses: copy them first */
    char(*namebuf)[48] = malloc((LO_TRACKING_MAX_COLUMNS + 1) * sizeof *namebuf);
    const char *cnames[LO_TRACKING_MAX_COLUMNS + 1];
    if (!rc && !namebuf) rc = lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    for (int j = 0; !rc && j < nf; j++) {
        snprintf(namebuf[j], sizeof namebuf[j], "%s", names[j]);
        cnames[j] = namebuf[j];
    }
    if (!rc)
        rc = read_rows(&r, buf, delim, nf, cols, scale, cnames, pointer, max_samples, "csv", out,
                       err);
    free(namebuf);
    free(buf);
    free(units);
    return rc;
}

static int strieq(const char *a, const char *b)
{
    return strcasecmp(a, b) == 0;
}

int lo_tracking_parse_mot(const char *text, size_t len, const char *pointer, int max_samples,
                          lo_tracking **out, lo_error *err)
{
    char *buf = malloc(LO_LINE_MAX);
    if (!buf) return lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    line_reader r = {skip_bom(text, len), text + len, 0};
    int n, rc = 0, in_degrees = -1, seen_end = 0;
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
                          "no 'endheader' line: an OpenSim .mot file has a header ending in "
                          "'endheader', then a row of column labels");
    if (!rc && in_degrees < 0)
        rc = lo_error_set(err, LO_EINVAL, pointer,
                          "the header does not say inDegrees=yes or inDegrees=no");
    char *fields[LO_TRACKING_MAX_COLUMNS + 1];
    int cols[LO_TRACKING_MAX_COLUMNS + 1], nf = 0;
    double scale[LO_TRACKING_MAX_COLUMNS + 1];
    char(*namebuf)[48] = malloc((LO_TRACKING_MAX_COLUMNS + 1) * sizeof *namebuf);
    const char *cnames[LO_TRACKING_MAX_COLUMNS + 1];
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
            rc = map_header(fields, nf, r.line, 1, pointer, cols, err);
    }
    for (int j = 0; !rc && j < nf; j++) {
        snprintf(namebuf[j], sizeof namebuf[j], "%s", fields[j]);
        cnames[j] = namebuf[j];
        scale[j] = j > 0 && cols[j] >= 0 && is_angle(cols[j]) && in_degrees ? LO_PI / 180.0 : 1.0;
    }
    if (!rc)
        rc = read_rows(&r, buf, strchr(text, '\t') ? '\t' : ' ', nf, cols, scale, cnames, pointer,
                       max_samples, "mot", out, err);
    free(namebuf);
    free(buf);
    return rc;
}

/* ------------------------------------------------------------------------------
 * the dispatcher */

const char *lo_tracking_data_dir(void)
{
    const char *d = getenv("LANDOPT_DATA_DIR");
    if (d && *d) return d;
#ifdef LANDOPT_SOURCE_DIR
    return LANDOPT_SOURCE_DIR "/data";
#else
    return "data";
#endif
}

static int read_file(const char *path, long max_bytes, char **text, size_t *len,
                     const char *pointer, const char *name, lo_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return lo_error_set(err, LO_EINVAL, pointer,
                            "there is no reference data set '%s' (looked for %s)", name, path);
    if (fseek(f, 0, SEEK_END) != 0) {
        fclose(f);
        return lo_error_set(err, LO_EIO, pointer, "cannot read %s", path);
    }
    long size = ftell(f);
    if (size < 0 || size > max_bytes) {
        fclose(f);
        return lo_error_set(err, LO_ELIMIT, pointer, "%s is larger than %ld bytes", path,
                            max_bytes);
    }
    rewind(f);
    *text = malloc((size_t)size + 1);
    if (!*text) {
        fclose(f);
        return lo_error_set(err, LO_ENOMEM, pointer, "out of memory");
    }
    *len = fread(*text, 1, (size_t)size, f);
    fclose(f);
    (*text)[*len] = 0;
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
                            "\"csv\"|\"mot\"|\"json\", \"content\": text}, or {\"time\": [..], "
                            "\"signals\": {..}}");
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
        char path[1024];
        snprintf(path, sizeof path, "%s/%s.csv", lo_tracking_data_dir(), name);
        char *text = NULL;
        size_t len = 0;
        if ((rc = read_file(path, max_bytes, &text, &len,
                            doc_ptr(p, sizeof p, pointer, "/reference"), name, err)))
            return rc;
        rc = lo_tracking_parse_csv(text, len, 1, doc_ptr(p, sizeof p, pointer, "/reference"),
                                   max_samples, &tr, err);
        free(text);
        if (rc) return rc;
        snprintf(tr->origin, sizeof tr->origin, "reference:%s", name);
    } else if (fmt) {
        static const char *const allowed[] = {"format", "content", "angle_unit", "interpolation",
                                              NULL};
        if ((rc = check_keys(tracking, allowed, pointer, err))) return rc;
        const char *f = json_string_value(fmt);
        if (!f || (strcmp(f, "csv") && strcmp(f, "mot") && strcmp(f, "json")))
            return lo_error_set(err, LO_EINVAL, doc_ptr(p, sizeof p, pointer, "/format"),
                                "'format' must be \"csv\", \"mot\" or \"json\"");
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
            rc = lo_tracking_parse_csv(text, len, deg, cp, max_samples, &tr, err);
        else if (!strcmp(f, "mot"))
            rc = lo_tracking_parse_mot(text, len, cp, max_samples, &tr, err);
        else {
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
