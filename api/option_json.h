/*
 * option_json.h: the option rows of core/lo_option.h meet JSON. A JSON value becomes an lo_value
 * for core's one parser (lo_option_set), and a row becomes its JSON Schema, so the job settings
 * and the solver options are parsed and described by the same two functions (api/job.c,
 * api/schema.c). Core knows no JSON; this is the only place that turns a row into it.
 */
#ifndef LO_OPTION_JSON_H
#define LO_OPTION_JSON_H

#include <jansson.h>

#include "lo_option.h"

/* v as an lo_value (strings borrowed from v). */
void lo_value_from_json(const json_t *v, lo_value *out);

/* lo_option_set of a JSON value: pointer `where`, effective maximum max (o->max: no limit). */
int lo_option_set_json(const lo_option *o, void *base, const json_t *v, double max,
                       const char *where, lo_error *err);

/* The JSON Schema of a row with default def (a number, BOOL 0/1, ENUM index; a string row's
 * def_str) and effective maximum max: type, default, minimum/maximum or enum, description,
 * x-unit. New reference. */
json_t *lo_option_schema_json(const lo_option *o, double def, double max);

#endif
