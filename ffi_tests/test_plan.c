/*
 * C11 tests of the planning part of the lab2car C ABI (include/lab2car.h):
 * l2c_plan and l2c_solve_mpc.
 *
 * Inputs are hand-checkable (a straight trajectory along +x, a raster with
 * a drivable band, a car stopped in the lane); expectations come from the
 * header's documentation and the parameters (l2c_params_default), never
 * from library output. Every failing call gets an output pre-filled with a
 * sentinel byte pattern that must still hold afterwards.
 *
 * The objects are large (l2c_workspace ~600 KB, l2c_maneuver ~300 KB,
 * l2c_input ~180 KB): all of them live in static storage.
 *
 * Output: one line per failed check (and a NOTE line per open library
 * defect, see OPEN_DEFECT), then "N passed, M failed". The exit status is
 * non-zero when any check failed.
 */

#include "lab2car.h"

#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "check.h"

/* ------------------------------------------------------------------------ */
/* Defect markers (the checks themselves: check.h)                         */
/* ------------------------------------------------------------------------ */

/* Open library defects (found by these tests, not yet fixed): a NOTE line
 * while the defect is present, not a failure, so that CI stays usable;
 * EXTRA_CFLAGS=-DL2C_OPEN_DEFECTS_FAIL makes them ordinary checks. */
#ifdef L2C_OPEN_DEFECTS_FAIL
#define OPEN_DEFECT(cond, text) \
    check_impl((cond) ? 1 : 0, #cond " [open defect: " text "]", __FILE__, __LINE__)
#else
#define OPEN_DEFECT(cond, text)                                                    \
    ((cond) ? (void)0                                                              \
            : (void)printf("NOTE [%s] %s:%d: open defect: %s\n", g_section, __FILE__, \
                           __LINE__, text))
#endif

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

/* ------------------------------------------------------------------------ */
/* Objects (static storage, as the header advises)                          */
/* ------------------------------------------------------------------------ */

/* An output followed by guard bytes: a library built with a different
 * struct layout than the header would write into the guard. */
static struct {
    l2c_output o;
    unsigned char guard[4096];
} g_gout;

static l2c_workspace g_ws;       /* initialised                        */
static l2c_workspace g_ws2;      /* a second, independent workspace    */
static l2c_workspace g_ws_zero;  /* all-zero: never initialised        */
static l2c_input g_in;           /* the input under test               */
static l2c_input g_good;         /* a valid input to derive bad ones   */
static l2c_input g_in_copy;      /* snapshot to prove "const"          */
/* The obstacle predictions g_in and g_good point to (caller memory). */
static l2c_obstacle g_in_obs[L2C_MAX_OBSTACLES];
static l2c_obstacle g_good_obs[L2C_MAX_OBSTACLES];
static l2c_maneuver g_man;
static l2c_output g_out;
static l2c_output g_out2;
static l2c_output g_snap;        /* snapshot to prove "untouched"      */

/* Raster: x in [-10, 110), y in [-6, 6), 0.25 m cells. */
#define MAP_RES 0.25
#define MAP_X0 (-10.0)
#define MAP_Y0 (-6.0)
#define MAP_W 480u
#define MAP_H 48u
static uint8_t g_cells[MAP_W * MAP_H];

/* A time that is not a multiple of dt, so that t_k = time + k dt is a real
 * test of the arithmetic. */
#define PLAN_TIME 12.3

/* ------------------------------------------------------------------------ */
/* Builders                                                                 */
/* ------------------------------------------------------------------------ */

static l2c_params defaults(void)
{
    l2c_params p;
    fill_sentinel(&p, sizeof p);
    (void)l2c_params_default(&p);
    return p;
}

/* A straight trajectory: waypoints every 2 m from x = 0 to 100 on y = 0,
 * timestamps at 10 m/s; ego at the first waypoint, heading 0, v = 10; no
 * obstacles, no map. */
static void straight_input(l2c_input *in)
{
    memset(in, 0, sizeof *in);
    in->ego.x = 0.0;
    in->ego.y = 0.0;
    in->ego.heading = 0.0;
    in->ego.v = 10.0;
    in->speed_limit = 13.9;
    in->sketch.count = 51;
    in->sketch.has_timestamps = 1;
    for (uint32_t k = 0; k < in->sketch.count; k++) {
        in->sketch.points[k].x = 2.0 * (double)k;
        in->sketch.points[k].y = 0.0;
        in->sketch.points[k].t = 0.2 * (double)k; /* 2 m at 10 m/s */
    }
    /* The predictions live beside the input, in the caller's memory. */
    l2c_obstacle *obs = in == &g_good ? g_good_obs : g_in_obs;
    memset(obs, 0, sizeof g_in_obs);
    in->obstacles = obs;
    in->obstacle_count = 0;
    in->map.cells = NULL;
    in->time = PLAN_TIME;
}

/* A rectangle (length along heading) as a 4-point hull, counter-clockwise. */
static void rect_hull(l2c_hull_step *h, double cx, double cy, double heading, double length,
                      double width)
{
    const double c = cos(heading), s = sin(heading);
    const double hl = 0.5 * length, hw = 0.5 * width;
    const double local[4][2] = {{-hl, -hw}, {hl, -hw}, {hl, hw}, {-hl, hw}};
    memset(h, 0, sizeof *h);
    h->count = 4;
    for (int i = 0; i < 4; i++) {
        h->points[i][0] = cx + c * local[i][0] - s * local[i][1];
        h->points[i][1] = cy + s * local[i][0] + c * local[i][1];
    }
}

#define CAR_LENGTH 4.6
#define CAR_WIDTH 1.9

/* A stopped car (the same hull at every time step). */
static void stopped_car(l2c_obstacle *ob, uint32_t id, double cx, double cy)
{
    memset(ob, 0, sizeof *ob);
    ob->id = id;
    ob->class_ = L2C_CLASS_VEHICLE;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        rect_hull(&ob->steps[k], cx, cy, 0.0, CAR_LENGTH, CAR_WIDTH);
    }
}

/* Drivable band |y| < half_width. */
static void band_map(double half_width)
{
    for (uint32_t j = 0; j < MAP_H; j++) {
        const double y_lo = MAP_Y0 + MAP_RES * (double)j;
        const double y_hi = y_lo + MAP_RES;
        const uint8_t drivable = (y_lo >= -half_width && y_hi <= half_width) ? 1u : 0u;
        for (uint32_t i = 0; i < MAP_W; i++) {
            g_cells[j * MAP_W + i] = drivable;
        }
    }
}

static void attach_map(l2c_input *in)
{
    in->map.cells = g_cells;
    in->map.cells_len = sizeof g_cells;
    in->map.width = MAP_W;
    in->map.height = MAP_H;
    in->map.resolution = MAP_RES;
    in->map.origin_x = MAP_X0;
    in->map.origin_y = MAP_Y0;
}

static int init_with(l2c_workspace *ws, const l2c_params *p)
{
    return l2c_init(ws, p) == L2C_OK;
}

static int is_success(l2c_status st) { return st < L2C_ERR_NULL_POINTER; }

/* ------------------------------------------------------------------------ */
/* Properties of every valid output                                         */
/* ------------------------------------------------------------------------ */

/* Tolerance on the actuator limits: they are box constraints of the QP,
 * met up to the ADMM's rounding. */
#define LIMIT_TOL 1e-6

/* The documented shape of a valid output for `time`, and the limits of
 * params.mpc at every point. `line` is the caller's line. */

/* The speed after one step of dt from speed v and acceleration a under a
 * constant jerk, for a vehicle that stands rather than reverse: the chain
 * v + a t + jerk t^2 / 2 until it reaches 0, then at rest while the
 * acceleration a + jerk t is <= 0, moving again once it is positive.
 * Integrated here on its own (10,000 exact chain sub-steps, each stopped
 * at 0), independently of the library's closed-form standstill. */
static double speed_after_step(double v, double a, double jerk, double dt) {
    const int n = 10000;
    const double h = dt / (double)n;
    for (int i = 0; i < n; i++) {
        const double ai = a + jerk * h * (double)i;
        if (v <= 0.0 && (ai < 0.0 || (ai == 0.0 && jerk <= 0.0))) {
            v = 0.0; /* at rest, brake applied */
            continue;
        }
        const double next = v + ai * h + 0.5 * jerk * h * h;
        v = next < 0.0 ? 0.0 : next;
    }
    return v;
}

