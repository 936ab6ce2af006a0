/*
 * schema.c: the description of one process for GET /processes/{id} (runner.h,
 * lo_process_describe_json_lim): its summary from the catalogue (process.c) and the JSON Schema
 * of its inputs, generated from the tables that drive parsing, so it cannot disagree with what
 * job.c accepts: the settings table of job.c (lo_job_setting_table, each process's defaults from
 * lo_job_setting_default) and the solver options table of core/solver_options.c, each row
 * through the one row-to-schema function (lo_option_schema_json, option_json.c), with the maxima
 * the caller's limits impose (lo_job_setting_max, lo_job_solver_max: the daemon advertises the
 * limits it enforces). What is not a table row (tracking data, sigma, warm start, initial
 * posture, sweep weights) is described here by hand, in the words of api/FORMATS.md.
 */
#include <stdio.h>
#include <string.h>

#include "ipopt_adapter.h"
#include "job.h"
#include "lo_option.h"
#include "model.h"
#include "option_json.h"
#include "process.h"

#define LO_PI 3.14159265358979323846

static json_t *object_input(const char *title, const char *description, json_t *properties)
{
    json_t *schema = json_pack("{s:s,s:b}", "type", "object", "additionalProperties", 0);
    if (properties) json_object_set_new(schema, "properties", properties);
    return json_pack("{s:s,s:s,s:o,s:i,s:i}", "title", title, "description", description, "schema",
                     schema, "minOccurs", 0, "maxOccurs", 1);
}

json_t *lo_process_describe_json(const char *process_id)
{
    return lo_process_describe_json_lim(process_id, NULL);
}

