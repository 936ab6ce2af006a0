/*
 * lo_option.c: the one parser, check and default of an option row (lo_option.h), and the choice
 * lists "a|b|c" (an index per choice in the order written).
 *
 * Every source of a value ends in lo_option_set: a JSON number and a flag's text pass the same
 * range check and fail with the same sentence, "'<name>' must be <what is allowed> (<doc>)" or
 * "'<name>' = <value> is out of range: allowed <min>..<max> <unit> (<doc>)", so a user reads what
 * to write instead wherever the value came from.
 */
#include "lo_option.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

const char *lo_choice_at(const char *choices, int idx, size_t *len)
{
    const char *c = choices;
    for (int k = 0; c && *c; k++) {
        const char *bar = strchr(c, '|');
        size_t n = bar ? (size_t)(bar - c) : strlen(c);
        if (k == idx) {
            *len = n;
            return c;
        }
        c = bar ? bar + 1 : NULL;
    }
    return NULL;
}

int lo_choice_index(const char *choices, const char *s)
{
    if (!s) return -1;
    size_t n = strlen(s), len;
    const char *c;
    for (int k = 0; (c = lo_choice_at(choices, k, &len)); k++)
        if (len == n && !strncmp(c, s, n)) return k;
    return -1;
}

const char *lo_option_number_text(double v, char *buf, size_t size)
{
    char t[40];
    if (v == floor(v) && fabs(v) < 1e18) {
        snprintf(t, sizeof t, "%.1g", v);
        if (fabs(v) < 1e6 || strtod(t, NULL) != v) {
            snprintf(buf, size, "%.0f", v);
            return buf;
        }
    } else {
        for (int p = 1; p <= 17; p++) {
            snprintf(t, sizeof t, "%.*g", p, v);
            if (strtod(t, NULL) == v) break;
        }
    }
    /* "1e+06" -> "1e6", "1e-06" -> "1e-6" */
    size_t k = 0;
    for (const char *c = t; *c && k + 1 < size; c++) {
        buf[k++] = *c;
        if (*c == 'e') {
            if (c[1] == '+') c++;
            if (c[1] == '-') buf[k++] = *++c;
            while (c[1] == '0' && c[2])
                c++;
        }
    }
    buf[k] = 0;
    return buf;
}

/* "a|b|c" as "a, b, c" */
static const char *choice_list(const char *choices, char *buf, size_t size)
{
    size_t k = 0, len;
    const char *c;
    buf[0] = 0;
    for (int i = 0; (c = lo_choice_at(choices, i, &len)) && k + 1 < size; i++) {
        int w = snprintf(buf + k, size - k, "%s%.*s", i ? ", " : "", (int)len, c);
        if (w < 0) break;
        k += (size_t)w;
    }
    return buf;
}

const char *lo_option_allowed_text(const lo_option *o, double max, char *buf, size_t size)
{
    switch (o->type) {
    case LO_OPT_BOOL:
        snprintf(buf, size, "true, false");
        break;
    case LO_OPT_ENUM:
        choice_list(o->choices, buf, size);
        break;
    case LO_OPT_STR:
        if (o->choices)
            choice_list(o->choices, buf, size);
        else
            snprintf(buf, size, "text (< %zu bytes)", o->size);
        break;
    default: {
        char a[40], b[40];
        snprintf(buf, size, "%s..%s", lo_option_number_text(o->min, a, sizeof a),
                 lo_option_number_text(max, b, sizeof b));
    }
    }
    return buf;
}

const char *lo_option_default_text(const lo_option *o, double def, char *buf, size_t size)
{
    size_t len;
    const char *c;
    switch (o->type) {
    case LO_OPT_BOOL:
        snprintf(buf, size, "%s", def != 0 ? "true" : "false");
        break;
    case LO_OPT_ENUM:
        c = lo_choice_at(o->choices, (int)def, &len);
        snprintf(buf, size, "%.*s", c ? (int)len : 0, c ? c : "");
        break;
    case LO_OPT_STR:
        snprintf(buf, size, "%s", o->def_str ? o->def_str : "");
        break;
    case LO_OPT_ARRAY: {
        size_t k = 0;
        buf[0] = 0;
        for (size_t i = 0; o->def_v && i < o->size && k + 1 < size; i++) {
            char num[40];
            int w = snprintf(buf + k, size - k, "%s%s", i ? ", " : "",
                             lo_option_number_text(o->def_v[i], num, sizeof num));
            if (w < 0) break;
            k += (size_t)w;
        }
        break;
    }
    default:
        lo_option_number_text(def, buf, size);
    }
    return buf;
}

