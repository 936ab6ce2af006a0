/*
 * http.h: libmicrohttpd (0.9.75) in front of routes.c. One thread per connection (so an event
 * stream may block waiting for its next event without stalling other clients), with limits on
 * connections in total and per client address and an idle timeout. A request body larger than
 * max_body_bytes is refused from its Content-Length on the first callback (413), before any of
 * it is read; a chunked body is cut off at the same limit.
 */
#ifndef LO_HTTP_H
#define LO_HTTP_H

#include "server.h"

typedef struct lo_http lo_http;

/* Listens on srv->cfg.host:port. */
int lo_http_start(lo_server *srv, lo_http **out, lo_error *err);
/* Stops accepting new connections (open ones go on). */
void lo_http_quiesce(lo_http *h);
/* Closes everything and joins the threads (end event streams first: lo_events_shutdown). */
void lo_http_stop(lo_http *h);

#endif