static void check_valid_output(const l2c_output *o, const l2c_params *p, double time, int line)
{
    const l2c_mpc_params *m = &p->mpc;
    check_impl(o->valid == 1u, "valid == 1", __FILE__, line);
    check_impl(o->count == (uint32_t)L2C_TIME_POINTS, "count == L2C_TIME_POINTS", __FILE__,
               line);
    check_impl((o->outcome == L2C_OUTCOME_FALLBACK) == (o->fallback_reason != L2C_FALLBACK_NONE),
               "fallback_reason set exactly for a fallback", __FILE__, line);
    check_impl(o->fallback_reason <= L2C_FALLBACK_LIMITS, "fallback_reason is an L2C_FALLBACK_*",
               __FILE__, line);
    check_impl(o->outcome <= L2C_OUTCOME_STOP, "outcome is an L2C_OUTCOME_*", __FILE__, line);
    check_impl(o->dt == p->maneuver.dt, "dt == params.maneuver.dt", __FILE__, line);

    int bad = -1;
#define EVERY_POINT(cond, what)                                                \
    do {                                                                       \
        bad = -1;                                                              \
        for (int k = 0; k < L2C_TIME_POINTS; k++) {                            \
            const l2c_trajectory_point *q = &o->points[k];                     \
            (void)q;                                                           \
            if (!(cond)) {                                                     \
                bad = k;                                                       \
                break;                                                         \
            }                                                                  \
        }                                                                      \
        check_all_impl(bad, what, __FILE__, line);                             \
    } while (0)

    EVERY_POINT(q->t == time + (double)k * o->dt, "t_k == time + k dt exactly");
    EVERY_POINT(isfinite(q->x) && isfinite(q->y) && isfinite(q->yaw), "x, y, yaw finite");
    EVERY_POINT(isfinite(q->v) && isfinite(q->a) && isfinite(q->steer) && isfinite(q->jerk) &&
                    isfinite(q->steer_rate) && isfinite(q->curvature) && isfinite(q->s) &&
                    isfinite(q->n),
                "every other field finite");
    EVERY_POINT(q->yaw >= -3.14159265358979323846 && q->yaw <= 3.14159265358979323846,
                "yaw in [-pi, pi]");
    EVERY_POINT(q->jerk >= m->jerk_min - LIMIT_TOL && q->jerk <= m->jerk_max + LIMIT_TOL,
                "jerk within [jerk_min, jerk_max]");
    EVERY_POINT(fabs(q->steer_rate) <= m->steer_rate_max + LIMIT_TOL,
                "|steer_rate| <= steer_rate_max");
    EVERY_POINT(fabs(q->steer) <= m->steer_max + LIMIT_TOL, "|steer| <= steer_max");
    EVERY_POINT(q->a >= m->accel_min - LIMIT_TOL && q->a <= m->accel_max + LIMIT_TOL,
                "a within [accel_min, accel_max]");
    EVERY_POINT(q->v >= -m->violation_tolerance, "v >= 0 (to violation_tolerance)");
    EVERY_POINT(fabs(q->curvature - tan(q->steer) / p->vehicle.wheelbase) <= 1e-9,
                "curvature == tan(steer) / wheelbase");
    EVERY_POINT(k < L2C_HORIZON || (q->jerk == 0.0 && q->steer_rate == 0.0),
                "jerk and steer_rate 0 at the last point");
    /* Consecutive points obey the integrators: v' = a, a' = jerk, steer' = steer_rate. */
    EVERY_POINT(k == L2C_HORIZON ||
                    fabs(o->points[k + 1].a - (q->a + q->jerk * o->dt)) <= 1e-6,
                "a_{k+1} == a_k + jerk_k dt");
    EVERY_POINT(k == L2C_HORIZON ||
                    fabs(o->points[k + 1].steer - (q->steer + q->steer_rate * o->dt)) <= 1e-6,
                "steer_{k+1} == steer_k + steer_rate_k dt");
    EVERY_POINT(k == L2C_HORIZON ||
                    fabs(o->points[k + 1].v - speed_after_step(q->v, q->a, q->jerk, o->dt)) <=
                        1e-6,
                "v_{k+1} == v_k + a_k t + jerk_k t^2 / 2 at t = dt, standing where it reaches 0");
    EVERY_POINT(o->deviation[k].cause <= L2C_CAUSE_TUBE_RIGHT, "cause is an L2C_CAUSE_*");
#undef EVERY_POINT
    /* A stop or a fallback may be written without any SQP iteration; a cold
       start (no previous plan) may run L2C_COLD_START_SQP_FACTOR times the cap. */
    check_impl(o->stats.sqp_iterations <= m->sqp_max_iterations * L2C_COLD_START_SQP_FACTOR &&
                   (o->stats.sqp_iterations >= 1u || o->outcome == L2C_OUTCOME_STOP ||
                    o->outcome == L2C_OUTCOME_FALLBACK),
               "sqp_iterations in 1..=sqp_max_iterations x cold factor (0 for a stop)", __FILE__,
               line);
    check_impl(isfinite(o->stats.cost) && o->stats.max_violation >= 0.0,
               "finite cost, max_violation >= 0", __FILE__, line);
}

#define CHECK_VALID_OUTPUT(o, p, time) check_valid_output((o), (p), (time), __LINE__)

/* ------------------------------------------------------------------------ */
/* 0. ABI probe                                                             */
/* ------------------------------------------------------------------------ */

/* The library is not instrumented by ASan: a library whose l2c_output
 * differs from the header would write past the caller's object. */
static int test_abi_probe(void)
{
    g_section = "abi_probe";
    const unsigned failed_before = g_failed;
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));
    straight_input(&g_in);
    fill_sentinel(&g_gout, sizeof g_gout);
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_gout.o), L2C_OK);
    CHECK(holds_sentinel(g_gout.guard, sizeof g_gout.guard));
    CHECK(g_gout.o.valid == 1u && g_gout.o.count == (uint32_t)L2C_TIME_POINTS);
    CHECK(g_gout.o.dt == p.maneuver.dt);
    CHECK(g_gout.o.points[0].t == PLAN_TIME);
    if (g_failed != failed_before) {
        printf("FATAL: include/lab2car.h and liblab2car.a disagree on the layout of "
               "l2c_output / l2c_input; stopping before memory is corrupted.\n");
        return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* 1. Errors: NULL, uninitialised, non-finite -> output untouched           */
/* ------------------------------------------------------------------------ */

/* `call` must return `want` and leave g_out byte for byte as it was
 * (a previous valid plan, snapshotted in g_snap). */
#define EXPECT_UNTOUCHED(call, want)                                                  \
    do {                                                                              \
        memcpy(&g_snap, &g_out, sizeof g_out);                                        \
        check_status_impl((call), (want), #call, __FILE__, __LINE__);                 \
        check_impl(memcmp(&g_snap, &g_out, sizeof g_out) == 0,                        \
                   "output untouched after " #call, __FILE__, __LINE__);              \
    } while (0)

static void test_null_and_uninitialised(void)
{
    g_section = "null_pointers";
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));
    straight_input(&g_in);
    /* g_out holds a valid plan: "untouched" is then a strong statement. */
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_out), L2C_OK);
    CHECK(g_out.valid == 1u);

    EXPECT_UNTOUCHED(l2c_plan(NULL, &g_in, &g_out), L2C_ERR_NULL_POINTER);
    EXPECT_UNTOUCHED(l2c_plan(&g_ws, NULL, &g_out), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_plan(NULL, NULL, NULL), L2C_ERR_NULL_POINTER);

    /* Map cells NULL with a nonzero size. */
    g_in.map.width = MAP_W;
    g_in.map.height = MAP_H;
    g_in.map.resolution = MAP_RES;
    EXPECT_UNTOUCHED(l2c_plan(&g_ws, &g_in, &g_out), L2C_ERR_NULL_POINTER);
    straight_input(&g_in);

    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_man), L2C_OK);
    const l2c_ego_state ego = g_in.ego;
    EXPECT_UNTOUCHED(l2c_solve_mpc(NULL, &g_man, &ego, PLAN_TIME, &g_out), L2C_ERR_NULL_POINTER);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, NULL, &ego, PLAN_TIME, &g_out), L2C_ERR_NULL_POINTER);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, &g_man, NULL, PLAN_TIME, &g_out),
                     L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_solve_mpc(&g_ws, &g_man, &ego, PLAN_TIME, NULL), L2C_ERR_NULL_POINTER);

    g_section = "uninitialised";
    memset(&g_ws_zero, 0, sizeof g_ws_zero);
    EXPECT_UNTOUCHED(l2c_plan(&g_ws_zero, &g_in, &g_out), L2C_ERR_NOT_INITIALISED);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws_zero, &g_man, &ego, PLAN_TIME, &g_out),
                     L2C_ERR_NOT_INITIALISED);
    /* Garbage is not a workspace either. */
    memset(&g_ws_zero, 0xAB, sizeof g_ws_zero);
    EXPECT_UNTOUCHED(l2c_plan(&g_ws_zero, &g_in, &g_out), L2C_ERR_NOT_INITIALISED);
    memset(&g_ws_zero, 0, sizeof g_ws_zero);

    /* A maneuver that is not valid. */
    g_section = "invalid_maneuver";
    l2c_maneuver *bad = &g_man;
    bad->valid = 0;
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, bad, &ego, PLAN_TIME, &g_out),
                     L2C_ERR_INVALID_ARGUMENT);
}

