/*
 * C11 tests of the workspace and maneuver part of the lab2car C ABI
 * (include/lab2car.h): l2c_init and l2c_extract_maneuver.
 *
 * Good inputs are hand-checkable (a straight trajectory along +x, a raster
 * with a drivable band, a parked car on the lane); the expectations are
 * computed here from the header's documentation and the parameters, never
 * copied from library output. Every failing call gets an output pre-filled
 * with a sentinel byte pattern that must still hold it afterwards.
 *
 * The objects are large (l2c_maneuver ~300 KB, l2c_input ~180 KB,
 * l2c_workspace ~90 KB): all of them live in static storage.
 *
 * Output: one line per failed check, then "N passed, M failed". The exit
 * status is non-zero when any check failed.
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

/* Checks of defects that were found and fixed (regression checks): ordinary
 * checks; EXTRA_CFLAGS=-DL2C_KNOWN_DEFECTS_AS_NOTES turns them into NOTE lines. */
#ifndef L2C_KNOWN_DEFECTS_AS_NOTES
#define KNOWN_DEFECT(cond, text) \
    check_impl((cond) ? 1 : 0, #cond " [known defect: " text "]", __FILE__, __LINE__)
#else
#define KNOWN_DEFECT(cond, text)                                                      \
    ((cond) ? (void)0                                                                 \
            : (void)printf("NOTE [%s] %s:%d: known defect still present: %s\n",       \
                           g_section, __FILE__, __LINE__, text))
#endif

/* A loop of per-element checks counts as one check (one FAIL line naming
 * the first offending index), so that the totals stay readable. */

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

/* Output objects followed by guard bytes: a library built with a different
 * struct layout than the header would write into the guard. */
static struct {
    l2c_workspace ws;
    unsigned char guard[4096];
} g_gws;

static struct {
    l2c_maneuver m;
    unsigned char guard[4096];
} g_gout;

static l2c_workspace g_ws;       /* initialised with the default params */
static l2c_workspace g_ws2;      /* a second, independent workspace     */
static l2c_workspace g_ws_copy;  /* snapshot to prove "untouched"       */
static l2c_input g_in;           /* the input under test                */
static l2c_input g_good;         /* a valid input to derive bad ones    */
static l2c_input g_in_copy;      /* snapshot to prove "const"           */
/* The obstacle predictions g_in and g_good point to (caller memory). */
static l2c_obstacle g_in_obs[L2C_MAX_OBSTACLES];
static l2c_obstacle g_good_obs[L2C_MAX_OBSTACLES];
static l2c_obstacle g_obs_copy[L2C_MAX_OBSTACLES];
static l2c_maneuver g_out;
static l2c_maneuver g_out2;
static l2c_maneuver g_ref;       /* a reference result                  */

/* Raster: x in [-10, 110), y in [-6, 6), 0.25 m cells. */
#define MAP_RES 0.25
#define MAP_X0 (-10.0)
#define MAP_Y0 (-6.0)
#define MAP_W 560u
#define MAP_H 48u
static uint8_t g_cells[MAP_W * MAP_H];

/* ------------------------------------------------------------------------ */
/* Builders                                                                 */
/* ------------------------------------------------------------------------ */

/* The workspace is opaque: what l2c_init stored is read back through the API. */
static l2c_params ws_params(const l2c_workspace *ws)
{
    l2c_params q;
    memset(&q, 0, sizeof q);
    (void)l2c_get_params(ws, &q);
    return q;
}

static int is_initialised(const l2c_workspace *ws)
{
    l2c_params q;
    return l2c_get_params(ws, &q) == L2C_OK;
}

static int ws_params_are(const l2c_workspace *ws, const l2c_params *p)
{
    const l2c_params q = ws_params(ws);
    return memcmp(&q, p, sizeof q) == 0;
}

static l2c_params defaults(void)
{
    l2c_params p;
    fill_sentinel(&p, sizeof p);
    (void)l2c_params_default(&p);
    return p;
}

/* The straight trajectory of the brief: waypoints every 2 m from x = 0 to
 * 100 on y = 0, timestamps at 10 m/s; ego at the first waypoint, heading 0,
 * v = 10; no obstacles, no map. */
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
    in->map.width = 0;
    in->map.height = 0;
}

/* The continuation of straight_input's baseline beyond x = 100 [m]: the
 * horizon's reach from 10 m/s (10 -> 13.9 m/s at accel_max = 3 m/s^2 takes
 * 1.3 s, then 13.9 m/s until t = 8 s: 108.665 m) plus the front bumper and
 * 1 m, less the 100 m of sketch ahead of the ego. */
static double straight_end_extension(const l2c_params *p)
{
    const double t_acc = (13.9 - 10.0) / p->mpc.accel_max;
    const double reach = 10.0 * t_acc + 0.5 * p->mpc.accel_max * t_acc * t_acc +
                         13.9 * (L2C_HORIZON * p->maneuver.dt - t_acc);
    return reach + p->vehicle.front_length + 1.0 - 100.0;
}

/* straight_input's baseline length: from x = -extension_behind to the end
 * of the continuation, the domain rounded up to whole control-point
 * spacings (N - 4 units of dist_max on a straight line). */
static double straight_length(const l2c_params *p)
{
    const double fit = p->baseline.extension_behind + 100.0 + straight_end_extension(p);
    return p->baseline.dist_max * ceil(fit / p->baseline.dist_max);
}

/* An axis-aligned-or-rotated rectangle (length along heading) as a 4-point
 * hull, counter-clockwise. */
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

/* A parked car (the same hull at every time step). */
static void parked_car(l2c_obstacle *ob, uint32_t id, double cx, double cy)
{
    memset(ob, 0, sizeof *ob);
    ob->id = id;
    ob->class_ = L2C_CLASS_VEHICLE;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        rect_hull(&ob->steps[k], cx, cy, 0.0, 4.6, 1.9);
    }
}

/* Drivable band |y| < half_width: rows whose cells lie inside [-hw, hw). */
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

/* ------------------------------------------------------------------------ */
/* Field-wise comparison of maneuvers (padding bytes excluded)              */
/* ------------------------------------------------------------------------ */

typedef struct {
    size_t off, len;
    const char *name;
} field_span;

#define SPAN(f) {offsetof(l2c_maneuver, f), sizeof(((l2c_maneuver *)0)->f), #f}

