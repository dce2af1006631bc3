// C++17 tests of the workspace and maneuver part of the lab2car C ABI
// (include/lab2car.h): l2c_init and l2c_extract_maneuver, used from C++.
//
// Compile-time checks pin the new capacities, source codes, tube indices,
// enum values and array extents; run-time checks use hand-checkable inputs
// (a straight trajectory, a raster with a drivable band, parked cars) whose
// expectations are computed here from the header's documentation and the
// parameters. Outputs of failing calls are pre-filled with a sentinel byte
// pattern that must survive.
//
// The objects are large (l2c_maneuver ~300 KB, l2c_input ~180 KB,
// l2c_workspace ~90 KB): heap (std::unique_ptr) or static storage only.
//
// Output: one line per failed check, then "N passed, M failed"; the exit
// status is non-zero when any check failed.

#include "lab2car.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <string_view>
#include <type_traits>

// ---------------------------------------------------------------------------
// Compile-time contract
// ---------------------------------------------------------------------------

// Capacities of the maneuver part, as documented in the header.
static_assert(L2C_HORIZON == 40);
static_assert(L2C_TIME_POINTS == L2C_HORIZON + 1);
static_assert(L2C_MAX_OBSTACLES == 64);
static_assert(L2C_MAX_HULL_POINTS == 8);
static_assert(L2C_MAX_TUBE_KNOTS == 128);
static_assert(L2C_MAX_RAY_SAMPLES == 1024);
static_assert(L2C_MAX_OBSTACLE_SAMPLES == 256);
static_assert(L2C_WORKSPACE_SIZE == 512 * 1024 && L2C_ABI_VERSION == 4);

// Source codes and tube indices.
static_assert(L2C_SOURCE_NONE == 0 && L2C_SOURCE_MAP == 1 && L2C_SOURCE_DOMAIN == 2 &&
              L2C_SOURCE_NARROW_TUBE == 3 && L2C_SOURCE_OBSTACLE == 100);
static_assert(L2C_SOURCE_OBSTACLE + L2C_MAX_OBSTACLES - 1 > L2C_SOURCE_NARROW_TUBE);
static_assert(L2C_TUBE_LEFT_HARD == 0 && L2C_TUBE_RIGHT_HARD == 1 && L2C_TUBE_LEFT_SOFT == 2 &&
              L2C_TUBE_RIGHT_SOFT == 3);

// Enums: fixed uint32_t underlying type in C++, documented values.
static_assert(std::is_same_v<std::underlying_type_t<l2c_configuration>, std::uint32_t>);
static_assert(std::is_same_v<std::underlying_type_t<l2c_obstacle_class>, std::uint32_t>);
static_assert(L2C_CONFIG_BASELINE == 0 && L2C_CONFIG_TRACKING == 1 && L2C_CONFIG_MAP == 2 &&
              L2C_CONFIG_STAY_BEHIND == 3 && L2C_CONFIG_STAY_AHEAD == 4 &&
              L2C_CONFIG_STAY_AHEAD_NO_TRACKING == 5);
static_assert(L2C_CLASS_VEHICLE == 0 && L2C_CLASS_PEDESTRIAN == 1 && L2C_CLASS_CYCLIST == 2 &&
              L2C_CLASS_STATIC_OBJECT == 3);
static_assert(L2C_ERR_OUT_OF_RANGE == 110 && L2C_ERR_NOT_INITIALISED == 111);

// Array extents follow the capacities.
static_assert(std::extent_v<decltype(l2c_hull_step::points)> == L2C_MAX_HULL_POINTS);
static_assert(std::extent_v<decltype(l2c_hull_step::points), 1> == 2);
static_assert(std::extent_v<decltype(l2c_obstacle::steps)> == L2C_TIME_POINTS);
static_assert(std::extent_v<decltype(l2c_maneuver::s_ref)> == L2C_TIME_POINTS);
static_assert(std::extent_v<decltype(l2c_maneuver::upper_source)> == L2C_TIME_POINTS);
static_assert(std::extent_v<decltype(l2c_maneuver::tubes)> == L2C_TIME_POINTS);
static_assert(std::extent_v<decltype(l2c_maneuver::tubes), 1> == 2); // hard tubes only
static_assert(std::extent_v<decltype(l2c_maneuver::tubes), 2> == L2C_MAX_TUBE_KNOTS);
static_assert(std::extent_v<decltype(l2c_maneuver::tube_bound), 1> == 2);
static_assert(std::extent_v<decltype(l2c_maneuver::tube_source), 2> == L2C_MAX_TUBE_KNOTS);
static_assert(std::is_same_v<decltype(l2c_maneuver::tube_source[0][0][0]), std::uint16_t &>);
static_assert(L2C_SOURCE_OBSTACLE + L2C_MAX_OBSTACLES < 65536, "source codes fit tube_source");
static_assert(std::is_same_v<decltype(l2c_maneuver::soft_clearance), l2c_real>);
static_assert(std::is_same_v<decltype(l2c_map_input::cells), const std::uint8_t *>);
static_assert(std::is_same_v<decltype(l2c_maneuver_params::configuration), std::uint32_t>);

// Plain old data: memset/memcpy-able, static storage.
template <class... T>
constexpr bool all_pod = (... && (std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T>));
static_assert(all_pod<l2c_workspace, l2c_input, l2c_maneuver, l2c_ego_state, l2c_hull_step,
                      l2c_obstacle, l2c_map_input, l2c_maneuver_stats,
                      l2c_maneuver_params>);
static_assert(sizeof(l2c_workspace) == L2C_WORKSPACE_SIZE && alignof(l2c_workspace) >= 8);

