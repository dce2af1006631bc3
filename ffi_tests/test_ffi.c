/*
 * C11 tests of the lab2car C ABI (include/lab2car.h).
 *
 * Every exported function is called with good input (results checked
 * against expectations computed here, independently of the library), with
 * NULL for each pointer argument, with NaN/Inf inputs and with out-of-range
 * counts, flags and parameters. Outputs of failing calls are pre-filled with
 * a sentinel byte pattern and must still hold it afterwards.
 *
 * Output: one line per failed check, then "N passed, M failed". The exit
 * status is non-zero when any check failed.
 */

#include "lab2car.h"

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

/* ------------------------------------------------------------------------ */
/* Sentinel helpers                                                         */
/* ------------------------------------------------------------------------ */

#define SENTINEL 0xA5u

static void fill_sentinel(void *p, size_t n) { memset(p, (int)SENTINEL, n); }

static int holds_sentinel(const void *p, size_t n)
{
    const unsigned char *b = (const unsigned char *)p;
    for (size_t i = 0; i < n; i++) {
        if (b[i] != SENTINEL) {
            return 0;
        }
    }
    return 1;
}

/* Output objects followed by guard bytes: a library built with a different
 * struct layout than the header would write into the guard. */
typedef struct {
    l2c_spline_point pt;
    unsigned char guard[64];
} guarded_point;

typedef struct {
    l2c_frenet_point fp;
    unsigned char guard[64];
} guarded_frenet;

typedef struct {
    l2c_params params;
    unsigned char guard[64];
} guarded_params;

typedef struct {
    l2c_baseline b;
    unsigned char guard[256];
} guarded_baseline;

/* ------------------------------------------------------------------------ */
/* Sketch builders and geometry                                             */
/* ------------------------------------------------------------------------ */

static const double PI = 3.14159265358979323846;

/* n waypoints evenly spaced on the segment (x0, y0) -> (x1, y1), t = k. */
static void sketch_line(l2c_sketch *sk, uint32_t n, double x0, double y0, double x1,
                        double y1)
{
    memset(sk, 0, sizeof *sk);
    sk->count = n;
    sk->has_timestamps = 0;
    for (uint32_t k = 0; k < n && k < L2C_MAX_WAYPOINTS; k++) {
        double f = (n > 1) ? (double)k / (double)(n - 1) : 0.0;
        sk->points[k].x = x0 + f * (x1 - x0);
        sk->points[k].y = y0 + f * (y1 - y0);
        sk->points[k].t = (double)k;
    }
}

/* n waypoints on a circle (cx, cy, r) from angle a0 to a1 (counter-clockwise
 * when a1 > a0). */
static void sketch_arc(l2c_sketch *sk, uint32_t n, double cx, double cy, double r, double a0,
                       double a1)
{
    memset(sk, 0, sizeof *sk);
    sk->count = n;
    for (uint32_t k = 0; k < n; k++) {
        double a = a0 + (a1 - a0) * (double)k / (double)(n - 1);
        sk->points[k].x = cx + r * cos(a);
        sk->points[k].y = cy + r * sin(a);
        sk->points[k].t = 0.1 * (double)k;
    }
}

static double polyline_length(const l2c_sketch *sk)
{
    double len = 0.0;
    for (uint32_t k = 1; k < sk->count; k++) {
        len += hypot(sk->points[k].x - sk->points[k - 1].x,
                     sk->points[k].y - sk->points[k - 1].y);
    }
    return len;
}

/* Wraps an angle into (-pi, pi]. */
static double wrap_angle(double a)
{
    while (a > PI) {
        a -= 2.0 * PI;
    }
    while (a <= -PI) {
        a += 2.0 * PI;
    }
    return a;
}

/* ------------------------------------------------------------------------ */
/* Objects (a baseline is ~40 KiB: static storage, as the header advises)    */
/* ------------------------------------------------------------------------ */

static l2c_baseline g_line;      /* straight sketch y = 0, x = 0..40     */
static l2c_baseline g_circle;    /* arc of radius 30 m                   */
static l2c_baseline g_zeroed;    /* never fitted                         */
static l2c_baseline g_work;      /* scratch for individual fits          */
static l2c_baseline g_snapshot;  /* copy used to prove "untouched"       */
static guarded_baseline g_guarded;

/* The default parameters (the named DEFAULT_* constants of the config
 * module; the header documents only extension_behind = rear overhang + 1 m). */
static void expect_defaults(const l2c_params *p)
{
    CHECK(p->vehicle.front_length == 3.85);
    CHECK(p->vehicle.rear_length == 1.0);
    CHECK(p->vehicle.width == 1.85);
    CHECK(p->vehicle.wheelbase == 2.85);
    CHECK(p->baseline.dist_max == 2.0);
    CHECK(p->baseline.c_reg == 0.5);
    /* "Default: rear overhang + 1 m" */
    CHECK(p->baseline.extension_behind == p->vehicle.rear_length + 1.0);
    CHECK(p->baseline.merge_distance == 1e-3);
    CHECK(p->baseline.projection_samples_per_unit == 4u);
    CHECK(p->baseline.projection_iterations == 3u);
}

static l2c_params defaults(void)
{
    l2c_params p;
    fill_sentinel(&p, sizeof p);
    (void)l2c_params_default(&p);
    return p;
}

/* ------------------------------------------------------------------------ */
/* ABI probe: header and library agree on the struct layouts               */
/* ------------------------------------------------------------------------ */

/* A library built from sources whose structs differ from include/lab2car.h
 * (e.g. a field added on the Rust side without regenerating the header)
 * writes outside the caller's objects: every later call would corrupt
 * memory. The library is not instrumented by ASan, so probe explicitly with
 * a large guard area and stop at once when it is overwritten. The internal
 * counters are read only to check that fields sit where the header says. */
static struct {
    l2c_baseline b;
    unsigned char guard[1u << 16];
} g_probe;

