/*
 * lo_option.h: the one row type of landopt's option tables, its one value-type enum, the one
 * parser of a value and the emitters of the tables' documentation.
 *
 * Four tables describe options, each a flat struct plus one row per field (STYLE.md; Redis's
 * standardConfig is the model): the job settings (api/job.c), the solver options
 * (core/solver_options.c), the daemon settings (server/settings.c) and the model parameters
 * (core/model_params.c). A row says everything about its field: name (and the JSON group it is a
 * member of), type, where it lives in the struct, its default, its range or choices, its unit, a
 * sentence of documentation, where the default comes from, and an optional validate hook for
 * what a range cannot say. Defaults, parsing, range checks, the JSON Schema (api/option_json.c),
 * `landoptd --help` and the Markdown tables of the documents (tools/doc_tables.c) all read the
 * rows, so no document restates a default by hand.
 *
 * One parser (lo_option_set) takes a value from any source: text (a flag, an environment
 * variable, a config-file line: lo_option_set_text) or a JSON value that the api layer has
 * turned into an lo_value (core knows no JSON). Every failure is one sentence that names the
 * field, says what was wrong and what is allowed.
 */
#ifndef LO_OPTION_H
#define LO_OPTION_H

#include <stddef.h>
#include <stdio.h>

#include "lo_error.h"

/* The type of an option's field in its struct. */
typedef enum lo_option_type {
    LO_OPT_DOUBLE = 0, /* double */
    LO_OPT_INT,        /* int */
    LO_OPT_BOOL,       /* int 0/1; JSON true/false, text true|false|yes|no|on|off|1|0 */
    LO_OPT_ENUM,       /* int index into the row's choices; JSON string */
    LO_OPT_LONG,       /* long (byte counts) */
    LO_OPT_STR,        /* char[size]; with choices: one of them (stored as text) */
    LO_OPT_ARRAY       /* double[size], every element in min..max */
} lo_option_type;

/* The longest LO_OPT_STR field a row may have [bytes incl. NUL]. */
#define LO_OPTION_STR_MAX 4096

/* Row flags. */
#define LO_OPT_ESTIMATE   1 /* the default is an engineering estimate (model parameters, [E]) */
#define LO_OPT_PER_MUSCLE 2 /* one field per muscle (model parameters: muscles.<name>.<field>) */

typedef struct lo_option lo_option;

/* A validate hook: called after the range check with the field's new value in place; returns 0
 * or an error (one sentence naming the field, pointer `where`). */
typedef int (*lo_option_validate_fn)(const lo_option *o, const void *field, const char *where,
                                     lo_error *err);

struct lo_option {
    const char *group; /* the JSON object it is a member of ("weights"), NULL: none */
    const char *name;  /* member / setting name */
    lo_option_type type;
    size_t offset;       /* offsetof(the table's struct, field) */
    size_t size;         /* LO_OPT_STR: capacity in bytes incl. NUL; LO_OPT_ARRAY: values */
    double def;          /* default of a number, BOOL 0/1, ENUM choice index */
    const char *def_str; /* default of a LO_OPT_STR */
    const double *def_v; /* default of a LO_OPT_ARRAY (size values; per muscle: a block of
                            size values per muscle of one side, lo_model_params_default) */
    double min, max;     /* allowed range, inclusive (numbers, every array element) */
    const char *choices; /* ENUM / STR: the allowed values "a|b|c"; NULL: any text */
    const char *unit;    /* "s", "N", "bytes", "" */
    const char *doc;     /* one sentence for --help, the schema and the documents */
    const char *source;  /* where the default comes from, or NULL */
    int flags;           /* LO_OPT_ESTIMATE, LO_OPT_PER_MUSCLE */
    lo_option_validate_fn validate; /* optional */
};

/* A value to be set, from whatever source. */
typedef enum lo_value_kind {
    LO_VAL_TEXT = 0, /* text to be read by the option's type (flag, environment, config file) */
    LO_VAL_NUMBER,   /* a number that is not written as an integer (JSON 2.5, 1e3) */
    LO_VAL_INTEGER,  /* a number written as an integer (JSON 60) */
    LO_VAL_BOOL,     /* true or false */
    LO_VAL_STRING,   /* a JSON string */
    LO_VAL_OTHER     /* anything else (null, an array, an object): always a type error */
} lo_value_kind;

typedef struct lo_value {
    lo_value_kind kind;
    double num;      /* NUMBER, INTEGER (also as double), BOOL 0/1 */
    long long ival;  /* INTEGER */
    const char *str; /* TEXT, STRING */
} lo_value;

/* The one parser: checks v against the row's type, range (up to max, the effective maximum under
 * a caller's limits; pass o->max when there is none) or choices, runs the validate hook and
 * stores the value in base (the table's struct). On failure nothing is stored and err names the
 * field (pointer `where`) with what is allowed: LO_ELIMIT when only the caller's limit max (<
 * o->max) refused it, LO_EINVAL otherwise. */
int lo_option_set(const lo_option *o, void *base, const lo_value *v, double max, const char *where,
                  lo_error *err);
/* lo_option_set of text (a flag, an environment variable, a config-file line). */
int lo_option_set_text(const lo_option *o, void *base, const char *text, const char *where,
                       lo_error *err);
/* Checks the value already in base against the row (range, choices, hook); same errors. */
int lo_option_check(const lo_option *o, const void *base, double max, const char *where,
                    lo_error *err);

/* Stores the row's default in base (not for LO_OPT_PER_MUSCLE rows, whose table does it). */
void lo_option_default(const lo_option *o, void *base);
/* The default of every row of a table of n rows. */
void lo_option_defaults(const lo_option *t, int n, void *base);
/* The row named name in a table of n rows (with group when group is not NULL); '-' and '_'
 * are the same, case does not matter. NULL when there is none. */
const lo_option *lo_option_find(const lo_option *t, int n, const char *group, const char *name);

/* A number as documents show it: the shortest text that reads back as v, integers written out
 * below 1e6 ("8388608", "1e6", "0.0001", "1e-12"), into buf. */
const char *lo_option_number_text(double v, char *buf, size_t size);
/* A default as documents show it (lo_option_number_text, true/false, the choice, the text), into
 * buf. */
const char *lo_option_default_text(const lo_option *o, double def, char *buf, size_t size);
/* What the row allows, as documents show it ("0..1e6", "du, xdot", "true, false", "text"). */
const char *lo_option_allowed_text(const lo_option *o, double max, char *buf, size_t size);

/* The one choice parser of every table's choices, written "a|b|c": the index of s among them,
 * or -1 (s NULL, or not one of them; case matters). */
int lo_choice_index(const char *choices, const char *s);
/* Choice idx of choices: its first character, *len its length; NULL when there is no such
 * choice. */
const char *lo_choice_at(const char *choices, int idx, size_t *len);

/* Markdown: a table of n rows, one line per row: | name | default | allowed | unit | meaning |
 * (name prefixed by the row's group and '.' when prefix_group). Line ends '\n'. */
void lo_option_markdown(FILE *out, const lo_option *t, int n, int prefix_group);

#endif