// Function signatures as seen from C++.
// l2c_init is a macro over l2c_init_versioned (ABI version and struct sizes).
static_assert(std::is_same_v<decltype(l2c_init(static_cast<l2c_workspace *>(nullptr), static_cast<const l2c_params *>(nullptr))), l2c_status>);
static_assert(std::is_same_v<decltype(&l2c_init_versioned),
                             l2c_status (*)(l2c_workspace *, const l2c_params *, std::uint32_t, std::size_t,
                                            std::size_t, std::size_t, std::size_t, std::size_t, std::size_t,
                                            std::size_t, std::size_t)>);
static_assert(std::is_same_v<decltype(&l2c_extract_maneuver),
                             l2c_status (*)(l2c_workspace *, const l2c_input *, l2c_maneuver *)>);

namespace {

// ---------------------------------------------------------------------------
// Check machinery (as in test_ffi.cpp)
// ---------------------------------------------------------------------------

unsigned g_passed = 0;
unsigned g_failed = 0;
std::string_view g_section;

void record(bool ok, std::string_view what, int line)
{
    if (ok) {
        ++g_passed;
        return;
    }
    ++g_failed;
    std::printf("FAIL [%.*s] test_maneuver.cpp:%d: %.*s\n", static_cast<int>(g_section.size()),
                g_section.data(), line, static_cast<int>(what.size()), what.data());
}

void record_status(l2c_status got, l2c_status want, std::string_view what, int line)
{
    if (got == want) {
        ++g_passed;
        return;
    }
    ++g_failed;
    std::printf("FAIL [%.*s] test_maneuver.cpp:%d: %.*s returned %u (%s), expected %u (%s)\n",
                static_cast<int>(g_section.size()), g_section.data(), line,
                static_cast<int>(what.size()), what.data(), static_cast<unsigned>(got),
                l2c_status_str(got), static_cast<unsigned>(want), l2c_status_str(want));
}

void record_near(double got, double want, double tol, std::string_view what, int line)
{
    if (std::fabs(got - want) <= tol) {  // false for NaN
        ++g_passed;
        return;
    }
    ++g_failed;
    std::printf("FAIL [%.*s] test_maneuver.cpp:%d: %.*s = %.17g, expected %.17g (tol %.3g)\n",
                static_cast<int>(g_section.size()), g_section.data(), line,
                static_cast<int>(what.size()), what.data(), got, want, tol);
}

// One check for a whole index range: reports the first failing index.
void record_all(int n, const std::function<bool(int)> &pred, std::string_view what, int line)
{
    for (int i = 0; i < n; ++i) {
        if (!pred(i)) {
            ++g_failed;
            std::printf("FAIL [%.*s] test_maneuver.cpp:%d: for all i < %d: %.*s (first failure "
                        "at %d)\n",
                        static_cast<int>(g_section.size()), g_section.data(), line, n,
                        static_cast<int>(what.size()), what.data(), i);
            return;
        }
    }
    ++g_passed;
}

#define CHECK(cond) record(static_cast<bool>(cond), #cond, __LINE__)
#define CHECK_STATUS(call, want) record_status((call), (want), #call, __LINE__)
#define CHECK_NEAR(got, want, tol) record_near((got), (want), (tol), #got, __LINE__)
// CHECK_ALL(n, [&](int i) { return ...; })
#define CHECK_ALL(n, ...) record_all(static_cast<int>(n), __VA_ARGS__, #__VA_ARGS__, __LINE__)

// Checks of defects that were found and fixed (regression checks): ordinary
// checks; -DL2C_KNOWN_DEFECTS_AS_NOTES turns them into NOTE lines.
void known_defect(bool ok, std::string_view text, int line)
{
#ifndef L2C_KNOWN_DEFECTS_AS_NOTES
    record(ok, text, line);
#else
    if (!ok) {
        std::printf("NOTE [%.*s] test_maneuver.cpp:%d: known defect still present: %.*s\n",
                    static_cast<int>(g_section.size()), g_section.data(), line,
                    static_cast<int>(text.size()), text.data());
    }
#endif
}
#define KNOWN_DEFECT(cond, text) known_defect(static_cast<bool>(cond), text, __LINE__)

// ---------------------------------------------------------------------------
// Sentinels and helpers
// ---------------------------------------------------------------------------

constexpr unsigned char kSentinel = 0x5A;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <class T>
void fill_bytes(T &obj, unsigned char byte)
{
    static_assert(std::is_trivially_copyable_v<T>);
    std::memset(static_cast<void *>(&obj), byte, sizeof obj);
}

template <class T>
void fill_sentinel(T &obj)
{
    fill_bytes(obj, kSentinel);
}

template <class T>
bool holds_sentinel(const T &obj)
{
    const auto *bytes = reinterpret_cast<const unsigned char *>(&obj);
    return std::all_of(bytes, bytes + sizeof obj, [](unsigned char b) { return b == kSentinel; });
}

template <class T>
bool same_bytes(const T &a, const T &b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// The workspace is opaque: what l2c_init stored is read back through the API.
l2c_params ws_params(const l2c_workspace *ws)
{
    l2c_params q{};
    (void)l2c_get_params(ws, &q);
    return q;
}

bool is_initialised(const l2c_workspace *ws)
{
    l2c_params q{};
    return l2c_get_params(ws, &q) == L2C_OK;
}

bool ws_params_are(const l2c_workspace *ws, const l2c_params &p)
{
    return same_bytes(ws_params(ws), p);
}

// Field-wise comparison of two maneuvers (padding bytes excluded).
template <class M>
bool same_field(const l2c_maneuver &a, const l2c_maneuver &b, M l2c_maneuver::*f)
{
    return std::memcmp(&(a.*f), &(b.*f), sizeof(a.*f)) == 0;
}

// The first field (other than tube_bound when `skip_tube_bound`) in which a
// and b differ, or nullptr.
const char *first_different_field(const l2c_maneuver &a, const l2c_maneuver &b,
                                  bool skip_tube_bound = false)
{
    using M = l2c_maneuver;
#define L2C_FIELD(f) \
    if (!same_field(a, b, &M::f)) return #f
    L2C_FIELD(valid);
    L2C_FIELD(configuration);
    L2C_FIELD(stay_ahead);
    L2C_FIELD(dt);
    if (a.ego.p != b.ego.p || a.ego.s != b.ego.s || a.ego.n != b.ego.n || a.ego.domain != b.ego.domain) {
        return "ego";
    }
    L2C_FIELD(ego_heading_error);
    L2C_FIELD(speed_limit);
    L2C_FIELD(has_references);
    L2C_FIELD(tracking);
    L2C_FIELD(s_ref);
    L2C_FIELD(v_ref);
    L2C_FIELD(a_ref);
    L2C_FIELD(s_lower);
    L2C_FIELD(s_upper);
    L2C_FIELD(lower_source);
    L2C_FIELD(upper_source);
    L2C_FIELD(knot_count);
    L2C_FIELD(knot_spacing);
    L2C_FIELD(soft_clearance);
    L2C_FIELD(tubes);
    if (!skip_tube_bound) {
        L2C_FIELD(tube_bound);
    }
    L2C_FIELD(tube_source);
    L2C_FIELD(stats);
#undef L2C_FIELD
    return nullptr;
}

l2c_params default_params()
{
    l2c_params p;
    fill_sentinel(p);
    l2c_params_default(&p);
    return p;
}

l2c_params params_with(l2c_configuration config)
{
    l2c_params p = default_params();
    p.maneuver.configuration = config;
    return p;
}

// A rectangle (length along `heading`) as a counter-clockwise 4-point hull.
struct Rect {
    double cx, cy, heading, length, width;
};

void set_hull(l2c_hull_step &h, const Rect &r)
{
    const double c = std::cos(r.heading), s = std::sin(r.heading);
    const double hl = 0.5 * r.length, hw = 0.5 * r.width;
    constexpr std::array<std::array<double, 2>, 4> unit{{{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}};
    h = l2c_hull_step{};
    h.count = 4;
    for (std::size_t i = 0; i < unit.size(); ++i) {
        const double lx = unit[i][0] * hl, ly = unit[i][1] * hw;
        h.points[i][0] = r.cx + c * lx - s * ly;
        h.points[i][1] = r.cy + s * lx + c * ly;
    }
}

// A static obstacle: the same rectangle at every time step.
void set_parked(l2c_obstacle &ob, std::uint32_t id, const Rect &r,
                l2c_obstacle_class cls = L2C_CLASS_VEHICLE)
{
    ob.id = id;
    ob.class_ = cls;
    for (l2c_hull_step &h : ob.steps) {
        set_hull(h, r);
    }
}

constexpr Rect car_at(double x, double y) { return Rect{x, y, 0.0, 4.6, 1.9}; }

// Value-initialised (zeroed) inputs on the heap; they live until exit.
const auto g_in = std::make_unique<l2c_input>();
const auto g_good = std::make_unique<l2c_input>();
// The obstacle predictions g_in and g_good point to (caller memory).
using Predictions = std::array<l2c_obstacle, L2C_MAX_OBSTACLES>;
const auto g_in_obs = std::make_unique<Predictions>();
const auto g_good_obs = std::make_unique<Predictions>();

// Straight trajectory along +x: waypoints every 2 m, x = 0..100, 10 m/s;
// ego at the origin, heading 0, v = 10. No obstacles, no map.
void straight_input(l2c_input &in)
{
    in = l2c_input{};
    in.ego = l2c_ego_state{0.0, 0.0, 0.0, 10.0, 0.0, 0.0};
    in.speed_limit = 15.0;
    in.sketch.count = 51;
    in.sketch.has_timestamps = 1;
    for (std::uint32_t k = 0; k < in.sketch.count; ++k) {
        in.sketch.points[k] = l2c_waypoint{2.0 * k, 0.0, 0.2 * k};
    }
    in.map = l2c_map_input{nullptr, 0, 0, 0, 0.0, 0.0, 0.0};
    // The predictions live beside the input, in the caller's memory.
    Predictions &obs = &in == g_good.get() ? *g_good_obs : *g_in_obs;
    obs.fill(l2c_obstacle{});
    in.obstacles = obs.data();
    in.obstacle_count = 0;
}

// straight_input's baseline length: from x = -extension_behind to x = 100
// continued by the horizon's reach from 10 m/s (at accel_max up to the
// 15 m/s limit, then 15 m/s until t = 8 s) plus the front bumper and 1 m,
// less the 100 m of sketch ahead of the ego; the domain rounded up to
// whole control-point spacings (N - 4 units of dist_max on a straight line).
double straight_length(const l2c_params &p)
{
    const double t_acc = (15.0 - 10.0) / p.mpc.accel_max;
    const double reach = 10.0 * t_acc + 0.5 * p.mpc.accel_max * t_acc * t_acc +
                         15.0 * (L2C_HORIZON * p.maneuver.dt - t_acc);
    const double end = reach + p.vehicle.front_length + 1.0 - 100.0;
    const double fit = p.baseline.extension_behind + 100.0 + end;
    return p.baseline.dist_max * std::ceil(fit / p.baseline.dist_max);
}

// Raster: x in [-10, 130), y in [-8, 8), 0.25 m cells; drivable band.
struct Raster {
    static constexpr double kRes = 0.25, kX0 = -10.0, kY0 = -8.0;
    static constexpr std::uint32_t kW = 560, kH = 64;
    std::array<std::uint8_t, kW * kH> cells{};

    void band(double half_width)
    {
        for (std::uint32_t j = 0; j < kH; ++j) {
            const double y_lo = kY0 + kRes * j, y_hi = y_lo + kRes;
            const std::uint8_t drivable = (y_lo >= -half_width && y_hi <= half_width) ? 1 : 0;
            std::fill_n(cells.begin() + j * kW, kW, drivable);
        }
    }
    l2c_map_input view() const { return l2c_map_input{cells.data(), cells.size(), kW, kH, kRes, kX0, kY0}; }
};

// ---------------------------------------------------------------------------
// Objects: static workspaces, heap inputs and outputs
// ---------------------------------------------------------------------------

struct GuardedWorkspace {
    l2c_workspace ws;
    std::array<unsigned char, 4096> guard;
};
struct GuardedManeuver {
    l2c_maneuver m;
    std::array<unsigned char, 4096> guard;
};

static GuardedWorkspace g_gws;
static l2c_workspace g_ws;
static l2c_workspace g_ws2;
static l2c_workspace g_ws_copy;
static Raster g_raster;

// Value-initialised (zeroed) on the heap; they live until exit.
const auto g_out = std::make_unique<l2c_maneuver>();
const auto g_out2 = std::make_unique<l2c_maneuver>();
const auto g_ref = std::make_unique<l2c_maneuver>();
const auto g_gout = std::make_unique<GuardedManeuver>();

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

// A library whose structs differ from the header writes outside the
// caller's objects; it is not ASan-instrumented, so probe with guards.
bool test_abi_probe()
{
    g_section = "abi_probe";
    const unsigned failed_before = g_failed;
    const l2c_params p = default_params();
    fill_sentinel(g_gws);
    CHECK_STATUS(l2c_init(&g_gws.ws, &p), L2C_OK);
    CHECK(holds_sentinel(g_gws.guard));
    CHECK(is_initialised(&g_gws.ws));
    CHECK(ws_params_are(&g_gws.ws, p));

    straight_input(*g_in);
    fill_sentinel(*g_gout);
    CHECK_STATUS(l2c_extract_maneuver(&g_gws.ws, g_in.get(), &g_gout->m), L2C_OK);
    CHECK(holds_sentinel(g_gws.guard));
    CHECK(holds_sentinel(g_gout->guard));
    const l2c_maneuver &m = g_gout->m;
    CHECK(m.valid == 1 && m.configuration == L2C_CONFIG_STAY_AHEAD && m.dt == p.maneuver.dt);
    CHECK(m.speed_limit == g_in->speed_limit);
    CHECK(m.knot_count >= 2 && m.knot_count <= L2C_MAX_TUBE_KNOTS);
    CHECK(m.stats.tube_qp_failures == 0 && m.stats.crossed_bounds == 0);
    if (g_failed != failed_before) {
        std::printf("FATAL: include/lab2car.h and liblab2car.a disagree on the layout of "
                    "l2c_workspace / l2c_maneuver; stopping before memory is corrupted.\n");
        return false;
    }
    return true;
}

void test_init()
{
    g_section = "init";
    const l2c_params def = default_params();
    CHECK_STATUS(l2c_init(&g_ws, &def), L2C_OK);
    CHECK(is_initialised(&g_ws) && ws_params_are(&g_ws, def));

    CHECK_STATUS(l2c_init(nullptr, &def), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_init(nullptr, nullptr), L2C_ERR_NULL_POINTER);
    fill_sentinel(g_gws);
    CHECK_STATUS(l2c_init(&g_gws.ws, nullptr), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(g_gws));

    struct Case {
        void (*mutate)(l2c_params &);
        l2c_status want;
    };
    const Case cases[] = {
        {[](l2c_params &p) { p.maneuver.dt = 0.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.dt = std::nextafter(0.01, 0.0); }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.dt = -kInf; }, L2C_ERR_NON_FINITE},
        {[](l2c_params &p) { p.maneuver.configuration = 9; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.configuration = L2C_CONFIG_STAY_AHEAD_NO_TRACKING + 1; },
         L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.lateral_threshold = kNaN; }, L2C_ERR_NON_FINITE},
        {[](l2c_params &p) { p.maneuver.lateral_threshold = 50.5; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.longitudinal_threshold = -0.1; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.min_tube_width = 20.5; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.longitudinal_margin = kNaN; }, L2C_ERR_NON_FINITE},
        {[](l2c_params &p) { p.maneuver.tube_smoothing = 1e5; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.soft_clearance = 5.5; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.ray_spacing = 0.01; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.hull_spacing = 3.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.maneuver.tube_qp_max_iterations = 0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.c_reg = 0.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.vehicle.front_length = kInf; }, L2C_ERR_NON_FINITE},
    };
    for (const Case &c : cases) {
        l2c_params p = def;
        c.mutate(p);
        const l2c_params before = p;
        fill_sentinel(g_gws);
        CHECK_STATUS(l2c_init(&g_gws.ws, &p), c.want);
        CHECK(holds_sentinel(g_gws));
        g_ws_copy = g_ws;
        CHECK_STATUS(l2c_init(&g_ws, &p), c.want);
        CHECK(same_bytes(g_ws_copy, g_ws));
        CHECK(same_bytes(before, p));  // const
    }
    // Documented boundaries.
    const Case ok_cases[] = {
        {[](l2c_params &p) { p.maneuver.dt = 0.01; }, L2C_OK},
        {[](l2c_params &p) { p.maneuver.dt = 1.0; }, L2C_OK},
        {[](l2c_params &p) { p.maneuver.lateral_threshold = 0.5; p.maneuver.longitudinal_threshold = 0.5; },
         L2C_OK},
        {[](l2c_params &p) { p.maneuver.tube_qp_max_iterations = 1000; }, L2C_OK},
        {[](l2c_params &p) { p.maneuver.configuration = L2C_CONFIG_BASELINE; }, L2C_OK},
        {[](l2c_params &p) { p.maneuver.configuration = L2C_CONFIG_STAY_AHEAD_NO_TRACKING; }, L2C_OK},
    };
    for (const Case &c : ok_cases) {
        l2c_params p = def;
        c.mutate(p);
        CHECK_STATUS(l2c_init(&g_ws2, &p), c.want);
        CHECK(ws_params_are(&g_ws2, p));
    }

    // Garbage-filled memory initialises.
    std::memset(static_cast<void *>(&g_gws), 0xAB, sizeof g_gws);
    CHECK_STATUS(l2c_init(&g_gws.ws, &def), L2C_OK);
    CHECK(is_initialised(&g_gws.ws) && ws_params_are(&g_gws.ws, def));
    CHECK(std::all_of(g_gws.guard.begin(), g_gws.guard.end(), [](unsigned char b) { return b == 0xAB; }));

    // Never initialised: all-zero, sentinel, failed init.
    straight_input(*g_in);
    static l2c_workspace zeroed{};
    fill_sentinel(*g_out);
    CHECK_STATUS(l2c_extract_maneuver(&zeroed, g_in.get(), g_out.get()), L2C_ERR_NOT_INITIALISED);
    CHECK(holds_sentinel(*g_out));
    fill_sentinel(g_ws2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, g_in.get(), g_out.get()), L2C_ERR_NOT_INITIALISED);
    CHECK(holds_sentinel(*g_out));
    g_ws2 = l2c_workspace{};
    l2c_params bad = def;
    bad.maneuver.configuration = 9;
    CHECK_STATUS(l2c_init(&g_ws2, &bad), L2C_ERR_INVALID_PARAMS);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, g_in.get(), g_out.get()), L2C_ERR_NOT_INITIALISED);
    CHECK(holds_sentinel(*g_out));
    CHECK(same_bytes(g_ws2, l2c_workspace{}));
}

