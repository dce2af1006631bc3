// C++17 tests of the lab2car C ABI, using include/lab2car.h from C++.
//
// Compile-time checks (static_assert) pin the capacity #defines, the enum
// values and the array extents of the structs; run-time checks call every
// exported function with good input (independent expectations), NULL for
// each pointer, NaN/Inf and out-of-range values. Outputs of failing calls
// are pre-filled with a sentinel byte pattern that must survive.
//
// Output: one line per failed check, then "N passed, M failed"; the exit
// status is non-zero when any check failed.

#include "lab2car.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>
#include <string_view>
#include <type_traits>

// ---------------------------------------------------------------------------
// Compile-time contract
// ---------------------------------------------------------------------------

// Capacities, as documented in the header.
static_assert(L2C_MAX_WAYPOINTS == 64);
static_assert(L2C_MAX_CONTROL_POINTS == 128);
static_assert(L2C_MAX_EXTENSION_POINTS == L2C_MAX_BEHIND_POINTS + L2C_MAX_CONNECTION_POINTS);
static_assert(L2C_MAX_FIT_POINTS ==
              L2C_MAX_WAYPOINTS + L2C_MAX_EXTENSION_POINTS + L2C_MAX_END_EXTENSION_POINTS);
static_assert(L2C_MAX_SPLINE_UNITS == L2C_MAX_CONTROL_POINTS - 4);
static_assert(L2C_MAX_SAMPLES_PER_UNIT == 8);
static_assert(L2C_MAX_PROJECTION_SAMPLES == L2C_MAX_SPLINE_UNITS * L2C_MAX_SAMPLES_PER_UNIT + 1);
static_assert(L2C_MAX_PROJECTION_ITERATIONS == 8);
static_assert(L2C_BASIS_FUNCTIONS == 5);
static_assert(L2C_ARC_TABLE_LEN == L2C_MAX_SPLINE_UNITS * L2C_ARC_SUBDIVISIONS + 1);
static_assert(L2C_MAX_PROJECTION_CHUNKS ==
              (L2C_MAX_PROJECTION_SAMPLES + L2C_PROJECTION_CHUNK - 1) / L2C_PROJECTION_CHUNK);
static_assert(L2C_MAX_PROJECTION_CHUNKS * L2C_PROJECTION_CHUNK >= L2C_MAX_PROJECTION_SAMPLES);

// Array extents of the structs follow the capacities.
static_assert(std::extent_v<decltype(l2c_sketch::points)> == L2C_MAX_WAYPOINTS);
static_assert(std::extent_v<decltype(l2c_baseline::ctrl_x)> == L2C_MAX_CONTROL_POINTS);
static_assert(std::extent_v<decltype(l2c_baseline::ctrl_y)> == L2C_MAX_CONTROL_POINTS);
static_assert(std::extent_v<decltype(l2c_baseline::internal)> == L2C_BASELINE_INTERNAL_WORDS);

// Plain old data: safe to memset/memcpy and to place in static storage.
template <class... T>
constexpr bool all_pod = (... && (std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T>));
static_assert(all_pod<l2c_params, l2c_vehicle_params, l2c_baseline_params, l2c_fit_report,
                      l2c_waypoint, l2c_sketch, l2c_baseline, l2c_spline_point,
                      l2c_frenet_point>);
static_assert(std::is_same_v<l2c_real, double>);
static_assert(sizeof(l2c_waypoint) == 3 * sizeof(double));

// Enums: fixed uint32_t underlying type in C++, documented values.
static_assert(std::is_same_v<std::underlying_type_t<l2c_status>, std::uint32_t>);
static_assert(std::is_same_v<std::underlying_type_t<l2c_domain_flag>, std::uint32_t>);
static_assert(std::is_same_v<std::underlying_type_t<l2c_extension_direction>, std::uint32_t>);
static_assert(L2C_OK == 0 && L2C_STATIONARY_SKETCH == 1 && L2C_ERR_NULL_POINTER == 100 &&
              L2C_ERR_INVALID_ARGUMENT == 109 &&
              L2C_ERR_OUT_OF_RANGE == 110);
