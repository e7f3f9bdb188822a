/* Minimal test harness: each tests/test_*.c is a program; tests/run.sh adds
 * up their counts and prints the closing line "N passed, N failed". */
#ifndef GMS_TEST_T_H
#define GMS_TEST_T_H
#include <math.h>
#include <stdio.h>
#include <string.h>

static int t_pass, t_fail;
static const char *t_name = "";

#define T_CHECK(cond, ...)                                                    \
    do {                                                                      \
        if (cond) t_pass++;                                                   \
        else {                                                                \
            t_fail++;                                                         \
            fprintf(stderr, "%s:%d: [%s] FAIL: %s: ", __FILE__, __LINE__,     \
                    t_name, #cond);                                           \
            fprintf(stderr, __VA_ARGS__);                                     \
            fputc('\n', stderr);                                              \
        }                                                                     \
    } while (0)
#define T_OK(cond) T_CHECK(cond, "%s", "")
/* |a-b| <= tol */
#define T_NEAR(a, b, tol)                                                     \
    do {                                                                      \
        double t_a_ = (a), t_b_ = (b), t_t_ = (tol);                          \
        T_CHECK(fabs(t_a_ - t_b_) <= t_t_, "%.17g vs %.17g (diff %.3g, tol %.3g)", \
                t_a_, t_b_, fabs(t_a_ - t_b_), t_t_);                         \
    } while (0)
#define T_RUN(fn)                                                             \
    do { t_name = #fn; fn(); } while (0)
#define T_END()                                                               \
    do {                                                                      \
        printf("%d passed, %d failed\n", t_pass, t_fail);                     \
        return t_fail ? 1 : 0;                                                \
    } while (0)
#endif
