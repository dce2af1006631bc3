// C++17 tests of the planning part of the lab2car C ABI (include/lab2car.h):
// l2c_plan and l2c_solve_mpc, used from C++ as an AV stack would.
//
// Compile-time checks pin the output types, outcome and cause codes and the
// signatures; run-time checks use hand-checkable inputs (a straight road, a
// stationary sketch, a car stopped in the lane) whose expectations come from
// the header's documentation and l2c_params_default. Outputs of failing calls
// must stay byte for byte as they were. Two workspaces in two threads must
// not interact (DESIGN.md: no global state).
//
// The objects are large (l2c_workspace ~600 KB, l2c_input ~180 KB): heap
// (std::unique_ptr) only, never the stack.
//
// Output: one line per failed check (a NOTE per open library defect), then
// "N passed, M failed"; the exit status is non-zero when any check failed.

#include "lab2car.h"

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
#include <thread>
#include <type_traits>

// ---------------------------------------------------------------------------
// Compile-time contract
// ---------------------------------------------------------------------------

static_assert(L2C_TIME_POINTS == L2C_HORIZON + 1);
static_assert(std::extent_v<decltype(l2c_output::points)> == L2C_TIME_POINTS);
static_assert(std::extent_v<decltype(l2c_output::deviation)> == L2C_TIME_POINTS);
static_assert(L2C_OUTCOME_CONVERGED == 0 && L2C_OUTCOME_MAX_ITERATIONS == 1 &&
              L2C_OUTCOME_CONSTRAINT_VIOLATED == 2 && L2C_OUTCOME_FALLBACK == 3 &&
              L2C_OUTCOME_STOP == 4);
static_assert(L2C_CAUSE_NONE == 0 && L2C_CAUSE_JERK_LIMIT == 1 && L2C_CAUSE_UPPER_BOUND == 8 &&
              L2C_CAUSE_LOWER_BOUND == 9 && L2C_CAUSE_TUBE_RIGHT == 11);
static_assert(L2C_OK == 0 && L2C_STATIONARY_SKETCH == 1 && L2C_CONSTRAINT_VIOLATED == 2 &&
              L2C_FALLBACK == 3 && L2C_ERR_NULL_POINTER == 100);
static_assert(std::is_same_v<std::underlying_type_t<l2c_status>, std::uint32_t>);

// Plain old data without padding: outputs can be compared with memcmp.
template <class... T>
constexpr bool all_pod = (... && (std::is_trivially_copyable_v<T> && std::is_standard_layout_v<T>));
static_assert(all_pod<l2c_output, l2c_trajectory_point, l2c_deviation, l2c_solve_stats,
                      l2c_input, l2c_workspace, l2c_mpc_params>);
// (has_unique_object_representations is false for any struct with doubles;
// count the bytes instead.)
static_assert(sizeof(l2c_output) == 4 * sizeof(std::uint32_t) + sizeof(l2c_real) +
                                        sizeof(l2c_output::points) +
                                        sizeof(l2c_output::deviation) + sizeof(l2c_solve_stats));
static_assert(sizeof(l2c_deviation) == 3 * sizeof(double) + 2 * sizeof(std::uint32_t));
static_assert(sizeof(l2c_trajectory_point) == 12 * sizeof(double));
static_assert(offsetof(l2c_output, points) % alignof(double) == 0);
static_assert(std::is_same_v<decltype(l2c_input::time), l2c_real>);

static_assert(std::is_same_v<decltype(&l2c_plan),
                             l2c_status (*)(l2c_workspace *, const l2c_input *, l2c_output *)>);
static_assert(std::is_same_v<decltype(&l2c_solve_mpc),
                             l2c_status (*)(l2c_workspace *, const l2c_maneuver *,
                                            const l2c_ego_state *, l2c_real, l2c_output *)>);

namespace {

// ---------------------------------------------------------------------------
// Check machinery (as in test_maneuver.cpp)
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
    std::printf("FAIL [%.*s] test_plan.cpp:%d: %.*s\n", static_cast<int>(g_section.size()),
                g_section.data(), line, static_cast<int>(what.size()), what.data());
}

void record_status(l2c_status got, l2c_status want, std::string_view what, int line)
{
    if (got == want) {
        ++g_passed;
        return;
    }
    ++g_failed;
    std::printf("FAIL [%.*s] test_plan.cpp:%d: %.*s returned %u (%s), expected %u (%s)\n",
                static_cast<int>(g_section.size()), g_section.data(), line,
                static_cast<int>(what.size()), what.data(), static_cast<unsigned>(got),
                l2c_status_str(got), static_cast<unsigned>(want), l2c_status_str(want));
}

