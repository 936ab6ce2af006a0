/*
 * jsonguard.h: hard limits on a JSON request body that hold before and after parsing: the
 * nesting depth is checked on the raw text (so a 10 MB "[[[[..." never reaches the recursive
 * parser), array lengths on the parsed tree. Errors carry the JSON pointer of the offending
 * container (RFC 6901) and LO_ELIMIT.
 */
#ifndef LO_JSONGUARD_H
#define LO_JSONGUARD_H

#include <jansson.h>
#include <stddef.h>

#include "lo_error.h"

/* Scans text[0..len) (need not be valid JSON: the parser judges that) for nesting deeper than
 * max_depth. 0 when within the limit. */
int lo_json_check_depth(const char *text, size_t len, int max_depth, lo_error *err);

/* Every array in doc has at most max_len elements. */
int lo_json_check_arrays(const json_t *doc, long max_len, lo_error *err);

/* Appends one reference token to a JSON pointer, escaping '~' and '/'. */
void lo_json_pointer_append(char *ptr, size_t cap, const char *token, size_t token_len);

#endif