static int test_abi_probe(void)
{
    g_section = "abi_probe";
    const unsigned failed_before = g_failed;
    l2c_params p = defaults();
    l2c_sketch sk;
    sketch_line(&sk, 21, 0.0, 0.0, 40.0, 0.0); /* 21 progress units */
    fill_sentinel(&g_probe, sizeof g_probe);
    CHECK_STATUS(l2c_fit_baseline(&g_probe.b, &p, &sk, NULL), L2C_OK);
    CHECK(holds_sentinel(g_probe.guard, sizeof g_probe.guard));
    const l2c_baseline *b = &g_probe.b;
    const uint32_t units = 21;
    CHECK(b->valid == 1u);
    CHECK(b->n_ctrl == units + 4u);
    CHECK(b->p_min == 1.5 && b->p_max == (double)units + 1.5);
    CHECK(b->report.fit_points == 22u && b->report.extension_points == 1u);
    CHECK(memcmp(&b->sketch, &sk, sizeof sk) == 0);
    CHECK(b->projection_iterations == p.baseline.projection_iterations);
    /* The straight line's length by hand: the 40 m sketch plus the
       extension behind its first waypoint. */
    CHECK_NEAR(b->length, 40.0 + p.baseline.extension_behind, 1e-6);
    if (g_failed == failed_before) { /* the public fields agree: query the tables */
        l2c_spline_point end;
        CHECK_STATUS(l2c_spline_eval(b, b->length, &end), L2C_OK);
        CHECK_NEAR(end.x, 40.0, 1e-6);
        CHECK_NEAR(end.y, 0.0, 1e-9);
    }
    if (g_failed != failed_before) {
        printf("FATAL: include/lab2car.h and liblab2car.a disagree on the layout of "
               "l2c_baseline (regenerate the header: L2C_BLESS=1 cargo test -p "
               "lab2car-capi --test header); stopping before memory is corrupted.\n");
        return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* l2c_version / l2c_status_str                                             */
/* ------------------------------------------------------------------------ */

static void test_version(void)
{
    g_section = "version";
    const char *v = l2c_version();
    CHECK(v != NULL);
    if (v == NULL) {
        return;
    }
    CHECK(strcmp(v, "0.1.0") == 0);
    unsigned major = 99, minor = 99, patch = 99;
    char tail = 0;
    CHECK(sscanf(v, "%u.%u.%u%c", &major, &minor, &patch, &tail) == 3);
    CHECK(major == 0 && minor == 1 && patch == 0);
    CHECK(l2c_version() == v); /* static storage, stable */
    /* The header's version macros name the library's version. */
    CHECK(major == L2C_VERSION_MAJOR && minor == L2C_VERSION_MINOR &&
          patch == L2C_VERSION_PATCH);
    CHECK(l2c_abi_version() == L2C_ABI_VERSION);
}

/* Issue 14 item 1: l2c_init passes the header's ABI version and struct
 * sizes; a caller built against another header gets L2C_ERR_ABI_MISMATCH,
 * with nothing read (params may be garbage) or written. */
static l2c_workspace g_abi_ws;

static void test_abi_mismatch(void)
{
    g_section = "abi_mismatch";
    const l2c_params p = defaults();
    size_t sz[8] = {sizeof(l2c_workspace), sizeof(l2c_params),   sizeof(l2c_input),
                    sizeof(l2c_output),    sizeof(l2c_maneuver), sizeof(l2c_baseline),
                    sizeof(l2c_obstacle),  sizeof(l2c_warm_start)};
#define INIT_WITH(ws, params, version) \
    l2c_init_versioned((ws), (params), (version), sz[0], sz[1], sz[2], sz[3], sz[4], sz[5], sz[6], sz[7])
    fill_sentinel(&g_abi_ws, sizeof g_abi_ws);
    CHECK_STATUS(INIT_WITH(&g_abi_ws, &p, L2C_ABI_VERSION + 1u), L2C_ERR_ABI_MISMATCH);
    CHECK_STATUS(INIT_WITH(&g_abi_ws, &p, 0u), L2C_ERR_ABI_MISMATCH);
    CHECK(holds_sentinel(&g_abi_ws, sizeof g_abi_ws));
    for (int i = 0; i < 8; i++) {
        const size_t keep = sz[i];
        const size_t wrong[2] = {keep - 8u, keep + 8u};
        for (int w = 0; w < 2; w++) {
            sz[i] = wrong[w];
            CHECK_STATUS(INIT_WITH(&g_abi_ws, &p, L2C_ABI_VERSION), L2C_ERR_ABI_MISMATCH);
        }
        sz[i] = keep;
    }
    CHECK(holds_sentinel(&g_abi_ws, sizeof g_abi_ws));
    /* The check comes first: a NULL workspace or garbage parameters are
     * not looked at when the header does not match. */
    CHECK_STATUS(INIT_WITH(NULL, NULL, L2C_ABI_VERSION + 1u), L2C_ERR_ABI_MISMATCH);
    CHECK_STATUS(INIT_WITH(NULL, &p, L2C_ABI_VERSION), L2C_ERR_NULL_POINTER);
    /* The matching call, spelled out and through the macro. */
    CHECK_STATUS(INIT_WITH(&g_abi_ws, &p, L2C_ABI_VERSION), L2C_OK);
    CHECK_STATUS(l2c_init(&g_abi_ws, &p), L2C_OK);
    CHECK(strcmp(l2c_status_str(L2C_ERR_ABI_MISMATCH), "unknown status") != 0);
#undef INIT_WITH
}

static void test_status_str(void)
{
    g_section = "status_str";
    static const l2c_status codes[] = {
        L2C_OK,
        L2C_STATIONARY_SKETCH,
        L2C_CONSTRAINT_VIOLATED,
        L2C_FALLBACK,
        L2C_ERR_NULL_POINTER,
        L2C_ERR_INVALID_PARAMS,
        L2C_ERR_NON_FINITE,
        L2C_ERR_EMPTY_SKETCH,
        L2C_ERR_TOO_MANY_WAYPOINTS,
        L2C_ERR_UNSORTED_TIMESTAMPS,
        L2C_ERR_INVALID_BASELINE,
        L2C_ERR_OUT_OF_DOMAIN,
        L2C_ERR_NUMERICAL,
        L2C_ERR_INVALID_ARGUMENT,
        L2C_ERR_OUT_OF_RANGE,
        L2C_ERR_NOT_INITIALISED,
        L2C_ERR_SKETCH_NOT_CONNECTED,
        L2C_ERR_ABI_MISMATCH,
        L2C_ERR_STALE_MANEUVER,
        L2C_ERR_EGO_ACCEL,
        L2C_ERR_EGO_STEER,
        L2C_ERR_EGO_LATERAL_ACCEL,
    };
    const size_t n = sizeof codes / sizeof codes[0];

    /* The documented numeric values of the contract. */
    CHECK(L2C_OK == 0 && L2C_STATIONARY_SKETCH == 1 && L2C_CONSTRAINT_VIOLATED == 2 &&
          L2C_FALLBACK == 3);
    CHECK(L2C_ERR_NULL_POINTER == 100 && L2C_ERR_INVALID_ARGUMENT == 109 &&
              L2C_ERR_OUT_OF_RANGE == 110);
    for (size_t i = 4; i < n; i++) {
        CHECK(codes[i] == 100u + (l2c_status)(i - 4));
    }

    for (size_t i = 0; i < n; i++) {
        const char *s = l2c_status_str(codes[i]);
        CHECK(s != NULL);
        if (s == NULL) {
            continue;
        }
        CHECK(s[0] != '\0');
        CHECK(strcmp(s, "unknown status") != 0);
        CHECK(l2c_status_str(codes[i]) == s); /* static storage */
        for (size_t j = 0; j < i; j++) {
            const char *o = l2c_status_str(codes[j]);
            CHECK(o != NULL && strcmp(s, o) != 0); /* distinct texts */
        }
    }
    CHECK(strcmp(l2c_status_str(L2C_OK), "ok") == 0);

    static const uint32_t unknown[] = {4u, 99u, 118u, 255u, 9999u, 0x7fffffffu, UINT32_MAX};
    for (size_t i = 0; i < sizeof unknown / sizeof unknown[0]; i++) {
        const char *s = l2c_status_str(unknown[i]);
        CHECK(s != NULL && strcmp(s, "unknown status") == 0);
    }
}

/* ------------------------------------------------------------------------ */
/* l2c_params_default / l2c_params_validate                                 */
/* ------------------------------------------------------------------------ */

static void test_params_default(void)
{
    g_section = "params_default";
    CHECK_STATUS(l2c_params_default(NULL), L2C_ERR_NULL_POINTER);

    guarded_params g;
    fill_sentinel(&g, sizeof g);
    CHECK_STATUS(l2c_params_default(&g.params), L2C_OK);
    expect_defaults(&g.params);
    CHECK(holds_sentinel(g.guard, sizeof g.guard));
    CHECK_STATUS(l2c_params_validate(&g.params), L2C_OK);

    /* Overwrites arbitrary previous contents completely. */
    l2c_params a, b;
    memset(&a, 0x00, sizeof a);
    memset(&b, 0xFF, sizeof b);
    CHECK_STATUS(l2c_params_default(&a), L2C_OK);
    CHECK_STATUS(l2c_params_default(&b), L2C_OK);
    CHECK(memcmp(&a, &b, sizeof a) == 0);
}

static double *real_field(l2c_params *p, int i)
{
    switch (i) {
    case 0: return &p->vehicle.front_length;
    case 1: return &p->vehicle.rear_length;
    case 2: return &p->vehicle.width;
    case 3: return &p->vehicle.wheelbase;
    case 4: return &p->baseline.dist_max;
    case 5: return &p->baseline.c_reg;
    case 6: return &p->baseline.extension_behind;
    default: return &p->baseline.merge_distance;
    }
}

static void test_params_validate(void)
{
    g_section = "params_validate";
    CHECK_STATUS(l2c_params_validate(NULL), L2C_ERR_NULL_POINTER);

    l2c_params p = defaults();
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);

    /* NaN / +Inf / -Inf in every real field. */
    const double bad[] = {NAN, INFINITY, -INFINITY};
    for (int f = 0; f < 8; f++) {
        for (size_t k = 0; k < 3; k++) {
            p = defaults();
            *real_field(&p, f) = bad[k];
            l2c_params before = p;
            CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_NON_FINITE);
            CHECK(memcmp(&before, &p, sizeof p) == 0); /* const input */
        }
    }
    p = defaults();
    p.baseline.dist_max = NAN;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_NON_FINITE);

    /* Documented ranges. */
    p = defaults(); p.baseline.dist_max = -1.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.dist_max = 0.1;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.dist_max = 50.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.dist_max = nextafter(0.1, 0.0);
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.dist_max = nextafter(50.0, 100.0);
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);

    p = defaults(); p.baseline.c_reg = 0.0; /* [L2C_MIN_C_REG, 1e3] */
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.c_reg = L2C_MIN_C_REG;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.c_reg = nextafter(L2C_MIN_C_REG, 0.0);
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.c_reg = 1e3;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.c_reg = 1001.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);

    p = defaults(); p.baseline.extension_behind = 0.0; /* [0, 100] */
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.extension_behind = 100.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.extension_behind = -0.5;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.extension_behind = 100.5;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);

    p = defaults(); p.baseline.merge_distance = 1e-9; /* [1e-9, 1] */
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.merge_distance = 1.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.merge_distance = 0.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.merge_distance = 1.5;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);

    p = defaults(); p.baseline.projection_samples_per_unit = 0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.projection_samples_per_unit = 1;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.projection_samples_per_unit = L2C_MAX_SAMPLES_PER_UNIT;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.projection_samples_per_unit = L2C_MAX_SAMPLES_PER_UNIT + 1;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.projection_samples_per_unit = UINT32_MAX;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);

    p = defaults(); p.baseline.projection_iterations = 0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.baseline.projection_iterations = 1;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.projection_iterations = L2C_MAX_PROJECTION_ITERATIONS;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.baseline.projection_iterations = L2C_MAX_PROJECTION_ITERATIONS + 1;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);

    /* Vehicle: FL > 0, RL >= 0, W > 0, 0 < L <= FL. */
    p = defaults(); p.vehicle.front_length = 0.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.vehicle.rear_length = 0.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.vehicle.rear_length = -0.1;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.vehicle.width = 0.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.vehicle.wheelbase = 0.0;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);
    p = defaults(); p.vehicle.wheelbase = p.vehicle.front_length;
    CHECK_STATUS(l2c_params_validate(&p), L2C_OK);
    p = defaults(); p.vehicle.wheelbase = p.vehicle.front_length + 0.01;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_INVALID_PARAMS);

    /* A NaN anywhere is reported as non-finite even when another field is
     * out of range. */
    p = defaults(); p.baseline.dist_max = -1.0; p.vehicle.width = NAN;
    CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_NON_FINITE);
}

