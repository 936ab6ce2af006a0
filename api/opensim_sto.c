/*
 * opensim_sto.c: one landopt solve written as the files an OpenSim 4 user expects
 * (api/FORMATS.md, "OpenSim files"): a states file, a controls file, a motion file for the GUI and
 * a file of the derived series. Works on the result JSON alone (result.h).
 *
 * The format is OpenSim's Storage file, version 1, as both of OpenSim 4's readers take it:
 *   - the classic Storage class (the GUI, the classic tools) reads the header line by line
 *     (first line: the name; keys nRows, nColumns, version, inDegrees, up to "endheader"), the
 *     labels split at spaces and tabs, then exactly nRows rows of nColumns numbers with a
 *     stream's numeric parse: "nan" or "inf" stops it and silently drops the rest of the file,
 *     a wrong nRows or nColumns shifts every value;
 *   - the newer STOFileAdapter (TimeSeriesTable) takes key=value header lines as metadata (a
 *     header line that starts like a number row is an error), splits labels and rows at tabs,
 *     needs "time" as the first label, stops at the first empty line and parses every cell with
 *     stod.
 * So: tab separated, labels without spaces, time first, nRows and nColumns (time included)
 * exact, no blank line, every cell a finite number with 10 significant digits, no header line
 * that starts with a digit. A column with a value that is not finite (null in the result) is left
 * out and named in the header's "omitted_columns" line; the derived file starts at the first node
 * where the loads exist (node 0 of a collocation has no dynamics: result.h), said in
 * "first_node".
 *
 * Units: states in SI with angles in rad (inDegrees=no), fibre lengths in m (lce x Lceopt, from
 * the result's "muscle_lceopt_m"; without it the fibre-length columns are left out, and said);
 * the motion file holds angles in degrees (inDegrees=yes) and positions in m; the derived
 * file's labels end in their unit (_n, _bw, _nm_per_kg, _deg, _rad, _m, or OpenSim's
 * normalized_fiber_length in optimal fibre lengths) and it has no coordinate column, so its
 * inDegrees=no converts nothing.
 */
#include "textbuf.h"
#include "opensim_sto.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"
#include "opensim_names.h"
#include "result.h"

#define LO_PI 3.14159265358979323846

typedef struct ocol {
    char label[128];
    char src[96];         /* the result's series name, for error pointers */
    const json_t *values; /* array of n */
    double scale;
} ocol;

static const json_t *series(const json_t *res, const char *name)
{
    const json_t *a = json_object_get(json_object_get(res, "series"), name);
    return json_is_array(a) ? a : NULL;
}

static double cell(const ocol *c, int k)
{
    const json_t *e = json_array_get(c->values, (size_t)k);
    return json_is_number(e) ? json_number_value(e) * c->scale : NAN;
}

static int add(ocol *cols, int *n, int cap, const char *src, const json_t *values, double scale,
               const char *fmt, ...) __attribute__((format(printf, 7, 8)));
static int add(ocol *cols, int *n, int cap, const char *src, const json_t *values, double scale,
               const char *fmt, ...)
{
    if (!values || *n >= cap) return 0;
    ocol *c = &cols[(*n)++];
    snprintf(c->src, sizeof c->src, "%s", src);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->label, sizeof c->label, fmt, ap);
    va_end(ap);
    c->values = values;
    c->scale = scale;
    return 1;
}

/* Suffix naming a series' unit in a derived label ("" when its name already ends in one). */
static const char *unit_suffix(const char *name, const char *unit)
{
    static const char *const named[] = {"_n", "_bw", "_nm_per_kg", "_deg", "_s", "_m"};
    size_t n = strlen(name);
    for (size_t k = 0; k < sizeof named / sizeof named[0]; k++) {
        size_t m = strlen(named[k]);
        if (n > m && !strcmp(name + n - m, named[k])) return "";
    }
    if (!unit || !*unit || !strcmp(unit, "-")) return "";
    if (!strcmp(unit, "N")) return "_n";
    if (!strcmp(unit, "BW")) return "_bw";
    if (!strcmp(unit, "rad")) return "_rad";
    if (!strcmp(unit, "m")) return "_m";
    if (!strcmp(unit, "m/s")) return "_m_per_s";
    if (!strcmp(unit, "rad/s")) return "_rad_per_s";
    return "_unit_unknown";
}