void test_straight()
{
    g_section = "straight";
    const l2c_params p = default_params();
    const double ext = p.baseline.extension_behind, dt = p.maneuver.dt;
    const double cap = p.maneuver.lateral_threshold;
    const double length = straight_length(p);
    CHECK_STATUS(l2c_init(&g_ws, &p), L2C_OK);
    straight_input(*g_in);
    fill_sentinel(*g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    const l2c_maneuver &m = *g_out;

    CHECK(m.valid == 1 && m.has_references == 1 && m.tracking == 1 && m.stay_ahead == 1);
    CHECK(m.configuration == L2C_CONFIG_STAY_AHEAD);
    CHECK_NEAR(m.ego.s, ext, 1e-6);
    CHECK_NEAR(m.ego.n, 0.0, 1e-9);
    CHECK_NEAR(m.ego_heading_error, 0.0, 1e-9);
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return std::fabs(m.s_ref[k] - (10.0 * k * dt + ext)) <= 1e-6; });
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return std::fabs(m.v_ref[k] - 10.0) <= 1e-6; });
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return std::fabs(m.a_ref[k]) <= 1e-5; });
    CHECK_NEAR(m.s_ref[L2C_HORIZON], 10.0 * L2C_HORIZON * dt + ext, 1e-6);
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) {
        return m.s_lower[k] == 0.0 && m.lower_source[k] == L2C_SOURCE_DOMAIN &&
               std::fabs(m.s_upper[k] - length) <= 1e-6 && m.upper_source[k] == L2C_SOURCE_DOMAIN;
    });
    const int nk = static_cast<int>(m.knot_count);
    CHECK(nk == static_cast<int>(std::floor(l2c_workspace_baseline(&g_ws)->length / m.knot_spacing)) + 1);
    CHECK_ALL(nk, [&](int j) {
        return std::fabs(m.tubes[L2C_HORIZON][L2C_TUBE_LEFT_HARD][j] - cap) <= 1e-9 &&
               std::fabs(m.tubes[L2C_HORIZON][L2C_TUBE_RIGHT_HARD][j] + cap) <= 1e-9;
    });

    // Slower trajectory (5 m/s) with dt = 0.1: the references follow.
    l2c_params p2 = p;
    p2.maneuver.dt = 0.1;
    CHECK_STATUS(l2c_init(&g_ws2, &p2), L2C_OK);
    for (std::uint32_t k = 0; k < g_in->sketch.count; ++k) {
        g_in->sketch.points[k].t = 0.4 * k;
    }
    g_in->ego.v = 5.0;
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, g_in.get(), g_out2.get()), L2C_OK);
    CHECK(g_out2->dt == 0.1);
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return std::fabs(g_out2->s_ref[k] - (5.0 * k * 0.1 + ext)) <= 1e-6; });
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return std::fabs(g_out2->v_ref[k] - 5.0) <= 1e-6; });
}