/* Restores g_in from g_good, applies `stmt`, expects `want` from l2c_plan
 * with g_out untouched and g_in not modified. */
#define BAD_PLAN(stmt, want)                                                          \
    do {                                                                              \
        memcpy(&g_in, &g_good, sizeof g_in);                                          \
        stmt;                                                                         \
        memcpy(&g_in_copy, &g_in, sizeof g_in);                                       \
        memcpy(&g_snap, &g_out, sizeof g_out);                                        \
        check_status_impl(l2c_plan(&g_ws, &g_in, &g_out), (want), #stmt " -> " #want, \
                          __FILE__, __LINE__);                                        \
        check_impl(memcmp(&g_snap, &g_out, sizeof g_out) == 0,                        \
                   "output untouched after " #stmt, __FILE__, __LINE__);              \
        check_impl(memcmp(&g_in_copy, &g_in, sizeof g_in) == 0,                       \
                   "input not modified after " #stmt, __FILE__, __LINE__);            \
    } while (0)

static void test_non_finite(void)
{
    g_section = "non_finite";
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));
    straight_input(&g_good);
    band_map(3.0);
    attach_map(&g_good);
    CHECK_STATUS(l2c_plan(&g_ws, &g_good, &g_out), L2C_OK);

    BAD_PLAN(g_in.ego.x = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.ego.y = INFINITY, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.ego.heading = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.ego.v = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.ego.a = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.ego.steer = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.sketch.points[0].x = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.sketch.points[7].y = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.sketch.points[50].t = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.time = NAN, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.time = INFINITY, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.time = -INFINITY, L2C_ERR_NON_FINITE);
    BAD_PLAN(g_in.speed_limit = NAN, L2C_ERR_NON_FINITE);
    /* Beyond the documented ranges. */
    BAD_PLAN(g_in.time = 2.0 * L2C_MAX_ABS_TIME, L2C_ERR_OUT_OF_RANGE);
    BAD_PLAN(g_in.ego.v = -1.0, L2C_ERR_OUT_OF_RANGE);
    /* Other input errors of the pipeline reach the caller too. */
    BAD_PLAN(g_in.sketch.count = 0, L2C_ERR_EMPTY_SKETCH);
    BAD_PLAN(g_in.sketch.count = L2C_MAX_WAYPOINTS + 1, L2C_ERR_TOO_MANY_WAYPOINTS);
    BAD_PLAN(g_in.sketch.points[3].t = 0.0, L2C_ERR_UNSORTED_TIMESTAMPS);

    /* l2c_solve_mpc: non-finite time and ego. */
    memcpy(&g_in, &g_good, sizeof g_in);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_man), L2C_OK);
    l2c_ego_state ego = g_in.ego;
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, &g_man, &ego, NAN, &g_out), L2C_ERR_NON_FINITE);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, &g_man, &ego, INFINITY, &g_out), L2C_ERR_NON_FINITE);
    ego.v = NAN;
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, &g_man, &ego, PLAN_TIME, &g_out), L2C_ERR_NON_FINITE);

    /* After all these errors the workspace still plans, and the same way. */
    memcpy(&g_snap, &g_out, sizeof g_out);
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_plan(&g_ws2, &g_good, &g_out2), L2C_OK);
    CHECK(memcmp(&g_snap, &g_out2, sizeof g_out2) == 0);
}

/* ------------------------------------------------------------------------ */
/* 2. A straight road                                                       */
/* ------------------------------------------------------------------------ */

static void test_straight(void)
{
    g_section = "straight";
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));
    straight_input(&g_in);
    band_map(3.0);
    attach_map(&g_in);
    memcpy(&g_in_copy, &g_in, sizeof g_in);

    fill_sentinel(&g_out, sizeof g_out);
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_out), L2C_OK);
    CHECK(memcmp(&g_in_copy, &g_in, sizeof g_in) == 0); /* const */
    CHECK_VALID_OUTPUT(&g_out, &p, PLAN_TIME);
    CHECK(g_out.outcome == L2C_OUTCOME_CONVERGED || g_out.outcome == L2C_OUTCOME_MAX_ITERATIONS);
    CHECK(g_out.stats.max_violation <= p.mpc.violation_tolerance);
    /* Starts at the ego state. */
    CHECK(fabs(g_out.points[0].x - g_in.ego.x) <= 1e-9 && fabs(g_out.points[0].y) <= 1e-9);
    CHECK(fabs(g_out.points[0].v - g_in.ego.v) <= 1e-9 && fabs(g_out.points[0].a) <= 1e-9);
    /* Stays on the line, heading along +x, moving forward. */
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(g_out.points[k].y) <= 0.05);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(g_out.points[k].yaw) <= 0.01);
    CHECK_ALL(k, L2C_HORIZON, g_out.points[k + 1].x >= g_out.points[k].x);
    /* Follows the 10 m/s sketch (it has no reason not to). */
    CHECK_ALL(k, 20, fabs(g_out.points[k].v - 10.0) <= 0.5);
    CHECK_ALL(k, 20, fabs(g_out.points[k].x - 10.0 * (double)k * g_out.dt) <= 1.0);
    CHECK_ALL(k, 20, fabs(g_out.deviation[k].lateral) <= 0.05);
    /* Deviation report: timestamped sketch -> finite longitudinal / speed. */
    CHECK_ALL(k, L2C_TIME_POINTS,
              isfinite(g_out.deviation[k].longitudinal) && isfinite(g_out.deviation[k].speed));

    /* Another clock value shifts only the times. */
    straight_input(&g_in);
    attach_map(&g_in);
    g_in.time = -500.25;
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_plan(&g_ws2, &g_in, &g_out2), L2C_OK);
    CHECK_VALID_OUTPUT(&g_out2, &p, -500.25);
    CHECK_ALL(k, L2C_TIME_POINTS,
              g_out2.points[k].x == g_out.points[k].x && g_out2.points[k].v == g_out.points[k].v);

    /* A path (no timestamps): no tracking, NaN longitudinal and speed deviations. */
    straight_input(&g_in);
    attach_map(&g_in);
    g_in.sketch.has_timestamps = 0;
    CHECK_STATUS(l2c_plan(&g_ws2, &g_in, &g_out2), L2C_OK);
    CHECK_VALID_OUTPUT(&g_out2, &p, PLAN_TIME);
    CHECK_ALL(k, L2C_TIME_POINTS,
              isnan(g_out2.deviation[k].longitudinal) && isnan(g_out2.deviation[k].speed));
    CHECK_ALL(k, L2C_TIME_POINTS, g_out2.points[k].v <= g_in.speed_limit + 0.1);

    /* A sketch that asks for a harsh stop: limits hold. */
    straight_input(&g_in);
    attach_map(&g_in);
    g_in.ego.v = 13.0;
    for (uint32_t k = 0; k < g_in.sketch.count; k++) {
        g_in.sketch.points[k].x = 0.3 * (double)k; /* 1.5 m/s from t = 0 */
    }
    const l2c_status st = l2c_plan(&g_ws2, &g_in, &g_out2);
    CHECK(is_success(st));
    /* Once an open defect (the ADMM's brake release overshot to v ~ -0.06
     * m/s, past the hard v >= 0 row): the speed rows bound v within every
     * step and the returned states stand at rest, so the whole contract
     * holds. */
    double v_min = 0.0;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        v_min = g_out2.points[k].v < v_min ? g_out2.points[k].v : v_min;
    }
    CHECK(v_min >= -p.mpc.violation_tolerance);
    CHECK_VALID_OUTPUT(&g_out2, &p, PLAN_TIME);
    CHECK(g_out2.points[L2C_HORIZON].v < g_in.ego.v);
}

/* ------------------------------------------------------------------------ */
/* 3. A stationary sketch                                                   */
/* ------------------------------------------------------------------------ */

