/*
 * knee_json.c: parsing and emitting the model file's "knee" object (format in knee_json.h).
 *
 * Parsing works on a copy and commits only when the whole object, merged with the values it does
 * not mention, passes lo_knee_params_validate, so a rejected document never leaves a half-updated
 * model. Array lengths are checked before anything is copied (hard limit LO_KNEE_TABLE_MAX).
 */
#include "knee_json.h"

#include <stdio.h>
#include <string.h>

#include "knee.h"

static const char *extrap_name(int mode)
{
    return mode == LO_KNEE_EXTRAP_HOLD ? "hold" : "linear";
}

static int parse_extrap(const json_t *v, int *mode, const char *ptr, lo_error *err)
{
    const char *s = json_string_value(v);
    if (s && strcmp(s, "linear") == 0) {
        *mode = LO_KNEE_EXTRAP_LINEAR;
        return 0;
    }
    if (s && strcmp(s, "hold") == 0) {
        *mode = LO_KNEE_EXTRAP_HOLD;
        return 0;
    }
    return lo_error_set(err, LO_EINVAL, ptr, "extrapolation must be \"linear\" or \"hold\"");
}

static int parse_numbers(const json_t *arr, double *dst, int *n, const char *ptr, lo_error *err)
{
    if (!json_is_array(arr))
        return lo_error_set(err, LO_EINVAL, ptr, "expected an array of 2 to %d numbers",
                            LO_KNEE_TABLE_MAX);
    size_t len = json_array_size(arr);
    if (len < 2 || len > LO_KNEE_TABLE_MAX)
        return lo_error_set(err, LO_EINVAL, ptr, "a knee table needs 2 to %d knots, not %zu",
                            LO_KNEE_TABLE_MAX, len);
    for (size_t i = 0; i < len; i++) {
        const json_t *v = json_array_get(arr, i);
        if (!json_is_number(v)) {
            char p[LO_ERROR_POINTER_MAX];
            snprintf(p, sizeof p, "%s/%zu", ptr, i);
            return lo_error_set(err, LO_EINVAL, p, "expected a number");
        }
        dst[i] = json_number_value(v);
    }
    *n = (int)len;
    return 0;
}

static int parse_table(const json_t *obj, lo_knee_table *t, const char *ptr, lo_error *err)
{
    char p[LO_ERROR_POINTER_MAX];
    if (!json_is_object(obj))
        return lo_error_set(err, LO_EINVAL, ptr,
                            "expected an object {\"theta\": [...], \"value\": [...]}");
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)obj, key, v)
    {
        if (strcmp(key, "theta") && strcmp(key, "value") && strcmp(key, "below") &&
            strcmp(key, "above")) {
            snprintf(p, sizeof p, "%s/%s", ptr, key);
            return lo_error_set(err, LO_EINVAL, p,
                                "unknown key: a table has theta, value, below and above");
        }
    }
    const json_t *th = json_object_get(obj, "theta"), *va = json_object_get(obj, "value");
    if (!th) {
        snprintf(p, sizeof p, "%s/theta", ptr);
        return lo_error_set(err, LO_EINVAL, p, "a table needs \"theta\" (knee flexion, deg)");
    }
    if (!va) {
        snprintf(p, sizeof p, "%s/value", ptr);
        return lo_error_set(err, LO_EINVAL, p, "a table needs \"value\"");
    }
    lo_knee_table nt = *t;
    int nth = 0, nva = 0, rc;
    snprintf(p, sizeof p, "%s/theta", ptr);
    if ((rc = parse_numbers(th, nt.theta, &nth, p, err))) return rc;
    snprintf(p, sizeof p, "%s/value", ptr);
    if ((rc = parse_numbers(va, nt.value, &nva, p, err))) return rc;
    if (nth != nva)
        return lo_error_set(err, LO_EINVAL, p, "\"value\" has %d entries but \"theta\" has %d", nva,
                            nth);
    nt.n = nth;
    for (int i = nt.n; i < LO_KNEE_TABLE_MAX; i++)
        nt.theta[i] = nt.value[i] = 0.0;
    if ((v = json_object_get(obj, "below"))) {
        snprintf(p, sizeof p, "%s/below", ptr);
        if ((rc = parse_extrap(v, &nt.below, p, err))) return rc;
    }
    if ((v = json_object_get(obj, "above"))) {
        snprintf(p, sizeof p, "%s/above", ptr);
        if ((rc = parse_extrap(v, &nt.above, p, err))) return rc;
    }
    *t = nt;
    return 0;
}