void test_map_band()
{
    g_section = "map_band";
    const l2c_params p = params_with(L2C_CONFIG_MAP);
    CHECK_STATUS(l2c_init(&g_ws, &p), L2C_OK);
    straight_input(*g_in);
    g_raster.band(3.0);
    g_in->map = g_raster.view();
    fill_sentinel(*g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    const l2c_maneuver &m = *g_out;
    CHECK(m.valid == 1 && m.configuration == L2C_CONFIG_MAP && m.stay_ahead == 0);
    const int nk = static_cast<int>(m.knot_count);
    constexpr double lo = 3.0 - Raster::kRes;
    for (int k = 0; k < L2C_TIME_POINTS; k += 5) {
        const auto &t = m.tubes[k];
        CHECK_ALL(nk, [&](int j) { return t[L2C_TUBE_LEFT_HARD][j] <= 3.0 && t[L2C_TUBE_RIGHT_HARD][j] >= -3.0; });
        CHECK_ALL(nk - 2, [&](int j) {
            return t[L2C_TUBE_LEFT_HARD][j + 1] >= lo && t[L2C_TUBE_RIGHT_HARD][j + 1] <= -lo;
        });
        CHECK_ALL(nk, [&](int j) {
            // The soft tubes as documented at l2c_maneuver::tubes.
            const double l = t[L2C_TUBE_LEFT_HARD][j], r = t[L2C_TUBE_RIGHT_HARD][j];
            const double ls = std::fmax(l - m.soft_clearance, 0.5 * (l + r));
            const double rs = std::fmin(r + m.soft_clearance, 0.5 * (l + r));
            return ls < l && rs > r && ls > rs;
        });
        CHECK_ALL(nk, [&](int j) {
            return m.tube_source[k][0][j] == L2C_SOURCE_MAP && m.tube_source[k][1][j] == L2C_SOURCE_MAP;
        });
    }
    CHECK(m.stats.narrow_map_stations == 0 && m.stats.narrow_tube_knots == 0);

    // An off-centre band, y in [-1, 5): the tubes follow it on each side.
    for (std::uint32_t j = 0; j < Raster::kH; ++j) {
        const double y_lo = Raster::kY0 + Raster::kRes * j, y_hi = y_lo + Raster::kRes;
        std::fill_n(g_raster.cells.begin() + j * Raster::kW, Raster::kW,
                    (y_lo >= -1.0 && y_hi <= 5.0) ? 1 : 0);
    }
    CHECK(5.0 > p.maneuver.lateral_threshold);  // the left edge is beyond the threshold
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    const double cap = p.maneuver.lateral_threshold;
    CHECK_ALL(nk - 2, [&](int j) {
        const auto &t = m.tubes[0];
        return t[L2C_TUBE_RIGHT_HARD][j + 1] >= -1.0 && t[L2C_TUBE_RIGHT_HARD][j + 1] <= -1.0 + Raster::kRes &&
               t[L2C_TUBE_LEFT_HARD][j + 1] <= cap + 1e-9 && t[L2C_TUBE_LEFT_HARD][j + 1] >= cap - Raster::kRes;
    });
    CHECK_ALL(nk, [&](int j) { return m.tube_source[0][1][j] == L2C_SOURCE_MAP; });
    // the band's left edge (5 m) is beyond the threshold, which then bounds:
    // a ray hit within threshold + a cell may still be reported as the map
    CHECK_ALL(nk, [&](int j) {
        return m.tube_source[0][0][j] == L2C_SOURCE_NONE || m.tube_source[0][0][j] == L2C_SOURCE_MAP;
    });
}

void test_obstacles()
{
    g_section = "obstacles";
    const double ext = default_params().baseline.extension_behind;

    // (c) Parked car on the lane, StayBehind.
    const l2c_params pb = params_with(L2C_CONFIG_STAY_BEHIND);
    const double margin = pb.maneuver.longitudinal_margin;
    const double car_s_min = (40.0 - 2.3) + ext, car_s_max = (40.0 + 2.3) + ext;
    CHECK_STATUS(l2c_init(&g_ws, &pb), L2C_OK);
    straight_input(*g_in);
    g_in->obstacle_count = 1;
    set_parked((*g_in_obs)[0], 77, car_at(40.0, 0.0));
    fill_sentinel(*g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    {
        const l2c_maneuver &m = *g_out;
        CHECK(m.stay_ahead == 0);
        CHECK_ALL(L2C_TIME_POINTS, [&](int k) {
            return std::fabs(m.s_upper[k] - (car_s_min - margin)) <= 1e-6 &&
                   m.upper_source[k] == L2C_SOURCE_OBSTACLE + 0;
        });
        CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return m.s_lower[k] == 0.0; });
    }

    // The same car, StayAhead: decided at the reference position s_ref(t_k)
    // = 10 t_k + ext when its points first constrain (k = 0: the reference
    // footprint is behind the car), and that decision holds for every later
    // step, although the reference drives through the car (an in-lane
    // obstacle cannot be passed): upper bounds at every step.
    const l2c_params pa = params_with(L2C_CONFIG_STAY_AHEAD);
    CHECK_STATUS(l2c_init(&g_ws, &pa), L2C_OK);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    {
        const l2c_maneuver &m = *g_out;
        CHECK(m.stay_ahead == 1);
        CHECK_ALL(L2C_TIME_POINTS, [&](int k) {
            return std::fabs(m.s_upper[k] - (car_s_min - margin)) <= 1e-6 &&
                   m.upper_source[k] == L2C_SOURCE_OBSTACLE + 0;
        });
        CHECK_ALL(L2C_TIME_POINTS, [&](int k) {
            return m.s_lower[k] == 0.0 && m.lower_source[k] == L2C_SOURCE_DOMAIN;
        });
    }

    // A car beside the lane (y in [2.25, 4.15], beyond the longitudinal
    // threshold, within the lateral one) narrows only the left tube, at the
    // knots within its s-range, to its nearest edge.
    const double near_n = 3.2 - 0.95;
    CHECK(near_n > pa.maneuver.longitudinal_threshold && near_n < pa.maneuver.lateral_threshold);
    set_parked((*g_in_obs)[0], 78, car_at(40.0, 3.2), L2C_CLASS_STATIC_OBJECT);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    {
        const l2c_maneuver &m = *g_out;
        const double h = m.knot_spacing, cap = pa.maneuver.lateral_threshold;
        const int nk = static_cast<int>(m.knot_count);
        CHECK_ALL(L2C_TIME_POINTS, [&](int k) {
            return m.upper_source[k] != L2C_SOURCE_OBSTACLE && m.lower_source[k] != L2C_SOURCE_OBSTACLE;
        });
        for (int k : {0, 20, L2C_HORIZON}) {
            CHECK_ALL(nk, [&](int j) {
                const double s = j * h;
                if (s < car_s_min || s > car_s_max) {
                    return true;
                }
                return m.tube_bound[k][0][j] <= near_n + 1e-6 &&
                       m.tube_source[k][0][j] == L2C_SOURCE_OBSTACLE &&
                       m.tubes[k][L2C_TUBE_LEFT_HARD][j] <= near_n + 1e-6;
            });
            CHECK_ALL(nk, [&](int j) {
                const double s = j * h;
                if (std::fabs(s - (40.0 + ext)) < 10.0) {
                    return true;  // near the car
                }
                return m.tube_bound[k][0][j] == cap && m.tube_source[k][0][j] == L2C_SOURCE_NONE;
            });
            CHECK_ALL(nk, [&](int j) {
                return m.tube_bound[k][1][j] == -cap && m.tube_source[k][1][j] == L2C_SOURCE_NONE;
            });
        }
        CHECK(m.stats.lateral_samples > 0 && m.stats.longitudinal_samples == 0);
    }

    // Beyond the lateral threshold: ignored.
    set_parked((*g_in_obs)[0], 79, car_at(40.0, 10.0));
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    CHECK(g_out->stats.considered == 0);
    CHECK(g_out->stats.rejected_far + g_out->stats.ignored_beyond_threshold == L2C_TIME_POINTS);
}

