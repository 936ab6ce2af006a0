/*
 * test_option.c: the one option parser (core/lo_option.h) and its JSON adapter
 * (api/option_json.h), on a table of one row per type, printing the sentence of each failure.
 *   - the same value from JSON and from text lands in the field alike (number, integer, bool,
 *     choice, text); a JSON 60.0 is not an integer, a text "2.5" neither;
 *   - each failure is one sentence that names the field and what is allowed, and stores nothing:
 *     wrong type, out of range (LO_EINVAL), over a caller's limit below the row's max
 *     (LO_ELIMIT, the limit in the sentence), unknown choice, text too long, the validate hook;
 *   - defaults, lo_option_find ('-' for '_'), the number texts of the documents.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lo_option.h"
#include "lo_test.h"
#include "option_json.h"

typedef struct demo {
    double x;
    int n, on, kind;
    long bytes;
    char name[8];
    double v[3];
} demo;

static int even_only(const lo_option *o, const void *field, const char *where, lo_error *err)
{
    int v = *(const int *)field;
    return v % 2 ? lo_error_set(err, LO_EINVAL, where, "'%s' = %d must be even", o->name, v) : 0;
}

#define OFF(f) offsetof(demo, f)
static const lo_option rows[] = {
    {.group = "g",
     .name = "x",
     .type = LO_OPT_DOUBLE,
     .offset = OFF(x),
     .def = 0.5,
     .min = 0,
     .max = 10,
     .unit = "s",
     .doc = "a time"},
    {.group = "g",
     .name = "n_even",
     .type = LO_OPT_INT,
     .offset = OFF(n),
     .def = 4,
     .min = 2,
     .max = 100,
     .doc = "a count",
     .validate = even_only},
    {.group = "g",
     .name = "on",
     .type = LO_OPT_BOOL,
     .offset = OFF(on),
     .def = 1,
     .max = 1,
     .doc = "a switch"},
    {.group = "g",
     .name = "kind",
     .type = LO_OPT_ENUM,
     .offset = OFF(kind),
     .def = 1,
     .max = 2,
     .choices = "a|bb|c",
     .doc = "a choice"},
    {.name = "bytes",
     .type = LO_OPT_LONG,
     .offset = OFF(bytes),
     .def = 4096,
     .min = 0,
     .max = 1e10,
     .unit = "bytes",
     .doc = "a size"},
    {.name = "name",
     .type = LO_OPT_STR,
     .offset = OFF(name),
     .size = 8,
     .def_str = "abc",
     .doc = "a name"},
    {.name = "v",
     .type = LO_OPT_ARRAY,
     .offset = OFF(v),
     .size = 3,
     .def_v = (const double[]){1, 2, 3},
     .min = 0,
     .max = 5,
     .doc = "a vector"},
};
#define NROWS ((int)(sizeof rows / sizeof rows[0]))

static int set_json(const char *row, const char *json, demo *d, double max, lo_error *err)
{
    json_error_t je;
    json_t *v = json_loads(json, JSON_DECODE_ANY, &je);
    const lo_option *o = lo_option_find(rows, NROWS, NULL, row);
    int rc = lo_option_set_json(o, d, v, isnan(max) ? o->max : max, "/g/field", err);
    printf("  json %-7s %-8s -> %d %s\n", row, json, rc, rc ? err->text : "");
    json_decref(v);
    return rc;
}

static int set_text(const char *row, const char *text, demo *d, lo_error *err)
{
    const lo_option *o = lo_option_find(rows, NROWS, NULL, row);
    int rc = lo_option_set_text(o, d, text, row, err);
    printf("  text %-7s %-8s -> %d %s\n", row, text, rc, rc ? err->text : "");
    return rc;
}

static void defaults_and_find(void)
{
    demo d;
    memset(&d, 0xff, sizeof d);
    lo_option_defaults(rows, NROWS, &d);
    EXPECT_NEAR(d.x, 0.5, 0);
    EXPECT_INT_EQ(d.n, 4);
    EXPECT_INT_EQ(d.on, 1);
    EXPECT_INT_EQ(d.kind, 1);
    EXPECT_INT_EQ((int)d.bytes, 4096);
    EXPECT_STR_EQ(d.name, "abc");
    EXPECT_NEAR(d.v[2], 3, 0);
    EXPECT_TRUE(lo_option_find(rows, NROWS, "g", "n-even") == &rows[1]);
    EXPECT_TRUE(lo_option_find(rows, NROWS, "other", "x") == NULL);
    EXPECT_TRUE(lo_option_find(rows, NROWS, NULL, "nope") == NULL);
    lo_error err;
    for (int k = 0; k < NROWS; k++)
        EXPECT_INT_EQ(lo_option_check(&rows[k], &d, rows[k].max, rows[k].name, &err), 0);
}

static void json_and_text_agree(void)
{
    demo a, b;
    lo_option_defaults(rows, NROWS, &a);
    lo_option_defaults(rows, NROWS, &b);
    lo_error err;
    EXPECT_INT_EQ(set_json("x", "2.5", &a, NAN, &err), 0);
    EXPECT_INT_EQ(set_text("x", " 2.5 ", &b, &err), 0);
    EXPECT_NEAR(a.x, b.x, 0);
    EXPECT_NEAR(a.x, 2.5, 0);
    EXPECT_INT_EQ(set_json("x", "3", &a, NAN, &err), 0); /* a JSON integer is a number */
    EXPECT_NEAR(a.x, 3, 0);
    EXPECT_INT_EQ(set_json("n_even", "60", &a, NAN, &err), 0);
    EXPECT_INT_EQ(set_text("n_even", "60", &b, &err), 0);
    EXPECT_INT_EQ(a.n, 60);
    EXPECT_INT_EQ(b.n, 60);
    EXPECT_INT_EQ(set_json("on", "false", &a, NAN, &err), 0);
    EXPECT_INT_EQ(set_text("on", "no", &b, &err), 0);
    EXPECT_INT_EQ(a.on, 0);
    EXPECT_INT_EQ(b.on, 0);
    EXPECT_INT_EQ(set_json("kind", "\"c\"", &a, NAN, &err), 0);
    EXPECT_INT_EQ(set_text("kind", "c", &b, &err), 0);
    EXPECT_INT_EQ(a.kind, 2);
    EXPECT_INT_EQ(b.kind, 2);
    EXPECT_INT_EQ(set_text("bytes", "8589934592", &b, &err), 0);
    EXPECT_TRUE(b.bytes == 8589934592L);
    EXPECT_INT_EQ(set_json("name", "\"xyz\"", &a, NAN, &err), 0);
    EXPECT_STR_EQ(a.name, "xyz");
}