/* "'name' must be <allowed> (<doc>)": the sentence of a value of the wrong type */
static int type_error(const lo_option *o, double max, const char *where, lo_error *err)
{
    char allowed[256];
    lo_option_allowed_text(o, max, allowed, sizeof allowed);
    const char *what;
    switch (o->type) {
    case LO_OPT_BOOL:
        what = "true or false";
        break;
    case LO_OPT_ENUM:
        what = "one of";
        break;
    case LO_OPT_STR:
        what = o->choices ? "one of" : "text";
        break;
    case LO_OPT_DOUBLE:
    case LO_OPT_ARRAY:
        what = "a number in";
        break;
    default:
        what = "an integer in";
    }
    if (o->type == LO_OPT_BOOL || (o->type == LO_OPT_STR && !o->choices))
        return lo_error_set(err, LO_EINVAL, where, "'%s' must be %s (%s)", o->name, what,
                            o->doc ? o->doc : "");
    return lo_error_set(err, LO_EINVAL, where, "'%s' must be %s %s%s%s (%s)", o->name, what,
                        allowed, o->unit && *o->unit ? " " : "", o->unit ? o->unit : "",
                        o->doc ? o->doc : "");
}

static int range_error(const lo_option *o, double v, double max, const char *where, lo_error *err)
{
    int code = v > max && max < o->max ? LO_ELIMIT : LO_EINVAL;
    char vt[40], lo[40], hi[40];
    return lo_error_set(err, code, where, "'%s' = %s is out of range: allowed %s..%s%s%s%s (%s)",
                        o->name, lo_option_number_text(v, vt, sizeof vt),
                        lo_option_number_text(o->min, lo, sizeof lo),
                        lo_option_number_text(max, hi, sizeof hi), o->unit && *o->unit ? " " : "",
                        o->unit ? o->unit : "", code == LO_ELIMIT ? ", this service's limit" : "",
                        o->doc ? o->doc : "");
}

/* text as a number: all of it, finite */
static int text_number(const char *s, double *out)
{
    if (!s) return 0;
    while (isspace((unsigned char)*s))
        s++;
    if (!*s) return 0;
    errno = 0;
    char *end = NULL;
    double v = strtod(s, &end);
    while (end && isspace((unsigned char)*end))
        end++;
    if (errno || !end || *end || !isfinite(v)) return 0;
    *out = v;
    return 1;
}

static int text_bool(const char *s, int *out)
{
    static const char *const t[] = {"true", "yes", "on", "1"}, *const f[] = {"false", "no", "off",
                                                                             "0"};
    for (int k = 0; s && k < 4; k++) {
        if (!strcasecmp(s, t[k])) return *out = 1, 1;
        if (!strcasecmp(s, f[k])) return *out = 0, 1;
    }
    return 0;
}

static int run_hook(const lo_option *o, const void *field, const char *where, lo_error *err)
{
    return o->validate ? o->validate(o, field, where, err) : 0;
}

/* Stores the n bytes at val in field, runs the row's hook and puts the old bytes back when the
 * hook refuses (a value is stored whole or not at all). */
static int store(const lo_option *o, char *field, const void *val, size_t n, const char *where,
                 lo_error *err)
{
    char old[LO_OPTION_STR_MAX];
    if (n > sizeof old) return lo_error_set(err, LO_EINVAL, where, "'%s' is too long", o->name);
    memcpy(old, field, n);
    memcpy(field, val, n);
    int rc = run_hook(o, field, where, err);
    if (rc) memcpy(field, old, n);
    return rc;
}

int lo_option_set(const lo_option *o, void *base, const lo_value *v, double max, const char *where,
                  lo_error *err)
{
    char *field = (char *)base + o->offset;
    const char *text = v->kind == LO_VAL_TEXT ? v->str : NULL;
    const char *str = v->kind == LO_VAL_STRING || v->kind == LO_VAL_TEXT ? v->str : NULL;
    if (isnan(max)) max = o->max;
    int i;
    switch (o->type) {
    case LO_OPT_BOOL:
        if (v->kind == LO_VAL_BOOL)
            i = v->num != 0;
        else if (!text_bool(text, &i))
            return type_error(o, max, where, err);
        return store(o, field, &i, sizeof i, where, err);
    case LO_OPT_ENUM:
        if ((i = lo_choice_index(o->choices, str)) < 0) return type_error(o, max, where, err);
        return store(o, field, &i, sizeof i, where, err);
    case LO_OPT_STR: {
        if (!str || (o->choices && lo_choice_index(o->choices, str) < 0))
            return type_error(o, max, where, err);
        size_t n = strlen(str);
        if (n >= o->size)
            return lo_error_set(err, LO_EINVAL, where,
                                "'%s' is %zu bytes long; it must be shorter than %zu bytes (%s)",
                                o->name, n, o->size, o->doc ? o->doc : "");
        return store(o, field, str, n + 1, where, err);
    }
    case LO_OPT_ARRAY:
        return type_error(o, max, where, err); /* arrays are set element by element */
    default: {
        double d;
        int integral = o->type == LO_OPT_INT || o->type == LO_OPT_LONG;
        if (v->kind == LO_VAL_INTEGER)
            d = (double)v->ival;
        else if (v->kind == LO_VAL_NUMBER && !integral)
            d = v->num;
        else if (!(v->kind == LO_VAL_TEXT && text_number(text, &d)))
            return type_error(o, max, where, err);
        if (integral && d != floor(d)) return type_error(o, max, where, err);
        if (!(d >= o->min && d <= max)) return range_error(o, d, max, where, err);
        long l = (long)d;
        i = (int)d;
        if (o->type == LO_OPT_INT) return store(o, field, &i, sizeof i, where, err);
        if (o->type == LO_OPT_LONG) return store(o, field, &l, sizeof l, where, err);
        return store(o, field, &d, sizeof d, where, err);
    }
    }
}