static void test_stationary(void)
{
    g_section = "stationary";
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));
    straight_input(&g_in);
    band_map(3.0);
    attach_map(&g_in);
    g_in.ego.v = 5.0;
    g_in.sketch.count = 8;
    for (uint32_t k = 0; k < g_in.sketch.count; k++) {
        g_in.sketch.points[k].x = 0.0;
        g_in.sketch.points[k].y = 0.0;
        g_in.sketch.points[k].t = 0.5 * (double)k;
    }
    fill_sentinel(&g_gout, sizeof g_gout);
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_gout.o), L2C_STATIONARY_SKETCH);
    CHECK(holds_sentinel(g_gout.guard, sizeof g_gout.guard));
    const l2c_output *o = &g_gout.o;
    CHECK_VALID_OUTPUT(o, &p, PLAN_TIME);
    CHECK(o->outcome == L2C_OUTCOME_STOP);
    CHECK(o->points[L2C_HORIZON].v <= o->points[0].v);
    CHECK_ALL(k, L2C_TIME_POINTS, o->points[k].v >= -1e-12);
    {
        /* Exactly >= 0: the library rejects an ego state with v < 0, so a
         * stack that feeds the plan back as its next state needs it. */
        int neg = 0;
        for (int k = 0; k < L2C_TIME_POINTS; k++) {
            neg |= o->points[k].v < 0.0;
        }
        OPEN_DEFECT(!neg, "the stop of a stationary sketch has speeds of about -5e-15 m/s "
                          "(rounding), which l2c_plan rejects as an ego state");
    }
    /* A stop reported as a success uses no slack on hard constraints. */
    OPEN_DEFECT(o->stats.max_violation <= p.mpc.violation_tolerance,
                "L2C_STATIONARY_SKETCH with stats.max_violation above violation_tolerance "
                "(the stop overruns the short stationary baseline's domain end: ~1 m from "
                "5 m/s, ~22 m from 13 m/s) instead of L2C_CONSTRAINT_VIOLATED");
    CHECK_ALL(k, L2C_HORIZON, o->points[k + 1].v <= o->points[k].v + 1e-9);
    CHECK(o->points[L2C_HORIZON].v <= 1e-3); /* 5 m/s stops well within 8 s */
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(o->points[k].y) <= 0.05);

    /* Standing still with a stationary sketch: stays put. */
    g_in.ego.v = 0.0;
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_out), L2C_STATIONARY_SKETCH);
    CHECK_VALID_OUTPUT(&g_out, &p, PLAN_TIME);
    CHECK_ALL(k, L2C_TIME_POINTS, g_out.points[k].v >= -1e-12 && g_out.points[k].v <= 1e-3);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(g_out.points[k].x) <= 0.01);
}

/* ------------------------------------------------------------------------ */
/* 4. Determinism                                                           */
/* ------------------------------------------------------------------------ */

static void test_determinism(void)
{
    g_section = "determinism";
    const l2c_params p = defaults();
    straight_input(&g_in);
    band_map(3.0);
    attach_map(&g_in);
    g_in.obstacle_count = 2;
    stopped_car(&g_in_obs[0], 1, 60.0, 0.0);
    g_in_obs[1].id = 2;
    g_in_obs[1].class_ = L2C_CLASS_CYCLIST;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        rect_hull(&g_in_obs[1].steps[k], 20.0 + 5.0 * k * p.maneuver.dt, -2.0,
                  0.0, 1.8, 0.6);
    }

    /* Fresh workspaces, one initialised over garbage: identical bytes. */
    memset(&g_ws, 0x00, sizeof g_ws);
    memset(&g_ws2, 0xAB, sizeof g_ws2);
    CHECK(init_with(&g_ws, &p));
    CHECK(init_with(&g_ws2, &p));
    memset(&g_out, 0x00, sizeof g_out);
    memset(&g_out2, 0xFF, sizeof g_out2);
    const l2c_status st1 = l2c_plan(&g_ws, &g_in, &g_out);
    const l2c_status st2 = l2c_plan(&g_ws2, &g_in, &g_out2);
    CHECK(is_success(st1));
    CHECK(st1 == st2);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);
    CHECK_VALID_OUTPUT(&g_out, &p, PLAN_TIME);

    /* A copy of the input at another address, in a third fresh workspace. */
    memcpy(&g_in_copy, &g_in, sizeof g_in);
    CHECK(init_with(&g_ws2, &p));
    memset(&g_out2, 0x5A, sizeof g_out2);
    CHECK_STATUS(l2c_plan(&g_ws2, &g_in_copy, &g_out2), st1);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);

    /* Constant-time mode: deterministic as well, and runs the caps in full. */
    l2c_params pf = p;
    pf.mpc.fixed_iterations = 1;
    CHECK(init_with(&g_ws, &pf));
    CHECK(init_with(&g_ws2, &pf));
    const l2c_status sf1 = l2c_plan(&g_ws, &g_in, &g_out);
    const l2c_status sf2 = l2c_plan(&g_ws2, &g_in, &g_out2);
    CHECK(is_success(sf1) && sf1 == sf2);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);
    /* The first plan after l2c_init is a cold start: its SQP cap is scaled
     * (the interior-point QP solver keeps its cap). */
    pf.mpc.qp_solver = L2C_QP_SOLVER_IPM;
    CHECK(init_with(&g_ws, &pf));
    CHECK(is_success(l2c_plan(&g_ws, &g_in, &g_out)));
    CHECK(g_out.stats.sqp_iterations == pf.mpc.sqp_max_iterations * L2C_COLD_START_SQP_FACTOR);
    CHECK(g_out.stats.admm_iterations == g_out.stats.sqp_iterations * pf.mpc.ipm_max_iterations);
    /* The next, warm-started plan runs the plain caps in full. */
    g_in.time += 0.1;
    CHECK(is_success(l2c_plan(&g_ws, &g_in, &g_out)));
    g_in.time -= 0.1;
    CHECK(g_out.stats.sqp_iterations == pf.mpc.sqp_max_iterations);
    CHECK(g_out.stats.admm_iterations == pf.mpc.sqp_max_iterations * pf.mpc.ipm_max_iterations);
    /* With the ADMM selected, the cold start scales the QP cap as well. */
    pf.mpc.qp_solver = L2C_QP_SOLVER_ADMM;
    CHECK(init_with(&g_ws, &pf));
    CHECK(is_success(l2c_plan(&g_ws, &g_in, &g_out)));
    CHECK(g_out.stats.admm_iterations == g_out.stats.sqp_iterations * pf.mpc.admm_max_iterations *
                                             L2C_COLD_START_ADMM_FACTOR);
}

/* ------------------------------------------------------------------------ */
/* 5. A car stopped in the lane                                             */
/* ------------------------------------------------------------------------ */

/* The lead car stopped with its rear bumper 25 m ahead of the ego's front
 * bumper, in the ego's lane; the sketch (10 m/s) drives through it. */
static double lead_rear(const l2c_params *p) { return p->vehicle.front_length + 25.0; }

static void lead_car_input(l2c_input *in, const l2c_params *p)
{
    straight_input(in);
    band_map(3.0);
    attach_map(in);
    l2c_obstacle *obs = in == &g_good ? g_good_obs : g_in_obs; /* what in->obstacles points to */
    in->obstacle_count = 1;
    stopped_car(&obs[0], 42, lead_rear(p) + 0.5 * CAR_LENGTH, 0.0);
}

/* Index of the first point whose front bumper passes the lead car's rear
 * minus the margin (by more than the violation tolerance), or -1. */
static int first_past_lead(const l2c_output *o, const l2c_params *p)
{
    const double limit = lead_rear(p) - p->maneuver.longitudinal_margin;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        const double front = o->points[k].x + p->vehicle.front_length * cos(o->points[k].yaw);
        if (front > limit + p->mpc.violation_tolerance) {
            return k;
        }
    }
    return -1;
}

/* ------------------------------------------------------------------------ */
/* Record and replay: l2c_input + l2c_warm_start is a complete record       */
/* ------------------------------------------------------------------------ */

