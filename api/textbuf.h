/*
 * textbuf.h: landopt's one growable buffer, born with its cap (curl's dynbuf is the model). The
 * writers that render a whole document in memory (api/result.c's CSV, api/opensim_sto.c's
 * Storage files, server/metrics.c's Prometheus text) append printf-style; the CLI's HTTP client
 * (clients/cli/http.c) appends response bytes and event-stream lines under the limits it
 * accepts. On a failed allocation or encoding error the buffer sets oom, and on an append that
 * would pass max it sets full; either way later appends do nothing, so a writer checks once at
 * the end instead of after every line. The text is NUL-terminated once anything was written; the
 * caller owns p (free it, or lo_textbuf_free). A zeroed struct is empty and has no cap;
 * LO_TEXTBUF_CAPPED(n) is an empty buffer that holds at most n bytes of text.
 */
#ifndef LO_TEXTBUF_H
#define LO_TEXTBUF_H

#include <stddef.h>

typedef struct lo_textbuf {
    char *p;         /* the text, NUL-terminated once anything was written (caller frees) */
    size_t len, cap; /* bytes of text, bytes allocated */
    size_t max;      /* the most bytes of text it may hold; 0: as many as memory allows */
    int oom;         /* 1 after a failed allocation or vsnprintf error */
    int full;        /* 1 after an append refused because it would pass max */
} lo_textbuf;

#define LO_TEXTBUF_CAPPED(n) ((lo_textbuf){.max = (n)})

/* Appends the formatted text, doubling the allocation as needed (first 4 KiB). */
void lo_textbuf_printf(lo_textbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/* Appends n bytes. 0, LO_ELIMIT (it would pass max: full is set) or LO_ENOMEM (oom is set). */
int lo_textbuf_append(lo_textbuf *b, const void *data, size_t n);
/* Empties the buffer and keeps its allocation and cap (oom and full cleared). */
void lo_textbuf_reset(lo_textbuf *b);
/* Frees the text; the buffer is empty again, with its cap. */
void lo_textbuf_free(lo_textbuf *b);

#endif