static_assert(L2C_DOMAIN_INSIDE == 0 && L2C_DOMAIN_BEFORE_START == 1 && L2C_DOMAIN_AFTER_END == 2);
static_assert(L2C_EXTENSION_EGO_HEADING == 0 && L2C_EXTENSION_FIRST_SEGMENT == 1 &&
              L2C_EXTENSION_MAP_X_AXIS == 2);

// Function signatures as seen from C++.
static_assert(std::is_same_v<decltype(&l2c_params_default), l2c_status (*)(l2c_params *)>);
static_assert(std::is_same_v<decltype(&l2c_fit_baseline),
                             l2c_status (*)(l2c_baseline *, const l2c_params *,
                                            const l2c_sketch *, const l2c_real *)>);
static_assert(std::is_same_v<decltype(&l2c_status_str), const char *(*)(std::uint32_t)>);

namespace {

// ---------------------------------------------------------------------------
// Check machinery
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
    std::printf("FAIL [%.*s] test_ffi.cpp:%d: %.*s\n", static_cast<int>(g_section.size()),
                g_section.data(), line, static_cast<int>(what.size()), what.data());
}

void record_status(l2c_status got, l2c_status want, std::string_view what, int line)
{
    if (got == want) {
        ++g_passed;
        return;
    }
    ++g_failed;
    std::printf("FAIL [%.*s] test_ffi.cpp:%d: %.*s returned %u (%s), expected %u (%s)\n",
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
    std::printf("FAIL [%.*s] test_ffi.cpp:%d: %.*s = %.17g, expected %.17g (tol %.3g)\n",
                static_cast<int>(g_section.size()), g_section.data(), line,
                static_cast<int>(what.size()), what.data(), got, want, tol);
}

#define CHECK(cond) record(static_cast<bool>(cond), #cond, __LINE__)
#define CHECK_STATUS(call, want) record_status((call), (want), #call, __LINE__)
#define CHECK_NEAR(got, want, tol) record_near((got), (want), (tol), #got, __LINE__)

// ---------------------------------------------------------------------------
// Sentinels and helpers
// ---------------------------------------------------------------------------

constexpr unsigned char kSentinel = 0x5A;
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::array<double, 3> kNonFinite{kNaN, kInf, -kInf};

template <class T>
void fill_sentinel(T &obj)
{
    static_assert(std::is_trivially_copyable_v<T>);
    std::memset(static_cast<void *>(&obj), kSentinel, sizeof obj);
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

l2c_params default_params()
{
    l2c_params p;
    fill_sentinel(p);
    l2c_params_default(&p);
    return p;
}

template <std::size_t N>
l2c_sketch make_sketch(const std::array<l2c_waypoint, N> &points, bool timed = false)
{
    static_assert(N <= L2C_MAX_WAYPOINTS, "sketch capacity");
    l2c_sketch sk{};
    sk.count = static_cast<std::uint32_t>(N);
    sk.has_timestamps = timed ? 1u : 0u;
    std::copy(points.begin(), points.end(), std::begin(sk.points));
    return sk;
}

template <std::size_t N>
std::array<l2c_waypoint, N> line_points(double x0, double y0, double x1, double y1)
{
    std::array<l2c_waypoint, N> pts{};
    for (std::size_t k = 0; k < N; ++k) {
        const double f = N > 1 ? static_cast<double>(k) / static_cast<double>(N - 1) : 0.0;
        pts[k] = l2c_waypoint{x0 + f * (x1 - x0), y0 + f * (y1 - y0), 0.25 * static_cast<double>(k)};
    }
    return pts;
}

template <std::size_t N>
std::array<l2c_waypoint, N> arc_points(double cx, double cy, double r, double a0, double a1)
{
    std::array<l2c_waypoint, N> pts{};
    for (std::size_t k = 0; k < N; ++k) {
        const double a = a0 + (a1 - a0) * static_cast<double>(k) / static_cast<double>(N - 1);
        pts[k] = l2c_waypoint{cx + r * std::cos(a), cy + r * std::sin(a), 0.1 * static_cast<double>(k)};
    }
    return pts;
}

double wrap(double a)
{
    return std::remainder(a, 2.0 * kPi);
}

// Baselines are ~40 KiB each: static storage, as the header advises.
static l2c_baseline g_line;      // straight y = 0, x = 0..40
static l2c_baseline g_circle;    // radius 30 m
static l2c_baseline g_zeroed{};  // never fitted
static l2c_baseline g_work;
static l2c_baseline g_copy;

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------


// A library whose structs differ from the header (a Rust-side field added
// without regenerating it) writes outside the caller's objects. The library
// is not ASan-instrumented, so probe with a large guard and stop at once.
struct Probe {
    l2c_baseline b;
    std::array<unsigned char, (1u << 16)> guard;
};
static Probe g_probe;

bool test_abi_probe()
{
    g_section = "abi_probe";
    const unsigned failed_before = g_failed;
    const l2c_params p = default_params();
    const l2c_sketch sk = make_sketch(line_points<21>(0.0, 0.0, 40.0, 0.0));
    fill_sentinel(g_probe);
    CHECK_STATUS(l2c_fit_baseline(&g_probe.b, &p, &sk, nullptr), L2C_OK);
    CHECK(holds_sentinel(g_probe.guard));
    const l2c_baseline &b = g_probe.b;
    constexpr std::uint32_t units = 21;
    CHECK(b.valid == 1 && b.n_ctrl == units + 4);
    CHECK(same_bytes(b.sketch, sk));
    CHECK(b.projection_iterations == p.baseline.projection_iterations);
    // The straight line's length by hand: the 40 m sketch plus the extension
    // behind its first waypoint.
    CHECK_NEAR(b.length, 40.0 + p.baseline.extension_behind, 1e-6);
    if (g_failed == failed_before) {  // the public fields agree: query the tables
        l2c_spline_point end{};
        CHECK_STATUS(l2c_spline_eval(&b, b.length, &end), L2C_OK);
        CHECK_NEAR(end.x, 40.0, 1e-6);
    }
    if (g_failed != failed_before) {
        std::printf("FATAL: include/lab2car.h and liblab2car.a disagree on the layout of "
                    "l2c_baseline; stopping before memory is corrupted.\n");
        return false;
    }
    return true;
}

void test_version_and_status()
{
    g_section = "version/status";
    const char *v = l2c_version();
    CHECK(v != nullptr);
    CHECK(v != nullptr && std::string_view(v) == "0.1.0");

    constexpr std::array<l2c_status, 22> codes{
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
    std::set<std::string_view> texts;
    for (l2c_status code : codes) {
        const char *s = l2c_status_str(code);
        CHECK(s != nullptr);
        if (s == nullptr) {
            continue;
        }
        const std::string_view text(s);
        CHECK(!text.empty());
        CHECK(text != "unknown status");
        texts.insert(text);
    }
    CHECK(texts.size() == codes.size());  // all distinct
    CHECK(std::string_view(l2c_status_str(L2C_OK)) == "ok");

    for (std::uint32_t unknown : {4u, 99u, 118u, 9999u, std::numeric_limits<std::uint32_t>::max()}) {
        const char *s = l2c_status_str(unknown);
        CHECK(s != nullptr && std::string_view(s) == "unknown status");
    }
    // Any uint32_t is a valid l2c_status value in C++ (fixed underlying type).
    CHECK(std::string_view(l2c_status_str(static_cast<l2c_status>(9999))) == "unknown status");
}

void test_params()
{
    g_section = "params";
    CHECK_STATUS(l2c_params_default(nullptr), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_params_validate(nullptr), L2C_ERR_NULL_POINTER);

    struct {
        l2c_params p;
        std::array<unsigned char, 32> guard;
    } g;
    fill_sentinel(g);
    CHECK_STATUS(l2c_params_default(&g.p), L2C_OK);
    CHECK(holds_sentinel(g.guard));
    CHECK(g.p.vehicle.front_length == 3.85 && g.p.vehicle.rear_length == 1.0);
    CHECK(g.p.vehicle.width == 1.85 && g.p.vehicle.wheelbase == 2.85);
    CHECK(g.p.baseline.dist_max == 2.0 && g.p.baseline.c_reg == 0.5);
    CHECK(g.p.baseline.extension_behind == g.p.vehicle.rear_length + 1.0);
    CHECK(g.p.baseline.merge_distance == 1e-3);
    CHECK(g.p.baseline.projection_samples_per_unit == 4 && g.p.baseline.projection_iterations == 3);
    CHECK_STATUS(l2c_params_validate(&g.p), L2C_OK);

    // Every real field, every non-finite value.
    const std::array<double *(*)(l2c_params &), 8> fields{
        [](l2c_params &p) { return &p.vehicle.front_length; },
        [](l2c_params &p) { return &p.vehicle.rear_length; },
        [](l2c_params &p) { return &p.vehicle.width; },
        [](l2c_params &p) { return &p.vehicle.wheelbase; },
        [](l2c_params &p) { return &p.baseline.dist_max; },
        [](l2c_params &p) { return &p.baseline.c_reg; },
        [](l2c_params &p) { return &p.baseline.extension_behind; },
        [](l2c_params &p) { return &p.baseline.merge_distance; },
    };
    for (auto field : fields) {
        for (double bad : kNonFinite) {
            l2c_params p = default_params();
            *field(p) = bad;
            CHECK_STATUS(l2c_params_validate(&p), L2C_ERR_NON_FINITE);
        }
    }

    struct Case {
        void (*mutate)(l2c_params &);
        l2c_status want;
    };
    const Case cases[] = {
        {[](l2c_params &p) { p.baseline.dist_max = kNaN; }, L2C_ERR_NON_FINITE},
        {[](l2c_params &p) { p.baseline.dist_max = -1.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.dist_max = 0.1; }, L2C_OK},
        {[](l2c_params &p) { p.baseline.dist_max = 50.0; }, L2C_OK},
        {[](l2c_params &p) { p.baseline.dist_max = 51.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.c_reg = 0.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.c_reg = -0.5; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.extension_behind = -1.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.merge_distance = 0.0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.projection_samples_per_unit = 0; }, L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.projection_samples_per_unit = L2C_MAX_SAMPLES_PER_UNIT + 1; },
         L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.baseline.projection_iterations = L2C_MAX_PROJECTION_ITERATIONS; },
         L2C_OK},
        {[](l2c_params &p) { p.baseline.projection_iterations = L2C_MAX_PROJECTION_ITERATIONS + 1; },
         L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.vehicle.wheelbase = p.vehicle.front_length + 1.0; },
         L2C_ERR_INVALID_PARAMS},
        {[](l2c_params &p) { p.vehicle.width = -1.85; }, L2C_ERR_INVALID_PARAMS},
    };
    for (const Case &c : cases) {
        l2c_params p = default_params();
        c.mutate(p);
        const l2c_params before = p;
        CHECK_STATUS(l2c_params_validate(&p), c.want);
        CHECK(same_bytes(before, p));
    }
}