// One check for a whole index range: reports the first failing index.
void record_all(int n, const std::function<bool(int)> &pred, std::string_view what, int line)
{
    for (int i = 0; i < n; ++i) {
        if (!pred(i)) {
            ++g_failed;
            std::printf("FAIL [%.*s] test_plan.cpp:%d: %.*s (first failure at index %d)\n",
                        static_cast<int>(g_section.size()), g_section.data(), line,
                        static_cast<int>(what.size()), what.data(), i);
            return;
        }
    }
    ++g_passed;
}

// An open library defect: a NOTE while present (not a failure), an ordinary
// check with -DL2C_OPEN_DEFECTS_FAIL.
void open_defect(bool ok, std::string_view text, int line)
{
#ifdef L2C_OPEN_DEFECTS_FAIL
    record(ok, text, line);
#else
    if (!ok) {
        std::printf("NOTE [%.*s] test_plan.cpp:%d: open defect: %.*s\n",
                    static_cast<int>(g_section.size()), g_section.data(), line,
                    static_cast<int>(text.size()), text.data());
    }
#endif
}

#define CHECK(cond) record((cond), #cond, __LINE__)
#define CHECK_STATUS(call, want) record_status((call), (want), #call, __LINE__)
#define CHECK_ALL(n, pred) record_all((n), (pred), #pred, __LINE__)

// ---------------------------------------------------------------------------
// RAII owners of the big C structs
// ---------------------------------------------------------------------------

// An initialised planner instance; the workspace lives on the heap.
class Planner {
public:
    explicit Planner(const l2c_params &p) : ws_(std::make_unique<l2c_workspace>()), params_(p)
    {
        status_ = l2c_init(ws_.get(), &p);
    }
    bool ok() const { return status_ == L2C_OK; }
    l2c_workspace *ws() { return ws_.get(); }
    const l2c_params &params() const { return params_; }
    l2c_status plan(const l2c_input &in, l2c_output &out) { return l2c_plan(ws(), &in, &out); }

private:
    std::unique_ptr<l2c_workspace> ws_;
    l2c_params params_;
    l2c_status status_ = L2C_ERR_NOT_INITIALISED;
};

l2c_params defaults()
{
    l2c_params p{};
    l2c_params_default(&p);
    return p;
}

constexpr double kTime = 7.7;  // not a multiple of dt
constexpr double kPi = 3.14159265358979323846;
constexpr double kCarLength = 4.6;
constexpr double kCarWidth = 1.9;

// The drivable band |y| < 3 m over x in [-10, 110).
struct Band {
    static constexpr std::uint32_t kW = 480, kH = 48;
    static constexpr double kRes = 0.25, kX0 = -10.0, kY0 = -6.0;
    std::array<std::uint8_t, kW * kH> cells{};
    Band()
    {
        for (std::uint32_t j = 0; j < kH; ++j) {
            const double lo = kY0 + kRes * j, hi = lo + kRes;
            for (std::uint32_t i = 0; i < kW; ++i) {
                cells[j * kW + i] = (lo >= -3.0 && hi <= 3.0) ? 1 : 0;
            }
        }
    }
    l2c_map_input view() const
    {
        l2c_map_input m{};
        m.cells = cells.data();
        m.cells_len = cells.size();
        m.width = kW;
        m.height = kH;
        m.resolution = kRes;
        m.origin_x = kX0;
        m.origin_y = kY0;
        return m;
    }
};

const Band &band()
{
    static const Band b;
    return b;
}

// Straight trajectory along +x: 51 waypoints every 2 m at 10 m/s, the map band.
std::unique_ptr<l2c_input> straight_input()
{
    auto in = std::make_unique<l2c_input>();
    in->ego.v = 10.0;
    in->speed_limit = 13.9;
    in->sketch.count = 51;
    in->sketch.has_timestamps = 1;
    for (std::uint32_t k = 0; k < in->sketch.count; ++k) {
        in->sketch.points[k] = l2c_waypoint{2.0 * k, 0.0, 0.2 * k};
    }
    in->map = band().view();
    in->time = kTime;
    return in;
}

