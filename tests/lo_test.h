/*
 * lo_test.h: the assertions of landopt's C tests.
 *
 * A test program is a main() that calls TEST_RUN(fn) for each case and returns TEST_DONE().
 * Every assertion prints both sides on failure (ASSERT_NEAR prints a, b and the tolerance, as
 * libuv's test macros do), the file and line, and marks the case failed; a case goes on after a
 * failed assertion only where the macro says so (EXPECT_*), so one run shows every wrong entry of
 * a Jacobian, not just the first. The closing line is "N passed, N failed", which ctest and CI read.
 */
#ifndef LO_TEST_H
#define LO_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int lo_test_failed_cases, lo_test_passed_cases, lo_test_case_failed;

#define LO_FAIL_(...)                                                                              \
    do {                                                                                           \
        fprintf(stderr, "%s:%d: ", __FILE__, __LINE__);                                            \
        fprintf(stderr, __VA_ARGS__);                                                              \
        fputc('\n', stderr);                                                                       \
        lo_test_case_failed = 1;                                                                   \
    } while (0)

/* EXPECT_*: record a failure and go on. ASSERT_*: record it and leave the test case. */
#define EXPECT_TRUE(c)                                                                             \
    do {                                                                                           \
        if (!(c)) LO_FAIL_("expected true: %s", #c);                                               \
    } while (0)
#define ASSERT_TRUE(c)                                                                             \
    do {                                                                                           \
        if (!(c)) {                                                                                \
            LO_FAIL_("expected true: %s", #c);                                                     \
            return;                                                                                \
        }                                                                                          \
    } while (0)
#define EXPECT_INT_EQ(a, b)                                                                        \
    do {                                                                                           \
        long long lo_a_ = (long long)(a), lo_b_ = (long long)(b);                                  \
        if (lo_a_ != lo_b_) LO_FAIL_("%s == %s: %lld != %lld", #a, #b, lo_a_, lo_b_);              \
    } while (0)
#define ASSERT_INT_EQ(a, b)                                                                        \
    do {                                                                                           \
        long long lo_a_ = (long long)(a), lo_b_ = (long long)(b);                                  \
        if (lo_a_ != lo_b_) {                                                                      \
            LO_FAIL_("%s == %s: %lld != %lld", #a, #b, lo_a_, lo_b_);                              \
            return;                                                                                \
        }                                                                                          \
    } while (0)
#define EXPECT_STR_EQ(a, b)                                                                        \
    do {                                                                                           \
        const char *lo_a_ = (a), *lo_b_ = (b);                                                     \
        if (!lo_a_ || !lo_b_ || strcmp(lo_a_, lo_b_) != 0)                                         \
            LO_FAIL_("%s == %s: \"%s\" != \"%s\"", #a, #b, lo_a_ ? lo_a_ : "(null)",               \
                     lo_b_ ? lo_b_ : "(null)");                                                    \
    } while (0)
/* |a - b| <= tol, printing a, b, |a - b| and tol. NaN never passes. */
#define EXPECT_NEAR(a, b, tol)                                                                     \
    do {                                                                                           \
        double lo_a_ = (a), lo_b_ = (b), lo_t_ = (tol);                                            \
        if (!(fabs(lo_a_ - lo_b_) <= lo_t_))                                                       \
            LO_FAIL_("%s ~ %s: %.10g vs %.10g (diff %.3g > tol %.3g)", #a, #b, lo_a_, lo_b_,       \
                     fabs(lo_a_ - lo_b_), lo_t_);                                                  \
    } while (0)
#define ASSERT_NEAR(a, b, tol)                                                                     \
    do {                                                                                           \
        double lo_a_ = (a), lo_b_ = (b), lo_t_ = (tol);                                            \
        if (!(fabs(lo_a_ - lo_b_) <= lo_t_)) {                                                     \
            LO_FAIL_("%s ~ %s: %.10g vs %.10g (diff %.3g > tol %.3g)", #a, #b, lo_a_, lo_b_,       \
                     fabs(lo_a_ - lo_b_), lo_t_);                                                  \
            return;                                                                                \
        }                                                                                          \
    } while (0)
/* a within [lo, hi]. */
#define EXPECT_RANGE(a, lo, hi)                                                                    \
    do {                                                                                           \
        double lo_a_ = (a), lo_l_ = (lo), lo_h_ = (hi);                                            \
        if (!(lo_a_ >= lo_l_ && lo_a_ <= lo_h_))                                                   \
            LO_FAIL_("%s = %.10g not in [%.6g, %.6g]", #a, lo_a_, lo_l_, lo_h_);                   \
    } while (0)

#define TEST_RUN(fn)                                                                               \
    do {                                                                                           \
        lo_test_case_failed = 0;                                                                   \
        fprintf(stderr, "-- %s\n", #fn);                                                           \
        fn();                                                                                      \
        if (lo_test_case_failed) {                                                                 \
            lo_test_failed_cases++;                                                                \
            fprintf(stderr, "FAILED %s\n", #fn);                                                   \
        } else {                                                                                   \
            lo_test_passed_cases++;                                                                \
        }                                                                                          \
    } while (0)

#define TEST_DONE()                                                                                \
    (printf("%d passed, %d failed\n", lo_test_passed_cases, lo_test_failed_cases),                 \
     lo_test_failed_cases ? 1 : 0)

#endif