void test_fit_and_queries_straight()
{
    g_section = "straight";
    const l2c_params p = default_params();
    const double ext = p.baseline.extension_behind;
    const l2c_sketch sk = make_sketch(line_points<21>(0.0, 0.0, 40.0, 0.0));

    CHECK_STATUS(l2c_fit_baseline(&g_line, &p, &sk, nullptr), L2C_OK);
    const l2c_baseline &b = g_line;
    CHECK(b.valid == 1);
    CHECK(b.report.extension_direction == L2C_EXTENSION_FIRST_SEGMENT);
    CHECK_NEAR(b.length, 40.0 + ext, 1e-6);
    CHECK_NEAR(b.report.first_waypoint_s, ext, 1e-6);
    CHECK(b.report.max_residual < 1e-6);

    // Eval: x = s - ext, y = 0, heading 0.
    for (double s : {0.0, 1.0, 2.0, 13.7, 30.0, 41.0}) {
        l2c_spline_point pt;
        CHECK_STATUS(l2c_spline_eval(&b, s, &pt), L2C_OK);
        CHECK_NEAR(pt.x, s - ext, 1e-6);
        CHECK_NEAR(pt.y, 0.0, 1e-9);
        CHECK_NEAR(pt.heading, 0.0, 1e-9);
        CHECK_NEAR(pt.curvature, 0.0, 1e-9);
    }
    l2c_spline_point pt;
    CHECK_STATUS(l2c_spline_eval(&b, b.length, &pt), L2C_OK);
    CHECK_NEAR(pt.x, 40.0, 1e-6);
    fill_sentinel(pt);
    CHECK_STATUS(l2c_spline_eval(&b, std::nextafter(b.length, kInf), &pt), L2C_ERR_OUT_OF_DOMAIN);
    CHECK_STATUS(l2c_spline_eval(&b, -1e-12, &pt), L2C_ERR_OUT_OF_DOMAIN);
    CHECK(holds_sentinel(pt));

    // Project: n = query y, s = x + ext.
    for (double qy : {-4.0, -0.5, 0.0, 1.0, 6.0}) {
        for (double qx : {0.0, 7.5, 20.0, 33.3, 40.0}) {
            l2c_frenet_point fp;
            CHECK_STATUS(l2c_spline_project(&b, qx, qy, &fp), L2C_OK);
            CHECK_NEAR(fp.n, qy, 1e-6);
            CHECK_NEAR(fp.s, qx + ext, 1e-6);
            CHECK(fp.domain == L2C_DOMAIN_INSIDE);
        }
    }
    l2c_frenet_point fp;
    CHECK_STATUS(l2c_spline_project(&b, -20.0, 0.0, &fp), L2C_OK);
    CHECK(fp.domain == L2C_DOMAIN_BEFORE_START && fp.s == 0.0);
    CHECK_STATUS(l2c_spline_project(&b, 100.0, 0.0, &fp), L2C_OK);
    CHECK(fp.domain == L2C_DOMAIN_AFTER_END);
    CHECK_NEAR(fp.s, b.length, 1e-9);

    std::array<double, 2> xy{};
    CHECK_STATUS(l2c_spline_to_cartesian(&b, 10.0, 1.5, &xy[0], &xy[1]), L2C_OK);
    CHECK_NEAR(xy[0], 10.0 - ext, 1e-6);
    CHECK_NEAR(xy[1], 1.5, 1e-9);
}

