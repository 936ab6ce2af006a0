/*
 * knee_json.h: the "knee" object of the model file <-> lo_knee_params (core/knee_params.h).
 *
 *   "knee": {
 *     "phi_q": {"theta": [deg...], "value": [deg...], "below": "linear", "above": "linear"},
 *     "phi_h": {...}, "f0": {... [N]}, "f100": {... [N]},
 *     "phi_g": 0, "phi_tf": 9, "acl_smooth": 10
 *   }
 *
 * Every key is optional: what is given replaces the value in *inout, the rest is kept. A table
 * that is given needs both "theta" and "value" (2..32 numbers each, theta strictly increasing
 * knee flexion in degrees); "below" and "above" ("linear" or "hold", knee_params.h) are optional.
 * Unknown keys are errors, so a misspelt field does not pass silently. Angles in degrees, forces
 * in newtons.
 */
#ifndef LO_KNEE_JSON_H
#define LO_KNEE_JSON_H

#include <jansson.h>

#include "knee_params.h"
#include "lo_error.h"

/* Reads obj (borrowed) into *inout. On error *inout is unchanged and err->pointer names the field
 * under pointer_prefix (e.g. prefix "/knee": "/knee/f100/theta/3"). Returns 0 or LO_EINVAL. */
int lo_knee_params_from_json(const json_t *obj, lo_knee_params *inout, const char *pointer_prefix,
                             lo_error *err);

/* A new JSON object with every field of p (caller owns the reference); NULL on out of memory. */
json_t *lo_knee_params_to_json(const lo_knee_params *p);

#endif