static const field_span k_fields[] = {
    SPAN(valid),          SPAN(configuration), SPAN(stay_ahead),   SPAN(dt),
    SPAN(ego.p),          SPAN(ego.s),         SPAN(ego.n),        SPAN(ego.domain),
    SPAN(ego_heading_error), SPAN(speed_limit), SPAN(has_references), SPAN(tracking),
    SPAN(s_ref),          SPAN(v_ref),         SPAN(a_ref),        SPAN(s_lower),
    SPAN(s_upper),        SPAN(lower_source),  SPAN(upper_source), SPAN(knot_count),
    SPAN(knot_spacing),   SPAN(soft_clearance), SPAN(tubes),       SPAN(tube_bound),
    SPAN(tube_source),    SPAN(stats),
};

/* The name of the first field (other than `skip`, if not NULL) in which a
 * and b differ, or NULL. */
static const char *first_different_field(const l2c_maneuver *a, const l2c_maneuver *b,
                                         const char *skip)
{
    const unsigned char *pa = (const unsigned char *)a, *pb = (const unsigned char *)b;
    for (size_t i = 0; i < sizeof k_fields / sizeof k_fields[0]; i++) {
        if (skip != NULL && strcmp(skip, k_fields[i].name) == 0) {
            continue;
        }
        if (memcmp(pa + k_fields[i].off, pb + k_fields[i].off, k_fields[i].len) != 0) {
            return k_fields[i].name;
        }
    }
    return NULL;
}

/* The soft tubes as the header documents them at l2c_maneuver.tubes: the
 * hard tube moved soft_clearance inwards, never past its midline (fmax/fmin
 * ignore the NaN midline of an unconstrained knot, so infinities stay). */
static double soft_tube(const l2c_maneuver *m, int k, int tube, int j)
{
    const double l = m->tubes[k][L2C_TUBE_LEFT_HARD][j];
    const double r = m->tubes[k][L2C_TUBE_RIGHT_HARD][j];
    const double mid = 0.5 * (l + r);
    return tube == L2C_TUBE_LEFT_SOFT ? fmax(l - m->soft_clearance, mid)
                                      : fmin(r + m->soft_clearance, mid);
}

/* ------------------------------------------------------------------------ */
/* ABI probe: header and library agree on the new struct layouts           */
/* ------------------------------------------------------------------------ */

/* The library is not instrumented by ASan: a library whose l2c_workspace or
 * l2c_maneuver differ from the header would write past the caller's objects.
 * Probe with guard areas and stop at once if they are overwritten. */
static int test_abi_probe(void)
{
    g_section = "abi_probe";
    const unsigned failed_before = g_failed;
    const l2c_params p = defaults();
    fill_sentinel(&g_gws, sizeof g_gws);
    CHECK_STATUS(l2c_init(&g_gws.ws, &p), L2C_OK);
    CHECK(holds_sentinel(g_gws.guard, sizeof g_gws.guard));
    CHECK(is_initialised(&g_gws.ws));
    CHECK(ws_params_are(&g_gws.ws, &p));

    straight_input(&g_in);
    fill_sentinel(&g_gout, sizeof g_gout);
    CHECK_STATUS(l2c_extract_maneuver(&g_gws.ws, &g_in, &g_gout.m), L2C_OK);
    CHECK(holds_sentinel(g_gws.guard, sizeof g_gws.guard));
    CHECK(holds_sentinel(g_gout.guard, sizeof g_gout.guard));
    /* Fields at both ends of the struct sit where the header says. */
    CHECK(g_gout.m.valid == 1u);
    CHECK(g_gout.m.configuration == (uint32_t)L2C_CONFIG_STAY_AHEAD);
    CHECK(g_gout.m.dt == p.maneuver.dt);
    CHECK(g_gout.m.speed_limit == g_in.speed_limit);
    CHECK(g_gout.m.knot_count >= 2u && g_gout.m.knot_count <= L2C_MAX_TUBE_KNOTS);
    CHECK(g_gout.m.stats.tube_qp_failures == 0u && g_gout.m.stats.crossed_bounds == 0u);
    CHECK(l2c_workspace_baseline(&g_gws.ws)->valid == 1u);
    if (g_failed != failed_before) {
        printf("FATAL: include/lab2car.h and liblab2car.a disagree on the layout of "
               "l2c_workspace / l2c_maneuver (regenerate the header: L2C_BLESS=1 cargo test "
               "-p lab2car-capi --test header); stopping before memory is corrupted.\n");
        return 0;
    }
    return 1;
}

/* ------------------------------------------------------------------------ */
/* 1. l2c_init                                                              */
/* ------------------------------------------------------------------------ */

/* l2c_init with invalid params must fail with `want` and leave both a
 * sentinel-filled and an initialised workspace byte for byte untouched. */
static void expect_init_error(const l2c_params *params, l2c_status want, const char *what,
                              int line)
{
    fill_sentinel(&g_gws, sizeof g_gws);
    check_status_impl(l2c_init(&g_gws.ws, params), want, what, __FILE__, line);
    check_impl(holds_sentinel(&g_gws, sizeof g_gws), "sentinel workspace untouched", __FILE__,
               line);

    memcpy(&g_ws_copy, &g_ws, sizeof g_ws);
    check_status_impl(l2c_init(&g_ws, params), want, what, __FILE__, line);
    check_impl(memcmp(&g_ws_copy, &g_ws, sizeof g_ws) == 0,
               "initialised workspace untouched", __FILE__, line);
}

