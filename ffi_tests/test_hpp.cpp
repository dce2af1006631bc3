// C++17 test of the header-only wrapper include/lab2car.hpp: statuses as an
// enum class, the RAII planner (static and heap), spans over outputs, the
// map and obstacle helpers, and equality with the C calls it wraps. Runs
// under ASan + UBSan like the other tests; built with -fno-exceptions to
// show that the wrapper needs none.

#include "lab2car.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <type_traits>
#include <vector>

extern "C" {
#include "check.h"
}

// The enum class carries the C values.
static_assert(static_cast<std::uint32_t>(lab2car::Status::Ok) == L2C_OK);
static_assert(static_cast<std::uint32_t>(lab2car::Status::ErrAbiMismatch) == L2C_ERR_ABI_MISMATCH);
static_assert(static_cast<std::uint32_t>(lab2car::Status::ErrStaleManeuver) == L2C_ERR_STALE_MANEUVER);
static_assert(lab2car::is_success(lab2car::Status::Fallback));
static_assert(!lab2car::is_success(lab2car::Status::ErrNullPointer));
static_assert(!std::is_copy_constructible_v<lab2car::Planner>);
static_assert(!std::is_move_constructible_v<lab2car::Planner>);
static_assert(noexcept(std::declval<lab2car::Planner &>().plan(std::declval<const l2c_input &>(),
                                                               std::declval<l2c_output &>())));