/* Gathers the columns of one kind of file. Returns the count (0: nothing of that kind). */
static int gather(const json_t *res, int format, ocol *cols, int cap, int *no_lceopt)
{
    int n = 0;
    char nm[96];
    *no_lceopt = 0;
    if (format == LO_FMT_STO) {
        const json_t *lopt = json_object_get(res, "muscle_lceopt_m");
        for (int i = 0; i < LO_NQ; i++) {
            char path[128];
            snprintf(nm, sizeof nm, "q/%s", lo_coord_name(i));
            lo_opensim_coord_path(i, 0, path, sizeof path);
            add(cols, &n, cap, nm, series(res, nm), 1.0, "%s", path);
            snprintf(nm, sizeof nm, "qdot/%s", lo_coord_name(i));
            lo_opensim_coord_path(i, 1, path, sizeof path);
            add(cols, &n, cap, nm, series(res, nm), 1.0, "%s", path);
        }
        for (int j = 0; j < LO_NMUS; j++) {
            const char *m = lo_muscle_name(j);
            snprintf(nm, sizeof nm, "a/%s", m);
            add(cols, &n, cap, nm, series(res, nm), 1.0, "/forceset/%s/activation", m);
            snprintf(nm, sizeof nm, "lce/%s", m);
            const json_t *lo = json_object_get(lopt, m);
            if (!series(res, nm)) continue;
            if (json_is_number(lo) && json_number_value(lo) > 0)
                add(cols, &n, cap, nm, series(res, nm), json_number_value(lo),
                    "/forceset/%s/fiber_length", m);
            else
                *no_lceopt = 1;
        }
    } else if (format == LO_FMT_CONTROLS) {
        for (int j = 0; j < LO_NMUS; j++) {
            snprintf(nm, sizeof nm, "u/%s", lo_muscle_name(j));
            add(cols, &n, cap, nm, series(res, nm), 1.0, "/forceset/%s", lo_muscle_name(j));
        }
    } else if (format == LO_FMT_MOT) {
        for (int i = 0; i < LO_NQ; i++) {
            snprintf(nm, sizeof nm, "q/%s", lo_coord_name(i));
            double s = strcmp(lo_coord_unit(i), "rad") ? 1.0 : 180.0 / LO_PI;
            add(cols, &n, cap, nm, series(res, nm), s, "%s", lo_coord_name(i));
        }
    } else { /* derived: every series that is not a state or control, in document order */
        const json_t *units = json_object_get(res, "units");
        const char *name;
        const json_t *arr;
        json_object_foreach((json_t *)json_object_get(res, "series"), name, arr)
        {
            if (!json_is_array(arr)) continue;
            if (!strncmp(name, "q/", 2) || !strncmp(name, "qdot/", 5) || !strncmp(name, "a/", 2) ||
                !strncmp(name, "u/", 2))
                continue;
            const char *u = json_string_value(json_object_get(units, name));
            if (!strncmp(name, "lce/", 4))
                add(cols, &n, cap, name, arr, 1.0, "/forceset/%s|normalized_fiber_length",
                    name + 4);
            else
                add(cols, &n, cap, name, arr, 1.0, "%s%s", name, unit_suffix(name, u));
        }
    }
    return n;
}

