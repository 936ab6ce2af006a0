/*
 * textbuf.c: the capped growable buffer of textbuf.h. vsnprintf is first asked for the length
 * with the room that is left; when it does not fit, the allocation doubles until it does and the
 * same append is formatted again. The cap is checked before anything is allocated, so a buffer
 * never holds more than max bytes of text, whoever feeds it.
 */
#include "textbuf.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lo_error.h"

/* Room for len + n bytes of text and a NUL: 0, LO_ELIMIT or LO_ENOMEM. */
static int reserve(lo_textbuf *b, size_t n)
{
    if (b->oom || b->full) return b->oom ? LO_ENOMEM : LO_ELIMIT;
    if (b->max && (n > b->max || b->len > b->max - n)) {
        b->full = 1;
        return LO_ELIMIT;
    }
    if (b->p && b->len + n < b->cap) return 0;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + n + 1)
        cap *= 2;
    char *q = realloc(b->p, cap);
    if (!q) {
        b->oom = 1;
        return LO_ENOMEM;
    }
    b->p = q;
    b->cap = cap;
    return 0;
}

void lo_textbuf_printf(lo_textbuf *b, const char *fmt, ...)
{
    if (b->oom || b->full) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        size_t room = b->cap - b->len;
        int n = vsnprintf(b->p ? b->p + b->len : NULL, b->p ? room : 0, fmt, ap);
        va_end(ap);
        if (n < 0) {
            b->oom = 1;
            return;
        }
        if (b->p && (size_t)n < room) {
            if (b->max && b->len + (size_t)n > b->max) { /* written, but past the cap */
                b->p[b->len] = 0;
                b->full = 1;
                return;
            }
            b->len += (size_t)n;
            return;
        }
        if (reserve(b, (size_t)n)) return;
    }
}

int lo_textbuf_append(lo_textbuf *b, const void *data, size_t n)
{
    int rc = reserve(b, n);
    if (rc) return rc;
    memcpy(b->p + b->len, data, n);
    b->len += n;
    b->p[b->len] = 0;
    return 0;
}

void lo_textbuf_reset(lo_textbuf *b)
{
    b->len = 0;
    b->oom = b->full = 0;
    if (b->p) b->p[0] = 0;
}

void lo_textbuf_free(lo_textbuf *b)
{
    free(b->p);
    *b = (lo_textbuf){.max = b->max};
}