int lo_knee_params_from_json(const json_t *obj, lo_knee_params *inout, const char *pointer_prefix,
                             lo_error *err)
{
    const char *pre = pointer_prefix ? pointer_prefix : "";
    char p[LO_ERROR_POINTER_MAX];
    if (!json_is_object(obj))
        return lo_error_set(err, LO_EINVAL, pre, "the knee parameters must be an object");
    lo_knee_params np = *inout;
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)obj, key, v)
    {
        snprintf(p, sizeof p, "%s/%s", pre, key);
        int rc = 0;
        if (!strcmp(key, "phi_q"))
            rc = parse_table(v, &np.phi_q, p, err);
        else if (!strcmp(key, "phi_h"))
            rc = parse_table(v, &np.phi_h, p, err);
        else if (!strcmp(key, "f0"))
            rc = parse_table(v, &np.f0, p, err);
        else if (!strcmp(key, "f100"))
            rc = parse_table(v, &np.f100, p, err);
        else if (!strcmp(key, "phi_g") || !strcmp(key, "phi_tf") || !strcmp(key, "acl_smooth")) {
            if (!json_is_number(v)) return lo_error_set(err, LO_EINVAL, p, "expected a number");
            double d = json_number_value(v);
            if (!strcmp(key, "phi_g"))
                np.phi_g = d;
            else if (!strcmp(key, "phi_tf"))
                np.phi_tf = d;
            else
                np.acl_smooth = d;
        } else {
            return lo_error_set(err, LO_EINVAL, p,
                                "unknown key: the knee object has phi_q, phi_h, f0, f100, "
                                "phi_g, phi_tf and acl_smooth");
        }
        if (rc) return rc;
    }
    int rc = lo_knee_params_validate(&np, pre, err);
    if (rc) return rc;
    *inout = np;
    return 0;
}

static json_t *table_to_json(const lo_knee_table *t)
{
    json_t *o = json_object(), *th = json_array(), *va = json_array();
    if (!o || !th || !va) goto fail;
    for (int i = 0; i < t->n; i++) {
        if (json_array_append_new(th, json_real(t->theta[i])) ||
            json_array_append_new(va, json_real(t->value[i])))
            goto fail;
    }
    if (json_object_set_new(o, "theta", th)) {
        th = NULL;
        goto fail;
    }
    th = NULL;
    if (json_object_set_new(o, "value", va)) {
        va = NULL;
        goto fail;
    }
    va = NULL;
    if (json_object_set_new(o, "below", json_string(extrap_name(t->below))) ||
        json_object_set_new(o, "above", json_string(extrap_name(t->above))))
        goto fail;
    return o;
fail:
    json_decref(th);
    json_decref(va);
    json_decref(o);
    return NULL;
}

json_t *lo_knee_params_to_json(const lo_knee_params *p)
{
    json_t *o = json_object();
    if (!o) return NULL;
    struct {
        const char *name;
        const lo_knee_table *t;
    } tabs[] = {{"phi_q", &p->phi_q}, {"phi_h", &p->phi_h}, {"f0", &p->f0}, {"f100", &p->f100}};
    for (size_t i = 0; i < sizeof tabs / sizeof tabs[0]; i++) {
        json_t *t = table_to_json(tabs[i].t);
        if (!t || json_object_set_new(o, tabs[i].name, t)) goto fail;
    }
    if (json_object_set_new(o, "phi_g", json_real(p->phi_g)) ||
        json_object_set_new(o, "phi_tf", json_real(p->phi_tf)) ||
        json_object_set_new(o, "acl_smooth", json_real(p->acl_smooth)))
        goto fail;
    return o;
fail:
    json_decref(o);
    return NULL;
}
