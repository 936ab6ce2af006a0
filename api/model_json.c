/*
 * model_json.c: reading and writing the model file, and the `describe` document, all driven by
 * the parameter table of core/model_params.c (no list of fields here).
 *
 * Reading walks the document, not the table: for each key it forms the dotted name ("snow" +
 * "stiffness"), and the name is either a table entry (a number or an array of fixed length),
 * a prefix of entries (an object to descend into) or unknown (an error naming the known keys at
 * that level). Descent only follows known prefixes, so the depth is bounded by the table (three
 * levels); the "knee" object goes to the knee model's own reader (api/knee_json.c). Values are
 * range-checked as they are read, so the pointer names the element ("/ski/joint_stiffness/3"),
 * and the result is validated as a whole at the end (cross-field rules). The caller's struct is
 * only replaced when everything passed.
 */
#include "model_json.h"
#include "file.h"
#include "knee_json.h"
#include "model.h"
#include "option_json.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* JSON pointer of dotted name + optional key and index, RFC 6901 escaping of the key. */
static void pointer_of(const char *dotted, const char *key, int index, char *buf, size_t n)
{
    size_t k = 0;
    if (dotted && *dotted) {
        if (k + 1 < n) buf[k++] = '/';
        for (const char *c = dotted; *c && k + 1 < n; c++)
            buf[k++] = *c == '.' ? '/' : *c;
    }
    if (key) {
        if (k + 1 < n) buf[k++] = '/';
        for (const char *c = key; *c && k + 2 < n; c++) {
            if (*c == '~' || *c == '/') {
                buf[k++] = '~';
                buf[k++] = *c == '~' ? '0' : '1';
            } else
                buf[k++] = *c;
        }
    }
    buf[k] = 0;
    if (index >= 0) snprintf(buf + k, n - k, "/%d", index);
}

/* 1 when some table entry's name starts with prefix + ".". */
static int is_prefix(const char *prefix)
{
    size_t len = strlen(prefix);
    lo_param_info info;
    int n = lo_model_params_count();
    for (int i = 0; i < n; i++) {
        lo_model_params_info(i, &info);
        if (!strncmp(info.name, prefix, len) && info.name[len] == '.') return 1;
    }
    return 0;
}

/* The keys allowed below dotted prefix ("" = top level), comma separated, into buf. */
static void known_keys(const char *prefix, char *buf, size_t n)
{
    size_t len = strlen(prefix), k = 0;
    lo_param_info info;
    int cnt = lo_model_params_count();
    char seen[64][LO_PARAM_NAME_MAX];
    int nseen = 0;
    buf[0] = 0;
    if (!len) {
        snprintf(seen[nseen++], LO_PARAM_NAME_MAX, "knee");
        k += (size_t)snprintf(buf, n, "knee");
    }
    for (int i = 0; i < cnt && k < n; i++) {
        lo_model_params_info(i, &info);
        const char *rest = info.name;
        if (len) {
            if (strncmp(info.name, prefix, len) || info.name[len] != '.') continue;
            rest = info.name + len + 1;
        }
        char comp[LO_PARAM_NAME_MAX];
        size_t c = strcspn(rest, ".");
        snprintf(comp, sizeof comp, "%.*s", (int)c, rest);
        int dup = 0;
        for (int s = 0; s < nseen; s++)
            dup |= !strcmp(seen[s], comp);
        if (dup || nseen >= 64) continue;
        snprintf(seen[nseen++], LO_PARAM_NAME_MAX, "%s", comp);
        k += (size_t)snprintf(buf + k, n - k, "%s%s", k ? ", " : "", comp);
    }
}

static int read_leaf(const json_t *val, const lo_param_info *info, lo_model_params *p,
                     lo_error *err)
{
    char ptr[LO_ERROR_POINTER_MAX];
    lo_option row;
    lo_model_params_row(info, &row);
    pointer_of(info->name, NULL, -1, ptr, sizeof ptr);
    if (info->n == 1) return lo_option_set_json(&row, p, val, row.max, ptr, err);
    if (!json_is_array(val) || (int)json_array_size(val) != info->n) {
        char range[96];
        return lo_error_set(err, LO_EINVAL, ptr,
                            "'%s' must be an array of %d numbers in %s %s (%s)", info->name,
                            info->n, lo_option_allowed_text(&row, row.max, range, sizeof range),
                            info->unit, info->doc);
    }
    /* element by element into a copy, so a bad element leaves p as it was */
    double tmp[LO_PARAM_ARRAY_MAX];
    row.type = LO_OPT_DOUBLE;
    for (int j = 0; j < info->n; j++) {
        row.offset = (size_t)j * sizeof(double);
        pointer_of(info->name, NULL, j, ptr, sizeof ptr);
        int rc = lo_option_set_json(&row, tmp, json_array_get(val, (size_t)j), row.max, ptr, err);
        if (rc) return rc;
    }
    memcpy(lo_model_params_value(p, info), tmp, sizeof(double) * (size_t)info->n);
    return 0;
}

