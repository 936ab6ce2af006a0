/*
 * engine.c: binds lo_engine to landopt's own runner (api/runner.h, api/result.h,
 * api/model_json.h). The daemon loads the model once here, before any worker forks, both into
 * the runner (lo_runner_init) and into the copy GET /model describes.
 */
#include "engine.h"

#include <string.h>

#include "model_json.h"
#include "result.h"

static lo_model_params lo_engine_params;
static int lo_engine_have_params;

static int lo_engine_init(const char *model_file, lo_error *err)
{
    const char *path = model_file && *model_file ? model_file : NULL;
    int rc = lo_model_params_load_file(path, &lo_engine_params, err);
    if (rc) return rc;
    lo_engine_have_params = 1;
    return lo_runner_init(path, err);
}

static json_t *lo_engine_model_json(void)
{
    if (!lo_engine_have_params) {
        lo_model_params_default(&lo_engine_params);
        lo_engine_have_params = 1;
    }
    return lo_model_params_to_json(&lo_engine_params);
}

static int lo_engine_result_format(const json_t *result, const char *format, char **text,
                                   size_t *len, lo_error *err)
{
    int f = lo_result_format_parse(format);
    if (f < 0) return lo_error_set(err, LO_EINVAL, "", "unknown result format '%s'", format);
    return lo_result_emit(result, f, text, len, err);
}

static const lo_engine lo_engine_real = {
    lo_engine_init,           lo_job_parse,         lo_job_destroy,
    lo_job_references,        lo_job_run,           lo_process_list_json,
    lo_process_describe_json, lo_engine_model_json, lo_engine_result_format,
};

const lo_engine *lo_engine_landopt(void)
{
    return &lo_engine_real;
}