#define EXPECT_INIT_ERROR(params, want) \
    expect_init_error((params), (want), "l2c_init(" #params ") -> " #want, __LINE__)

static void test_init(void)
{
    g_section = "init";
    const l2c_params def = defaults();
    l2c_params p = def;

    CHECK_STATUS(l2c_init(&g_ws, &def), L2C_OK);
    CHECK(is_initialised(&g_ws));
    CHECK(ws_params_are(&g_ws, &def));

    /* NULL pointers. */
    CHECK_STATUS(l2c_init(NULL, &def), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_init(NULL, NULL), L2C_ERR_NULL_POINTER);
    fill_sentinel(&g_gws, sizeof g_gws);
    CHECK_STATUS(l2c_init(&g_gws.ws, NULL), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(&g_gws, sizeof g_gws));

    /* Invalid maneuver params: the codes of l2c_params_validate. */
    p = def; p.maneuver.dt = 0.0; /* [0.01, 1] */
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.dt = 1.5;
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.dt = INFINITY;
    EXPECT_INIT_ERROR(&p, L2C_ERR_NON_FINITE);
    p = def; p.maneuver.configuration = 9; /* 0..=5 */
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.configuration = (uint32_t)L2C_CONFIG_STAY_AHEAD_NO_TRACKING + 1u;
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.configuration = UINT32_MAX;
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.lateral_threshold = NAN;
    EXPECT_INIT_ERROR(&p, L2C_ERR_NON_FINITE);
    p = def; p.maneuver.lateral_threshold = 0.25; /* [0.5, 50] */
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.longitudinal_threshold = p.maneuver.lateral_threshold + 0.5;
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.tube_knot_spacing = 0.05; /* [0.1, 10] */
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.hull_spacing = -INFINITY;
    EXPECT_INIT_ERROR(&p, L2C_ERR_NON_FINITE);
    p = def; p.maneuver.tube_qp_max_iterations = 0; /* 1..=1000 */
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.maneuver.tube_qp_max_iterations = 1001;
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    /* ... and the other sub-structs. */
    p = def; p.baseline.dist_max = -1.0;
    EXPECT_INIT_ERROR(&p, L2C_ERR_INVALID_PARAMS);
    p = def; p.vehicle.width = NAN;
    EXPECT_INIT_ERROR(&p, L2C_ERR_NON_FINITE);

    /* Documented boundaries are accepted. */
    p = def; p.maneuver.dt = 0.01;
    CHECK_STATUS(l2c_init(&g_ws2, &p), L2C_OK);
    p = def; p.maneuver.dt = 1.0;
    CHECK_STATUS(l2c_init(&g_ws2, &p), L2C_OK);
    for (uint32_t c = L2C_CONFIG_BASELINE; c <= L2C_CONFIG_STAY_AHEAD_NO_TRACKING; c++) {
        p = def;
        p.maneuver.configuration = c;
        CHECK_STATUS(l2c_init(&g_ws2, &p), L2C_OK);
        CHECK(ws_params(&g_ws2).maneuver.configuration == c);
    }
    p = def; p.maneuver.longitudinal_threshold = p.maneuver.lateral_threshold;
    CHECK_STATUS(l2c_init(&g_ws2, &p), L2C_OK);

    /* The params are const. */
    p = def; p.maneuver.dt = 0.0;
    l2c_params before = p;
    (void)l2c_init(&g_ws2, &p);
    CHECK(memcmp(&before, &p, sizeof p) == 0);

    /* Any previous contents: a garbage-filled workspace initialises. */
    memset(&g_gws, 0xAB, sizeof g_gws);
    CHECK_STATUS(l2c_init(&g_gws.ws, &def), L2C_OK);
    CHECK(is_initialised(&g_gws.ws));
    CHECK(ws_params_are(&g_gws.ws, &def));
    for (size_t i = 0; i < sizeof g_gws.guard; i++) {
        if (g_gws.guard[i] != 0xAB) {
            CHECK(!"guard after the workspace overwritten by l2c_init");
            break;
        }
    }
    /* Re-initialising replaces the params. */
    p = def;
    p.maneuver.configuration = L2C_CONFIG_MAP;
    CHECK_STATUS(l2c_init(&g_gws.ws, &p), L2C_OK);
    CHECK(ws_params(&g_gws.ws).maneuver.configuration == (uint32_t)L2C_CONFIG_MAP);

    /* Extraction on workspaces l2c_init never initialised. */
    straight_input(&g_in);
    static l2c_workspace zeroed;
    memset(&zeroed, 0, sizeof zeroed); /* "a valid (uninitialised) value" */
    fill_sentinel(&g_out, sizeof g_out);
    CHECK_STATUS(l2c_extract_maneuver(&zeroed, &g_in, &g_out), L2C_ERR_NOT_INITIALISED);
    CHECK(holds_sentinel(&g_out, sizeof g_out));
    memset(&g_ws_copy, 0, sizeof g_ws_copy);
    CHECK(memcmp(&zeroed, &g_ws_copy, sizeof zeroed) == 0); /* not written either */

    fill_sentinel(&g_ws2, sizeof g_ws2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out), L2C_ERR_NOT_INITIALISED);
    CHECK(holds_sentinel(&g_out, sizeof g_out));

    /* A failed l2c_init does not initialise. */
    memset(&g_ws2, 0, sizeof g_ws2);
    p = def; p.maneuver.dt = 0.0;
    CHECK_STATUS(l2c_init(&g_ws2, &p), L2C_ERR_INVALID_PARAMS);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out), L2C_ERR_NOT_INITIALISED);
    CHECK(holds_sentinel(&g_out, sizeof g_out));

    /* A workspace whose bytes were overwritten is no longer initialised. */
    CHECK_STATUS(l2c_init(&g_ws2, &def), L2C_OK);
    memset(&g_ws2, 0xAB, sizeof g_ws2); /* overwritten by the caller */
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out), L2C_ERR_NOT_INITIALISED);
    CHECK(holds_sentinel(&g_out, sizeof g_out));

    /* The ws check comes first: it is reported even with NULL in/out. */
    CHECK_STATUS(l2c_extract_maneuver(&zeroed, NULL, NULL), L2C_ERR_NOT_INITIALISED);
}

/* ------------------------------------------------------------------------ */
/* 2a. Straight trajectory, no obstacles, no map                            */
/* ------------------------------------------------------------------------ */

