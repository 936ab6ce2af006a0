/*
 * lo_clock.h: the two clocks of landopt, declared once (lo_clock.c).
 *
 * Monotonic time (lo_mono) measures durations and deadlines: solve times, wall-time limits,
 * timeouts, retry pauses; a step of the system clock never shortens or lengthens them. Wall time
 * (lo_now) only stamps things a person reads: job times, log lines. lo_clock_deadline is the
 * absolute time a pthread_cond_timedwait waits until, on the clock its condition variable uses.
 */
#ifndef LO_CLOCK_H
#define LO_CLOCK_H

#include <time.h>

/* Monotonic clock [s] from an arbitrary origin (CLOCK_MONOTONIC). */
double lo_mono(void);
/* Wall clock [s since the epoch] (CLOCK_REALTIME). */
double lo_now(void);
/* CPU time of this process [s] (CLOCK_PROCESS_CPUTIME_ID: all its threads). */
double lo_cpu(void);
/* The time after_s [s] (>= 0) from now on clock (CLOCK_MONOTONIC or CLOCK_REALTIME), as an
 * absolute timespec with tv_nsec normalised to 0..999999999. */
struct timespec lo_clock_deadline(clockid_t clock, double after_s);

#endif