/* ------------------------------------------------------------------------ */
/* l2c_fit_baseline: input errors leave the baseline untouched              */
/* ------------------------------------------------------------------------ */

/* Calls the fit on g_work (holding a previous valid fit) and on a
 * sentinel-filled guarded baseline; both must be byte-for-byte unchanged. */
static void expect_fit_error(const l2c_params *params, const l2c_sketch *sketch,
                             const double *heading, l2c_status want, const char *what,
                             int line)
{
    memcpy(&g_snapshot, &g_work, sizeof g_work);
    l2c_status st = l2c_fit_baseline(&g_work, params, sketch, heading);
    check_status_impl(st, want, what, __FILE__, line);
    check_impl(memcmp(&g_snapshot, &g_work, sizeof g_work) == 0,
               "fitted baseline untouched after input error", __FILE__, line);

    fill_sentinel(&g_guarded, sizeof g_guarded);
    st = l2c_fit_baseline(&g_guarded.b, params, sketch, heading);
    check_status_impl(st, want, what, __FILE__, line);
    check_impl(holds_sentinel(&g_guarded, sizeof g_guarded),
               "sentinel baseline untouched after input error", __FILE__, line);
}

#define EXPECT_FIT_ERROR(params, sketch, heading, want) \
    expect_fit_error((params), (sketch), (heading), (want), #sketch " -> " #want, __LINE__)

static void test_fit_errors(void)
{
    g_section = "fit_errors";
    l2c_params p = defaults();
    l2c_sketch sk;
    sketch_line(&sk, 21, 0.0, 0.0, 40.0, 0.0);
    const double h0 = 0.0;

    /* A valid fit in g_work, so that "untouched" is meaningful. */
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &h0), L2C_OK);
    CHECK(g_work.valid == 1u);

    /* NULL for each pointer argument. */
    EXPECT_FIT_ERROR(NULL, &sk, &h0, L2C_ERR_NULL_POINTER);
    EXPECT_FIT_ERROR(&p, NULL, &h0, L2C_ERR_NULL_POINTER);
    EXPECT_FIT_ERROR(NULL, NULL, NULL, L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_fit_baseline(NULL, &p, &sk, &h0), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_fit_baseline(NULL, &p, &sk, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_fit_baseline(NULL, NULL, NULL, NULL), L2C_ERR_NULL_POINTER);

    /* Counts. */
    l2c_sketch bad = sk;
    bad.count = 0;
    EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_EMPTY_SKETCH);
    EXPECT_FIT_ERROR(&p, &bad, NULL, L2C_ERR_EMPTY_SKETCH);
    bad.count = L2C_MAX_WAYPOINTS + 1;
    EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_TOO_MANY_WAYPOINTS);
    bad.count = UINT32_MAX;
    EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_TOO_MANY_WAYPOINTS);

    /* has_timestamps outside {0, 1}. */
    bad = sk;
    bad.has_timestamps = 7;
    EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_INVALID_ARGUMENT);
    bad.has_timestamps = 2;
    EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_INVALID_ARGUMENT);

    /* Timestamps not strictly increasing. */
    bad = sk;
    bad.has_timestamps = 1;
    bad.points[10].t = bad.points[9].t; /* equal */
    EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_UNSORTED_TIMESTAMPS);
    bad.points[10].t = bad.points[9].t - 0.5; /* decreasing */
    EXPECT_FIT_ERROR(&p, &bad, NULL, L2C_ERR_UNSORTED_TIMESTAMPS);
    bad = sk;
    bad.has_timestamps = 1;
    bad.points[sk.count - 1].t = -1.0; /* last one */
    EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_UNSORTED_TIMESTAMPS);

    /* NaN / Inf in sketch points. */
    const double nonfinite[] = {NAN, INFINITY, -INFINITY};
    for (size_t k = 0; k < 3; k++) {
        bad = sk;
        bad.points[0].x = nonfinite[k];
        EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_NON_FINITE);
        bad = sk;
        bad.points[sk.count - 1].y = nonfinite[k];
        EXPECT_FIT_ERROR(&p, &bad, NULL, L2C_ERR_NON_FINITE);
        bad = sk;
        bad.has_timestamps = 1;
        bad.points[5].t = nonfinite[k];
        EXPECT_FIT_ERROR(&p, &bad, &h0, L2C_ERR_NON_FINITE);
        /* Non-finite ego heading. */
        EXPECT_FIT_ERROR(&p, &sk, &nonfinite[k], L2C_ERR_NON_FINITE);
    }

    /* Invalid parameters are rejected by the fit as well. */
    l2c_params bp = defaults();
    bp.baseline.dist_max = NAN;
    EXPECT_FIT_ERROR(&bp, &sk, &h0, L2C_ERR_NON_FINITE);
    bp = defaults();
    bp.baseline.dist_max = -1.0;
    EXPECT_FIT_ERROR(&bp, &sk, &h0, L2C_ERR_INVALID_PARAMS);
    bp = defaults();
    bp.baseline.c_reg = INFINITY;
    EXPECT_FIT_ERROR(&bp, &sk, NULL, L2C_ERR_NON_FINITE);
    bp = defaults();
    bp.baseline.projection_iterations = 0;
    EXPECT_FIT_ERROR(&bp, &sk, NULL, L2C_ERR_INVALID_PARAMS);

    /* Garbage past `count` and in `t` of an untimed sketch is ignored. */
    l2c_sketch ok = sk;
    ok.count = 10;
    for (uint32_t k = 10; k < L2C_MAX_WAYPOINTS; k++) {
        ok.points[k].x = NAN;
        ok.points[k].y = INFINITY;
        ok.points[k].t = NAN;
    }
    for (uint32_t k = 0; k < 10; k++) {
        ok.points[k].t = (k % 2) ? NAN : -(double)k; /* ignored: has_timestamps = 0 */
    }
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &ok, &h0), L2C_OK);
    CHECK(g_work.valid == 1u);
    CHECK(g_work.report.fit_points == 10u + g_work.report.extension_points);
}

