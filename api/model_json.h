/*
 * model_json.h: the model file <-> lo_model_params, and the `describe` document.
 *
 * A model file is one JSON object that overrides any subset of the compiled-in default skier.
 * Its shape follows the dotted names of the parameter table (core/model_params.c): the table
 * entry "snow.stiffness" is {"snow": {"stiffness": 2e6}}, "muscles.vasti_r.fmax" is
 * {"muscles": {"vasti_r": {"fmax": 6000}}}, arrays have their fixed length
 * ({"ski": {"joint_stiffness": [8 numbers]}}); the "knee" key holds the knee model's object
 * (api/knee_json.h). All values SI (angles in rad) except the knee's, which are in degrees.
 * Unknown keys, wrong types, wrong array lengths and values out of range are errors whose
 * pointer names the field ("/snow/stiffness", "/ski/joint_stiffness/3") and whose sentence gives
 * the allowed range and unit.
 */
#ifndef LO_MODEL_JSON_H
#define LO_MODEL_JSON_H

#include <jansson.h>

#include "lo_error.h"
#include "model_params.h"

#define LO_MODEL_FILE_MAX (1 << 20) /* bytes of a model file */

/* Applies the model document obj (borrowed) to *inout: every field given replaces the value,
 * the rest is kept; then validates the whole (lo_model_params_validate). On error *inout is
 * unchanged. Returns 0, LO_EINVAL (err names the field). */
int lo_model_params_from_json(const json_t *obj, lo_model_params *inout, lo_error *err);

/* Defaults, then the model file at path (NULL: defaults only). Returns 0, LO_EIO (unreadable),
 * LO_ELIMIT (larger than LO_MODEL_FILE_MAX), LO_EPARSE (not JSON; err->text has line and
 * column), LO_EINVAL. */
int lo_model_params_load_file(const char *path, lo_model_params *out, lo_error *err);

/* The full model document of p (every table entry and the knee), the shape from_json reads, so
 * from_json(to_json(p)) == p. New reference; NULL on out of memory. */
json_t *lo_model_params_to_json(const lo_model_params *p);

/* The `landopt model describe` object (new reference, NULL on out of memory):
 *   "landopt" version, "model_hash", "body_weight" [N], "total_mass" [kg],
 *   "coordinates": [{name, index, unit, sign_convention, paper_moment_sign}],
 *   "muscles": [{name, index, side, parameters: {field: {value, unit}}}],
 *   "parameters": [{name, pointer, value, unit, min, max, provenance, estimate, doc}],
 *   "estimates": [names of the parameters that are engineering estimates],
 *   "knee": the knee object, "model": lo_model_params_to_json(p). */
json_t *lo_model_describe_json(const lo_model_params *p);

#endif