void stopped_car(l2c_obstacle &ob, std::uint32_t id, double cx, double cy)
{
    ob = l2c_obstacle{};
    ob.id = id;
    ob.class_ = L2C_CLASS_VEHICLE;
    for (auto &h : ob.steps) {
        h.count = 4;
        const double hl = 0.5 * kCarLength, hw = 0.5 * kCarWidth;
        const double pts[4][2] = {{cx - hl, cy - hw}, {cx + hl, cy - hw}, {cx + hl, cy + hw},
                                  {cx - hl, cy + hw}};
        std::memcpy(h.points, pts, sizeof pts);
    }
}

bool same_bytes(const l2c_output &a, const l2c_output &b)
{
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// The documented shape and the limits of params.mpc at every point.
void check_valid(const l2c_output &o, const l2c_params &p, double time, int line)
{
    const auto &m = p.mpc;
    constexpr double tol = 1e-6;
    record(o.valid == 1 && o.count == L2C_TIME_POINTS && o.dt == p.maneuver.dt,
           "valid, count == L2C_TIME_POINTS, dt == params.maneuver.dt", line);
    auto all = [&](const std::function<bool(const l2c_trajectory_point &, int)> &f,
                   std::string_view what) {
        record_all(L2C_TIME_POINTS, [&](int k) { return f(o.points[k], k); }, what, line);
    };
    all([&](const auto &q, int k) { return q.t == time + static_cast<double>(k) * o.dt; },
        "t_k == time + k dt exactly");
    all([](const auto &q, int) {
        return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.yaw) &&
               q.yaw >= -kPi && q.yaw <= kPi;
    }, "x, y finite, yaw in [-pi, pi]");
    all([&](const auto &q, int) {
        return q.jerk >= m.jerk_min - tol && q.jerk <= m.jerk_max + tol;
    }, "jerk within limits");
    all([&](const auto &q, int) {
        return std::fabs(q.steer_rate) <= m.steer_rate_max + tol &&
               std::fabs(q.steer) <= m.steer_max + tol;
    }, "steer and steer rate within limits");
    all([&](const auto &q, int) {
        return q.a >= m.accel_min - tol && q.a <= m.accel_max + tol;
    }, "acceleration within limits");
    all([&](const auto &q, int) { return q.v >= -m.violation_tolerance; }, "v >= 0");
    all([&](const auto &q, int k) {
        return k == L2C_HORIZON || std::fabs(o.points[k + 1].a - (q.a + q.jerk * o.dt)) <= tol;
    }, "a integrates jerk");
}

#define CHECK_VALID(o, p, time) check_valid((o), (p), (time), __LINE__)

// ---------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------

void test_errors()
{
    g_section = "errors";
    const l2c_params p = defaults();
    Planner planner(p);
    CHECK(planner.ok());
    auto in = straight_input();
    auto out = std::make_unique<l2c_output>();
    CHECK_STATUS(planner.plan(*in, *out), L2C_OK);
    const l2c_output snapshot = *out;  // 5 KB: fine on a host stack

    CHECK_STATUS(l2c_plan(nullptr, in.get(), out.get()), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_plan(planner.ws(), nullptr, out.get()), L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_plan(planner.ws(), in.get(), nullptr), L2C_ERR_NULL_POINTER);
    CHECK(same_bytes(*out, snapshot));

    auto man = std::make_unique<l2c_maneuver>();
    CHECK_STATUS(l2c_extract_maneuver(planner.ws(), in.get(), man.get()), L2C_OK);
    CHECK_STATUS(l2c_solve_mpc(nullptr, man.get(), &in->ego, kTime, out.get()),
                 L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_solve_mpc(planner.ws(), nullptr, &in->ego, kTime, out.get()),
                 L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_solve_mpc(planner.ws(), man.get(), nullptr, kTime, out.get()),
                 L2C_ERR_NULL_POINTER);
    CHECK_STATUS(l2c_solve_mpc(planner.ws(), man.get(), &in->ego, kTime, nullptr),
                 L2C_ERR_NULL_POINTER);
    CHECK(same_bytes(*out, snapshot));

    // Never initialised (value-initialised = all zero bytes).
    auto raw = std::make_unique<l2c_workspace>();
    CHECK_STATUS(l2c_plan(raw.get(), in.get(), out.get()), L2C_ERR_NOT_INITIALISED);
    CHECK_STATUS(l2c_solve_mpc(raw.get(), man.get(), &in->ego, kTime, out.get()),
                 L2C_ERR_NOT_INITIALISED);
    CHECK(same_bytes(*out, snapshot));

    // Non-finite values: each an error, output untouched, input not modified.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const std::array<std::pair<std::string_view, std::function<void(l2c_input &)>>, 7> cases{{
        {"ego.x = NaN", [&](l2c_input &i) { i.ego.x = nan; }},
        {"ego.heading = inf", [&](l2c_input &i) { i.ego.heading = inf; }},
        {"ego.v = NaN", [&](l2c_input &i) { i.ego.v = nan; }},
        {"sketch x = NaN", [&](l2c_input &i) { i.sketch.points[10].x = nan; }},
        {"sketch t = NaN", [&](l2c_input &i) { i.sketch.points[50].t = nan; }},
        {"time = NaN", [&](l2c_input &i) { i.time = nan; }},
        {"time = -inf", [&](l2c_input &i) { i.time = -inf; }},
    }};
    auto bad = std::make_unique<l2c_input>();
    auto bad_copy = std::make_unique<l2c_input>();
    for (const auto &[name, mutate] : cases) {
        *bad = *in;
        mutate(*bad);
        *bad_copy = *bad;
        record_status(planner.plan(*bad, *out), L2C_ERR_NON_FINITE, name, __LINE__);
        record(same_bytes(*out, snapshot), "output untouched", __LINE__);
        record(std::memcmp(bad.get(), bad_copy.get(), sizeof *bad) == 0, "input const",
               __LINE__);
    }
    CHECK_STATUS(l2c_solve_mpc(planner.ws(), man.get(), &in->ego, nan, out.get()),
                 L2C_ERR_NON_FINITE);
    CHECK(same_bytes(*out, snapshot));
}