/* ------------------------------------------------------------------------ */
/* Straight sketch y = 0, x = 0..40                                         */
/* ------------------------------------------------------------------------ */

static void test_straight(void)
{
    g_section = "straight";
    l2c_params p = defaults();
    l2c_sketch sk;
    sketch_line(&sk, 21, 0.0, 0.0, 40.0, 0.0);
    const double ext = p.baseline.extension_behind; /* 2 m behind x = 0 */
    const double dist = p.baseline.dist_max;

    fill_sentinel(&g_guarded, sizeof g_guarded); /* "need not be initialised" */
    CHECK_STATUS(l2c_fit_baseline(&g_guarded.b, &p, &sk, NULL), L2C_OK);
    CHECK(holds_sentinel(g_guarded.guard, sizeof g_guarded.guard));

    CHECK_STATUS(l2c_fit_baseline(&g_line, &p, &sk, NULL), L2C_OK);
    const l2c_baseline *b = &g_line;
    CHECK(b->valid == 1u);
    CHECK(b->n_ctrl >= 5u && b->n_ctrl <= L2C_MAX_CONTROL_POINTS);
    CHECK(b->p_min == 1.5);
    CHECK(b->p_max == (double)b->n_ctrl - 2.5);
    /* Eq. 1: progress = distance / dist_max over the 42 m of fit points
     * (the domain spans ceil() of it: exactly 21 units here). */
    CHECK(b->p_max - b->p_min == ceil((40.0 + ext) / dist));
    CHECK_NEAR(b->length, 40.0 + ext, 1e-6);
    CHECK(memcmp(&b->sketch, &sk, sizeof sk) == 0);
    CHECK(b->projection_iterations == p.baseline.projection_iterations);

    /* The fit into a sentinel-filled baseline gives the same spline. */
    CHECK(g_guarded.b.valid == 1u && g_guarded.b.n_ctrl == b->n_ctrl);
    CHECK(memcmp(g_guarded.b.ctrl_x, b->ctrl_x, sizeof b->ctrl_x) == 0);
    CHECK(memcmp(g_guarded.b.ctrl_y, b->ctrl_y, sizeof b->ctrl_y) == 0);
    CHECK(g_guarded.b.length == b->length);

    /* Report. */
    const l2c_fit_report *r = &b->report;
    CHECK(r->effective_dist_max == dist);
    CHECK(r->stretched == 0u);
    CHECK(r->merged_waypoints == 0u);
    CHECK(r->extension_points == (uint32_t)ceil(ext / dist));
    CHECK(r->fit_points == sk.count + r->extension_points);
    CHECK(r->extension_direction == L2C_EXTENSION_FIRST_SEGMENT);
    CHECK_NEAR(r->first_waypoint_p, 1.5 + ext / dist, 1e-12);
    CHECK_NEAR(r->first_waypoint_s, ext, 1e-6);
    CHECK(r->max_residual >= 0.0 && r->max_residual < 1e-6);
    CHECK(r->rms_residual >= 0.0 && r->rms_residual <= r->max_residual);

    /* Eval: the line x = s - ext, y = 0, heading 0, no curvature. */
    for (int k = 0; k <= 20; k++) {
        double s = b->length * (double)k / 20.0;
        guarded_point g;
        fill_sentinel(&g, sizeof g);
        CHECK_STATUS(l2c_spline_eval(b, s, &g.pt), L2C_OK);
        CHECK(holds_sentinel(g.guard, sizeof g.guard));
        CHECK(g.pt.s == s);
        CHECK(g.pt.p >= b->p_min && g.pt.p <= b->p_max);
        CHECK_NEAR(g.pt.p, 1.5 + s / dist, 1e-9);
        CHECK_NEAR(g.pt.x, s - ext, 1e-6);
        CHECK_NEAR(g.pt.y, 0.0, 1e-9);
        CHECK_NEAR(g.pt.heading, 0.0, 1e-9);
        CHECK_NEAR(g.pt.tangent_x, 1.0, 1e-12);
        CHECK_NEAR(g.pt.tangent_y, 0.0, 1e-9);
        CHECK_NEAR(g.pt.curvature, 0.0, 1e-9);
        CHECK_NEAR(g.pt.curvature_rate, 0.0, 1e-9);
    }

    /* Domain boundaries: s = 0 and s = length work, just outside fails. */
    l2c_spline_point pt;
    CHECK_STATUS(l2c_spline_eval(b, 0.0, &pt), L2C_OK);
    CHECK(pt.p == b->p_min && pt.s == 0.0);
    CHECK_STATUS(l2c_spline_eval(b, -0.0, &pt), L2C_OK);
    CHECK_STATUS(l2c_spline_eval(b, b->length, &pt), L2C_OK);
    CHECK_NEAR(pt.p, b->p_max, 1e-9);
    CHECK_NEAR(pt.x, 40.0, 1e-6);
    const double beyond[] = {nextafter(b->length, INFINITY), b->length + 1e-6, b->length + 1.0,
                             -1e-300, -DBL_MIN, -1.0, 1e300};
    for (size_t k = 0; k < sizeof beyond / sizeof beyond[0]; k++) {
        guarded_point g;
        fill_sentinel(&g, sizeof g);
        CHECK_STATUS(l2c_spline_eval(b, beyond[k], &g.pt), L2C_ERR_OUT_OF_DOMAIN);
        CHECK(holds_sentinel(&g, sizeof g));
    }

    /* Project: n = query y (left positive), s = x + ext. */
    const double qy[] = {-7.5, -1.0, 0.0, 0.25, 3.0, 12.0};
    for (size_t i = 0; i < sizeof qy / sizeof qy[0]; i++) {
        for (int k = 0; k <= 8; k++) {
            double qx = 5.0 * (double)k; /* 0..40 */
            guarded_frenet g;
            fill_sentinel(&g, sizeof g);
            CHECK_STATUS(l2c_spline_project(b, qx, qy[i], &g.fp), L2C_OK);
            CHECK(holds_sentinel(g.guard, sizeof g.guard));
            CHECK_NEAR(g.fp.n, qy[i], 1e-6);
            CHECK_NEAR(g.fp.s, qx + ext, 1e-6);
            CHECK(g.fp.domain == L2C_DOMAIN_INSIDE);
        }
    }
    /* Behind the start and beyond the end: clamped and flagged. */
    l2c_frenet_point fp;
    CHECK_STATUS(l2c_spline_project(b, -10.0, 1.0, &fp), L2C_OK);
    CHECK(fp.domain == L2C_DOMAIN_BEFORE_START);
    CHECK(fp.p == b->p_min);
    CHECK_NEAR(fp.s, 0.0, 1e-12);
    CHECK_NEAR(fp.n, 1.0, 1e-6);
    CHECK_STATUS(l2c_spline_project(b, 55.0, -2.0, &fp), L2C_OK);
    CHECK(fp.domain == L2C_DOMAIN_AFTER_END);
    CHECK(fp.p == b->p_max);
    CHECK_NEAR(fp.s, b->length, 1e-9);
    CHECK_NEAR(fp.n, -2.0, 1e-6);

    /* To Cartesian: (s, n) -> (s - ext, n). */
    for (int k = 0; k <= 10; k++) {
        double s = b->length * (double)k / 10.0;
        double x = 0.0, y = 0.0;
        CHECK_STATUS(l2c_spline_to_cartesian(b, s, -2.5, &x, &y), L2C_OK);
        CHECK_NEAR(x, s - ext, 1e-6);
        CHECK_NEAR(y, -2.5, 1e-9);
    }
}