static void test_straight_free(void)
{
    g_section = "straight_free";
    const l2c_params p = defaults();
    const double ext = p.baseline.extension_behind;
    const double dt = p.maneuver.dt;
    const double cap = p.maneuver.lateral_threshold;
    const double length = straight_length(&p); /* x = -ext to 100, continued */
    CHECK(p.maneuver.configuration == (uint32_t)L2C_CONFIG_STAY_AHEAD); /* the default */
    CHECK(init_with(&g_ws, &p));

    straight_input(&g_in);
    memcpy(&g_in_copy, &g_in, sizeof g_in);
    memcpy(g_obs_copy, g_in_obs, sizeof g_in_obs);
    fill_sentinel(&g_out, sizeof g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out), L2C_OK);
    CHECK(memcmp(&g_in_copy, &g_in, sizeof g_in) == 0); /* const input */
    CHECK(memcmp(g_obs_copy, g_in_obs, sizeof g_in_obs) == 0); /* and predictions */
    const l2c_maneuver *m = &g_out;

    CHECK(m->valid == 1u);
    CHECK(m->configuration == (uint32_t)L2C_CONFIG_STAY_AHEAD);
    CHECK(m->has_references == 1u);
    CHECK(m->tracking == 1u);   /* StayAhead tracks */
    CHECK(m->stay_ahead == 1u); /* and decides at the reference (trajectory) */
    CHECK(m->dt == dt);
    CHECK(m->speed_limit == 13.9);

    /* Ego at the first waypoint: s = extension_behind, n = 0, aligned. */
    CHECK_NEAR(m->ego.s, ext, 1e-6);
    CHECK_NEAR(m->ego.n, 0.0, 1e-9);
    CHECK(m->ego.domain == L2C_DOMAIN_INSIDE);
    CHECK_NEAR(m->ego_heading_error, 0.0, 1e-9);
    CHECK_NEAR(l2c_workspace_baseline(&g_ws)->length, length, 1e-6);
    CHECK_NEAR(l2c_workspace_baseline(&g_ws)->report.end_extension, straight_end_extension(&p), 1e-9);
    CHECK(l2c_workspace_baseline(&g_ws)->report.ego_connection == L2C_EGO_ON_SKETCH);

    /* s_ref(t_k) = 10 t_k + ext; v_ref = 10; a_ref = 0 (8 s < 100 m / 10 m/s). */
    CHECK(L2C_HORIZON * dt * 10.0 + ext < length);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(m->s_ref[k] - (10.0 * k * dt + ext)) <= 1e-6);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(m->v_ref[k] - 10.0) <= 1e-6);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(m->a_ref[k]) <= 1e-5);
    for (int k = 0; k <= L2C_HORIZON; k += 10) { /* a few individually, with values */
        CHECK_NEAR(m->s_ref[k], 10.0 * k * dt + ext, 1e-6);
        CHECK_NEAR(m->v_ref[k], 10.0, 1e-6);
    }

    /* No obstacle, no map: the bounds are the valid domain [0, length]. */
    CHECK_ALL(k, L2C_TIME_POINTS, m->s_lower[k] == 0.0);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(m->s_upper[k] - length) <= 1e-6);
    CHECK_ALL(k, L2C_TIME_POINTS, m->lower_source[k] == L2C_SOURCE_DOMAIN);
    CHECK_ALL(k, L2C_TIME_POINTS, m->upper_source[k] == L2C_SOURCE_DOMAIN);

    /* Knots every tube_knot_spacing over [0, length]. */
    CHECK(m->knot_spacing == p.maneuver.tube_knot_spacing);
    CHECK(m->knot_count == (uint32_t)floor(l2c_workspace_baseline(&g_ws)->length / p.maneuver.tube_knot_spacing) + 1u);
    CHECK(m->knot_count == 117u); /* length 116 m (13.515 m continuation) */

    /* Nothing constrains laterally: the hard tubes sit at the lateral
     * threshold, the soft ones soft_clearance inside, all sources NONE. */
    const int nk = (int)m->knot_count;
    const double soft = cap - p.maneuver.soft_clearance;
    CHECK(m->soft_clearance == p.maneuver.soft_clearance);
    for (int k = 0; k < L2C_TIME_POINTS; k += 8) {
        CHECK_ALL(j, nk, fabs(m->tubes[k][L2C_TUBE_LEFT_HARD][j] - cap) <= 1e-9);
        CHECK_ALL(j, nk, fabs(m->tubes[k][L2C_TUBE_RIGHT_HARD][j] + cap) <= 1e-9);
        CHECK_ALL(j, nk, fabs(soft_tube(m, k, L2C_TUBE_LEFT_SOFT, j) - soft) <= 1e-9);
        CHECK_ALL(j, nk, fabs(soft_tube(m, k, L2C_TUBE_RIGHT_SOFT, j) + soft) <= 1e-9);
        CHECK_ALL(j, nk, m->tube_bound[k][0][j] == cap && m->tube_bound[k][1][j] == -cap);
        CHECK_ALL(j, nk, m->tube_source[k][0][j] == L2C_SOURCE_NONE &&
                             m->tube_source[k][1][j] == L2C_SOURCE_NONE);
    }

    /* Counters: nothing to reject, consider or narrow. */
    CHECK(m->stats.rejected_far == 0u && m->stats.ignored_beyond_threshold == 0u);
    CHECK(m->stats.considered == 0u && m->stats.projected_samples == 0u);
    CHECK(m->stats.lateral_samples == 0u && m->stats.longitudinal_samples == 0u);
    CHECK(m->stats.narrow_map_stations == 0u && m->stats.narrow_tube_knots == 0u);
    CHECK(m->stats.crossed_bounds == 0u && m->stats.tube_qp_failures == 0u);

    /* A path (no timestamps): no references, no tracking, never stay-ahead. */
    g_in.sketch.has_timestamps = 0;
    fill_sentinel(&g_out2, sizeof g_out2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out2), L2C_OK);
    CHECK(g_out2.valid == 1u && g_out2.has_references == 0u);
    CHECK(g_out2.tracking == 0u && g_out2.stay_ahead == 0u);

    /* The same sketch shifted to UTM-like coordinates gives the same s, n. */
    straight_input(&g_in);
    const double X0 = 512345.678, Y0 = 5712345.678;
    g_in.ego.x += X0;
    g_in.ego.y += Y0;
    for (uint32_t k = 0; k < g_in.sketch.count; k++) {
        g_in.sketch.points[k].x += X0;
        g_in.sketch.points[k].y += Y0;
    }
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out2), L2C_OK);
    CHECK_NEAR(g_out2.ego.s, ext, 1e-6);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(g_out2.s_ref[k] - (10.0 * k * dt + ext)) <= 1e-6);
}

/* ------------------------------------------------------------------------ */
/* Configurations (Table II): what each one switches on                     */
/* ------------------------------------------------------------------------ */