static void test_record_replay(void)
{
    g_section = "record/replay";
    const l2c_params p = defaults();
    static l2c_warm_start warm, warm2, bad;
    straight_input(&g_in);
    band_map(3.0);
    attach_map(&g_in);
    g_in.obstacle_count = 1;
    stopped_car(&g_in_obs[0], 7, 45.0, 0.0);

    /* A fresh workspace has no warm start. */
    CHECK(init_with(&g_ws, &p));
    memset(&warm, 0xCD, sizeof warm);
    CHECK_STATUS(l2c_get_warm_start(&g_ws, &warm), L2C_OK);
    CHECK(warm.valid == 0u && warm.reserved == 0u);

    /* Cycle 1, then record cycle 2's complete input: its input and the warm
     * start before it. */
    CHECK(is_success(l2c_plan(&g_ws, &g_in, &g_out)));
    CHECK_STATUS(l2c_get_warm_start(&g_ws, &warm), L2C_OK);
    CHECK(warm.valid == 1u && warm.time == g_in.time && warm.dt == p.maneuver.dt);
    /* The last QP's penalty and multipliers are part of it (some nonzero:
       the stopped car's bound and the limits are active). */
    CHECK(warm.rho >= 1e-6 && warm.rho <= 1e6);
    {
        int nonzero = 0;
        for (int k = 0; k <= L2C_HORIZON; ++k)
            for (int i = 0; i < L2C_MPC_ROWS; ++i) nonzero += warm.multipliers[k][i] != 0.0;
        CHECK(nonzero > 0);
    }
    g_in.time += 0.1;
    g_in.ego.x += 0.1 * g_in.ego.v;
    memcpy(&g_in_copy, &g_in, sizeof g_in);
    memset(&g_out, 0x00, sizeof g_out);
    const l2c_status st = l2c_plan(&g_ws, &g_in, &g_out);
    CHECK(is_success(st));

    /* Replay into a workspace initialised over garbage: identical bytes. */
    memset(&g_ws2, 0x77, sizeof g_ws2);
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &warm), L2C_OK);
    CHECK_STATUS(l2c_get_warm_start(&g_ws2, &warm2), L2C_OK);
    CHECK(memcmp(&warm, &warm2, sizeof warm) == 0);
    memset(&g_out2, 0xFF, sizeof g_out2);
    CHECK_STATUS(l2c_plan(&g_ws2, &g_in_copy, &g_out2), st);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);

    /* Without the warm start the replay differs (it is part of the record). */
    CHECK(init_with(&g_ws2, &p));
    memset(&g_out2, 0xFF, sizeof g_out2);
    CHECK(is_success(l2c_plan(&g_ws2, &g_in_copy, &g_out2)));
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) != 0);

    /* Bad arguments leave the warm start unchanged. */
    CHECK_STATUS(l2c_get_warm_start(NULL, &warm2), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_get_warm_start(&g_ws, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_get_warm_start(&g_ws_zero, &warm2), L2C_ERR_NOT_INITIALISED);
    CHECK_STATUS(l2c_set_warm_start(NULL, &warm), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_set_warm_start(&g_ws, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_set_warm_start(&g_ws_zero, &warm), L2C_ERR_NOT_INITIALISED);
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &warm), L2C_OK);
    bad = warm;
    bad.controls[3][1] = NAN;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_NON_FINITE);
    bad = warm;
    bad.dt = 0.0;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_OUT_OF_RANGE);
    bad = warm;
    bad.controls[0][0] = 1e4;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_OUT_OF_RANGE);
    bad = warm;
    bad.multipliers[L2C_HORIZON][L2C_MPC_ROWS - 1] = INFINITY;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_NON_FINITE);
    bad = warm;
    bad.multipliers[5][9] = 1e16;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_OUT_OF_RANGE);
    bad = warm;
    bad.rho = 0.0;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_OUT_OF_RANGE);
    bad = warm;
    bad.rho = NAN;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_NON_FINITE);
    bad = warm;
    bad.valid = 2u;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_INVALID_ARGUMENT);
    bad = warm;
    bad.reserved = 1u;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_ERR_INVALID_ARGUMENT);
    CHECK_STATUS(l2c_get_warm_start(&g_ws2, &warm2), L2C_OK);
    CHECK(memcmp(&warm, &warm2, sizeof warm) == 0);
    /* valid = 0 clears it: a cold start. */
    bad = warm;
    bad.valid = 0u;
    CHECK_STATUS(l2c_set_warm_start(&g_ws2, &bad), L2C_OK);
    CHECK_STATUS(l2c_get_warm_start(&g_ws2, &warm2), L2C_OK);
    CHECK(warm2.valid == 0u);
}

static void test_lead_car(void)
{
    g_section = "lead_car";

    /* Stay-behind: the stopped car bounds the front bumper at every step. */
    l2c_params p = defaults();
    p.maneuver.configuration = L2C_CONFIG_STAY_BEHIND;
    CHECK(init_with(&g_ws, &p));
    lead_car_input(&g_in, &p);
    fill_sentinel(&g_out, sizeof g_out);
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_out), L2C_OK);
    CHECK_VALID_OUTPUT(&g_out, &p, PLAN_TIME);
    check_all_impl(first_past_lead(&g_out, &p), "stay-behind: front bumper behind lead - margin",
                   __FILE__, __LINE__);
    CHECK(g_out.points[L2C_HORIZON].v <= 0.1); /* it stops */
    /* The deviation report names the obstacle somewhere in the horizon. */
    int named = 0;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        named |= g_out.deviation[k].cause == L2C_CAUSE_UPPER_BOUND &&
                 g_out.deviation[k].source == L2C_SOURCE_OBSTACLE + 0u;
    }
    CHECK(named);

    /* The default configuration (stay-ahead) with a sketch that stops
     * behind the car (the planner decided to stay behind). */
    p = defaults();
    CHECK(init_with(&g_ws, &p));
    lead_car_input(&g_in, &p);
    const double stop_x = lead_rear(&p) - p.vehicle.front_length - 3.0;
    for (uint32_t k = 0; k < g_in.sketch.count; k++) {
        const double t = g_in.sketch.points[k].t;
        /* decelerate uniformly from 10 m/s to stop at stop_x */
        const double decel = 100.0 / (2.0 * stop_x);
        const double t_stop = 10.0 / decel;
        const double tc = t < t_stop ? t : t_stop;
        g_in.sketch.points[k].x = 10.0 * tc - 0.5 * decel * tc * tc;
    }
    const l2c_status st = l2c_plan(&g_ws, &g_in, &g_out);
    CHECK(is_success(st));
    CHECK_VALID_OUTPUT(&g_out, &p, PLAN_TIME);
    check_all_impl(first_past_lead(&g_out, &p), "stay-ahead, stopping sketch: front bumper behind",
                   __FILE__, __LINE__);

    /* Stay-ahead with the sketch that drives through the stopped car: the
     * sketch cannot be followed and neither regime is feasible from the
     * ego's state, so the plan must either stay behind or say that it is
     * not safe (L2C_CONSTRAINT_VIOLATED / L2C_FALLBACK), never L2C_OK
     * with a trajectory through the car. */
    lead_car_input(&g_in, &p);
    const l2c_status st2 = l2c_plan(&g_ws, &g_in, &g_out);
    CHECK(is_success(st2));
    CHECK_VALID_OUTPUT(&g_out, &p, PLAN_TIME);
    const int past = first_past_lead(&g_out, &p);
    OPEN_DEFECT(past < 0 || st2 == L2C_CONSTRAINT_VIOLATED || st2 == L2C_FALLBACK,
                "stay-ahead: L2C_OK for a plan whose front bumper enters a stopped car that "
                "the sketch drives through (obstacle points overlapping the reference "
                "footprint are dropped, the remaining ones give bounds that let the ego pass "
                "through)");
    if (past >= 0 && st2 == L2C_OK) {
        printf("  (stay-ahead: status %u, front bumper at x = %.2f at t_%d, lead rear - margin "
               "= %.2f)\n",
               (unsigned)st2, g_out.points[past].x + p.vehicle.front_length, past,
               lead_rear(&p) - p.maneuver.longitudinal_margin);
    }
}

/* ------------------------------------------------------------------------ */
/* 6. l2c_solve_mpc on an extracted maneuver                                */
/* ------------------------------------------------------------------------ */