void test_circle()
{
    g_section = "circle";
    constexpr double R = 30.0;
    const double a0 = -kPi / 2.0, a1 = -kPi / 2.0 + 2.0 * kPi / 3.0;
    const l2c_params p = default_params();
    const l2c_sketch sk = make_sketch(arc_points<41>(0.0, R, R, a0, a1), true);
    const l2c_real heading = 0.0;

    CHECK_STATUS(l2c_fit_baseline(&g_circle, &p, &sk, &heading), L2C_OK);
    const l2c_baseline &b = g_circle;
    CHECK(b.valid == 1);
    CHECK(b.report.extension_direction == L2C_EXTENSION_EGO_HEADING);
    CHECK(same_bytes(b.sketch, sk));

    const double arc = R * (a1 - a0);
    const double mid = b.report.first_waypoint_s + 0.5 * arc;
    for (double ds : {-0.2 * arc, -0.1 * arc, 0.0, 0.1 * arc, 0.2 * arc}) {
        l2c_spline_point pt;
        CHECK_STATUS(l2c_spline_eval(&b, mid + ds, &pt), L2C_OK);
        CHECK_NEAR(pt.curvature, 1.0 / R, 0.01 / R);
        CHECK_NEAR(std::hypot(pt.x, pt.y - R), R, 0.05);
        CHECK_NEAR(wrap(pt.heading - (std::atan2(pt.y - R, pt.x) + kPi / 2.0)), 0.0, 2e-3);
    }

    // project(to_cartesian(s, n)) == (s, n).
    for (int k = 0; k <= 30; ++k) {
        const double s = b.length * k / 30.0;
        for (double n : {-3.0, -1.0, 0.0, 0.5, 2.5}) {
            std::array<double, 2> xy{kNaN, kNaN};
            CHECK_STATUS(l2c_spline_to_cartesian(&b, s, n, &xy[0], &xy[1]), L2C_OK);
            l2c_frenet_point fp;
            CHECK_STATUS(l2c_spline_project(&b, xy[0], xy[1], &fp), L2C_OK);
            CHECK_NEAR(fp.s, s, 1e-6);
            CHECK_NEAR(fp.n, n, 1e-6);
        }
    }

    // A copy of the caller-owned baseline behaves identically.
    g_copy = g_circle;
    l2c_frenet_point f1, f2;
    CHECK_STATUS(l2c_spline_project(&g_circle, 12.0, 9.0, &f1), L2C_OK);
    CHECK_STATUS(l2c_spline_project(&g_copy, 12.0, 9.0, &f2), L2C_OK);
    CHECK(f1.s == f2.s && f1.n == f2.n && f1.p == f2.p && f1.domain == f2.domain);
}