static void test_configurations(void)
{
    g_section = "configurations";
    l2c_params p = defaults();
    straight_input(&g_in);
    band_map(3.0);
    attach_map(&g_in);
    g_in.obstacle_count = 1;
    parked_car(&g_in_obs[0], 7, 40.0, 0.0);
    const double length = straight_length(&p);

    /* expected flags per configuration, from the header's descriptions */
    static const struct {
        uint32_t config, tracking, stay_ahead, map, obstacles;
    } table[] = {
        {L2C_CONFIG_BASELINE, 0, 0, 0, 0},
        {L2C_CONFIG_TRACKING, 1, 0, 0, 0},
        {L2C_CONFIG_MAP, 1, 0, 1, 0},
        {L2C_CONFIG_STAY_BEHIND, 1, 0, 1, 1},
        {L2C_CONFIG_STAY_AHEAD, 1, 1, 1, 1},
        {L2C_CONFIG_STAY_AHEAD_NO_TRACKING, 0, 1, 1, 1},
    };
    for (size_t c = 0; c < sizeof table / sizeof table[0]; c++) {
        p.maneuver.configuration = table[c].config;
        CHECK(init_with(&g_ws2, &p));
        fill_sentinel(&g_out, sizeof g_out);
        CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out), L2C_OK);
        const l2c_maneuver *m = &g_out;
        const int nk = (int)m->knot_count;
        CHECK(m->valid == 1u && m->configuration == table[c].config);
        CHECK(m->has_references == 1u);
        CHECK(m->tracking == table[c].tracking);
        CHECK(m->stay_ahead == table[c].stay_ahead);
        if (table[c].map) {
            /* the band bounds the hard tubes within 3 m */
            CHECK_ALL(j, nk, m->tubes[0][L2C_TUBE_LEFT_HARD][j] <= 3.0 &&
                                 m->tubes[0][L2C_TUBE_RIGHT_HARD][j] >= -3.0);
        } else {
            /* "+-INFINITY when unconstrained" */
            CHECK_ALL(j, nk, m->tubes[0][L2C_TUBE_LEFT_HARD][j] == INFINITY &&
                                 m->tubes[0][L2C_TUBE_RIGHT_HARD][j] == -INFINITY &&
                                 soft_tube(m, 0, L2C_TUBE_LEFT_SOFT, j) == INFINITY &&
                                 soft_tube(m, 0, L2C_TUBE_RIGHT_SOFT, j) == -INFINITY);
            CHECK_ALL(j, nk, m->tube_source[0][0][j] == L2C_SOURCE_NONE &&
                                 m->tube_source[0][1][j] == L2C_SOURCE_NONE);
        }
        /* The car ahead bounds s_upper at t = 0 only when obstacles count. */
        if (table[c].obstacles) {
            CHECK(m->upper_source[0] == L2C_SOURCE_OBSTACLE + 0u);
            CHECK(m->s_upper[0] < length - 10.0);
        } else {
            CHECK(m->upper_source[0] == L2C_SOURCE_DOMAIN);
            CHECK_NEAR(m->s_upper[0], length, 1e-6);
        }
    }
}

/* ------------------------------------------------------------------------ */
/* 2b. Drivable band |y| < 3 from a raster                                  */
/* ------------------------------------------------------------------------ */

static void test_map_band(void)
{
    g_section = "map_band";
    l2c_params p = defaults();
    p.maneuver.configuration = L2C_CONFIG_MAP;
    CHECK(init_with(&g_ws, &p));
    straight_input(&g_in);
    band_map(3.0);
    attach_map(&g_in);

    /* The raster covers the whole baseline (x from -ext to its continued
     * end) and the lateral threshold beyond the band. */
    CHECK(MAP_X0 < -p.baseline.extension_behind - p.maneuver.lateral_threshold);
    CHECK(MAP_X0 + MAP_W * MAP_RES >
          straight_length(&p) - p.baseline.extension_behind + p.maneuver.lateral_threshold);
    CHECK(MAP_Y0 < -3.0 - MAP_RES && MAP_Y0 + MAP_H * MAP_RES > 3.0 + MAP_RES);

    fill_sentinel(&g_out, sizeof g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out), L2C_OK);
    const l2c_maneuver *m = &g_out;
    CHECK(m->valid == 1u && m->configuration == (uint32_t)L2C_CONFIG_MAP);
    CHECK(m->stay_ahead == 0u && m->tracking == 1u);
    const int nk = (int)m->knot_count;
    CHECK(nk == 117);

    const double lo = 3.0 - MAP_RES; /* within one cell inside the band edge */
    const double clearance = p.maneuver.soft_clearance;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        const double *lh = m->tubes[k][L2C_TUBE_LEFT_HARD];
        const double *rh = m->tubes[k][L2C_TUBE_RIGHT_HARD];
        if (k % 10 == 0) {
            /* never beyond the band, at any knot */
            CHECK_ALL(j, nk, lh[j] <= 3.0 && rh[j] >= -3.0);
            /* within one cell at the interior knots */
            CHECK_ALL(j, nk - 2, lh[j + 1] >= lo && rh[j + 1] <= -lo);
            /* the bounds the QP saw come from the map, within the band */
            CHECK_ALL(j, nk, m->tube_bound[k][0][j] <= 3.0 && m->tube_bound[k][0][j] >= lo);
            CHECK_ALL(j, nk, m->tube_bound[k][1][j] >= -3.0 && m->tube_bound[k][1][j] <= -lo);
            CHECK_ALL(j, nk, m->tube_source[k][0][j] == L2C_SOURCE_MAP &&
                                 m->tube_source[k][1][j] == L2C_SOURCE_MAP);
            /* the hard tubes respect their bounds; soft tubes keep the clearance */
            CHECK_ALL(j, nk, lh[j] <= m->tube_bound[k][0][j] + 1e-9 &&
                                 rh[j] >= m->tube_bound[k][1][j] - 1e-9);
            CHECK_ALL(j, nk, fabs(lh[j] - soft_tube(m, k, L2C_TUBE_LEFT_SOFT, j) - clearance) <= 1e-9 &&
                                 fabs(soft_tube(m, k, L2C_TUBE_RIGHT_SOFT, j) - rh[j] - clearance) <= 1e-9);
        }
        /* 5.5 m or more of drivable width: never narrow. */
        if (m->s_upper[k] < l2c_workspace_baseline(&g_ws)->length - 1e-6 || m->s_lower[k] != 0.0) {
            CHECK(!"a longitudinal bound appeared on a wide band");
            break;
        }
    }
    CHECK(m->stats.narrow_map_stations == 0u && m->stats.narrow_tube_knots == 0u);
    CHECK(m->stats.tube_qp_failures == 0u);
    CHECK(m->stats.considered == 0u); /* Map ignores obstacles (none anyway) */

    /* A band only 1 m wide at x in [60, 64) is narrower than min_tube_width
     * (2 m): it becomes an upper bound ahead of it (map or narrow tube), a
     * margin before the narrowing, from s = 60 + ext at the latest. */
    for (uint32_t j = 0; j < MAP_H; j++) {
        const double y_lo = MAP_Y0 + MAP_RES * (double)j;
        for (uint32_t i = 0; i < MAP_W; i++) {
            const double x_lo = MAP_X0 + MAP_RES * (double)i;
            if (x_lo >= 60.0 && x_lo < 64.0 && (y_lo < -0.5 || y_lo + MAP_RES > 0.5)) {
                g_cells[j * MAP_W + i] = 0;
            }
        }
    }
    CHECK(p.maneuver.min_tube_width > 1.0);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out), L2C_OK);
    const double narrow_s = 60.0 + p.baseline.extension_behind;
    CHECK(m->stats.narrow_map_stations > 0u);
    CHECK_ALL(k, L2C_TIME_POINTS,
              m->s_upper[k] <= narrow_s - p.maneuver.longitudinal_margin + MAP_RES &&
                  m->s_upper[k] > narrow_s - 10.0);
    CHECK_ALL(k, L2C_TIME_POINTS, m->upper_source[k] == L2C_SOURCE_MAP ||
                                      m->upper_source[k] == L2C_SOURCE_NARROW_TUBE);
    band_map(3.0); /* restore */
}