namespace {

lab2car::Planner g_static_planner; // static placement, initialised in main
l2c_workspace g_c_ws;              // the same calls through the C API

void straight_input(l2c_input &in)
{
    in = l2c_input{};
    in.ego.v = 10.0;
    in.speed_limit = 13.9;
    in.sketch.count = 51;
    in.sketch.has_timestamps = 1;
    for (std::uint32_t k = 0; k < in.sketch.count; ++k) {
        in.sketch.points[k].x = 2.0 * k;
        in.sketch.points[k].t = 0.2 * k;
    }
    in.time = 1.5;
}

void test_status()
{
    g_section = "status";
    CHECK(std::strcmp(lab2car::to_string(lab2car::Status::Ok), l2c_status_str(L2C_OK)) == 0);
    CHECK(lab2car::to_c(lab2car::from_c(L2C_ERR_NON_FINITE)) == L2C_ERR_NON_FINITE);
    l2c_params p = lab2car::default_params();
    const char *field = nullptr;
    CHECK(lab2car::check(p, &field) == lab2car::Status::Ok);
    CHECK(field != nullptr && field[0] == '\0');
    p.maneuver.dt = -1.0;
    CHECK(lab2car::check(p, &field) == lab2car::Status::ErrInvalidParams);
    CHECK(field != nullptr && std::strcmp(field, "maneuver.dt") == 0);
}

void test_planner()
{
    g_section = "planner";
    const l2c_params p = lab2car::default_params();
    lab2car::Status st = lab2car::Status::ErrNumerical;
    auto heap = lab2car::Planner::create(p, &st);
    CHECK(heap != nullptr && st == lab2car::Status::Ok);
    l2c_params bad = p;
    bad.baseline.c_reg = 0.0;
    auto none = lab2car::Planner::create(bad, &st);
    CHECK(none == nullptr && st == lab2car::Status::ErrInvalidParams);
    if (!heap) {
        return;
    }
    CHECK(g_static_planner.init(p) == lab2car::Status::Ok);
    CHECK(l2c_init(&g_c_ws, &p) == L2C_OK);

    // The wrapper's plan is the C call's plan, bit for bit.
    auto in = std::make_unique<l2c_input>();
    straight_input(*in);
    auto out = std::make_unique<l2c_output>();
    auto out_c = std::make_unique<l2c_output>();
    CHECK(heap->plan(*in, *out) == lab2car::Status::Ok);
    CHECK(l2c_plan(&g_c_ws, in.get(), out_c.get()) == L2C_OK);
    CHECK(std::memcmp(out.get(), out_c.get(), sizeof *out) == 0);
    CHECK(g_static_planner.plan(*in, *out) == lab2car::Status::Ok);
    CHECK(std::memcmp(out.get(), out_c.get(), sizeof *out) == 0);

    // Spans view the output's points and deviations.
    const auto pts = lab2car::points(*out);
    CHECK(pts.size() == out->count && pts.size() == L2C_TIME_POINTS);
    CHECK(pts.data() == out->points);
    double t_prev = -1.0;
    bool increasing = true;
    for (const l2c_trajectory_point &q : pts) {
        increasing = increasing && q.t > t_prev;
        t_prev = q.t;
    }
    CHECK(increasing);
    CHECK(lab2car::deviations(*out).size() == out->count);
    CHECK(std::fabs(pts[0].x - in->ego.x) <= 1e-9);

    // Accessors.
    l2c_params q{};
    CHECK(heap->params(q) == lab2car::Status::Ok && std::memcmp(&q, &p, sizeof q) == 0);
    CHECK(heap->baseline() != nullptr && heap->baseline()->valid == 1u);
    CHECK(heap->last_maneuver() != nullptr && heap->last_maneuver()->valid == 1u);
    lab2car::Planner *fresh = new (std::nothrow) lab2car::Planner();
    CHECK(fresh != nullptr && fresh->baseline() == nullptr);
    if (fresh != nullptr) {
        CHECK(fresh->plan(*in, *out) == lab2car::Status::ErrNotInitialised);
    }
    delete fresh;

    // Extract + solve, warm start, update_params.
    auto man = std::make_unique<l2c_maneuver>();
    CHECK(heap->extract_maneuver(*in, *man) == lab2car::Status::Ok);
    CHECK(heap->solve_mpc(*man, in->ego, in->time, *out) == lab2car::Status::Ok);
    l2c_warm_start warm{};
    CHECK(heap->warm_start(warm) == lab2car::Status::Ok && warm.valid == 1u);
    CHECK(heap->set_warm_start(warm) == lab2car::Status::Ok);
    bool kept = false;
    CHECK(heap->update_params(p, &kept) == lab2car::Status::Ok && kept);
    l2c_params p2 = p;
    p2.maneuver.dt = 0.25;
    CHECK(heap->update_params(p2, &kept) == lab2car::Status::Ok && !kept);
    CHECK(heap->update_params(bad, &kept) == lab2car::Status::ErrInvalidParams);
}

void test_helpers()
{
    g_section = "helpers";
    const l2c_params p = lab2car::default_params();
    auto in = std::make_unique<l2c_input>();
    straight_input(*in);
    // A drivable band |y| < 3 m, 100 m long, at 0.25 m.
    const std::uint32_t w = 440, h = 32;
    std::vector<std::uint8_t> cells(static_cast<std::size_t>(w) * h);
    for (std::uint32_t j = 0; j < h; ++j) {
        const double y = -4.0 + 0.25 * j;
        for (std::uint32_t i = 0; i < w; ++i) {
            cells[j * w + i] = (y >= -3.0 && y + 0.25 <= 3.0) ? 1 : 0;
        }
    }
    lab2car::set_map(*in, {cells.data(), cells.size()}, w, h, 0.25, -10.0, -4.0);
    CHECK(in->map.cells == cells.data() && in->map.cells_len == cells.size());
    auto obstacles = std::make_unique<l2c_obstacle[]>(2);
    lab2car::set_obstacles(*in, {obstacles.get(), 0});
    CHECK(in->obstacle_count == 0u && in->obstacles == obstacles.get());
    auto out = std::make_unique<l2c_output>();
    CHECK(g_static_planner.init(p) == lab2car::Status::Ok);
    CHECK(lab2car::is_success(g_static_planner.plan(*in, *out)));
    // A short buffer is refused, the output untouched.
    lab2car::set_map(*in, {cells.data(), cells.size() - 1}, w, h, 0.25, -10.0, -4.0);
    out->valid = 7u;
    CHECK(g_static_planner.plan(*in, *out) == lab2car::Status::ErrInvalidArgument);
    CHECK(out->valid == 7u);
    lab2car::clear_map(*in);
    CHECK(in->map.cells == nullptr && in->map.cells_len == 0u);
    CHECK(g_static_planner.plan(*in, *out) == lab2car::Status::Ok);
}

} // namespace

int main()
{
    test_status();
    test_planner();
    test_helpers();
    std::printf("%u passed, %u failed\n", g_passed, g_failed);
    return g_failed == 0 ? 0 : 1;
}
