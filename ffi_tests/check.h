/*
 * The check machinery shared by the C tests: counters, the current section
 * name, and one macro per kind of check. Each check counts as passed or
 * failed; a failure prints its file, line and section. Include after
 * lab2car.h, <math.h> and <stdio.h>.
 */
#ifndef L2C_FFI_TESTS_CHECK_H
#define L2C_FFI_TESTS_CHECK_H

static unsigned g_passed;
static unsigned g_failed;
static const char *g_section = "";

static inline void check_impl(int ok, const char *what, const char *file, int line)
{
    if (ok) {
        g_passed++;
    } else {
        g_failed++;
        printf("FAIL [%s] %s:%d: %s\n", g_section, file, line, what);
    }
}

#define CHECK(cond) check_impl((cond) ? 1 : 0, #cond, __FILE__, __LINE__)

static inline void check_status_impl(l2c_status got, l2c_status want, const char *call,
                                     const char *file, int line)
{
    if (got == want) {
        g_passed++;
    } else {
        g_failed++;
        printf("FAIL [%s] %s:%d: %s returned %u (%s), expected %u (%s)\n", g_section, file,
               line, call, (unsigned)got, l2c_status_str(got), (unsigned)want,
               l2c_status_str(want));
    }
}

#define CHECK_STATUS(call, want) check_status_impl((call), (want), #call, __FILE__, __LINE__)

static inline void check_near_impl(double got, double want, double tol, const char *what,
                                   const char *file, int line)
{
    /* NaN never passes: !(x <= tol) is true for NaN. */
    if (fabs(got - want) <= tol) {
        g_passed++;
    } else {
        g_failed++;
        printf("FAIL [%s] %s:%d: %s = %.17g, expected %.17g (tol %.3g, diff %.3g)\n",
               g_section, file, line, what, got, want, tol, fabs(got - want));
    }
}

#define CHECK_NEAR(got, want, tol) \
    check_near_impl((got), (want), (tol), #got, __FILE__, __LINE__)

static inline void check_all_impl(int bad_index, const char *what, const char *file, int line)
{
    if (bad_index < 0) {
        g_passed++;
    } else {
        g_failed++;
        printf("FAIL [%s] %s:%d: %s (first failure at index %d)\n", g_section, file, line,
               what, bad_index);
    }
}

/* CHECK_ALL(i, n, cond): cond must hold for every i in [0, n); one check. */
#define CHECK_ALL(i, n, cond)                                                  \
    do {                                                                       \
        int bad_ = -1;                                                         \
        for (int i = 0; i < (int)(n); i++) {                                   \
            if (!(cond)) {                                                     \
                bad_ = i;                                                      \
                break;                                                         \
            }                                                                  \
        }                                                                      \
        check_all_impl(bad_, "for all " #i " < " #n ": " #cond, __FILE__, __LINE__); \
    } while (0)

#endif