/* ------------------------------------------------------------------------ */
/* 2c. A parked car on the lane, StayBehind                                 */
/* ------------------------------------------------------------------------ */

static void test_parked_car(void)
{
    g_section = "parked_car";
    l2c_params p = defaults();
    p.maneuver.configuration = L2C_CONFIG_STAY_BEHIND;
    CHECK(init_with(&g_ws, &p));
    const double ext = p.baseline.extension_behind;
    const double margin = p.maneuver.longitudinal_margin;

    straight_input(&g_in);
    g_in.obstacle_count = 1;
    parked_car(&g_in_obs[0], 4711, 40.0, 0.0);
    /* the whole car is within the longitudinal threshold of the baseline */
    CHECK(1.9 / 2.0 < p.maneuver.longitudinal_threshold);

    fill_sentinel(&g_out, sizeof g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out), L2C_OK);
    const l2c_maneuver *m = &g_out;
    CHECK(m->valid == 1u && m->configuration == (uint32_t)L2C_CONFIG_STAY_BEHIND);
    CHECK(m->stay_ahead == 0u);

    /* Rear bumper of the car at x = 40 - 4.6 / 2, i.e. s = 37.7 + ext; the
     * front bumper must stay `margin` behind it at every step. */
    const double want = (40.0 - 2.3) + ext - margin;
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(m->s_upper[k] - want) <= 1e-6);
    CHECK_ALL(k, L2C_TIME_POINTS, m->upper_source[k] == L2C_SOURCE_OBSTACLE + 0u);
    CHECK_NEAR(m->s_upper[0], want, 1e-6);
    CHECK_NEAR(m->s_upper[L2C_HORIZON], want, 1e-6);
    /* nothing behind */
    CHECK_ALL(k, L2C_TIME_POINTS, m->s_lower[k] == 0.0 && m->lower_source[k] == L2C_SOURCE_DOMAIN);
    /* it is considered at every step, only longitudinally */
    CHECK(m->stats.considered == (uint32_t)L2C_TIME_POINTS);
    CHECK(m->stats.longitudinal_samples > 0u && m->stats.lateral_samples == 0u);
    CHECK(m->stats.crossed_bounds == 0u);

    /* The source names the obstacle's index in the input, not its id. */
    g_in.obstacle_count = 3;
    parked_car(&g_in_obs[0], 1, 40.0, 30.0); /* far to the left */
    parked_car(&g_in_obs[1], 2, 90.0, 0.0);  /* farther ahead  */
    parked_car(&g_in_obs[2], 3, 40.0, 0.0);  /* the one        */
    g_in_obs[2].class_ = L2C_CLASS_STATIC_OBJECT;
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out), L2C_OK);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(m->s_upper[k] - want) <= 1e-6);
    CHECK_ALL(k, L2C_TIME_POINTS, m->upper_source[k] == L2C_SOURCE_OBSTACLE + 2u);
    /* the far one is rejected (or ignored) at every step, never considered */
    CHECK(m->stats.rejected_far + m->stats.ignored_beyond_threshold ==
          (uint32_t)L2C_TIME_POINTS);
    CHECK(m->stats.considered == 2u * (uint32_t)L2C_TIME_POINTS);

    /* A hull absent at some steps (count 0) bounds only the others. */
    g_in.obstacle_count = 1;
    parked_car(&g_in_obs[0], 1, 40.0, 0.0);
    for (int k = 20; k < L2C_TIME_POINTS; k++) {
        g_in_obs[0].steps[k].count = 0;
    }
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out), L2C_OK);
    CHECK_ALL(k, 20, fabs(m->s_upper[k] - want) <= 1e-6 &&
                         m->upper_source[k] == L2C_SOURCE_OBSTACLE);
    CHECK_ALL(k, L2C_TIME_POINTS - 20,
              m->upper_source[k + 20] == L2C_SOURCE_DOMAIN &&
                  fabs(m->s_upper[k + 20] - straight_length(&p)) <= 1e-6);
    CHECK(m->stats.considered == 20u);
}

/* ------------------------------------------------------------------------ */
/* 3. Bad input: the documented L2C_ERR_*, output untouched                 */
/* ------------------------------------------------------------------------ */

/* Runs the extraction on g_in (a modified copy of g_good) and expects
 * `want` with g_out still sentinel-filled; also on a guarded output. */
static void expect_extract(l2c_status want, const char *what, int line)
{
    fill_sentinel(&g_gout, sizeof g_gout);
    check_status_impl(l2c_extract_maneuver(&g_ws, &g_in, &g_gout.m), want, what, __FILE__,
                      line);
    if (want >= L2C_ERR_NULL_POINTER) {
        check_impl(holds_sentinel(&g_gout, sizeof g_gout), "output untouched after error",
                   __FILE__, line);
    } else {
        check_impl(g_gout.m.valid == 1u && holds_sentinel(g_gout.guard, sizeof g_gout.guard),
                   "valid output, guard untouched", __FILE__, line);
    }
}