static int read_object(const json_t *obj, const char *prefix, lo_model_params *p, lo_error *err)
{
    const char *key;
    const json_t *val;
    char ptr[LO_ERROR_POINTER_MAX];
    json_object_foreach((json_t *)obj, key, val)
    {
        if (!*prefix && !strcmp(key, "knee")) {
            int rc = lo_knee_params_from_json(val, &p->knee, "/knee", err);
            if (rc) return rc;
            continue;
        }
        char full[2 * LO_PARAM_NAME_MAX];
        int ok = strlen(key) < LO_PARAM_NAME_MAX && !strchr(key, '.');
        if (ok) snprintf(full, sizeof full, "%s%s%s", prefix, *prefix ? "." : "", key);
        int idx = ok ? lo_model_params_find(full) : -1;
        if (idx >= 0) {
            lo_param_info info;
            lo_model_params_info(idx, &info);
            int rc = read_leaf(val, &info, p, err);
            if (rc) return rc;
        } else if (ok && is_prefix(full)) {
            if (!json_is_object(val)) {
                pointer_of(prefix, key, -1, ptr, sizeof ptr);
                return lo_error_set(err, LO_EINVAL, ptr,
                                    "%s must be an object (see `landopt model describe`)", full);
            }
            int rc = read_object(val, full, p, err);
            if (rc) return rc;
        } else {
            char keys[320];
            known_keys(prefix, keys, sizeof keys);
            pointer_of(prefix, key, -1, ptr, sizeof ptr);
            return lo_error_set(err, LO_EINVAL, ptr, "unknown field \"%.64s\"%s%s; known: %s", key,
                                *prefix ? " in " : "", prefix, keys);
        }
    }
    return 0;
}

int lo_model_params_from_json(const json_t *obj, lo_model_params *inout, lo_error *err)
{
    if (!json_is_object(obj))
        return lo_error_set(err, LO_EINVAL, "", "a model document must be a JSON object");
    lo_model_params tmp = *inout;
    int rc = read_object(obj, "", &tmp, err);
    if (!rc) rc = lo_model_params_validate(&tmp, err);
    if (!rc) *inout = tmp;
    return rc;
}

int lo_model_params_load_file(const char *path, lo_model_params *out, lo_error *err)
{
    lo_model_params_default(out);
    if (!path) return 0;
    json_t *doc;
    int rc = lo_file_read_json(path, LO_MODEL_FILE_MAX, "model file", &doc, err);
    if (rc) return rc;
    lo_model_params p = *out;
    rc = lo_model_params_from_json(doc, &p, err);
    json_decref(doc);
    if (!rc) *out = p;
    return rc;
}

/* The JSON value of entry info in p: a real or an array of reals. New reference. */
static json_t *value_json(const lo_model_params *p, const lo_param_info *info)
{
    const double *v = lo_model_params_cvalue(p, info);
    if (info->n == 1) return json_real(v[0]);
    json_t *a = json_array();
    for (int j = 0; a && j < info->n; j++)
        if (json_array_append_new(a, json_real(v[j]))) {
            json_decref(a);
            return NULL;
        }
    return a;
}

json_t *lo_model_params_to_json(const lo_model_params *p)
{
    json_t *root = json_object();
    if (!root) return NULL;
    lo_param_info info;
    int n = lo_model_params_count();
    for (int i = 0; i < n; i++) {
        lo_model_params_info(i, &info);
        json_t *cur = root;
        char name[LO_PARAM_NAME_MAX];
        snprintf(name, sizeof name, "%s", info.name);
        char *save = NULL, *comp = strtok_r(name, ".", &save);
        while (comp) {
            char *next = strtok_r(NULL, ".", &save);
            if (!next) {
                if (json_object_set_new(cur, comp, value_json(p, &info))) goto fail;
            } else {
                json_t *child = json_object_get(cur, comp);
                if (!child) {
                    child = json_object();
                    if (json_object_set_new(cur, comp, child)) goto fail;
                }
                cur = child;
            }
            comp = next;
        }
    }
    json_t *knee = lo_knee_params_to_json(&p->knee);
    if (!knee || json_object_set_new(root, "knee", knee)) goto fail;
    return root;
fail:
    json_decref(root);
    return NULL;
}