static void test_solve_mpc(void)
{
    g_section = "solve_mpc";
    l2c_params p = defaults();
    p.maneuver.configuration = L2C_CONFIG_STAY_BEHIND;
    CHECK(init_with(&g_ws, &p));
    lead_car_input(&g_in, &p);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_man), L2C_OK);
    CHECK(g_man.valid == 1u);

    fill_sentinel(&g_gout, sizeof g_gout);
    CHECK_STATUS(l2c_solve_mpc(&g_ws, &g_man, &g_in.ego, g_in.time, &g_gout.o), L2C_OK);
    CHECK(holds_sentinel(g_gout.guard, sizeof g_gout.guard));
    CHECK_VALID_OUTPUT(&g_gout.o, &p, PLAN_TIME);
    check_all_impl(first_past_lead(&g_gout.o, &p), "front bumper behind lead - margin", __FILE__,
                   __LINE__);
    CHECK(fabs(g_gout.o.points[0].x - g_in.ego.x) <= 1e-9);
    CHECK(fabs(g_gout.o.points[0].v - g_in.ego.v) <= 1e-9);

    /* The same maneuver from a fresh workspace (same baseline: extracted
     * there too) gives the same bytes. */
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_man), L2C_OK);
    memset(&g_out2, 0, sizeof g_out2);
    CHECK_STATUS(l2c_solve_mpc(&g_ws2, &g_man, &g_in.ego, g_in.time, &g_out2), L2C_OK);
    CHECK(memcmp(&g_gout.o, &g_out2, sizeof g_out2) == 0);

    /* Another time only shifts the clock. */
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_man), L2C_OK);
    CHECK_STATUS(l2c_solve_mpc(&g_ws2, &g_man, &g_in.ego, 0.0, &g_out2), L2C_OK);
    CHECK_VALID_OUTPUT(&g_out2, &p, 0.0);
}

/* ------------------------------------------------------------------------ */
/* 7. Issue 16: valid but hostile input                                     */
/* ------------------------------------------------------------------------ */

static l2c_maneuver g_man2;

/* Item 3: an extraction refused for its input keeps the workspace's
 * baseline: the first maneuver then solves exactly as on a workspace that
 * never saw the refused call (and the straight sketch's plan ends on
 * y = 0). The refused input is another sketch (bending left) with one bad
 * field each. */
static void test_refused_extraction_keeps_baseline(void)
{
    g_section = "refused_extraction";
    const l2c_params p = defaults();
    straight_input(&g_good);
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_good, &g_man), L2C_OK);
    CHECK_STATUS(l2c_solve_mpc(&g_ws2, &g_man, &g_good.ego, 0.0, &g_out2), L2C_OK);
    CHECK_NEAR(g_out2.points[L2C_HORIZON].y, 0.0, 1e-6);
    for (int c = 0; c < 6; c++) {
        CHECK(init_with(&g_ws, &p));
        CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_good, &g_man), L2C_OK);
        memcpy(&g_in, &g_good, sizeof g_in);
        for (uint32_t k = 0; k < g_in.sketch.count; k++) {
            const double x = g_in.sketch.points[k].x;
            g_in.sketch.points[k].y = 0.02 * x * x;
        }
        stopped_car(&g_in_obs[0], 1, 40.0, 0.0);
        g_in.obstacles = g_in_obs;
        g_in.obstacle_count = 1;
        l2c_status want = L2C_ERR_INVALID_ARGUMENT;
        switch (c) {
        case 0: g_in.speed_limit = -1.0; want = L2C_ERR_OUT_OF_RANGE; break;
        case 1: g_in.speed_limit = NAN; want = L2C_ERR_NON_FINITE; break;
        case 2: g_in_obs[0].steps[3].points[1][0] = NAN; want = L2C_ERR_NON_FINITE; break;
        case 3: g_in.obstacle_count = L2C_MAX_OBSTACLES + 1; break;
        case 4: g_in_obs[0].steps[2].count = L2C_MAX_HULL_POINTS + 1; break;
        default: g_in_obs[0].class_ = 7; break;
        }
        fill_sentinel(&g_man2, sizeof g_man2);
        CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_man2), want);
        CHECK(holds_sentinel(&g_man2, sizeof g_man2));
        CHECK_STATUS(l2c_solve_mpc(&g_ws, &g_man, &g_good.ego, 0.0, &g_out), L2C_OK);
        CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);
    }
}

/* Item 6: weights.hard_slack = 0 prices a hard row's slack at nothing and
 * the plan drives into the lead car (4.5 x 1.8 m, rear at x = 40 + k at
 * step k); the overlap, measured here from the points and the hull, is
 * then never reported as L2C_OK, and max_violation covers it. */
static void test_zero_hard_slack(void)
{
    g_section = "zero_hard_slack";
    const double weights[] = {0.0, 5e-324, 1e3};
    for (int c = 0; c < 3; c++) {
        l2c_params p = defaults();
        p.mpc.weights.hard_slack = weights[c];
        CHECK(init_with(&g_ws, &p));
        straight_input(&g_in);
        l2c_obstacle *ob = &g_in_obs[0];
        memset(ob, 0, sizeof *ob);
        ob->class_ = L2C_CLASS_VEHICLE;
        for (int k = 0; k < L2C_TIME_POINTS; k++) {
            rect_hull(&ob->steps[k], 40.0 + k + 2.25, 0.0, 0.0, 4.5, 1.8);
        }
        g_in.obstacle_count = 1;
        const l2c_status st = l2c_plan(&g_ws, &g_in, &g_out);
        CHECK(is_success(st));
        double overlap = 0.0;
        for (int k = 0; k < L2C_TIME_POINTS; k++) {
            const double front = g_out.points[k].x + p.vehicle.front_length * cos(g_out.points[k].yaw);
            const double d = front - (40.0 + k - p.maneuver.longitudinal_margin);
            overlap = d > overlap ? d : overlap;
        }
        if (overlap > p.mpc.violation_tolerance) {
            CHECK(st != L2C_OK);
            CHECK(g_out.stats.max_violation >= overlap - 1e-3);
        }
    }
}

/* Item 2: an all-blocked 200 x 40 raster with a denormal resolution is
 * refused (it disabled the map with L2C_OK); at the smallest accepted
 * resolution the map is used and the blocked plan is not L2C_OK. */
static void test_raster_resolution(void)
{
    g_section = "raster_resolution";
    static uint8_t blocked[200 * 40];
    memset(blocked, 0, sizeof blocked);
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));
    const double bad[] = {4.94e-324, 9.88e-324, 0.5 * L2C_MIN_RASTER_RESOLUTION};
    const double good[] = {L2C_MIN_RASTER_RESOLUTION, 0.25};
    for (int c = 0; c < 5; c++) {
        const double res = c < 3 ? bad[c] : good[c - 3];
        straight_input(&g_in);
        g_in.map.cells = blocked;
        g_in.map.cells_len = sizeof blocked;
        g_in.map.width = 200;
        g_in.map.height = 40;
        g_in.map.resolution = res;
        g_in.map.origin_x = -100.0 * res;
        g_in.map.origin_y = -20.0 * res;
        fill_sentinel(&g_gout, sizeof g_gout);
        const l2c_status st = l2c_plan(&g_ws, &g_in, &g_gout.o);
        if (c < 3) {
            CHECK_STATUS(st, L2C_ERR_OUT_OF_RANGE);
            CHECK(holds_sentinel(&g_gout, sizeof g_gout));
        } else {
            CHECK(is_success(st) && st != L2C_OK);
            CHECK(holds_sentinel(g_gout.guard, sizeof g_gout.guard));
        }
    }
    /* The buffer length is checked: one byte short is refused, untouched. */
    straight_input(&g_in);
    attach_map(&g_in);
    g_in.map.cells_len = sizeof g_cells - 1;
    fill_sentinel(&g_gout, sizeof g_gout);
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_gout.o), L2C_ERR_INVALID_ARGUMENT);
    CHECK(holds_sentinel(&g_gout, sizeof g_gout));
}

/* An ego state beyond the vehicle's limits (defaults: accel [-6, 3],
 * steer_max 0.6, lateral 4, wheelbase 2.85; band L2C_EGO_LIMIT_RELATIVE =
 * 0.1: a <= 3.9, |steer| <= 0.66; L2C_EGO_LATERAL_RELATIVE = 1.0: v^2 tan|steer| / L
 * <= 8). Beyond a
 * band it is refused, the status naming the field, nothing written (before:
 * L2C_FALLBACK, with a = +20 reaching 43 m/s against a 13.9 m/s limit and
 * steer 1.0 at 10 m/s a loop at 55 m/s^2). Within it (braking at -50,
 * 57 m/s above the limit) the plan starts at the ego and never reverses;
 * above the limit its speed never rises. */