#define EXPECT_EXTRACT(want) expect_extract((want), "extract -> " #want, __LINE__)
/* Restores g_in from g_good, applies `stmt`, runs the extraction. */
#define BAD_CASE(stmt, want)                                               \
    do {                                                                   \
        memcpy(&g_in, &g_good, sizeof g_in);                               \
        memcpy(g_in_obs, g_good_obs, sizeof g_in_obs);                     \
        g_in.obstacles = g_in_obs;                                         \
        stmt;                                                              \
        expect_extract((want), #stmt " -> " #want, __LINE__);              \
    } while (0)

static void test_bad_input(void)
{
    g_section = "bad_input";
    const l2c_params p = defaults();
    CHECK(init_with(&g_ws, &p));

    straight_input(&g_good);
    band_map(3.0);
    attach_map(&g_good);
    g_good.obstacle_count = 2;
    parked_car(&g_good_obs[0], 10, 40.0, 0.0);
    parked_car(&g_good_obs[1], 11, 70.0, 2.5);

    /* The good input works, and gives the reference result. */
    BAD_CASE((void)0, L2C_OK);
    fill_sentinel(&g_ref, sizeof g_ref);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_good, &g_ref), L2C_OK);

    /* NULL pointers. */
    fill_sentinel(&g_out, sizeof g_out);
    memcpy(&g_ws_copy, &g_ws, sizeof g_ws);
    CHECK_STATUS(l2c_extract_maneuver(NULL, &g_good, &g_out), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(&g_out, sizeof g_out));
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, NULL, &g_out), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(&g_out, sizeof g_out));
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_good, NULL), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_extract_maneuver(NULL, NULL, NULL), L2C_ERR_NULL_POINTER);
    CHECK(memcmp(&g_ws_copy, &g_ws, sizeof g_ws) == 0); /* nothing was done */

    /* Obstacles: non-finite or huge hull points, counts, classes. */
    BAD_CASE(g_in_obs[0].steps[5].points[2][1] = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in_obs[1].steps[L2C_HORIZON].points[0][0] = INFINITY,
             L2C_ERR_NON_FINITE);
    BAD_CASE(g_in_obs[1].steps[0].points[3][0] = -INFINITY,
             L2C_ERR_NON_FINITE);
    BAD_CASE(g_in_obs[0].steps[7].points[1][0] = 2.0 * L2C_MAX_ABS_COORDINATE,
             L2C_ERR_OUT_OF_RANGE);
    BAD_CASE(g_in.obstacle_count = L2C_MAX_OBSTACLES + 1, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.obstacle_count = UINT32_MAX, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in_obs[1].steps[3].count = L2C_MAX_HULL_POINTS + 1,
             L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in_obs[0].steps[0].count = UINT32_MAX,
             L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in_obs[0].class_ = 99, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in_obs[1].class_ = L2C_CLASS_STATIC_OBJECT + 1,
             L2C_ERR_INVALID_ARGUMENT);
    /* ... entries past a count are ignored */
    BAD_CASE(g_in_obs[0].steps[5].points[L2C_MAX_HULL_POINTS - 1][0] = NAN,
             L2C_OK);
    BAD_CASE(g_in_obs[2].steps[0].points[0][0] = NAN;
             g_in_obs[2].steps[0].count = 99;
             g_in_obs[2].class_ = 99, L2C_OK);
    BAD_CASE(g_in_obs[0].steps[5].count = L2C_MAX_HULL_POINTS, L2C_OK);
    BAD_CASE(g_in.obstacle_count = L2C_MAX_OBSTACLES, L2C_OK); /* the rest are empty */

    /* Map: sizes, NULL cells, resolution, origin. */
    BAD_CASE(g_in.map.width = 0, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.height = 0, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.width = 0; g_in.map.height = 0, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.cells = NULL; g_in.map.width = 5; g_in.map.height = 0,
             L2C_ERR_NULL_POINTER);
    BAD_CASE(g_in.map.cells = NULL; g_in.map.width = 0; g_in.map.height = 5,
             L2C_ERR_NULL_POINTER);
    BAD_CASE(g_in.map.cells = NULL, L2C_ERR_NULL_POINTER);
    BAD_CASE(g_in.map.resolution = 0.0, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.resolution = -1.0, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.resolution = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.map.resolution = INFINITY, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.map.origin_x = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.map.origin_y = -INFINITY, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.map.origin_x = 2.0 * L2C_MAX_ABS_COORDINATE, L2C_ERR_OUT_OF_RANGE);
    /* ... "no map" is NULL cells with width = height = 0, whatever the rest */
    BAD_CASE(g_in.map.cells = NULL; g_in.map.width = 0; g_in.map.height = 0;
             g_in.map.cells_len = 0; g_in.map.resolution = NAN, L2C_OK);
    BAD_CASE(g_in.map.cells = NULL; g_in.map.width = 0; g_in.map.height = 0,
             L2C_ERR_NULL_POINTER); /* cells_len still nonzero */
    /* Issue 16: the buffer length is checked (one byte short is refused,
       a longer buffer is fine), and a resolution for which no ray can be
       cast is refused at validation instead of disabling the map. */
    BAD_CASE(g_in.map.cells_len = (size_t)MAP_W * MAP_H - 1, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.cells_len = 0, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.width = MAP_W + 1, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.map.height = MAP_H - 1, L2C_OK);
    BAD_CASE(g_in.map.resolution = 4.94e-324, L2C_ERR_OUT_OF_RANGE);
    BAD_CASE(g_in.map.resolution = 9.88e-324, L2C_ERR_OUT_OF_RANGE);
    BAD_CASE(g_in.map.resolution = 0.999 * L2C_MIN_RASTER_RESOLUTION, L2C_ERR_OUT_OF_RANGE);

    /* Ego. */
    BAD_CASE(g_in.ego.v = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.ego.x = INFINITY, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.ego.heading = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.ego.a = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.ego.steer = -INFINITY, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.ego.y = 2.0 * L2C_MAX_ABS_COORDINATE, L2C_ERR_OUT_OF_RANGE);
    BAD_CASE(g_in.ego.v = -1.0, L2C_ERR_OUT_OF_RANGE); /* ">= 0" */

    /* Speed limit, in [0, 100]. */
    BAD_CASE(g_in.speed_limit = -1.0, L2C_ERR_OUT_OF_RANGE);
    BAD_CASE(g_in.speed_limit = 100.5, L2C_ERR_OUT_OF_RANGE);
    BAD_CASE(g_in.speed_limit = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.speed_limit = INFINITY, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.speed_limit = 0.0, L2C_OK);
    BAD_CASE(g_in.speed_limit = 100.0, L2C_OK);

    /* Sketch (the errors of l2c_fit_baseline). */
    BAD_CASE(g_in.sketch.count = 0, L2C_ERR_EMPTY_SKETCH);
    /* An input error in the sketch keeps the workspace's previous (valid)
     * baseline, as documented for l2c_extract_maneuver. */
    KNOWN_DEFECT(l2c_workspace_baseline(&g_ws)->valid == 1u,
                 "a sketch input error keeps the previous baseline");
    BAD_CASE(g_in.sketch.count = L2C_MAX_WAYPOINTS + 1, L2C_ERR_TOO_MANY_WAYPOINTS);
    BAD_CASE(g_in.sketch.has_timestamps = 2, L2C_ERR_INVALID_ARGUMENT);
    BAD_CASE(g_in.sketch.points[10].t = g_in.sketch.points[9].t, L2C_ERR_UNSORTED_TIMESTAMPS);
    BAD_CASE(g_in.sketch.points[20].y = NAN, L2C_ERR_NON_FINITE);
    BAD_CASE(g_in.sketch.points[0].x = -2.0 * L2C_MAX_ABS_COORDINATE, L2C_ERR_OUT_OF_RANGE);

    /* After all these failures the workspace still gives the reference. */
    fill_sentinel(&g_out, sizeof g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_good, &g_out), L2C_OK);
    CHECK(memcmp(&g_out, &g_ref, sizeof g_out) == 0);

    /* A stationary sketch is not an error: a valid maneuver that stops. */
    memcpy(&g_in, &g_good, sizeof g_in);
    g_in.obstacle_count = 0;
    g_in.sketch.count = 5;
    for (uint32_t k = 0; k < 5; k++) {
        g_in.sketch.points[k].x = 0.0;
        g_in.sketch.points[k].y = 0.0;
    }
    EXPECT_EXTRACT(L2C_STATIONARY_SKETCH);
    CHECK(g_gout.m.has_references == 1u);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(g_gout.m.v_ref[k]) <= 1e-9);
    CHECK_ALL(k, L2C_TIME_POINTS, fabs(g_gout.m.s_ref[k] - g_gout.m.ego.s) <= 1e-6);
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
    parked_car(&g_in_obs[0], 1, 40.0, 0.0);
    parked_car(&g_in_obs[1], 2, 60.0, 3.5);
    /* a moving one, too, so that the steps differ */
    g_in.obstacle_count = 3;
    g_in_obs[2].id = 3;
    g_in_obs[2].class_ = L2C_CLASS_CYCLIST;
    for (int k = 0; k < L2C_TIME_POINTS; k++) {
        rect_hull(&g_in_obs[2].steps[k], 20.0 + 5.0 * k * p.maneuver.dt, -2.0,
                  0.1, 1.8, 0.6);
    }

    /* Same input twice, same workspace: identical bytes. */
    CHECK(init_with(&g_ws, &p));
    fill_sentinel(&g_out, sizeof g_out);
    fill_sentinel(&g_out2, sizeof g_out2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out), L2C_OK);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out2), L2C_OK);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);
    CHECK(g_out.stats.considered > 0u); /* the obstacles did something */

    /* A second workspace, initialised over garbage: identical bytes. */
    memset(&g_ws2, 0xAB, sizeof g_ws2);
    CHECK(init_with(&g_ws2, &p));
    fill_sentinel(&g_out2, sizeof g_out2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out2), L2C_OK);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);

    /* Other inputs in between leave no trace (warm starts are per call). */
    memcpy(&g_in_copy, &g_in, sizeof g_in);
    memcpy(g_obs_copy, g_in_obs, sizeof g_in_obs);
    g_in_copy.obstacles = g_obs_copy; /* the copy's own predictions */
    straight_input(&g_in);
    g_in.ego.y = 0.7;
    g_in.obstacle_count = 1;
    parked_car(&g_in_obs[0], 9, 15.0, -1.0);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out2), L2C_OK);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) != 0);
    fill_sentinel(&g_out2, sizeof g_out2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in_copy, &g_out2), L2C_OK);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);

    /* A copy of the input and its predictions (other addresses) gives the
     * same result. */
    memcpy(&g_in, &g_in_copy, sizeof g_in);
    fill_sentinel(&g_out2, sizeof g_out2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &g_in, &g_out2), L2C_OK);
    CHECK(memcmp(&g_out, &g_out2, sizeof g_out) == 0);

    /* Every field is written: outputs pre-filled with different bytes agree
     * field by field (padding excluded), in every configuration. */
    for (uint32_t c = L2C_CONFIG_BASELINE; c <= L2C_CONFIG_STAY_AHEAD_NO_TRACKING; c++) {
        l2c_params pc = p;
        pc.maneuver.configuration = c;
        CHECK(init_with(&g_ws2, &pc));
        memset(&g_out, 0x00, sizeof g_out);
        memset(&g_out2, 0xFF, sizeof g_out2);
        CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out), L2C_OK);
        CHECK_STATUS(l2c_extract_maneuver(&g_ws2, &g_in, &g_out2), L2C_OK);
        const char *diff = first_different_field(&g_out, &g_out2, NULL);
        if (c == L2C_CONFIG_BASELINE || c == L2C_CONFIG_TRACKING) {
            /* without tubes to fit, tube_bound is never written */
            KNOWN_DEFECT(diff == NULL, "Baseline/Tracking: l2c_maneuver.tube_bound keeps the "
                                       "caller's previous bytes");
            CHECK(first_different_field(&g_out, &g_out2, "tube_bound") == NULL);
        } else {
            if (diff != NULL) {
                printf("  (configuration %u: field %s depends on the previous contents)\n",
                       (unsigned)c, diff);
            }
            CHECK(diff == NULL);
        }
    }
}

int main(void)
{
    if (!test_abi_probe()) {
        printf("%u passed, %u failed\n", g_passed, g_failed);
        return 1;
    }
    test_init();
    test_straight_free();
    test_configurations();
    test_map_band();
    test_parked_car();
    test_bad_input();
    test_determinism();

    printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