static const char *coord_sign_convention(int i)
{
    if (i == LO_Q_TRUNK_TX) return "hip position along the slope, downhill positive";
    if (i == LO_Q_TRUNK_TY) return "hip position normal to the slope, away from the snow positive";
    if (i == LO_Q_TRUNK_TILT)
        return "trunk angle from the slope normal, ccw (leaning back) positive";
    if (i == LO_Q_HIP_R || i == LO_Q_HIP_L) return "positive in flexion";
    if (i == LO_Q_KNEE_R || i == LO_Q_KNEE_L) return "negative in flexion (0: straight)";
    if (i == LO_Q_ANKLE_R || i == LO_Q_ANKLE_L) return "positive in dorsiflexion";
    return "positive when the tip-side ski segment bends up (ccw)";
}

static int add_coordinates(json_t *doc)
{
    json_t *arr = json_array();
    if (!arr || json_object_set_new(doc, "coordinates", arr)) return -1;
    for (int i = 0; i < LO_NQ; i++) {
        json_t *c = json_pack("{s:s?, s:i, s:s?, s:s, s:i}", "name", lo_coord_name(i), "index", i,
                              "unit", lo_coord_unit(i), "sign_convention", coord_sign_convention(i),
                              "paper_moment_sign", lo_model_paper_moment_sign(i));
        if (!c || json_array_append_new(arr, c)) return -1;
    }
    return 0;
}

static int add_muscles(json_t *doc, const lo_model_params *p)
{
    json_t *arr = json_array();
    if (!arr || json_object_set_new(doc, "muscles", arr)) return -1;
    int n = lo_model_params_count();
    lo_param_info info;
    for (int j = 0; j < LO_NMUS; j++) {
        const char *name = lo_muscle_name(j);
        json_t *par = json_object();
        json_t *m = json_pack("{s:s?, s:i, s:s, s:o}", "name", name, "index", j, "side",
                              j < LO_NMUS / 2 ? "right" : "left", "parameters", par);
        if (!m || json_array_append_new(arr, m)) return -1;
        char prefix[LO_PARAM_NAME_MAX];
        snprintf(prefix, sizeof prefix, "muscles.%s.", name ? name : "?");
        size_t len = strlen(prefix);
        for (int i = 0; i < n; i++) {
            lo_model_params_info(i, &info);
            if (strncmp(info.name, prefix, len)) continue;
            json_t *e = json_pack("{s:o, s:s}", "value", value_json(p, &info), "unit", info.unit);
            if (!e || json_object_set_new(par, info.name + len, e)) return -1;
        }
    }
    return 0;
}

static int add_parameters(json_t *doc, const lo_model_params *p)
{
    json_t *arr = json_array(), *est = json_array();
    if (!arr || json_object_set_new(doc, "parameters", arr)) return -1;
    if (!est || json_object_set_new(doc, "estimates", est)) return -1;
    int n = lo_model_params_count();
    lo_param_info info;
    for (int i = 0; i < n; i++) {
        lo_model_params_info(i, &info);
        char ptr[LO_ERROR_POINTER_MAX];
        pointer_of(info.name, NULL, -1, ptr, sizeof ptr);
        json_t *e = json_pack("{s:s, s:s, s:o, s:s, s:f, s:f, s:s, s:b, s:s}", "name", info.name,
                              "pointer", ptr, "value", value_json(p, &info), "unit", info.unit,
                              "min", info.min, "max", info.max, "provenance", info.provenance,
                              "estimate", info.is_estimate, "doc", info.doc);
        if (!e || json_array_append_new(arr, e)) return -1;
        if (info.is_estimate && json_array_append_new(est, json_string(info.name))) return -1;
    }
    return 0;
}

json_t *lo_model_describe_json(const lo_model_params *p)
{
    char hash[17];
    lo_model_params_hash(p, hash);
    json_t *doc = json_pack("{s:s, s:s, s:f, s:f}", "landopt", lo_version(), "model_hash", hash,
                            "body_weight", lo_model_params_body_weight(p), "total_mass",
                            lo_model_params_total_mass(p));
    if (!doc) return NULL;
    json_t *model = lo_model_params_to_json(p);
    if (!model || json_object_set(doc, "knee", json_object_get(model, "knee")) ||
        json_object_set_new(doc, "model", model) || add_coordinates(doc) || add_muscles(doc, p) ||
        add_parameters(doc, p)) {
        json_decref(doc);
        return NULL;
    }
    return doc;
}