void test_fit_errors()
{
    g_section = "fit_errors";
    const l2c_params p = default_params();
    const l2c_sketch good = make_sketch(line_points<21>(0.0, 0.0, 40.0, 0.0));
    const l2c_real h0 = 0.0;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &good, &h0), L2C_OK);

    // Each failing fit must leave both a fitted and a sentinel baseline untouched.
    auto expect_error = [&](const l2c_params *params, const l2c_sketch *sketch,
                            const l2c_real *heading, l2c_status want, int line) {
        g_copy = g_work;
        record_status(l2c_fit_baseline(&g_work, params, sketch, heading), want, "fit", line);
        record(same_bytes(g_copy, g_work), "fitted baseline untouched", line);
        static l2c_baseline sentinel;
        fill_sentinel(sentinel);
        record_status(l2c_fit_baseline(&sentinel, params, sketch, heading), want, "fit", line);
        record(holds_sentinel(sentinel), "sentinel baseline untouched", line);
    };

    expect_error(nullptr, &good, &h0, L2C_ERR_NULL_POINTER, __LINE__);
    expect_error(&p, nullptr, &h0, L2C_ERR_NULL_POINTER, __LINE__);
    CHECK_STATUS(l2c_fit_baseline(nullptr, &p, &good, &h0), L2C_ERR_NULL_POINTER);

    l2c_sketch bad = good;
    bad.count = 0;
    expect_error(&p, &bad, &h0, L2C_ERR_EMPTY_SKETCH, __LINE__);
    bad.count = L2C_MAX_WAYPOINTS + 1;
    expect_error(&p, &bad, &h0, L2C_ERR_TOO_MANY_WAYPOINTS, __LINE__);

    bad = good;
    bad.has_timestamps = 7;
    expect_error(&p, &bad, &h0, L2C_ERR_INVALID_ARGUMENT, __LINE__);

    bad = good;
    bad.has_timestamps = 1;
    std::swap(bad.points[3].t, bad.points[4].t);
    expect_error(&p, &bad, &h0, L2C_ERR_UNSORTED_TIMESTAMPS, __LINE__);
    bad.has_timestamps = 0;  // the same times are ignored for a path
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &bad, &h0), L2C_OK);

    for (double nf : kNonFinite) {
        bad = good;
        bad.points[7].x = nf;
        expect_error(&p, &bad, &h0, L2C_ERR_NON_FINITE, __LINE__);
        bad = good;
        bad.points[20].y = nf;
        expect_error(&p, &bad, nullptr, L2C_ERR_NON_FINITE, __LINE__);
        bad = good;
        bad.has_timestamps = 1;
        bad.points[0].t = nf;
        expect_error(&p, &bad, &h0, L2C_ERR_NON_FINITE, __LINE__);
        expect_error(&p, &good, &nf, L2C_ERR_NON_FINITE, __LINE__);
    }

    l2c_params bp = p;
    bp.baseline.dist_max = kNaN;
    expect_error(&bp, &good, &h0, L2C_ERR_NON_FINITE, __LINE__);
    bp.baseline.dist_max = -1.0;
    expect_error(&bp, &good, &h0, L2C_ERR_INVALID_PARAMS, __LINE__);
}