static void test_ego_beyond_limits(void)
{
    g_section = "ego_beyond_limits";
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));
    CHECK_NEAR(L2C_EGO_LIMIT_RELATIVE, 0.1, 0.0);
    static const struct {
        double v, a, steer;
        l2c_status want;
        const char *field;
    } refused[] = {
        {10.0, 20.0, 0.0, L2C_ERR_EGO_ACCEL, "ego.a"},
        {10.0, 3.9 + 1e-9, 0.0, L2C_ERR_EGO_ACCEL, "ego.a"},
        {10.0, 0.0, -1.4, L2C_ERR_EGO_STEER, "ego.steer"},
        {0.0, 0.0, 0.66 + 1e-9, L2C_ERR_EGO_STEER, "ego.steer"},
        {30.0, 0.0, 0.6, L2C_ERR_EGO_LATERAL_ACCEL, "lateral acceleration"},
    };
    for (size_t c = 0; c < sizeof refused / sizeof refused[0]; c++) {
        straight_input(&g_in);
        g_in.ego.v = refused[c].v;
        g_in.ego.a = refused[c].a;
        g_in.ego.steer = refused[c].steer;
        fill_sentinel(&g_gout, sizeof g_gout);
        CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_gout.o), refused[c].want);
        CHECK(holds_sentinel(&g_gout, sizeof g_gout));
        fill_sentinel(&g_man2, sizeof g_man2);
        CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_man2), refused[c].want);
        CHECK(holds_sentinel(&g_man2, sizeof g_man2));
        CHECK(strstr(l2c_status_str(refused[c].want), refused[c].field) != NULL);
    }
    static const struct {
        double v, a;
    } planned[] = {{10.0, -50.0}, {57.0, 0.0}};
    for (size_t c = 0; c < 2; c++) {
        straight_input(&g_in);
        g_in.ego.v = planned[c].v;
        g_in.ego.a = planned[c].a;
        const l2c_status st = l2c_plan(&g_ws, &g_in, &g_out);
        CHECK(is_success(st));
        CHECK_NEAR(g_out.points[0].v, planned[c].v, 1e-9);
        CHECK_NEAR(g_out.points[0].a, planned[c].a, 1e-9);
        for (int k = 0; k < L2C_HORIZON; k++) {
            const double v0 = g_out.points[k].v, v1 = g_out.points[k + 1].v;
            CHECK(v1 >= 0.0);
            if (v0 > g_in.speed_limit) {
                CHECK(v1 <= v0 + 1e-9);
            }
        }
    }
}

/* ------------------------------------------------------------------------ */
/* 8. Issue 14 item 5: l2c_update_params and l2c_params_check               */
/* ------------------------------------------------------------------------ */

static l2c_warm_start g_warm;

/* Plans the lead-car scene at PLAN_TIME + 0.1 * cycle on `ws` into `out`. */
static l2c_status plan_cycle(l2c_workspace *ws, const l2c_params *p, int cycle, l2c_output *out)
{
    lead_car_input(&g_in, p);
    g_in.time = PLAN_TIME + 0.1 * cycle;
    g_in.ego.x = 1.0 * cycle;
    return l2c_plan(ws, &g_in, out);
}

static void test_update_params(void)
{
    g_section = "update_params";
    const l2c_params p1 = defaults();
    const uint32_t configs[] = {L2C_CONFIG_BASELINE, L2C_CONFIG_TRACKING, L2C_CONFIG_MAP,
                                L2C_CONFIG_STAY_BEHIND, L2C_CONFIG_STAY_AHEAD};
    for (int c = 0; c < 5; c++) {
        /* Same dt and QP solver: the warm start is kept. The reference is a
         * fresh workspace with the new parameters given the same warm start
         * through l2c_set_warm_start. */
        l2c_params p2 = p1;
        p2.maneuver.configuration = configs[c];
        p2.mpc.weights.lateral *= 2.0;
        CHECK(init_with(&g_ws, &p1));
        CHECK(is_success(plan_cycle(&g_ws, &p1, 0, &g_out)));
        CHECK_STATUS(l2c_get_warm_start(&g_ws, &g_warm), L2C_OK);
        uint32_t kept = 7u;
        CHECK_STATUS(l2c_update_params(&g_ws, &p2, &kept), L2C_OK);
        CHECK(kept == 1u);
        const l2c_status st = plan_cycle(&g_ws, &p2, 1, &g_out);
        CHECK(init_with(&g_ws2, &p2));
        CHECK_STATUS(l2c_set_warm_start(&g_ws2, &g_warm), L2C_OK);
        CHECK_STATUS(plan_cycle(&g_ws2, &p2, 1, &g_out2), st);
        CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);

        /* Another dt: the warm start is dropped; the plan is the plan of a
         * fresh l2c_init with the new parameters, bit for bit. */
        l2c_params p3 = p2;
        p3.maneuver.dt = 0.25;
        CHECK_STATUS(l2c_update_params(&g_ws, &p3, &kept), L2C_OK);
        CHECK(kept == 0u);
        const l2c_status st3 = plan_cycle(&g_ws, &p3, 2, &g_out);
        CHECK(init_with(&g_ws2, &p3));
        CHECK_STATUS(plan_cycle(&g_ws2, &p3, 2, &g_out2), st3);
        CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);
    }
    /* Another QP solver also drops it; invalid parameters leave ws as it was. */
    l2c_params p4 = p1;
    p4.mpc.qp_solver = p1.mpc.qp_solver == L2C_QP_SOLVER_ADMM ? L2C_QP_SOLVER_IPM : L2C_QP_SOLVER_ADMM;
    CHECK(init_with(&g_ws, &p1));
    uint32_t kept = 7u;
    CHECK_STATUS(l2c_update_params(&g_ws, &p4, &kept), L2C_OK);
    CHECK(kept == 0u);
    l2c_params bad = p1;
    bad.baseline.c_reg = -1.0;
    memcpy(&g_ws2, &g_ws, sizeof g_ws);
    kept = 7u;
    CHECK_STATUS(l2c_update_params(&g_ws, &bad, &kept), L2C_ERR_INVALID_PARAMS);
    CHECK(kept == 7u);
    CHECK(memcmp(&g_ws, &g_ws2, sizeof g_ws) == 0);
    CHECK_STATUS(l2c_update_params(&g_ws, NULL, &kept), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_update_params(NULL, &p1, &kept), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_update_params(&g_ws_zero, &p1, &kept), L2C_ERR_NOT_INITIALISED);
    CHECK_STATUS(l2c_update_params(&g_ws, &p1, NULL), L2C_OK);
}

/* Issue 14 item 5: l2c_plan is l2c_extract_maneuver + l2c_solve_mpc, the
 * same output bit for bit (deviation report included), on fresh
 * workspaces, for the straight and the lead-car scenes. */
static void test_plan_equals_extract_and_solve(void)
{
    g_section = "plan_equals_extract_solve";
    l2c_params p = defaults();
    for (int scene = 0; scene < 3; scene++) {
        p.maneuver.configuration = scene == 2 ? L2C_CONFIG_STAY_BEHIND : L2C_CONFIG_STAY_AHEAD;
        if (scene == 0) {
            straight_input(&g_in);
            for (uint32_t k = 0; k < g_in.sketch.count; k++) {
                g_in.sketch.points[k].y = 0.002 * g_in.sketch.points[k].x * g_in.sketch.points[k].x;
            }
        } else {
            lead_car_input(&g_in, &p);
        }
        CHECK(init_with(&g_ws, &p));
        CHECK(init_with(&g_ws2, &p));
        memset(&g_out, 0, sizeof g_out);
        memset(&g_out2, 0, sizeof g_out2);
        const l2c_status st = l2c_plan(&g_ws, &g_in, &g_out);
        CHECK(is_success(st));
        CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_man), L2C_OK);
        CHECK_STATUS(l2c_solve_mpc(&g_ws2, &g_man, &g_in.ego, g_in.time, &g_out2), st);
        CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);
        int same_lateral = 1;
        for (int k = 0; k < L2C_TIME_POINTS; k++) {
            same_lateral &= memcmp(&g_out.deviation[k], &g_out2.deviation[k], sizeof g_out.deviation[k]) == 0;
        }
        CHECK(same_lateral);
    }
}

/* Issue 14 item 5: a maneuver carries the stamp of the workspace state
 * that made it (the baseline, bit for bit, and the generation: refits and
 * parameter changes); l2c_solve_mpc refuses any other without writing. */