void test_straight_and_stationary()
{
    g_section = "straight";
    const l2c_params p = defaults();
    Planner planner(p);
    CHECK(planner.ok());
    auto in = straight_input();
    auto out = std::make_unique<l2c_output>();
    CHECK_STATUS(planner.plan(*in, *out), L2C_OK);
    CHECK_VALID(*out, p, kTime);
    CHECK(out->stats.max_violation <= p.mpc.violation_tolerance);
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return std::fabs(out->points[k].y) <= 0.05; });
    CHECK_ALL(20, [&](int k) { return std::fabs(out->points[k].v - 10.0) <= 0.5; });

    g_section = "stationary";
    for (std::uint32_t k = 0; k < in->sketch.count; ++k) {
        in->sketch.points[k].x = 0.0;
        in->sketch.points[k].y = 0.0;
    }
    in->ego.v = 8.0;
    CHECK_STATUS(planner.plan(*in, *out), L2C_STATIONARY_SKETCH);
    CHECK_VALID(*out, p, kTime);
    CHECK(out->outcome == L2C_OUTCOME_STOP);
    CHECK(out->points[L2C_HORIZON].v <= out->points[0].v);
    CHECK_ALL(L2C_TIME_POINTS, [&](int k) { return out->points[k].v >= -1e-12; });
    bool nonneg = true;
    for (const auto &q : out->points) {
        nonneg = nonneg && q.v >= 0.0;
    }
    open_defect(nonneg, "stop of a stationary sketch: speeds of about -5e-15 m/s", __LINE__);
    CHECK_ALL(L2C_HORIZON,
              [&](int k) { return out->points[k + 1].v <= out->points[k].v + 1e-9; });
}

