/*
 * test_server_events.c: the SSE fan-out hub: events arrive in order with increasing sequence
 * numbers; a subscriber that joins late reads the kept events (or none with from_now); a
 * timeout returns 0; a reconnect resumes after its Last-Event-ID; the final event closes the
 * channel and ends every subscriber after it has drained; a slow subscriber skips what the ring
 * dropped; channels of finished or idle jobs do not pile up (thousands of jobs, every new one still
 * gets its events); shutdown ends waiters.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "events.h"
#include "log.h"
#include "lo_test.h"

static void test_order_timeout_close(void)
{
    lo_events *h = lo_events_create();
    ASSERT_TRUE(h);
    lo_events_publish(h, "job1", "status", "{\"status\":\"running\"}", 0);
    lo_events_sub *late = lo_events_subscribe(h, "job1", 0);
    lo_events_sub *now = lo_events_subscribe(h, "job1", 1);
    ASSERT_TRUE(late && now);
    char *name, *data;
    long seq;
    ASSERT_INT_EQ(lo_events_next(late, 0.01, &name, &data, &seq), 1);
    EXPECT_STR_EQ(name, "status");
    EXPECT_INT_EQ(seq, 1);
    free(name);
    free(data);
    double t0 = lo_mono();
    EXPECT_INT_EQ(lo_events_next(now, 0.1, &name, &data, &seq), 0);
    EXPECT_RANGE(lo_mono() - t0, 0.09, 0.5);
    for (int i = 0; i < 3; i++) {
        char d[32];
        snprintf(d, sizeof d, "{\"i\":%d}", i);
        lo_events_publish(h, "job1", "progress", d, 0);
    }
    lo_events_publish(h, "job1", "status", "{\"status\":\"successful\"}", 1);
    long last = 1;
    int got = 0;
    while (lo_events_next(now, 1.0, &name, &data, &seq) == 1) {
        EXPECT_INT_EQ(seq, last + 1);
        last = seq;
        got++;
        free(name);
        free(data);
    }
    EXPECT_INT_EQ(got, 4);
    EXPECT_INT_EQ(lo_events_next(now, 0.01, &name, &data, &seq), -1);
    EXPECT_INT_EQ(lo_events_subscribers(h), 2);
    lo_events_unsubscribe(now);
    lo_events_unsubscribe(late);
    EXPECT_INT_EQ(lo_events_subscribers(h), 0);
    lo_events_destroy(h);
}

static void test_resume_after(void)
{
    lo_events *h = lo_events_create();
    for (int i = 0; i < 5; i++)
        lo_events_publish(h, "r", "progress", "{}", 0);
    char *name, *data;
    long seq;
    lo_events_sub *s = lo_events_subscribe_after(h, "r", 3);
    ASSERT_INT_EQ(lo_events_next(s, 0.01, &name, &data, &seq), 1);
    EXPECT_INT_EQ(seq, 4);
    free(name);
    free(data);
    lo_events_unsubscribe(s);
    /* an id from before a restart (beyond the channel): from now on */
    s = lo_events_subscribe_after(h, "r", 900);
    EXPECT_INT_EQ(lo_events_next(s, 0.01, &name, &data, &seq), 0);
    lo_events_publish(h, "r", "progress", "{}", 0);
    ASSERT_INT_EQ(lo_events_next(s, 0.01, &name, &data, &seq), 1);
    EXPECT_INT_EQ(seq, 6);
    free(name);
    free(data);
    lo_events_unsubscribe(s);
    lo_events_destroy(h);
}

static void test_ring_drops_oldest(void)
{
    lo_events *h = lo_events_create();
    lo_events_sub *s = lo_events_subscribe(h, "j", 0);
    for (int i = 0; i < LO_EVENTS_KEEP + 10; i++)
        lo_events_publish(h, "j", "progress", "{}", 0);
    char *name, *data;
    long seq;
    ASSERT_INT_EQ(lo_events_next(s, 0.01, &name, &data, &seq), 1);
    EXPECT_INT_EQ(seq, 11); /* the first 10 were dropped */
    free(name);
    free(data);
    lo_events_unsubscribe(s);
    lo_events_destroy(h);
}

static void test_channels_do_not_pile_up(void)
{
    lo_events *h = lo_events_create();
    char id[32];
    /* jobs looked at after they finished (subscribe, no events, unsubscribe), and jobs that ran
     * with nobody listening */
    for (int i = 0; i < 10000; i++) {
        snprintf(id, sizeof id, "done%d", i);
        lo_events_unsubscribe(lo_events_subscribe(h, id, 1));
        snprintf(id, sizeof id, "ran%d", i);
        lo_events_publish(h, id, "progress", "{}", 0);
        lo_events_publish(h, id, "status", "{}", 1);
    }
    /* jobs re-queued by a crash keep a channel with events; past the cap the oldest goes */
    for (int i = 0; i < 5000; i++) {
        snprintf(id, sizeof id, "live%d", i);
        lo_events_publish(h, id, "progress", "{}", 0);
    }
    lo_events_sub *s = lo_events_subscribe(h, "fresh", 0);
    ASSERT_TRUE(s != NULL);
    lo_events_publish(h, "fresh", "progress", "{\"x\":1}", 0);
    char *name, *data;
    long seq;
    EXPECT_INT_EQ(lo_events_next(s, 0.1, &name, &data, &seq), 1);
    EXPECT_STR_EQ(data, "{\"x\":1}");
    free(name);
    free(data);
    lo_events_unsubscribe(s);
    lo_events_destroy(h);
}

static void *waiter(void *arg)
{
    lo_events *h = arg;
    lo_events_sub *s = lo_events_subscribe(h, "w", 1);
    char *name, *data;
    long seq;
    long r = lo_events_next(s, 30.0, &name, &data, &seq);
    lo_events_unsubscribe(s);
    return (void *)r;
}

static void test_shutdown_wakes(void)
{
    lo_events *h = lo_events_create();
    pthread_t t;
    pthread_create(&t, NULL, waiter, h);
    struct timespec ts = {0, 100 * 1000 * 1000};
    nanosleep(&ts, NULL);
    double t0 = lo_mono();
    lo_events_shutdown(h);
    void *r;
    pthread_join(t, &r);
    EXPECT_INT_EQ((long)r, -1);
    EXPECT_RANGE(lo_mono() - t0, 0, 1.0);
    lo_events_destroy(h);
}

int main(void)
{
    TEST_RUN(test_order_timeout_close);
    TEST_RUN(test_resume_after);
    TEST_RUN(test_ring_drops_oldest);
    TEST_RUN(test_channels_do_not_pile_up);
    TEST_RUN(test_shutdown_wakes);
    return TEST_DONE();
}