int lo_opensim_emit(const json_t *res, int format, const char *title, char **text, size_t *len,
                    lo_error *err)
{
    *text = NULL;
    *len = 0;
    const json_t *time = json_object_get(res, "time");
    int n = json_is_array(time) ? (int)json_array_size(time) : 0;
    if (n < 1)
        return lo_error_set(err, LO_EINVAL, "/time",
                            "the result has no \"time\" array (it may be a failed job)");
    for (int k = 0; k < n; k++)
        if (!json_is_number(json_array_get(time, (size_t)k)))
            return lo_error_set(err, LO_EINVAL, "/time", "time %d is not a number", k);
    int cap = 4 * LO_NQ + 8 * LO_NMUS + (int)json_object_size(json_object_get(res, "series"));
    ocol *cols = calloc((size_t)cap, sizeof *cols);
    if (!cols) return lo_error_set(err, LO_ENOMEM, "", "out of memory");
    int no_lceopt, ncol = gather(res, format, cols, cap, &no_lceopt);
    for (int j = 0; j < ncol; j++)
        if ((int)json_array_size(cols[j].values) != n) {
            char p[LO_ERROR_POINTER_MAX];
            snprintf(p, sizeof p, "/series/%s", cols[j].src);
            int rc = lo_error_set(
                err, LO_EINVAL, p, "series '%s' (column '%s') has %d values for %d nodes",
                cols[j].src, cols[j].label, (int)json_array_size(cols[j].values), n);
            free(cols);
            return rc;
        }
    if (ncol == 0) {
        free(cols);
        return lo_error_set(err, LO_EINVAL, "/series",
                            "the result has no series for this OpenSim file (the skier's q/, "
                            "qdot/, a/, u/ series, or loads); a selftest result has none");
    }
    /* rows: the derived file starts at node 1 when a column has no value at node 0 but has one
     * at node 1 (node 0 has no loads); a column undefined at later nodes too (a ski's centre of
     * pressure while it is in the air) is left out below rather than trimming the rows */
    int k0 = 0;
    if (format == LO_FMT_DERIVED && n > 1)
        for (int j = 0; j < ncol && !k0; j++)
            k0 = !isfinite(cell(&cols[j], 0)) && isfinite(cell(&cols[j], 1));
    /* columns with a value that is not finite in the rows written are left out */
    int kept = 0, omitted = 0;
    char first_omitted[128] = "";
    for (int j = 0; j < ncol; j++) {
        int ok = 1;
        for (int k = k0; k < n && ok; k++)
            ok = isfinite(cell(&cols[j], k));
        if (ok)
            cols[kept++] = cols[j];
        else if (!omitted++)
            snprintf(first_omitted, sizeof first_omitted, "%s", cols[j].label);
    }
    if (kept == 0) {
        free(cols);
        return lo_error_set(err, LO_EINVAL, "/series",
                            "every column of this OpenSim file has values that are not finite "
                            "(the solve failed before producing a trajectory?)");
    }
    lo_textbuf b = {0};
    lo_textbuf_printf(&b, "%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=%s\n", title, n - k0,
                      kept + 1, format == LO_FMT_MOT ? "yes" : "no");
    if (k0 > 0)
        lo_textbuf_printf(
            &b, "first_node=%d (the collocation imposes no dynamics before it: no loads)\n", k0);
    if (omitted)
        lo_textbuf_printf(&b,
                          "omitted_columns=%d (a value not finite at some node; the first: %s)\n",
                          omitted, first_omitted);
    if (no_lceopt)
        lo_textbuf_printf(&b,
                          "omitted_fiber_length=the result has no muscle_lceopt_m (written before "
                          "landopt exported fibre lengths in m)\n");
    lo_textbuf_printf(&b, "endheader\ntime");
    for (int j = 0; j < kept; j++)
        lo_textbuf_printf(&b, "\t%s", cols[j].label);
    lo_textbuf_printf(&b, "\n");
    for (int k = k0; k < n; k++) {
        lo_textbuf_printf(&b, "%.10g", json_number_value(json_array_get(time, (size_t)k)));
        for (int j = 0; j < kept; j++)
            lo_textbuf_printf(&b, "\t%.10g", cell(&cols[j], k));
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
