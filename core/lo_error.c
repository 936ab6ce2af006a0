/*
 * lo_error.c: names, messages and HTTP statuses of the error codes of lo_error.h, and the helper
 * that fills an lo_error. Everything here derives from LO_ERROR_LIST; there is no second table.
 */
#include "lo_error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

const char *lo_error_name(int code)
{
    switch (code) {
#define LO_ERROR_NAME_(name, value, http, msg)                                                     \
    case value:                                                                                    \
        return #name;
        LO_ERROR_LIST(LO_ERROR_NAME_)
#undef LO_ERROR_NAME_
    }
    return "LO_UNKNOWN";
}

const char *lo_error_message(int code)
{
    switch (code) {
#define LO_ERROR_MSG_(name, value, http, msg)                                                      \
    case value:                                                                                    \
        return msg;
        LO_ERROR_LIST(LO_ERROR_MSG_)
#undef LO_ERROR_MSG_
    }
    return "unknown error";
}

int lo_error_http_status(int code)
{
    switch (code) {
#define LO_ERROR_HTTP_(name, value, http, msg)                                                     \
    case value:                                                                                    \
        return http;
        LO_ERROR_LIST(LO_ERROR_HTTP_)
#undef LO_ERROR_HTTP_
    }
    return 500;
}

int lo_error_set(lo_error *err, int code, const char *pointer, const char *fmt, ...)
{
    if (!err) return code;
    err->code = code;
    snprintf(err->pointer, sizeof err->pointer, "%s", pointer ? pointer : "");
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->text, sizeof err->text, fmt, ap);
    va_end(ap);
    return code;
}

void lo_error_clear(lo_error *err)
{
    if (!err) return;
    err->code = LO_OK;
    err->pointer[0] = '\0';
    err->text[0] = '\0';
}

const char *lo_version(void)
{
    return LANDOPT_VERSION;
}