/* each failure: its code, the field's name and what is allowed in the sentence, nothing stored */
static void failures_say_what_is_allowed(void)
{
    demo d;
    lo_option_defaults(rows, NROWS, &d);
    demo before = d;
    lo_error err;
    EXPECT_INT_EQ(set_json("x", "\"2\"", &d, NAN, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "'x' must be a number in 0..10 s") != NULL);
    EXPECT_STR_EQ(err.pointer, "/g/field");
    EXPECT_INT_EQ(set_json("x", "11", &d, NAN, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "'x' = 11 is out of range: allowed 0..10 s") != NULL);
    EXPECT_INT_EQ(set_text("x", "1e999", &d, &err), LO_EINVAL);
    EXPECT_INT_EQ(set_text("x", "", &d, &err), LO_EINVAL);
    EXPECT_INT_EQ(set_json("n_even", "60.0", &d, NAN, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "'n_even' must be an integer in 2..100") != NULL);
    EXPECT_INT_EQ(set_text("n_even", "2.5", &d, &err), LO_EINVAL);
    EXPECT_INT_EQ(set_json("n_even", "50", &d, 40, &err), LO_ELIMIT);
    EXPECT_TRUE(strstr(err.text, "allowed 2..40") != NULL && strstr(err.text, "limit") != NULL);
    EXPECT_INT_EQ(set_json("n_even", "7", &d, NAN, &err), LO_EINVAL); /* the hook */
    EXPECT_TRUE(strstr(err.text, "'n_even' = 7 must be even") != NULL);
    EXPECT_INT_EQ(set_json("on", "1", &d, NAN, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "'on' must be true or false") != NULL);
    EXPECT_INT_EQ(set_text("on", "maybe", &d, &err), LO_EINVAL);
    EXPECT_INT_EQ(set_json("kind", "\"B\"", &d, NAN, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "'kind' must be one of a, bb, c") != NULL);
    EXPECT_INT_EQ(set_json("kind", "null", &d, NAN, &err), LO_EINVAL);
    EXPECT_INT_EQ(set_json("name", "\"12345678\"", &d, NAN, &err), LO_EINVAL);
    EXPECT_TRUE(strstr(err.text, "shorter than 8 bytes") != NULL);
    EXPECT_INT_EQ(set_json("name", "[1]", &d, NAN, &err), LO_EINVAL);
    EXPECT_TRUE(memcmp(&d, &before, sizeof d) == 0);
    d.v[1] = 6;
    EXPECT_INT_EQ(lo_option_check(&rows[6], &d, rows[6].max, "/v", &err), LO_EINVAL);
    printf("  check v = {1, 6, 3} -> %s at %s\n", err.text, err.pointer);
    EXPECT_STR_EQ(err.pointer, "/v/1");
}

static void number_texts(void)
{
    static const struct {
        double v;
        const char *text;
    } cases[] = {{1e6, "1e6"},
                 {8388608, "8388608"},
                 {200000, "200000"},
                 {1e-4, "0.0001"},
                 {1e-12, "1e-12"},
                 {0.27, "0.27"},
                 {-0.1, "-0.1"},
                 {2592000, "2592000"},
                 {4294967296.0, "4294967296"},
                 {3.177718213017602, "3.177718213017602"}};
    char buf[40];
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        lo_option_number_text(cases[k].v, buf, sizeof buf);
        printf("  %.17g -> %s (want %s)\n", cases[k].v, buf, cases[k].text);
        EXPECT_STR_EQ(buf, cases[k].text);
    }
}

int main(void)
{
    TEST_RUN(defaults_and_find);
    TEST_RUN(json_and_text_agree);
    TEST_RUN(failures_say_what_is_allowed);
    TEST_RUN(number_texts);
    return TEST_DONE();
}