void test_bad_input()
{
    g_section = "bad_input";
    const l2c_params p = default_params();
    CHECK_STATUS(l2c_init(&g_ws, &p), L2C_OK);
    l2c_input &good = *g_good;
    straight_input(good);
    g_raster.band(3.0);
    good.map = g_raster.view();
    good.obstacle_count = 2;
    set_parked((*g_good_obs)[0], 1, car_at(40.0, 0.0));
    set_parked((*g_good_obs)[1], 2, car_at(70.0, -2.5), L2C_CLASS_CYCLIST);
    fill_sentinel(*g_ref);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &good, g_ref.get()), L2C_OK);

    // NULLs: out untouched.
    fill_sentinel(*g_out);
    CHECK_STATUS(l2c_extract_maneuver(nullptr, &good, g_out.get()), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, nullptr, g_out.get()), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &good, nullptr), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_extract_maneuver(nullptr, nullptr, nullptr), L2C_ERR_NULL_POINTER);
    CHECK(holds_sentinel(*g_out));

    struct Case {
        const char *what;
        void (*mutate)(l2c_input &);
        l2c_status want;
    };
    const Case cases[] = {
        {"hull NaN", [](l2c_input &) { (*g_in_obs)[0].steps[9].points[1][1] = kNaN; },
         L2C_ERR_NON_FINITE},
        {"hull -inf", [](l2c_input &) { (*g_in_obs)[1].steps[0].points[0][0] = -kInf; },
         L2C_ERR_NON_FINITE},
        {"hull far", [](l2c_input &) { (*g_in_obs)[1].steps[40].points[3][1] = -1.5e8; },
         L2C_ERR_OUT_OF_RANGE},
        {"obstacle count", [](l2c_input &in) { in.obstacle_count = L2C_MAX_OBSTACLES + 1; },
         L2C_ERR_INVALID_ARGUMENT},
        {"hull count", [](l2c_input &) { (*g_in_obs)[0].steps[2].count = L2C_MAX_HULL_POINTS + 1; },
         L2C_ERR_INVALID_ARGUMENT},
        {"class 99", [](l2c_input &) { (*g_in_obs)[1].class_ = 99; }, L2C_ERR_INVALID_ARGUMENT},
        {"map width 0", [](l2c_input &in) { in.map.width = 0; }, L2C_ERR_INVALID_ARGUMENT},
        {"map height 0", [](l2c_input &in) { in.map.height = 0; }, L2C_ERR_INVALID_ARGUMENT},
        {"map NULL, width 5",
         [](l2c_input &in) {
             in.map.cells = nullptr;
             in.map.width = 5;
             in.map.height = 0;
         },
         L2C_ERR_NULL_POINTER},
        {"resolution 0", [](l2c_input &in) { in.map.resolution = 0.0; }, L2C_ERR_INVALID_ARGUMENT},
        {"resolution -1", [](l2c_input &in) { in.map.resolution = -1.0; }, L2C_ERR_INVALID_ARGUMENT},
        {"resolution NaN", [](l2c_input &in) { in.map.resolution = kNaN; }, L2C_ERR_NON_FINITE},
        {"origin far", [](l2c_input &in) { in.map.origin_y = -2e8; }, L2C_ERR_OUT_OF_RANGE},
        // Issue 16: a resolution no ray can be cast at, and the buffer's length.
        {"resolution denormal", [](l2c_input &in) { in.map.resolution = 4.94e-324; }, L2C_ERR_OUT_OF_RANGE},
        {"resolution below minimum",
         [](l2c_input &in) { in.map.resolution = 0.5 * L2C_MIN_RASTER_RESOLUTION; }, L2C_ERR_OUT_OF_RANGE},
        {"cells_len short", [](l2c_input &in) { in.map.cells_len -= 1; }, L2C_ERR_INVALID_ARGUMENT},
        {"cells_len 0", [](l2c_input &in) { in.map.cells_len = 0; }, L2C_ERR_INVALID_ARGUMENT},
        {"NULL cells, cells_len set",
         [](l2c_input &in) {
             in.map.cells = nullptr;
             in.map.width = 0;
             in.map.height = 0;
         },
         L2C_ERR_NULL_POINTER},
        {"ego v NaN", [](l2c_input &in) { in.ego.v = kNaN; }, L2C_ERR_NON_FINITE},
        {"ego far", [](l2c_input &in) { in.ego.x = 1.5e8; }, L2C_ERR_OUT_OF_RANGE},
        {"speed limit -1", [](l2c_input &in) { in.speed_limit = -1.0; }, L2C_ERR_OUT_OF_RANGE},
        {"speed limit NaN", [](l2c_input &in) { in.speed_limit = kNaN; }, L2C_ERR_NON_FINITE},
        {"sketch count 0", [](l2c_input &in) { in.sketch.count = 0; }, L2C_ERR_EMPTY_SKETCH},
        {"sketch too long", [](l2c_input &in) { in.sketch.count = L2C_MAX_WAYPOINTS + 1; },
         L2C_ERR_TOO_MANY_WAYPOINTS},
        {"sketch unsorted", [](l2c_input &in) { std::swap(in.sketch.points[3].t, in.sketch.points[4].t); },
         L2C_ERR_UNSORTED_TIMESTAMPS},
        {"sketch flag", [](l2c_input &in) { in.sketch.has_timestamps = 3; }, L2C_ERR_INVALID_ARGUMENT},
        // Valid variations.
        {"no map", [](l2c_input &in) { in.map = l2c_map_input{}; }, L2C_OK},
        {"L2C_MAX_OBSTACLES obstacles", [](l2c_input &in) { in.obstacle_count = L2C_MAX_OBSTACLES; }, L2C_OK},
        {"ignored past count", [](l2c_input &) { (*g_in_obs)[0].steps[0].points[7][0] = kNaN; },
         L2C_OK},
    };
    for (const Case &c : cases) {
        *g_in = good;
        *g_in_obs = *g_good_obs;
        g_in->obstacles = g_in_obs->data();
        c.mutate(*g_in);
        fill_sentinel(*g_gout);
        record_status(l2c_extract_maneuver(&g_ws, g_in.get(), &g_gout->m), c.want, c.what, __LINE__);
        if (c.want >= L2C_ERR_NULL_POINTER) {
            record(holds_sentinel(*g_gout), c.what, __LINE__);
        } else {
            record(g_gout->m.valid == 1 && holds_sentinel(g_gout->guard), c.what, __LINE__);
        }
    }

    // The workspace is still good and gives the reference.
    fill_sentinel(*g_out);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, &good, g_out.get()), L2C_OK);
    CHECK(same_bytes(*g_out, *g_ref));

    *g_in = good;
    g_in->sketch.count = 0;
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_ERR_EMPTY_SKETCH);
    // An input error in the sketch keeps the previous (valid) baseline, as documented.
    KNOWN_DEFECT(l2c_workspace_baseline(&g_ws)->valid == 1, "a sketch input error keeps the previous baseline");
}