void test_stationary_and_heading()
{
    g_section = "stationary/heading";
    const l2c_params p = default_params();
    const double ext = p.baseline.extension_behind;
    std::array<l2c_waypoint, 6> same{};
    same.fill(l2c_waypoint{-7.0, 2.0, 0.0});
    const l2c_sketch sk = make_sketch(same);

    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, nullptr), L2C_STATIONARY_SKETCH);
    CHECK(g_work.valid == 1);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_MAP_X_AXIS);
    CHECK(g_work.report.merged_waypoints == same.size() - 1);
    l2c_spline_point pt;
    CHECK_STATUS(l2c_spline_eval(&g_work, g_work.length, &pt), L2C_OK);
    CHECK_NEAR(pt.heading, 0.0, 1e-9);
    CHECK_NEAR(pt.y, 2.0, 1e-9);
    CHECK_NEAR(pt.x, -7.0 - ext + g_work.length, 1e-6);

    const l2c_real up = kPi / 2.0;
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &sk, &up), L2C_STATIONARY_SKETCH);
    CHECK(g_work.valid == 1);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_EGO_HEADING);
    CHECK_STATUS(l2c_spline_eval(&g_work, 0.0, &pt), L2C_OK);
    CHECK_NEAR(pt.heading, up, 1e-9);
    CHECK_NEAR(pt.x, -7.0, 1e-9);
    CHECK_NEAR(pt.y, 2.0 - ext, 1e-6);

    // A moving sketch along +x: NULL heading follows the first segment, a
    // given heading of pi/2 makes the extension run along +y.
    const l2c_sketch line = make_sketch(line_points<11>(0.0, 0.0, 20.0, 0.0));
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &line, nullptr), L2C_OK);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_FIRST_SEGMENT);
    CHECK_STATUS(l2c_spline_eval(&g_work, 0.0, &pt), L2C_OK);
    CHECK_NEAR(pt.x, -ext, 1e-6);
    CHECK_STATUS(l2c_fit_baseline(&g_work, &p, &line, &up), L2C_OK);
    CHECK(g_work.report.extension_direction == L2C_EXTENSION_EGO_HEADING);
    CHECK_STATUS(l2c_spline_eval(&g_work, 0.0, &pt), L2C_OK);
    CHECK(pt.y < -0.5 * ext && pt.tangent_y > 0.5);
}

