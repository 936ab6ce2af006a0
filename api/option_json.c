/*
 * option_json.c: JSON values into core's option parser and option rows into JSON Schema
 * (option_json.h). A JSON integer stays an integer (an integer option refuses 2.5 and also
 * 60.0, as JSON Schema's "integer" does); null, arrays and objects are a type error of the row.
 */
#include "option_json.h"

#include <math.h>

void lo_value_from_json(const json_t *v, lo_value *out)
{
    *out = (lo_value){.kind = LO_VAL_OTHER};
    if (json_is_integer(v)) {
        out->kind = LO_VAL_INTEGER;
        out->ival = (long long)json_integer_value(v);
        out->num = (double)out->ival;
    } else if (json_is_real(v)) {
        out->kind = LO_VAL_NUMBER;
        out->num = json_real_value(v);
    } else if (json_is_boolean(v)) {
        out->kind = LO_VAL_BOOL;
        out->num = json_is_true(v);
    } else if (json_is_string(v)) {
        out->kind = LO_VAL_STRING;
        out->str = json_string_value(v);
    }
}

int lo_option_set_json(const lo_option *o, void *base, const json_t *v, double max,
                       const char *where, lo_error *err)
{
    lo_value val;
    lo_value_from_json(v, &val);
    return lo_option_set(o, base, &val, max, where, err);
}

/* "a|b|c" as ["a", "b", "c"] */
static json_t *choices_json(const char *choices)
{
    json_t *e = json_array();
    size_t len;
    const char *c;
    for (int k = 0; (c = lo_choice_at(choices, k, &len)); k++)
        json_array_append_new(e, json_stringn(c, len));
    return e;
}

json_t *lo_option_schema_json(const lo_option *o, double def, double max)
{
    json_t *s = json_object();
    switch (o->type) {
    case LO_OPT_BOOL:
        json_object_set_new(s, "type", json_string("boolean"));
        json_object_set_new(s, "default", json_boolean(def != 0));
        break;
    case LO_OPT_ENUM: {
        json_object_set_new(s, "type", json_string("string"));
        json_t *e = choices_json(o->choices);
        json_object_set_new(s, "default", json_incref(json_array_get(e, (size_t)def)));
        json_object_set_new(s, "enum", e);
        break;
    }
    case LO_OPT_STR:
        json_object_set_new(s, "type", json_string("string"));
        json_object_set_new(s, "default", json_string(o->def_str ? o->def_str : ""));
        if (o->choices)
            json_object_set_new(s, "enum", choices_json(o->choices));
        else
            json_object_set_new(s, "maxLength", json_integer((json_int_t)o->size - 1));
        break;
    case LO_OPT_ARRAY: {
        json_t *d = json_array();
        for (size_t i = 0; o->def_v && i < o->size; i++)
            json_array_append_new(d, json_real(o->def_v[i]));
        json_object_set_new(s, "type", json_string("array"));
        json_object_set_new(s, "default", d);
        json_object_set_new(
            s, "items",
            json_pack("{s:s,s:f,s:f}", "type", "number", "minimum", o->min, "maximum", max));
        json_object_set_new(s, "minItems", json_integer((json_int_t)o->size));
        json_object_set_new(s, "maxItems", json_integer((json_int_t)o->size));
        break;
    }
    default: {
        int integral = o->type == LO_OPT_INT || o->type == LO_OPT_LONG;
        json_object_set_new(s, "type", json_string(integral ? "integer" : "number"));
        json_object_set_new(s, "default",
                            integral ? json_integer((json_int_t)def) : json_real(def));
        json_object_set_new(s, "minimum", json_real(o->min));
        json_object_set_new(s, "maximum", json_real(isnan(max) ? o->max : max));
    }
    }
    if (o->doc) json_object_set_new(s, "description", json_string(o->doc));
    if (o->unit && *o->unit) json_object_set_new(s, "x-unit", json_string(o->unit));
    return s;
}
