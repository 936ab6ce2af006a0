/*
 * lo_clock.c: the monotonic and the wall clock (lo_clock.h), in seconds as doubles.
 */
#define _POSIX_C_SOURCE 200809L
#include "lo_clock.h"

#include <math.h>
#include <time.h>

static double seconds(clockid_t id)
{
    struct timespec ts;
    clock_gettime(id, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

double lo_mono(void)
{
    return seconds(CLOCK_MONOTONIC);
}

double lo_now(void)
{
    return seconds(CLOCK_REALTIME);
}

double lo_cpu(void)
{
    return seconds(CLOCK_PROCESS_CPUTIME_ID);
}

struct timespec lo_clock_deadline(clockid_t clock, double after_s)
{
    struct timespec ts;
    clock_gettime(clock, &ts);
    double whole = floor(after_s);
    ts.tv_sec += (time_t)whole;
    ts.tv_nsec += (long)((after_s - whole) * 1e9);
    if (ts.tv_nsec >= 1000000000L) {
        ts.tv_sec++;
        ts.tv_nsec -= 1000000000L;
    }
    return ts;
}