void test_query_errors()
{
    g_section = "query_errors";
    const l2c_baseline &b = g_line;
    g_copy = b;

    l2c_spline_point pt;
    l2c_frenet_point fp;
    std::array<double, 2> xy;

    CHECK_STATUS(l2c_spline_eval(&b, 1.0, nullptr), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_project(&b, 1.0, 1.0, nullptr), L2C_ERR_NULL_POINTER);

    fill_sentinel(pt);
    fill_sentinel(fp);
    fill_sentinel(xy);
    CHECK_STATUS(l2c_spline_eval(nullptr, 1.0, &pt), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_project(nullptr, 1.0, 1.0, &fp), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_to_cartesian(nullptr, 1.0, 0.0, &xy[0], &xy[1]), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_to_cartesian(&b, 1.0, 0.0, nullptr, &xy[1]), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_spline_to_cartesian(&b, 1.0, 0.0, &xy[0], nullptr), L2C_ERR_NULL_POINTER);

    CHECK_STATUS(l2c_spline_eval(&g_zeroed, 1.0, &pt), L2C_ERR_INVALID_BASELINE);
    CHECK_STATUS(l2c_spline_project(&g_zeroed, 1.0, 1.0, &fp), L2C_ERR_INVALID_BASELINE);
    CHECK_STATUS(l2c_spline_to_cartesian(&g_zeroed, 1.0, 0.0, &xy[0], &xy[1]),
                 L2C_ERR_INVALID_BASELINE);

    for (double nf : kNonFinite) {
        CHECK_STATUS(l2c_spline_eval(&b, nf, &pt), L2C_ERR_NON_FINITE);
        CHECK_STATUS(l2c_spline_project(&b, nf, 0.0, &fp), L2C_ERR_NON_FINITE);
        CHECK_STATUS(l2c_spline_project(&b, 0.0, nf, &fp), L2C_ERR_NON_FINITE);
        CHECK_STATUS(l2c_spline_to_cartesian(&b, nf, 0.0, &xy[0], &xy[1]), L2C_ERR_NON_FINITE);
        CHECK_STATUS(l2c_spline_to_cartesian(&b, 0.0, nf, &xy[0], &xy[1]), L2C_ERR_NON_FINITE);
    }
    CHECK_STATUS(l2c_spline_to_cartesian(&b, b.length + 1e-6, 0.0, &xy[0], &xy[1]),
                 L2C_ERR_OUT_OF_DOMAIN);
    CHECK(holds_sentinel(pt));
    CHECK(holds_sentinel(fp));
    CHECK(holds_sentinel(xy));
    CHECK(same_bytes(g_copy, b));  // const baseline not modified by queries
}

}  // namespace

int main()
{
    if (!test_abi_probe()) {
        std::printf("%u passed, %u failed\n", g_passed, g_failed);
        return 1;
    }
    test_version_and_status();
    test_params();
    test_fit_and_queries_straight();
    test_circle();
    test_fit_errors();
    test_stationary_and_heading();
    test_query_errors();
    std::printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