/* ------------------------------------------------------------------------ */
/* Circle of radius 30 m                                                    */
/* ------------------------------------------------------------------------ */

static void test_circle(void)
{
    g_section = "circle";
    const double R = 30.0, cx = 0.0, cy = R;
    const double a0 = -PI / 2.0, a1 = -PI / 2.0 + 2.0 * PI / 3.0; /* 120 deg, CCW */
    l2c_params p = defaults();
    l2c_sketch sk;
    sketch_arc(&sk, 41, cx, cy, R, a0, a1);
    sk.has_timestamps = 1;
    const double heading0 = 0.0; /* tangent at (0, 0) */

    CHECK_STATUS(l2c_fit_baseline(&g_circle, &p, &sk, &heading0), L2C_OK);
    const l2c_baseline *b = &g_circle;
    CHECK(b->valid == 1u);
    CHECK(b->report.extension_direction == L2C_EXTENSION_EGO_HEADING);
    CHECK(memcmp(&b->sketch, &sk, sizeof sk) == 0); /* timestamps carried */
    const double arc = R * (a1 - a0);
    const double chord_len = polyline_length(&sk);
    /* The baseline covers extension + (roughly) the arc. */
    CHECK_NEAR(b->length, p.baseline.extension_behind + arc, 0.05 * arc);
    CHECK(b->report.max_residual < 0.1);
    /* Eq. 1: the domain spans ceil(fit polyline length / dist_max) units. */
    CHECK(b->p_max - b->p_min ==
          ceil((chord_len + p.baseline.extension_behind) / p.baseline.dist_max));

    /* Middle of the arc: curvature 1/R within 1 %, on the circle, tangent. */
    const double s0 = b->report.first_waypoint_s;
    for (int k = -4; k <= 4; k++) {
        double s = s0 + 0.5 * arc + (double)k * 0.05 * arc; /* middle 40 % */
        l2c_spline_point pt;
        CHECK_STATUS(l2c_spline_eval(b, s, &pt), L2C_OK);
        CHECK_NEAR(pt.curvature * R, 1.0, 0.01);
        CHECK_NEAR(hypot(pt.x - cx, pt.y - cy), R, 0.05);
        double expect_heading = wrap_angle(atan2(pt.y - cy, pt.x - cx) + PI / 2.0);
        CHECK_NEAR(wrap_angle(pt.heading - expect_heading), 0.0, 2e-3);
        CHECK_NEAR(hypot(pt.tangent_x, pt.tangent_y), 1.0, 1e-12);
        CHECK_NEAR(pt.tangent_x, cos(pt.heading), 1e-12);
        CHECK_NEAR(pt.tangent_y, sin(pt.heading), 1e-12);
        CHECK(pt.heading > -PI && pt.heading <= PI);
    }

    /* s is arc length and the local geometry matches finite differences. */
    const double h = 1e-3;
    for (int k = 1; k <= 9; k++) {
        double s = b->length * (double)k / 10.0;
        l2c_spline_point m, c, q;
        CHECK_STATUS(l2c_spline_eval(b, s - h, &m), L2C_OK);
        CHECK_STATUS(l2c_spline_eval(b, s, &c), L2C_OK);
        CHECK_STATUS(l2c_spline_eval(b, s + h, &q), L2C_OK);
        CHECK_NEAR(hypot(q.x - m.x, q.y - m.y), 2.0 * h, 1e-8);
        CHECK_NEAR((q.x - m.x) / (2.0 * h), c.tangent_x, 1e-5);
        CHECK_NEAR((q.y - m.y) / (2.0 * h), c.tangent_y, 1e-5);
        CHECK_NEAR(wrap_angle(q.heading - m.heading) / (2.0 * h), c.curvature, 1e-5);
        CHECK_NEAR((q.curvature - m.curvature) / (2.0 * h), c.curvature_rate, 1e-5);
    }
    /* Total chord length of a fine polyline along the baseline = length. */
    {
        const int steps = 4000;
        double total = 0.0, px = 0.0, py = 0.0;
        for (int k = 0; k <= steps; k++) {
            l2c_spline_point pt;
            double s = (k == steps) ? b->length : b->length * (double)k / (double)steps;
            CHECK_STATUS(l2c_spline_eval(b, s, &pt), L2C_OK);
            if (k > 0) {
                total += hypot(pt.x - px, pt.y - py);
            }
            px = pt.x;
            py = pt.y;
        }
        CHECK_NEAR(total, b->length, 1e-5);
    }

    /* project(to_cartesian(s, n)) == (s, n) within 1e-6. */
    const double ns[] = {-4.0, -1.5, -0.2, 0.0, 0.3, 2.0, 5.0};
    for (int k = 0; k <= 24; k++) {
        double s = b->length * (double)k / 24.0;
        for (size_t i = 0; i < sizeof ns / sizeof ns[0]; i++) {
            double x = NAN, y = NAN;
            CHECK_STATUS(l2c_spline_to_cartesian(b, s, ns[i], &x, &y), L2C_OK);
            l2c_frenet_point fp;
            CHECK_STATUS(l2c_spline_project(b, x, y, &fp), L2C_OK);
            CHECK_NEAR(fp.s, s, 1e-6);
            CHECK_NEAR(fp.n, ns[i], 1e-6);
            if (k > 0 && k < 24) {
                CHECK(fp.domain == L2C_DOMAIN_INSIDE);
            }
        }
    }
    /* Inside the circle is left of a CCW baseline. */
    l2c_frenet_point fp;
    l2c_spline_point mid;
    CHECK_STATUS(l2c_spline_eval(b, s0 + 0.5 * arc, &mid), L2C_OK);
    CHECK_STATUS(l2c_spline_project(b, 0.5 * (mid.x + cx), 0.5 * (mid.y + cy), &fp), L2C_OK);
    CHECK_NEAR(fp.n, 0.5 * hypot(mid.x - cx, mid.y - cy), 1e-6);
    CHECK_NEAR(fp.s, s0 + 0.5 * arc, 1e-6);
    CHECK(fp.domain == L2C_DOMAIN_INSIDE);

    /* Refitting is deterministic. */
    memcpy(&g_snapshot, &g_circle, sizeof g_circle);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &heading0), L2C_OK);
    CHECK(memcmp(g_work.ctrl_x, g_snapshot.ctrl_x, sizeof g_work.ctrl_x) == 0);
    CHECK(memcmp(g_work.ctrl_y, g_snapshot.ctrl_y, sizeof g_work.ctrl_y) == 0);
    CHECK(g_work.length == g_snapshot.length);

    /* A plain memcpy of the baseline is a working baseline (caller-owned POD). */
    l2c_frenet_point a, c;
    CHECK_STATUS(l2c_spline_project(&g_circle, 10.0, 5.0, &a), L2C_OK);
    CHECK_STATUS(l2c_spline_project(&g_snapshot, 10.0, 5.0, &c), L2C_OK);
    CHECK(memcmp(&a, &c, offsetof(l2c_frenet_point, domain) + sizeof a.domain) == 0);
}