void test_determinism()
{
    g_section = "determinism";
    const l2c_params p = default_params();
    straight_input(*g_in);
    g_raster.band(3.0);
    g_in->map = g_raster.view();
    g_in->obstacle_count = 2;
    set_parked((*g_in_obs)[0], 1, car_at(45.0, 0.3));
    l2c_obstacle &walker = (*g_in_obs)[1];
    walker.id = 2;
    walker.class_ = L2C_CLASS_PEDESTRIAN;
    for (int k = 0; k < L2C_TIME_POINTS; ++k) {
        set_hull(walker.steps[k], Rect{30.0, 4.0 - 0.1 * k, 0.0, 0.6, 0.6});
    }

    CHECK_STATUS(l2c_init(&g_ws, &p), L2C_OK);
    fill_sentinel(*g_out);
    fill_sentinel(*g_out2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out.get()), L2C_OK);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws, g_in.get(), g_out2.get()), L2C_OK);
    CHECK(same_bytes(*g_out, *g_out2));
    CHECK(g_out->stats.considered > 0);

    // A copy of the workspace and of the input behave identically.
    g_ws2 = g_ws;
    *g_good = *g_in;
    fill_sentinel(*g_out2);
    CHECK_STATUS(l2c_extract_maneuver(&g_ws2, g_good.get(), g_out2.get()), L2C_OK);
    CHECK(same_bytes(*g_out, *g_out2));

    // Many repetitions: always the same bytes.
    bool all_same = true;
    for (int r = 0; r < 5; ++r) {
        fill_sentinel(*g_out2);
        all_same = all_same && l2c_extract_maneuver(&g_ws, g_in.get(), g_out2.get()) == L2C_OK &&
                   same_bytes(*g_out, *g_out2);
    }
    CHECK(all_same);

    // Every field is written, whatever the output held before, in every
    // configuration.
    for (std::uint32_t c = L2C_CONFIG_BASELINE; c <= L2C_CONFIG_STAY_AHEAD_NO_TRACKING; ++c) {
        const l2c_params pc = params_with(static_cast<l2c_configuration>(c));
        CHECK_STATUS(l2c_init(&g_ws2, &pc), L2C_OK);
        fill_bytes(*g_out, 0x00);
        fill_bytes(*g_out2, 0xFF);
        CHECK_STATUS(l2c_extract_maneuver(&g_ws2, g_in.get(), g_out.get()), L2C_OK);
        CHECK_STATUS(l2c_extract_maneuver(&g_ws2, g_in.get(), g_out2.get()), L2C_OK);
        const char *diff = first_different_field(*g_out, *g_out2);
        if (c == L2C_CONFIG_BASELINE || c == L2C_CONFIG_TRACKING) {
            KNOWN_DEFECT(diff == nullptr,
                         "Baseline/Tracking: l2c_maneuver.tube_bound keeps the caller's previous bytes");
            CHECK(first_different_field(*g_out, *g_out2, true) == nullptr);
        } else {
            if (diff != nullptr) {
                std::printf("  (configuration %u: field %s depends on the previous contents)\n",
                            static_cast<unsigned>(c), diff);
            }
            CHECK(diff == nullptr);
        }
    }
}

}  // namespace

int main()
{
    if (!test_abi_probe()) {
        std::printf("%u passed, %u failed\n", g_passed, g_failed);
        return 1;
    }
    test_init();
    test_straight();
    test_map_band();
    test_obstacles();
    test_bad_input();
    test_determinism();
    std::printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
