/*
 * auth.h: API tokens of a shared lab. The tokens file holds one `TOKEN OWNER ROLE` line per user
 * (role user | admin; `#` comments, blank lines ignored). A request carries
 * `Authorization: Bearer TOKEN`; the token names the owner of the jobs it submits. Users see and
 * cancel their own jobs; admins see and cancel all. Without a tokens file the daemon has no auth
 * (and serves loopback only): every request is the admin "local".
 */
#ifndef LO_AUTH_H
#define LO_AUTH_H

#include "lo_error.h"

#define LO_AUTH_MAX_TOKENS 10000
#define LO_AUTH_TOKEN_MAX  256

typedef struct lo_auth lo_auth;

typedef struct lo_principal {
    char owner[64];
    int admin; /* 1 for role admin */
} lo_principal;

/* Reads a tokens file. Tokens must be 16..255 printable characters, owners 1..63 of
 * [A-Za-z0-9._@-]; err names the line otherwise. */
int lo_auth_load(const char *path, lo_auth **out, lo_error *err);
void lo_auth_destroy(lo_auth *a);
int lo_auth_count(const lo_auth *a);

/* Who sends this Authorization header value (NULL if absent)? a == NULL: no auth, "local" admin.
 * LO_EAUTH when the header is missing, malformed or the token unknown. */
int lo_auth_check(const lo_auth *a, const char *authorization, lo_principal *who, lo_error *err);

#endif
