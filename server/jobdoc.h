/*
 * jobdoc.h: the status document of a job (OGC API - Processes Part 1, statusInfo), built from a
 * store row: jobID, processID, type "process", status, message, progress (0-100), created,
 * started, finished, updated (RFC 3339 UTC), owner, attempts, queuePosition (accepted jobs),
 * resultStatus (the result document's status, when there is one) and links (self, results,
 * events).
 */
#ifndef LO_JOBDOC_H
#define LO_JOBDOC_H

#include <jansson.h>

#include "store.h"

/* New reference. queue_pos: 1-based, 0 when not queued. */
json_t *lo_jobdoc_status(const lo_job_row *row, long queue_pos);

/* Is this status final (successful, failed, dismissed)? */
int lo_jobdoc_final(const char *status);

#endif