json_t *lo_process_describe_json_lim(const char *process_id, const lo_job_limits *limits)
{
    int id = lo_process_parse(process_id);
    if (id < 0) return NULL;
    lo_job_limits lim;
    lo_job_limits_default(&lim);
    if (limits) lim = *limits;
    json_t *d = lo_process_summary_json(id);
    json_t *in = json_object();
    int selftest = id == LO_PROC_SELFTEST;
    if (!selftest) {
        json_object_set_new(
            in, "model",
            object_input("Model overrides",
                         "Any subset of the model file (`landopt model describe`, "
                         "GET /model): applied on top of the daemon's loaded model.",
                         NULL));
        json_object_set_new(json_object_get(json_object_get(in, "model"), "schema"),
                            "additionalProperties", json_true());
        json_object_set_new(
            in, "tracking",
            json_pack("{s:s,s:s,s:{s:[{s:s,s:{s:{s:s}}},{s:s,s:{s:{s:s,s:[s,s,s,s]},s:{s:s}}},"
                      "{s:s,s:{s:{s:s},s:{s:s},s:{s:s,s:[s,s]}}}]},s:i,s:i,s:{s:s}}",
                      "title", "Tracking data", "description",
                      "The measured motion, signals named as model coordinates (angles in deg "
                      "unless said otherwise, positions in m, time in s, touchdown at 0): a "
                      "bundled data set, a CSV/.mot/.sto/JSON file's text (OpenSim 4 labels "
                      "mapped; \"columns\" maps others), or inline arrays. Resampled "
                      "to the grid by a natural cubic spline (or \"interpolation\": \"linear\").",
                      "schema", "oneOf", "type", "object", "properties", "reference", "type",
                      "string", "type", "object", "properties", "format", "type", "string", "enum",
                      "csv", "mot", "sto", "json", "content", "type", "string", "type", "object",
                      "properties", "time", "type", "array", "signals", "type", "object",
                      "angle_unit", "type", "string", "enum", "deg", "rad", "minOccurs", 0,
                      "maxOccurs", 1, "default", "reference", "reference_landing"));
        json_t *sig = json_object();
        for (int k = 0; k < LO_JOB_NBODY; k++) {
            int i = lo_job_body_coords[k];
            int ang = !strcmp(lo_coord_unit(i), "rad");
            json_object_set_new(
                sig, lo_coord_name(i),
                json_pack("{s:[s,s],s:f,s:f,s:s}", "type", "number", "null", "default",
                          ang ? lo_job_default_sigma(i) * 180.0 / LO_PI : lo_job_default_sigma(i),
                          "exclusiveMinimum", 0.0, "x-unit", ang ? "deg" : "m"));
        }
        json_object_set_new(sig, "reference",
                            json_pack("{s:s,s:s}", "type", "string", "description",
                                      "a bundled data set whose noise levels are the sigmas"));
        json_object_set_new(in, "sigma",
                            object_input("Tracking sigmas",
                                         "sigma_i of eq. 4 per tracked coordinate (deg for angles, "
                                         "m for trunk_tx/ty); null stops tracking a signal; any "
                                         "coordinate of the data may be added. Defaults are "
                                         "estimates. {\"reference\": \"reference_landing\"} "
                                         "takes that data set's noise levels (members beside "
                                         "it override them).",
                                         sig));
        static const char *const groups[] = {"weights", "acl", "constraints", "grid", "guess"};
        static const char *const titles[] = {"Objective weights", "ACL term (eq. 10)",
                                             "Constraints", "Time grid", "Initial guess"};
        static const char *const docs[] = {
            "J = w_tracking J1 + J2(w_mus) + w J_acl + regularization (eqs. 4, 5, 9, 10)",
            "normalisation c and window [t_c, t_c + window_s] of J_acl",
            "eq. 3c (initial hip position = data) and the initial posture (section 2.4)",
            "collocation nodes between t0 and t1 (touchdown at 0)",
            "the start of the solve when there is no warm start: q and qdot from the smoothed "
            "data, these activations, fibre lengths of static equilibrium"};
        int nsettings;
        const lo_option *settings = lo_job_setting_table(&nsettings);
        for (int g = 0; g < 5; g++) {
            json_t *props = json_object();
            for (int k = 0; k < nsettings; k++) {
                if (strcmp(settings[k].group, groups[g])) continue;
                json_object_set_new(props, settings[k].name,
                                    lo_option_schema_json(&settings[k],
                                                          lo_job_setting_default(&settings[k], id),
                                                          lo_job_setting_max(&settings[k], &lim)));
            }
            if (g == 2)
                json_object_set_new(
                    props, "initial_posture",
                    json_pack("{s:[s,s],s:s,s:n}", "type", "object", "null", "description",
                              "null | {\"job\": id}: that result's first-node q | {\"q\": [25 "
                              "numbers, m and rad]}; minimize_acl with a warm start defaults to "
                              "the warm start's result",
                              "default"));
            json_object_set_new(in, groups[g], object_input(titles[g], docs[g], props));
        }
        json_object_set_new(
            in, "warm_start",
            json_pack("{s:s,s:s,s:{s:[s,s]},s:i,s:i}", "title", "Warm start", "description",
                      "null | {\"job\": id} | {\"result\": result document}: the initial guess "
                      "is that solution interpolated onto this grid",
                      "schema", "type", "object", "null", "minOccurs", 0, "maxOccurs", 1));
        if (id == LO_PROC_SWEEP)
            json_object_set_new(
                in, "sweep",
                json_pack("{s:s,s:s,s:{s:s,s:{s:{s:s,s:{s:s,s:f},s:i,s:i}},s:[s]},s:i}", "title",
                          "ACL weights", "description",
                          "the weights w of the stages, solved in this order", "schema", "type",
                          "object", "properties", "weights", "type", "array", "items", "type",
                          "number", "minimum", 0.0, "minItems", 1, "maxItems", lim.max_sweep,
                          "required", "weights", "minOccurs", 1));
    }
    int n;
    const lo_option *tab = lo_solver_option_table(&n);
    json_t *sp = json_object();
    for (int k = 0; k < n; k++)
        json_object_set_new(sp, tab[k].name,
                            lo_option_schema_json(&tab[k], tab[k].def,
                                                  lo_job_solver_max(&tab[k], &lim)));
    json_object_set_new(
        in, "solver",
        object_input("Solver options", "IPOPT options (the daemon's limits apply)", sp));
    json_object_set_new(d, "inputs", in);
    json_object_set_new(
        d, "outputs",
        json_pack("{s:{s:s,s:s,s:{s:s,s:s},s:[s,s,s,s,s,s]}}", "result", "title", "Result document",
                  "description",
                  "landopt-result/1 (api/FORMATS.md): series per node, summary, objective terms, "
                  "solver statistics, diagnosis, verification, provenance; also as CSV or "
                  "OpenSim 4 files (?format=csv|sto|controls|mot|derived)",
                  "schema", "type", "object", "contentMediaType", "application/json", "formats",
                  "json", "csv", "sto", "controls", "mot", "derived"));
    return d;
}