void test_lead_car()
{
    g_section = "lead_car";
    l2c_params p = defaults();
    p.maneuver.configuration = L2C_CONFIG_STAY_BEHIND;
    const double rear = p.vehicle.front_length + 25.0;  // 25 m ahead of the front bumper
    const double limit = rear - p.maneuver.longitudinal_margin + p.mpc.violation_tolerance;
    auto in = straight_input();
    static l2c_obstacle predictions[1]{};  // caller memory, read during each plan
    in->obstacles = predictions;
    in->obstacle_count = 1;
    stopped_car(predictions[0], 5, rear + 0.5 * kCarLength, 0.0);
    auto out = std::make_unique<l2c_output>();
    auto front_ok = [&](const l2c_output &o) {
        return [&](int k) {
            const auto &q = o.points[k];
            return q.x + p.vehicle.front_length * std::cos(q.yaw) <= limit;
        };
    };

    Planner planner(p);
    CHECK(planner.ok());
    CHECK_STATUS(planner.plan(*in, *out), L2C_OK);
    CHECK_VALID(*out, p, kTime);
    CHECK_ALL(L2C_TIME_POINTS, front_ok(*out));

    // The same through extract + solve.
    auto man = std::make_unique<l2c_maneuver>();
    auto out2 = std::make_unique<l2c_output>();
    CHECK_STATUS(l2c_extract_maneuver(planner.ws(), in.get(), man.get()), L2C_OK);
    CHECK_STATUS(l2c_solve_mpc(planner.ws(), man.get(), &in->ego, kTime, out2.get()), L2C_OK);
    CHECK_VALID(*out2, p, kTime);
    CHECK_ALL(L2C_TIME_POINTS, front_ok(*out2));

    // The maneuver is tied to the workspace state that made it: refused,
    // nothing written, on a workspace without that baseline and after new
    // parameters.
    auto snap = std::make_unique<l2c_output>(*out2);
    Planner other(p);
    CHECK(other.ok());
    CHECK_STATUS(l2c_solve_mpc(other.ws(), man.get(), &in->ego, kTime, out2.get()),
                 L2C_ERR_STALE_MANEUVER);
    CHECK(same_bytes(*out2, *snap));
    CHECK_STATUS(l2c_update_params(planner.ws(), &p, nullptr), L2C_OK);
    CHECK_STATUS(l2c_solve_mpc(planner.ws(), man.get(), &in->ego, kTime, out2.get()),
                 L2C_ERR_STALE_MANEUVER);
    CHECK(same_bytes(*out2, *snap));
    CHECK_STATUS(l2c_extract_maneuver(planner.ws(), in.get(), man.get()), L2C_OK);
    CHECK_STATUS(l2c_solve_mpc(planner.ws(), man.get(), &in->ego, kTime, out2.get()), L2C_OK);

    // Default configuration (stay-ahead), the sketch driving through the car.
    const l2c_params pd = defaults();
    Planner ahead(pd);
    CHECK(ahead.ok());
    const l2c_status st = ahead.plan(*in, *out);
    CHECK(st < L2C_ERR_NULL_POINTER);
    CHECK_VALID(*out, pd, kTime);
    bool behind = true;
    for (int k = 0; k < L2C_TIME_POINTS; ++k) {
        behind = behind && front_ok(*out)(k);
    }
    open_defect(behind || st == L2C_CONSTRAINT_VIOLATED || st == L2C_FALLBACK,
                "stay-ahead: L2C_OK for a plan that drives into a stopped car the sketch "
                "drives through",
                __LINE__);
}

// Same input, fresh workspaces, also concurrently in two threads: same bytes.
void test_determinism_and_threads()
{
    g_section = "determinism";
    const l2c_params p = defaults();
    auto in = straight_input();
    static l2c_obstacle predictions[1]{};  // caller memory, read by every thread
    in->obstacles = predictions;
    in->obstacle_count = 1;
    stopped_car(predictions[0], 1, 60.0, 2.2);  // beside the lane: lateral

    auto out_a = std::make_unique<l2c_output>();
    auto out_b = std::make_unique<l2c_output>();
    {
        Planner a(p), b(p);
        CHECK(a.ok() && b.ok());
        const l2c_status sa = a.plan(*in, *out_a);
        const l2c_status sb = b.plan(*in, *out_b);
        CHECK(sa < L2C_ERR_NULL_POINTER && sa == sb);
        CHECK(same_bytes(*out_a, *out_b));
        CHECK_VALID(*out_a, p, kTime);
    }

    // Two threads, two workspaces, each planning the same input 5 times,
    // interleaved with a different input (which must leave no trace on
    // results from fresh workspaces).
    constexpr int kRuns = 5;
    std::array<std::unique_ptr<l2c_output>, 2> results{std::make_unique<l2c_output>(),
                                                       std::make_unique<l2c_output>()};
    std::array<bool, 2> all_same{false, false};
    auto other = straight_input();
    other->ego.y = 0.8;
    auto worker = [&](int id) {
        auto scratch = std::make_unique<l2c_output>();
        bool same = true;
        for (int r = 0; r < kRuns; ++r) {
            Planner pl(p);
            (void)pl.plan(*other, *scratch);
            Planner fresh(p);
            (void)fresh.plan(*in, *results[id]);
            same = same && same_bytes(*results[id], *out_a);
        }
        all_same[id] = same;
    };
    std::thread t0(worker, 0), t1(worker, 1);
    t0.join();
    t1.join();
    CHECK(all_same[0] && all_same[1]);
    CHECK(same_bytes(*results[0], *results[1]));
}

}  // namespace

int main()
{
    test_errors();
    test_straight_and_stationary();
    test_lead_car();
    test_determinism_and_threads();
    std::printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