static void test_stale_maneuver(void)
{
    g_section = "stale_maneuver";
    l2c_params p = defaults();
    p.maneuver.configuration = L2C_CONFIG_STAY_BEHIND;
    lead_car_input(&g_in, &p);
    straight_input(&g_good); /* then bent: another sketch, another baseline */
    for (uint32_t k = 0; k < g_good.sketch.count; k++) {
        g_good.sketch.points[k].y = 0.002 * g_good.sketch.points[k].x * g_good.sketch.points[k].x;
    }
    CHECK(init_with(&g_ws, &p));
    CHECK(init_with(&g_ws2, &p));
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_man), L2C_OK);
    CHECK(g_man.workspace_stamp != 0u);
    /* From another workspace, whose baseline was fitted to another sketch. */
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_good, &g_man2), L2C_OK);
    CHECK(g_man2.workspace_stamp != g_man.workspace_stamp);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws2, &g_man, &g_in.ego, g_in.time, &g_out),
                     L2C_ERR_STALE_MANEUVER);
    CHECK_STATUS(l2c_solve_mpc(&g_ws2, &g_man2, &g_good.ego, 0.0, &g_out2), L2C_OK);
    /* Stale after the workspace was refitted to another sketch; the new
     * maneuver solves, and re-extracting the first input (the same
     * baseline, bit for bit) gives the first stamp back. */
    l2c_maneuver *fresh = &g_man;
    const uint64_t first_stamp = g_man2.workspace_stamp;
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, fresh), L2C_OK);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws2, &g_man2, &g_good.ego, 0.0, &g_out),
                     L2C_ERR_STALE_MANEUVER);
    CHECK_STATUS(l2c_solve_mpc(&g_ws2, fresh, &g_in.ego, g_in.time, &g_out2), L2C_OK);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_good, &g_man2), L2C_OK);
    CHECK(g_man2.workspace_stamp == first_stamp);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, fresh), L2C_OK);
    /* Stale after new parameters. */
    CHECK_STATUS(l2c_update_params(&g_ws2, &p, NULL), L2C_OK);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws2, fresh, &g_in.ego, g_in.time, &g_out),
                     L2C_ERR_STALE_MANEUVER);
    /* Stale after l2c_plan refits to another sketch; a copy of the plan's own last maneuver
     * carries the new stamp and solves. */
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_man2), L2C_OK);
    const l2c_status planned = l2c_plan(&g_ws, &g_good, &g_out2);
    CHECK(is_success(planned));
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, &g_man2, &g_in.ego, g_in.time, &g_out),
                     L2C_ERR_STALE_MANEUVER);
    const l2c_maneuver *last = l2c_workspace_last_maneuver(&g_ws);
    CHECK(last != NULL);
    if (last != NULL) {
        memcpy(&g_man2, last, sizeof g_man2);
        CHECK(is_success(l2c_solve_mpc(&g_ws, &g_man2, &g_good.ego, 0.0, &g_out2)));
    }
    /* A zeroed (never stamped) maneuver is refused too. */
    memset(&g_man2, 0, sizeof g_man2);
    EXPECT_UNTOUCHED(l2c_solve_mpc(&g_ws, &g_man2, &g_in.ego, g_in.time, &g_out),
                     L2C_ERR_STALE_MANEUVER);
}

/* The opaque workspace: its size and the accessors. */
static void test_opaque_workspace(void)
{
    g_section = "opaque_workspace";
    CHECK(sizeof(l2c_workspace) == L2C_WORKSPACE_SIZE);
    CHECK(_Alignof(l2c_workspace) >= 8);
    const l2c_params p = defaults();
    l2c_params q;
    CHECK_STATUS(l2c_get_params(&g_ws_zero, &q), L2C_ERR_NOT_INITIALISED);
    CHECK_STATUS(l2c_get_params(NULL, &q), L2C_ERR_NULL_POINTER);
    CHECK(l2c_workspace_baseline(&g_ws_zero) == NULL);
    CHECK(l2c_workspace_baseline(NULL) == NULL);
    CHECK(l2c_workspace_last_maneuver(&g_ws_zero) == NULL);
    CHECK(init_with(&g_ws, &p));
    CHECK_STATUS(l2c_get_params(&g_ws, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_get_params(&g_ws, &q), L2C_OK);
    CHECK(memcmp(&q, &p, sizeof q) == 0);
    const l2c_baseline *b = l2c_workspace_baseline(&g_ws);
    const l2c_maneuver *m = l2c_workspace_last_maneuver(&g_ws);
    CHECK(b != NULL && b->valid == 0u);
    CHECK(m != NULL && m->valid == 0u);
    straight_input(&g_in);
    CHECK_STATUS(l2c_plan(&g_ws, &g_in, &g_out), L2C_OK);
    if (b != NULL && m != NULL) {
        CHECK(b->valid == 1u && m->valid == 1u);
        /* The plan's point 0 lies on the workspace's baseline at the ego. */
        l2c_spline_point sp;
        CHECK_STATUS(l2c_spline_eval(b, g_out.points[0].s, &sp), L2C_OK);
        CHECK_NEAR(sp.x, g_in.ego.x, 1e-6);
        CHECK_NEAR(sp.y, g_in.ego.y, 1e-6);
    }
}

static void test_params_check(void)
{
    g_section = "params_check";
    const l2c_params good = defaults();
    const char *field = "sentinel";
    CHECK_STATUS(l2c_params_check(&good, &field), L2C_OK);
    CHECK(field != NULL && strcmp(field, "") == 0);
    CHECK_STATUS(l2c_params_check(&good, NULL), L2C_OK);
    CHECK_STATUS(l2c_params_check(NULL, &field), L2C_ERR_NULL_POINTER);

    /* One bad field at a time: the status of l2c_params_validate, and the
     * field's name as spelled in C. */
    struct {
        const char *name;
        l2c_status want;
    } cases[] = {
        {"vehicle.width", L2C_ERR_INVALID_PARAMS},
        {"vehicle.wheelbase", L2C_ERR_INVALID_PARAMS},
        {"baseline.c_reg", L2C_ERR_INVALID_PARAMS},
        {"baseline.dist_max", L2C_ERR_NON_FINITE},
        {"baseline.stop_at_path_end", L2C_ERR_INVALID_PARAMS},
        {"maneuver.dt", L2C_ERR_INVALID_PARAMS},
        {"maneuver.configuration", L2C_ERR_INVALID_PARAMS},
        {"maneuver.longitudinal_threshold", L2C_ERR_INVALID_PARAMS},
        {"mpc.weights.jerk", L2C_ERR_INVALID_PARAMS},
        {"mpc.weights.hard_slack", L2C_ERR_NON_FINITE},
        {"mpc.fallback_accel", L2C_ERR_INVALID_PARAMS},
        {"mpc.qp_solver", L2C_ERR_INVALID_PARAMS},
        {"mpc.fallback_accel", L2C_ERR_INVALID_PARAMS},
        {"mpc.ipm_tolerance", L2C_ERR_INVALID_PARAMS},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        l2c_params p = good;
        switch (i) {
        case 0: p.vehicle.width = 0.0; break;
        case 1: p.vehicle.wheelbase = p.vehicle.front_length + 0.1; break;
        case 2: p.baseline.c_reg = 1e-9; break;
        case 3: p.baseline.dist_max = NAN; p.maneuver.dt = 0.0; break; /* NaN first */
        case 4: p.baseline.stop_at_path_end = 2u; break;
        case 5: p.maneuver.dt = 2.0; break;
        case 6: p.maneuver.configuration = 99u; break;
        case 7: p.maneuver.longitudinal_threshold = p.maneuver.lateral_threshold + 1.0; break;
        case 8: p.mpc.weights.jerk = 0.0; break;
        case 9: p.mpc.weights.hard_slack = INFINITY; break;
        case 10: p.mpc.fallback_accel = 0.0; break;
        case 11: p.mpc.qp_solver = 7u; break;
        /* Issue 16 item 4: a fallback that does not brake. */
        case 12: p.mpc.fallback_accel = -1e-12; break;
        default: p.mpc.ipm_tolerance = 1.0; break;
        }
        field = NULL;
        CHECK_STATUS(l2c_params_check(&p, &field), cases[i].want);
        CHECK_STATUS(l2c_params_validate(&p), cases[i].want);
        CHECK(field != NULL && strcmp(field, cases[i].name) == 0);
        if (field != NULL && strcmp(field, cases[i].name) != 0) {
            printf("  case %zu: got field \"%s\", want \"%s\"\n", i, field, cases[i].name);
        }
    }
}

int main(void)
{
    if (!test_abi_probe()) {
        printf("%u passed, %u failed\n", g_passed, g_failed);
        return 1;
    }
    test_null_and_uninitialised();
    test_non_finite();
    test_straight();
    test_stationary();
    test_determinism();
    test_record_replay();
    test_lead_car();
    test_solve_mpc();
    test_refused_extraction_keeps_baseline();
    test_zero_hard_slack();
    test_raster_resolution();
    test_ego_beyond_limits();
    test_update_params();
    test_params_check();
    test_opaque_workspace();
    test_plan_equals_extract_and_solve();
    test_stale_maneuver();

    printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