/* ------------------------------------------------------------------------ */
/* Ego heading, stationary sketches, capacities, stretching, merging        */
/* ------------------------------------------------------------------------ */

static void test_ego_heading(void)
{
    g_section = "ego_heading";
    l2c_params p = defaults();
    const double ext = p.baseline.extension_behind;
    l2c_sketch sk;
    l2c_spline_point pt;

    /* NULL heading: the extension continues the first segment (+x). */
    sketch_line(&sk, 21, 0.0, 0.0, 40.0, 0.0);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_OK);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_FIRST_SEGMENT);
    CHECK_STATUS(l2c_spline_eval(&g_work, 0.0, &pt), L2C_OK);
    CHECK_NEAR(pt.x, -ext, 1e-6);
    CHECK_NEAR(pt.y, 0.0, 1e-9);

    /* Heading pi/2 on the same sketch: the extension runs along +y into the
     * first waypoint, so the baseline starts below it, heading up. */
    const double up = PI / 2.0;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &up), L2C_OK);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_EGO_HEADING);
    CHECK_STATUS(l2c_spline_eval(&g_work, 0.0, &pt), L2C_OK);
    CHECK(pt.y < -0.5 * ext);
    CHECK(fabs(pt.x) < 0.5 * ext);
    CHECK(pt.tangent_y > 0.5);

    /* A sketch along +y with heading pi/2: exact straight line x = 0. */
    sketch_line(&sk, 11, 0.0, 0.0, 0.0, 20.0);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &up), L2C_OK);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_EGO_HEADING);
    CHECK_NEAR(g_work.length, 20.0 + ext, 1e-6);
    for (int k = 0; k <= 4; k++) {
        CHECK_STATUS(l2c_spline_eval(&g_work, g_work.length * (double)k / 4.0, &pt), L2C_OK);
        CHECK_NEAR(pt.heading, up, 1e-9);
        CHECK_NEAR(pt.x, 0.0, 1e-9);
        CHECK_NEAR(pt.y, g_work.length * (double)k / 4.0 - ext, 1e-6);
    }

    /* A sketch along -x: heading is +pi (the documented range is (-pi, pi]). */
    sketch_line(&sk, 11, 0.0, 0.0, -20.0, 0.0);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_OK);
    for (int k = 0; k <= 4; k++) {
        CHECK_STATUS(l2c_spline_eval(&g_work, g_work.length * (double)k / 4.0, &pt), L2C_OK);
        CHECK(pt.heading > -PI && pt.heading <= PI);
        CHECK_NEAR(fabs(pt.heading), PI, 1e-9);
    }
}

static void test_stationary(void)
{
    g_section = "stationary";
    l2c_params p = defaults();
    const double ext = p.baseline.extension_behind;
    l2c_sketch sk;
    memset(&sk, 0, sizeof sk);
    sk.count = 5;
    sk.has_timestamps = 1; /* standing still over time */
    for (uint32_t k = 0; k < sk.count; k++) {
        sk.points[k].x = 3.0;
        sk.points[k].y = 4.0;
        sk.points[k].t = 0.5 * (double)k;
    }
    l2c_spline_point pt;

    /* No heading: straight along +x through the point. */
    fill_sentinel(&g_work, sizeof g_work);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_STATIONARY_SKETCH);
    CHECK(g_work.valid == 1u);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_MAP_X_AXIS);
    CHECK(g_work.report.merged_waypoints == sk.count - 1u);
    CHECK(g_work.length > ext);
    CHECK_NEAR(g_work.report.first_waypoint_s, ext, 1e-6);
    for (int k = 0; k <= 4; k++) {
        CHECK_STATUS(l2c_spline_eval(&g_work, g_work.length * (double)k / 4.0, &pt), L2C_OK);
        CHECK_NEAR(pt.heading, 0.0, 1e-9);
        CHECK_NEAR(pt.y, 4.0, 1e-9);
        CHECK_NEAR(pt.x, 3.0 - ext + g_work.length * (double)k / 4.0, 1e-6);
    }
    l2c_frenet_point fp;
    CHECK_STATUS(l2c_spline_project(&g_work, 3.0, 4.0, &fp), L2C_OK);
    CHECK_NEAR(fp.s, ext, 1e-6);
    CHECK_NEAR(fp.n, 0.0, 1e-9);

    /* Heading pi/2: straight along +y through the point. */
    const double up = PI / 2.0;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &up), L2C_STATIONARY_SKETCH);
    CHECK(g_work.valid == 1u);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_EGO_HEADING);
    for (int k = 0; k <= 4; k++) {
        CHECK_STATUS(l2c_spline_eval(&g_work, g_work.length * (double)k / 4.0, &pt), L2C_OK);
        CHECK_NEAR(pt.heading, up, 1e-9);
        CHECK_NEAR(pt.x, 3.0, 1e-9);
        CHECK_NEAR(pt.y, 4.0 - ext + g_work.length * (double)k / 4.0, 1e-6);
    }
    CHECK_STATUS(l2c_spline_project(&g_work, 2.0, 4.0, &fp), L2C_OK);
    CHECK_NEAR(fp.n, 1.0, 1e-9); /* -x is left of +y */
    CHECK_NEAR(fp.s, ext, 1e-6);

    /* A single waypoint is stationary too; points within merge_distance merge. */
    sk.count = 1;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_STATIONARY_SKETCH);
    CHECK(g_work.valid == 1u && g_work.report.merged_waypoints == 0u);
    sk.count = 3;
    sk.points[1].x = 3.0 + 0.4 * p.baseline.merge_distance;
    sk.points[2].y = 4.0 - 0.4 * p.baseline.merge_distance;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_STATIONARY_SKETCH);
    CHECK(g_work.report.merged_waypoints == 2u);
}

