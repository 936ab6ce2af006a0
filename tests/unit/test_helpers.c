/*
 * test_helpers.c: the one-of-each helpers of issue 17, each against what it promises: the
 * monotonic clock advances over a sleep by about the sleep and never goes back; the wall clock
 * is the epoch time of time(2); FNV-1a gives the published 64-bit test vectors and hashes -0 as
 * +0; the choice parser finds each choice of "a|b|c" at its index, nothing else, and lists them;
 * the converged-result predicate is true for optimal and acceptable only; the deadline of a
 * condition variable lies the asked time ahead with its nanoseconds normalised; the capped
 * buffer holds exactly up to its cap, refuses the byte past it (append and printf alike) and
 * keeps what it had.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "lo_clock.h"
#include "lo_hash.h"
#include "lo_option.h"
#include "lo_test.h"
#include "result.h"
#include "textbuf.h"

static void clocks(void)
{
    double t0 = lo_mono(), prev = t0;
    for (int k = 0; k < 1000; k++) {
        double t = lo_mono();
        EXPECT_TRUE(t >= prev);
        prev = t;
    }
    usleep(50000);
    double dt = lo_mono() - t0;
    fprintf(stderr, "slept 0.050 s, lo_mono advanced %.4f s\n", dt);
    EXPECT_RANGE(dt, 0.049, 1.0);
    double wall = lo_now(), sys = (double)time(NULL);
    fprintf(stderr, "lo_now %.3f, time() %.0f\n", wall, sys);
    EXPECT_RANGE(wall - sys, -1.0, 2.0);
}

static void fnv1a_vectors(void)
{
    /* the published FNV-1a 64-bit vectors of "", "a" and "foobar" */
    static const struct {
        const char *s;
        unsigned long long h;
    } v[] = {{"", 0xcbf29ce484222325ULL},
             {"a", 0xaf63dc4c8601ec8cULL},
             {"foobar", 0x85944171f73967e8ULL}};
    for (int k = 0; k < 3; k++) {
        unsigned long long h = lo_fnv1a(LO_FNV64_OFFSET, v[k].s, strlen(v[k].s));
        fprintf(stderr, "fnv1a64(\"%s\") = %016llx, published %016llx\n", v[k].s, h, v[k].h);
        EXPECT_TRUE(h == v[k].h);
    }
    EXPECT_TRUE(lo_fnv1a_double(LO_FNV64_OFFSET, -0.0) == lo_fnv1a_double(LO_FNV64_OFFSET, 0.0));
    EXPECT_TRUE(lo_fnv1a_double(LO_FNV64_OFFSET, 1.0) != lo_fnv1a_double(LO_FNV64_OFFSET, 2.0));
    /* the bytes of 1.0 little-endian: 00 00 00 00 00 00 f0 3f */
    static const unsigned char one[8] = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f};
    EXPECT_TRUE(lo_fnv1a_double(LO_FNV64_OFFSET, 1.0) == lo_fnv1a(LO_FNV64_OFFSET, one, 8));
}

static void choices(void)
{
    const char *c = "du|xdot|backward_euler";
    EXPECT_INT_EQ(lo_choice_index(c, "du"), 0);
    EXPECT_INT_EQ(lo_choice_index(c, "xdot"), 1);
    EXPECT_INT_EQ(lo_choice_index(c, "backward_euler"), 2);
    EXPECT_INT_EQ(lo_choice_index(c, "d"), -1);
    EXPECT_INT_EQ(lo_choice_index(c, "xdot|"), -1);
    EXPECT_INT_EQ(lo_choice_index(c, ""), -1);
    EXPECT_INT_EQ(lo_choice_index(c, NULL), -1);
    EXPECT_INT_EQ(lo_choice_index("", "a"), -1);
    size_t len;
    const char *s = lo_choice_at(c, 1, &len);
    ASSERT_TRUE(s != NULL);
    EXPECT_INT_EQ((int)len, 4);
    EXPECT_TRUE(!strncmp(s, "xdot", len));
    EXPECT_TRUE(lo_choice_at(c, 3, &len) == NULL);
    EXPECT_TRUE(lo_choice_at(c, -1, &len) == NULL);
}

static void converged(void)
{
    EXPECT_TRUE(lo_result_status_ok("optimal"));
    EXPECT_TRUE(lo_result_status_ok("acceptable"));
    static const char *const no[] = {"not_converged", "infeasible", "failed",
                                     "cancelled",     "",           "Optimal"};
    for (int k = 0; k < 6; k++)
        EXPECT_TRUE(!lo_result_status_ok(no[k]));
    EXPECT_TRUE(!lo_result_status_ok(NULL));
}

static void deadline(void)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    struct timespec d = lo_clock_deadline(CLOCK_MONOTONIC, 1.75);
    double ahead = (double)(d.tv_sec - now.tv_sec) + 1e-9 * (double)(d.tv_nsec - now.tv_nsec);
    fprintf(stderr, "deadline 1.75 s ahead: %.4f s, tv_nsec %ld\n", ahead, d.tv_nsec);
    EXPECT_RANGE(ahead, 1.75, 1.80);
    EXPECT_TRUE(d.tv_nsec >= 0 && d.tv_nsec < 1000000000L);
}

static void capped_buffer(void)
{
    lo_textbuf b = LO_TEXTBUF_CAPPED(10);
    EXPECT_INT_EQ(lo_textbuf_append(&b, "12345", 5), 0);
    EXPECT_INT_EQ(lo_textbuf_append(&b, "67890", 5), 0); /* exactly the cap */
    EXPECT_INT_EQ(lo_textbuf_append(&b, "x", 1), LO_ELIMIT);
    EXPECT_TRUE(b.full);
    EXPECT_STR_EQ(b.p, "1234567890");
    fprintf(stderr, "cap 10: holds \"%s\" (%zu bytes), the 11th refused\n", b.p, b.len);
    lo_textbuf_reset(&b);
    EXPECT_INT_EQ((int)b.len, 0);
    lo_textbuf_printf(&b, "%d-%s", 42, "abc");
    EXPECT_STR_EQ(b.p, "42-abc");
    lo_textbuf_printf(&b, "%s", "toolong"); /* 6 + 7 > 10: refused whole */
    EXPECT_TRUE(b.full);
    EXPECT_STR_EQ(b.p, "42-abc");
    lo_textbuf_free(&b);
    EXPECT_TRUE(b.p == NULL && b.max == 10);
    lo_textbuf u = {0}; /* no cap: grows past the first 4 KiB */
    for (int k = 0; k < 1000; k++)
        lo_textbuf_printf(&u, "%08d\n", k);
    EXPECT_INT_EQ((int)u.len, 9000);
    EXPECT_TRUE(!u.full && !u.oom && !strncmp(u.p + 8991, "00000999\n", 9));
    lo_textbuf_free(&u);
}

int main(void)
{
    TEST_RUN(clocks);
    TEST_RUN(fnv1a_vectors);
    TEST_RUN(choices);
    TEST_RUN(converged);
    TEST_RUN(deadline);
    TEST_RUN(capped_buffer);
    return TEST_DONE();
}
