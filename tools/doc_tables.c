/*
 * doc_tables.c: landopt-doc-tables, the Markdown emitter of the option tables (core/lo_option.h).
 *
 * The documents do not restate a default, a range or a unit by hand: the tables of api/FORMATS.md
 * (the job settings, the solver options) and server/README.md (the daemon settings) stand
 * between marker comments
 *
 *     <!-- BEGIN generated: NAME (landopt-doc-tables; regenerate: cmake --build build --target
 * doc-tables) -->
 *     ...
 *     <!-- END generated: NAME -->
 *
 * and this program writes them from the rows the code parses with (lo_job_setting_table,
 * lo_solver_option_table, lo_settings_table; each row through lo_option_markdown). The build
 * runs it (build/doc-tables/NAME.md), `--check` fails when a document's block differs from its
 * output (tests/integration/test_doc_tables.sh), `--write` rewrites the blocks in place (the
 * cmake target doc-tables).
 *
 * Usage: landopt-doc-tables NAME              print table NAME (job, solver, daemon)
 *        landopt-doc-tables --check FILE...   exit 1 naming each block that differs
 *        landopt-doc-tables --write FILE...   rewrite the blocks
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "file.h"
#include "ipopt_adapter.h"
#include "job.h"
#include "lo_option.h"
#include "settings.h"

#define BEGIN_MARK "<!-- BEGIN generated: "
#define END_MARK   "<!-- END generated: "

/* Writes table name to out; -1 for an unknown name. */
static int emit(FILE *out, const char *name)
{
    if (!strcmp(name, "job")) {
        int n;
        const lo_option *t = lo_job_setting_table(&n);
        lo_option_markdown(out, t, n, 1);
    } else if (!strcmp(name, "solver")) {
        int n;
        const lo_option *t = lo_solver_option_table(&n);
        lo_option_markdown(out, t, n, 0);
    } else if (!strcmp(name, "daemon")) {
        size_t n;
        const lo_option *t = lo_settings_table(&n);
        lo_option_markdown(out, t, (int)n, 0);
    } else {
        return -1;
    }
    return 0;
}

/* The table as a string (malloc'd), or NULL. */
static char *emit_string(const char *name)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&buf, &len);
    if (!m) return NULL;
    int rc = emit(m, name);
    fclose(m);
    if (rc) {
        free(buf);
        return NULL;
    }
    return buf;
}

/* Checks (write = 0) or rewrites (write = 1) every generated block of path. Returns the number of
 * blocks that differed (check) or -1 on an error. */
static int process_file(const char *path, int write)
{
    char *text = NULL;
    size_t len = 0;
    lo_error err;
    if (lo_file_read(path, 16L << 20, "", &text, &len, &err)) {
        fprintf(stderr, "landopt-doc-tables: %s: %s\n", path, err.text);
        return -1;
    }
    char *outbuf = NULL;
    size_t outlen = 0;
    FILE *out = open_memstream(&outbuf, &outlen);
    int differ = 0, blocks = 0;
    const char *p = text;
    while (p) {
        const char *b = strstr(p, BEGIN_MARK);
        if (!b) {
            fputs(p, out);
            break;
        }
        const char *nl = strchr(b, '\n');
        const char *nm = b + strlen(BEGIN_MARK);
        size_t nlen = strcspn(nm, " -\n");
        char name[32];
        snprintf(name, sizeof name, "%.*s", (int)(nlen < sizeof name ? nlen : sizeof name - 1), nm);
        char endm[96];
        snprintf(endm, sizeof endm, "%s%s -->", END_MARK, name);
        const char *e = nl ? strstr(nl, endm) : NULL;
        char *table = emit_string(name);
        if (!nl || !e || !table) {
            fprintf(stderr, "landopt-doc-tables: %s: block '%s' %s\n", path, name,
                    !table ? "names no table (job, solver, daemon)" : "has no end marker");
            free(table);
            fclose(out);
            free(outbuf);
            free(text);
            return -1;
        }
        blocks++;
        fwrite(p, 1, (size_t)(nl + 1 - p), out);
        size_t have = (size_t)(e - (nl + 1));
        if (have != strlen(table) || memcmp(nl + 1, table, have)) {
            differ++;
            if (!write)
                fprintf(stderr,
                        "%s: the generated table '%s' differs from the code's rows; run "
                        "`cmake --build build --target doc-tables` (landopt-doc-tables --write "
                        "%s) and commit the document\n",
                        path, name, path);
        }
        fputs(table, out);
        free(table);
        p = e;
        fwrite(p, 1, strlen(endm), out);
        p += strlen(endm);
    }
    fclose(out);
    if (blocks == 0) {
        fprintf(stderr, "landopt-doc-tables: %s has no generated block\n", path);
        differ = -1;
    } else if (write && differ) {
        FILE *f = fopen(path, "w");
        if (!f || fwrite(outbuf, 1, outlen, f) != outlen || fclose(f)) {
            fprintf(stderr, "landopt-doc-tables: cannot write %s\n", path);
            differ = -1;
        } else {
            printf("%s: %d table(s) rewritten\n", path, differ);
        }
    }
    free(outbuf);
    free(text);
    return differ;
}

int main(int argc, char **argv)
{
    if (argc == 2 && argv[1][0] != '-') {
        if (emit(stdout, argv[1]) == 0) return 0;
        fprintf(stderr, "landopt-doc-tables: no table '%s'; one of job, solver, daemon\n", argv[1]);
        return 2;
    }
    if (argc < 3 || (strcmp(argv[1], "--check") && strcmp(argv[1], "--write"))) {
        fprintf(stderr, "usage: landopt-doc-tables job|solver|daemon\n"
                        "       landopt-doc-tables --check|--write FILE...\n");
        return 2;
    }
    int write = !strcmp(argv[1], "--write"), bad = 0;
    for (int i = 2; i < argc; i++) {
        int d = process_file(argv[i], write);
        if (d < 0) return 2;
        bad += d;
    }
    return !write && bad ? 1 : 0;
}
