/*
 * fuzz_job.c: libFuzzer target over the job parser the daemon runs on every submission:
 * the daemon's own body checks (depth on the raw text, then JSON, then array lengths) and then
 * lo_job_parse of api/ with the daemon's default limits, for the process named by the first
 * byte. Every error must carry a NUL-terminated pointer that starts with '/' or is empty.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "jsonguard.h"
#include "runner.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *const procs[] = {"track", "minimize_acl", "study", "sweep", "selftest"};
    if (size < 1) return 0;
    const char *proc = procs[data[0] % 5];
    const char *text = (const char *)data + 1;
    size_t len = size - 1;
    lo_error err;
    lo_error_clear(&err);
    if (lo_json_check_depth(text, len, 32, &err)) return 0;
    json_t *doc = json_loadb(text, len, JSON_REJECT_DUPLICATES, NULL);
    if (!doc) return 0;
    if (lo_json_check_arrays(doc, 200000, &err) == 0) {
        lo_job_limits lim;
        lo_job_limits_default(&lim);
        lim.max_nodes = 60;
        lo_job *job = NULL;
        int rc = lo_job_parse(proc, doc, &lim, &job, &err);
        if (rc) {
            if (job) abort(); /* *out untouched on error */
            if (memchr(err.pointer, 0, sizeof err.pointer) == NULL) abort();
            if (err.pointer[0] && err.pointer[0] != '/') abort();
        } else {
            const char *const *refs = lo_job_references(job);
            for (int i = 0; refs && refs[i]; i++)
                if (strlen(refs[i]) == 0) abort();
            lo_job_destroy(job);
        }
    }
    json_decref(doc);
    return 0;
}