static void test_capacity_and_stretch(void)
{
    g_section = "capacity";
    l2c_params p = defaults();
    l2c_sketch sk;

    /* Exactly L2C_MAX_WAYPOINTS waypoints is accepted. */
    sketch_line(&sk, L2C_MAX_WAYPOINTS, 0.0, 0.0, 63.0, 0.0);
    sk.has_timestamps = 1;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_OK);
    CHECK(g_work.report.fit_points == L2C_MAX_WAYPOINTS + g_work.report.extension_points);
    CHECK(g_work.report.fit_points <= L2C_MAX_FIT_POINTS);

    /* A sketch too long for L2C_MAX_CONTROL_POINTS at dist_max stretches. */
    sketch_line(&sk, L2C_MAX_WAYPOINTS, 0.0, 0.0, 630.0, 0.0);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_OK);
    const double total = 630.0 + p.baseline.extension_behind;
    CHECK(g_work.report.stretched == 1u);
    CHECK(g_work.n_ctrl == L2C_MAX_CONTROL_POINTS);
    CHECK(g_work.report.effective_dist_max > p.baseline.dist_max);
    CHECK_NEAR(g_work.report.effective_dist_max, total / (double)L2C_MAX_SPLINE_UNITS, 1e-9);
    CHECK_NEAR(g_work.length, total, 1e-5);
    l2c_frenet_point fp;
    CHECK_STATUS(l2c_spline_project(&g_work, 400.0, 1.0, &fp), L2C_OK);
    CHECK_NEAR(fp.s, 400.0 + p.baseline.extension_behind, 1e-6);
    CHECK_NEAR(fp.n, 1.0, 1e-6);

    /* Maximum projection sampling on the maximal baseline. */
    p.baseline.projection_samples_per_unit = L2C_MAX_SAMPLES_PER_UNIT;
    p.baseline.projection_iterations = L2C_MAX_PROJECTION_ITERATIONS;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_OK);
    CHECK(g_work.projection_iterations == L2C_MAX_PROJECTION_ITERATIONS);
    CHECK_STATUS(l2c_spline_project(&g_work, 123.0, -3.0, &fp), L2C_OK);
    CHECK_NEAR(fp.n, -3.0, 1e-6);

    /* No extension: the baseline starts at the first waypoint. */
    p = defaults();
    p.baseline.extension_behind = 0.0;
    sketch_line(&sk, 11, 0.0, 0.0, 20.0, 0.0);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_OK);
    CHECK(g_work.report.extension_points == 0u);
    CHECK_NEAR(g_work.report.first_waypoint_s, 0.0, 1e-12);
    CHECK_NEAR(g_work.length, 20.0, 1e-6);

    /* Consecutive duplicates are merged and counted. */
    p = defaults();
    sketch_line(&sk, 11, 0.0, 0.0, 20.0, 0.0);
    sk.count = 13;
    sk.points[11] = sk.points[10];
    sk.points[12] = sk.points[10];
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, NULL), L2C_OK);
    CHECK(g_work.report.merged_waypoints == 2u);
    CHECK(g_work.report.fit_points == 11u + g_work.report.extension_points);
}

/* ------------------------------------------------------------------------ */
/* eval / project / to_cartesian: NULL, invalid baseline, non-finite        */
/* ------------------------------------------------------------------------ */

