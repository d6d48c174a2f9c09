/* A minimal test harness: CHECK records a failure and goes on; main returns
 * check_exit(). Each failure prints file:line and the values. A test that ran no
 * check at all fails: it proved nothing (docs/testing.md). */
#ifndef CPD_TEST_CHECK_H
#define CPD_TEST_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_failures = 0;
static int check_count = 0;

#define CHECK(cond, ...)                                                    \
    do {                                                                    \
        check_count++;                                                      \
        if (!(cond)) {                                                      \
            check_failures++;                                               \
            fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                   \
            fputc('\n', stderr);                                            \
        }                                                                   \
    } while (0)

/* |a - b| <= tol */
#define CHECK_NEAR(a, b, tol, what)                                                                       \
    do {                                                                                                  \
        double ca_ = (a), cb_ = (b), ct_ = (tol);                                                         \
        CHECK(fabs(ca_ - cb_) <= ct_ && !isnan(ca_) && !isnan(cb_),                                       \
              "%s: got %.17g, want %.17g, |diff| %.3g > tol %.3g", what, ca_, cb_, fabs(ca_ - cb_), ct_); \
    } while (0)

static int check_exit(const char *name)
{
    printf("%s: %d checks, %d failed\n", name, check_count, check_failures);
    if (check_count == 0) {
        fprintf(stderr, "FAIL %s: no check ran\n", name);
        return 1;
    }
    return check_failures ? 1 : 0;
}

#endif