int lo_option_set_text(const lo_option *o, void *base, const char *text, const char *where,
                       lo_error *err)
{
    lo_value v = {.kind = LO_VAL_TEXT, .str = text};
    return lo_option_set(o, base, &v, o->max, where, err);
}

int lo_option_check(const lo_option *o, const void *base, double max, const char *where,
                    lo_error *err)
{
    const char *field = (const char *)base + o->offset;
    if (isnan(max)) max = o->max;
    switch (o->type) {
    case LO_OPT_BOOL: {
        int b = *(const int *)field;
        if (b != 0 && b != 1) return type_error(o, max, where, err);
        break;
    }
    case LO_OPT_ENUM: {
        size_t len;
        if (!lo_choice_at(o->choices, *(const int *)field, &len))
            return type_error(o, max, where, err);
        break;
    }
    case LO_OPT_STR:
        if (!memchr(field, '\0', o->size) || (o->choices && lo_choice_index(o->choices, field) < 0))
            return type_error(o, max, where, err);
        break;
    case LO_OPT_ARRAY:
        for (size_t i = 0; i < o->size; i++) {
            double d = ((const double *)field)[i];
            if (!(d >= o->min && d <= max)) {
                char p[LO_ERROR_POINTER_MAX];
                snprintf(p, sizeof p, "%s/%zu", where, i);
                return range_error(o, d, max, p, err);
            }
        }
        break;
    default: {
        double d = o->type == LO_OPT_INT    ? *(const int *)field
                   : o->type == LO_OPT_LONG ? (double)*(const long *)field
                                            : *(const double *)field;
        if (!(d >= o->min && d <= max)) return range_error(o, d, max, where, err);
    }
    }
    return run_hook(o, field, where, err);
}

void lo_option_default(const lo_option *o, void *base)
{
    char *field = (char *)base + o->offset;
    switch (o->type) {
    case LO_OPT_BOOL:
    case LO_OPT_ENUM:
    case LO_OPT_INT:
        *(int *)field = (int)o->def;
        break;
    case LO_OPT_LONG:
        *(long *)field = (long)o->def;
        break;
    case LO_OPT_STR:
        snprintf(field, o->size, "%s", o->def_str ? o->def_str : "");
        break;
    case LO_OPT_ARRAY:
        if (o->def_v) memcpy(field, o->def_v, o->size * sizeof(double));
        break;
    default:
        *(double *)field = o->def;
    }
}

void lo_option_defaults(const lo_option *t, int n, void *base)
{
    for (int k = 0; k < n; k++)
        if (!(t[k].flags & LO_OPT_PER_MUSCLE)) lo_option_default(&t[k], base);
}

const lo_option *lo_option_find(const lo_option *t, int n, const char *group, const char *name)
{
    for (int k = 0; k < n; k++) {
        if (group && (!t[k].group || strcmp(t[k].group, group))) continue;
        const char *a = t[k].name, *b = name;
        while (*a && *b &&
               (*a == *b || (*a == '_' && *b == '-') ||
                tolower((unsigned char)*a) == tolower((unsigned char)*b)))
            a++, b++;
        if (!*a && !*b) return &t[k];
    }
    return NULL;
}

/* a Markdown table cell: '|' escaped, no line breaks */
static void md_cell(FILE *out, const char *s)
{
    fputc(' ', out);
    for (; s && *s; s++) {
        if (*s == '|')
            fputs("\\|", out);
        else if (*s == '\n')
            fputc(' ', out);
        else
            fputc(*s, out);
    }
    fputs(" |", out);
}

void lo_option_markdown(FILE *out, const lo_option *t, int n, int prefix_group)
{
    fputs("| name | default | allowed | unit | meaning |\n|---|---|---|---|---|\n", out);
    for (int k = 0; k < n; k++) {
        const lo_option *o = &t[k];
        char name[160], def[256], allowed[256];
        snprintf(name, sizeof name, "%s%s%s", prefix_group && o->group ? o->group : "",
                 prefix_group && o->group ? "." : "", o->name);
        lo_option_default_text(o, o->def, def, sizeof def);
        lo_option_allowed_text(o, o->max, allowed, sizeof allowed);
        fputc('|', out);
        md_cell(out, name);
        md_cell(out, o->type == LO_OPT_STR && !o->choices && !*def ? "(empty)" : def);
        md_cell(out, allowed);
        md_cell(out, o->unit && *o->unit ? o->unit : "-");
        md_cell(out, o->doc);
        fputc('\n', out);
    }
}