static void test_query_errors(void)
{
    g_section = "query_errors";
    const l2c_baseline *b = &g_line;
    CHECK(b->valid == 1u);
    memcpy(&g_snapshot, b, sizeof *b);
    memset(&g_zeroed, 0, sizeof g_zeroed);
    const double nonfinite[] = {NAN, INFINITY, -INFINITY};

    guarded_point gp;
    guarded_frenet gf;
    double xy[2];

    /* --- l2c_spline_eval --- */
    CHECK_STATUS(l2c_spline_eval(b, 1.0, NULL), L2C_ERR_NULL_POINTER);
    fill_sentinel(&gp, sizeof gp);
    CHECK_STATUS(l2c_spline_eval(NULL, 1.0, &gp.pt), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(&gp, sizeof gp));
    CHECK_STATUS(l2c_spline_eval(NULL, 1.0, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_eval(&g_zeroed, 1.0, &gp.pt), L2C_ERR_INVALID_BASELINE);
    CHECK_STATUS(l2c_spline_eval(&g_zeroed, 0.0, &gp.pt), L2C_ERR_INVALID_BASELINE);
    CHECK(holds_sentinel(&gp, sizeof gp));
    for (size_t k = 0; k < 3; k++) {
        CHECK_STATUS(l2c_spline_eval(b, nonfinite[k], &gp.pt), L2C_ERR_NON_FINITE);
        CHECK(holds_sentinel(&gp, sizeof gp));
    }

    /* --- l2c_spline_project --- */
    CHECK_STATUS(l2c_spline_project(b, 1.0, 1.0, NULL), L2C_ERR_NULL_POINTER);
    fill_sentinel(&gf, sizeof gf);
    CHECK_STATUS(l2c_spline_project(NULL, 1.0, 1.0, &gf.fp), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(&gf, sizeof gf));
    CHECK_STATUS(l2c_spline_project(NULL, 1.0, 1.0, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_project(&g_zeroed, 1.0, 1.0, &gf.fp), L2C_ERR_INVALID_BASELINE);
    CHECK(holds_sentinel(&gf, sizeof gf));
    for (size_t k = 0; k < 3; k++) {
        CHECK_STATUS(l2c_spline_project(b, nonfinite[k], 1.0, &gf.fp), L2C_ERR_NON_FINITE);
        CHECK_STATUS(l2c_spline_project(b, 1.0, nonfinite[k], &gf.fp), L2C_ERR_NON_FINITE);
        CHECK_STATUS(l2c_spline_project(b, nonfinite[k], nonfinite[k], &gf.fp),
                     L2C_ERR_NON_FINITE);
        CHECK(holds_sentinel(&gf, sizeof gf));
    }
    /* Far-away but finite queries are fine (clamped, flagged). */
    l2c_frenet_point fp;
    CHECK_STATUS(l2c_spline_project(b, -1e6, 0.0, &fp), L2C_OK);
    CHECK(fp.domain == L2C_DOMAIN_BEFORE_START && fp.s == 0.0);
    CHECK_STATUS(l2c_spline_project(b, 1e6, 3.0, &fp), L2C_OK);
    CHECK(fp.domain == L2C_DOMAIN_AFTER_END);
    CHECK_NEAR(fp.s, b->length, 1e-9);

    /* --- l2c_spline_to_cartesian --- */
    fill_sentinel(xy, sizeof xy);
    CHECK_STATUS(l2c_spline_to_cartesian(b, 1.0, 0.0, NULL, &xy[1]), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(xy, sizeof xy));
    CHECK_STATUS(l2c_spline_to_cartesian(b, 1.0, 0.0, &xy[0], NULL), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(xy, sizeof xy));
    CHECK_STATUS(l2c_spline_to_cartesian(b, 1.0, 0.0, NULL, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_to_cartesian(NULL, 1.0, 0.0, &xy[0], &xy[1]),
                 L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(xy, sizeof xy));
    CHECK_STATUS(l2c_spline_to_cartesian(&g_zeroed, 1.0, 0.0, &xy[0], &xy[1]),
                 L2C_ERR_INVALID_BASELINE);
    CHECK(holds_sentinel(xy, sizeof xy));
    for (size_t k = 0; k < 3; k++) {
        CHECK_STATUS(l2c_spline_to_cartesian(b, nonfinite[k], 0.0, &xy[0], &xy[1]),
                     L2C_ERR_NON_FINITE);
        CHECK_STATUS(l2c_spline_to_cartesian(b, 1.0, nonfinite[k], &xy[0], &xy[1]),
                     L2C_ERR_NON_FINITE);
        CHECK(holds_sentinel(xy, sizeof xy));
    }
    CHECK_STATUS(l2c_spline_to_cartesian(b, nextafter(b->length, INFINITY), 0.0, &xy[0],
                                         &xy[1]),
                 L2C_ERR_OUT_OF_DOMAIN);
    CHECK_STATUS(l2c_spline_to_cartesian(b, -1e-9, 0.0, &xy[0], &xy[1]),
                 L2C_ERR_OUT_OF_DOMAIN);
    CHECK(holds_sentinel(xy, sizeof xy));
    CHECK_STATUS(l2c_spline_to_cartesian(b, b->length, 0.0, &xy[0], &xy[1]), L2C_OK);
    CHECK_NEAR(xy[0], 40.0, 1e-6);
    CHECK_STATUS(l2c_spline_to_cartesian(b, 0.0, 0.0, &xy[0], &xy[1]), L2C_OK);
    CHECK_NEAR(xy[0], -defaults().baseline.extension_behind, 1e-6);

    /* A sentinel-filled (never fitted) baseline is rejected too. */
    fill_sentinel(&g_guarded, sizeof g_guarded);
    CHECK_STATUS(l2c_spline_eval(&g_guarded.b, 1.0, &gp.pt), L2C_ERR_INVALID_BASELINE);
    CHECK_STATUS(l2c_spline_project(&g_guarded.b, 1.0, 1.0, &gf.fp), L2C_ERR_INVALID_BASELINE);
    CHECK_STATUS(l2c_spline_to_cartesian(&g_guarded.b, 1.0, 0.0, &xy[0], &xy[1]),
                 L2C_ERR_INVALID_BASELINE);

    /* A baseline whose sizes are inconsistent is rejected, not trusted. */
    memcpy(&g_work, b, sizeof *b);
    g_work.n_ctrl = L2C_MAX_CONTROL_POINTS + 1;
    CHECK_STATUS(l2c_spline_eval(&g_work, 1.0, &gp.pt), L2C_ERR_INVALID_BASELINE);
    memcpy(&g_work, b, sizeof *b);
    g_work.valid = 2;
    CHECK_STATUS(l2c_spline_project(&g_work, 1.0, 1.0, &gf.fp), L2C_ERR_INVALID_BASELINE);

    /* The queries never modify the (const) baseline. */
    CHECK(memcmp(&g_snapshot, b, sizeof *b) == 0);
}

/* ------------------------------------------------------------------------ */
/* Map-frame offsets and extreme magnitudes                                 */
/* ------------------------------------------------------------------------ */

/* The circle test again at UTM-like coordinates (x ~ 5e5 m, y ~ 5.7e6 m):
 * the spline space must stay accurate to well below a micrometre. */
static void test_utm_offset(void)
{
    g_section = "utm_offset";
    const double R = 30.0, cx = 512345.678, cy = 5712345.678 + R;
    const double a0 = -PI / 2.0, a1 = -PI / 2.0 + 2.0 * PI / 3.0;
    l2c_params p = defaults();
    l2c_sketch sk;
    sketch_arc(&sk, 41, cx, cy, R, a0, a1);
    const double heading0 = 0.0;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &heading0), L2C_OK);
    CHECK_NEAR(g_work.length, g_circle.length, 1e-6); /* translation invariant */
    l2c_spline_point pt;
    const double arc = R * (a1 - a0);
    CHECK_STATUS(l2c_spline_eval(&g_work, g_work.report.first_waypoint_s + 0.5 * arc, &pt),
                 L2C_OK);
    CHECK_NEAR(pt.curvature * R, 1.0, 0.01);
    CHECK_NEAR(hypot(pt.x - cx, pt.y - cy), R, 0.05);
    for (int k = 0; k <= 12; k++) {
        double s = g_work.length * (double)k / 12.0;
        for (int i = -2; i <= 2; i++) {
            double n = 1.5 * (double)i, x = NAN, y = NAN;
            CHECK_STATUS(l2c_spline_to_cartesian(&g_work, s, n, &x, &y), L2C_OK);
            l2c_frenet_point fp;
            CHECK_STATUS(l2c_spline_project(&g_work, x, y, &fp), L2C_OK);
            CHECK_NEAR(fp.s, s, 1e-6);
            CHECK_NEAR(fp.n, n, 1e-6);
        }
    }
}

/* Finite but huge coordinates: up to L2C_MAX_ABS_COORDINATE a fit succeeds
 * with a finite baseline; beyond it the call fails with
 * L2C_ERR_OUT_OF_RANGE and leaves the baseline byte for byte untouched (the
 * magnitude check is part of input validation). Projections of query points
 * beyond the bound fail the same way. */
static void test_extreme_magnitudes(void)
{
    g_section = "extreme_magnitudes";
    l2c_params p = defaults();
    static l2c_baseline before;
    const double mags[] = {1e3, 1e6, 5e7, L2C_MAX_ABS_COORDINATE, 1.0000001e8, 1e100,
                           1e155, 1e300, 1.7e308};
    for (size_t i = 0; i < sizeof mags / sizeof mags[0]; i++) {
        l2c_sketch sk;
        memset(&sk, 0, sizeof sk);
        sk.count = 3; /* (-m, 0), (0, 0), (m, 0) */
        sk.points[0].x = -mags[i];
        sk.points[2].x = mags[i];
        memcpy(&before, &g_work, sizeof before);
        l2c_status st = l2c_fit_baseline(&g_work, &p, &sk, NULL);
        l2c_frenet_point fp;
        if (mags[i] <= L2C_MAX_ABS_COORDINATE) {
            CHECK_STATUS(st, L2C_OK);
            CHECK(g_work.valid == 1u && isfinite(g_work.length));
            CHECK_STATUS(l2c_spline_project(&g_work, 0.0, 1.0, &fp), L2C_OK);
            CHECK(isfinite(fp.s) && fabs(fp.n - 1.0) < 1e-6);
        } else {
            CHECK_STATUS(st, L2C_ERR_OUT_OF_RANGE);
            CHECK(memcmp(&before, &g_work, sizeof before) == 0);
            CHECK_STATUS(l2c_spline_project(&g_work, mags[i], 0.0, &fp), L2C_ERR_OUT_OF_RANGE);
        }
    }
}

/* Issue 16 item 5: c_reg down to L2C_MIN_C_REG fits the sketch (0,0),
 * (10,0), (20,0) as the exact least-squares solution, the straight line
 * along +x (collinear fit points equally spaced in progress: zero residual
 * and zero regularisation cost). The normal equations gave a 28 m
 * baseline that reversed (tangent_x = -1) at c_reg = 1e-8. */
static void test_small_c_reg(void)
{
    g_section = "small_c_reg";
    const double c_regs[] = {1e-5, 1e-6, 1e-7, 1e-8, L2C_MIN_C_REG};
    l2c_sketch sk;
    memset(&sk, 0, sizeof sk);
    sk.count = 3;
    for (int k = 0; k < 3; k++) {
        sk.points[k].x = 10.0 * k;
    }
    for (size_t c = 0; c < sizeof c_regs / sizeof c_regs[0]; c++) {
        l2c_params p = defaults();
        p.baseline.c_reg = c_regs[c];
        const double h0 = 0.0;
        CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &h0), L2C_OK);
        /* From extension_behind behind the first waypoint to ceil(.) units
         * of dist_max: the line x = s - extension_behind, y = 0. */
        const double total = 20.0 + p.baseline.extension_behind;
        const double want_len = ceil(total / p.baseline.dist_max) * p.baseline.dist_max;
        CHECK_NEAR(g_work.length, want_len, 1e-6);
        for (double s = 0.0; s < g_work.length - 1e-9; s += 0.25) {
            l2c_spline_point q;
            CHECK_STATUS(l2c_spline_eval(&g_work, s, &q), L2C_OK);
            CHECK_NEAR(q.x, s - p.baseline.extension_behind, 1e-6);
            CHECK_NEAR(q.y, 0.0, 1e-6);
            CHECK_NEAR(q.tangent_x, 1.0, 1e-6);
        }
    }
}

int main(void)
{
    if (!test_abi_probe()) {
        printf("%u passed, %u failed\n", g_passed, g_failed);
        return 1;
    }
    test_version();
    test_abi_mismatch();
    test_status_str();
    test_params_default();
    test_params_validate();
    test_fit_errors();
    test_straight();
    test_circle();
    test_ego_heading();
    test_stationary();
    test_capacity_and_stretch();
    test_query_errors();
    test_utm_offset();
    test_extreme_magnitudes();
    test_small_c_reg();

    printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
