// plan_loop.cpp: lab2car in a 10 Hz planning loop, as a C++ AV stack would
// call it.
//
// The world: a straight two-lane road (a drivable raster of 400 m x 12 m at
// 0.25 m, lanes y in [-3.5, 0] and [0, 3.5], shoulders not drivable) and a
// lead car in the ego's lane that cruises, then brakes hard to a stop.
//
// Every 0.1 s cycle:
//   1. an "experimental planner" (IDM car following on the lead car's known
//      future) produces a rough sketch: 16 timestamped waypoints at 2 Hz;
//   2. prediction: the lead car's rectangle at every step k dt of the
//      lab2car horizon;
//   3. l2c_plan turns sketch + prediction + map into a feasible trajectory;
//   4. the "vehicle" executes the first 0.1 s of it (the trajectory
//      interpolated at t + 0.1 s).
// One summary line per simulated second, a final summary, and a nonzero
// exit status if the ego ever overlaps the lead car or a call fails.
//
// Build and run:   make -C c_examples run
//
// Memory: l2c_workspace (512 KiB) and the predictions (~5.6 KB per obstacle) are too big
// for a thread's stack; they live on the heap behind std::unique_ptr here
// (static storage works as well). The library itself never allocates.

#include "lab2car.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCyclePeriod = 0.1;  // [s], 10 Hz
constexpr int kCycles = 150;          // 15 s
constexpr double kSpeedLimit = 13.9;  // [m/s], 50 km/h
constexpr double kLaneWidth = 3.5;    // [m]
constexpr double kEgoLaneY = -0.5 * kLaneWidth;  // right lane centre

// ---------------------------------------------------------------------------
// The world
// ---------------------------------------------------------------------------

// A straight two-lane road along +x as a drivable raster.
class Road {
public:
    static constexpr double kOriginX = -20.0;
    static constexpr double kOriginY = -6.0;
    static constexpr double kResolution = 0.25;
    static constexpr std::uint32_t kWidth = 1600;  // 400 m
    static constexpr std::uint32_t kHeight = 48;   // 12 m

    Road() : cells_(static_cast<std::size_t>(kWidth) * kHeight, 0)
    {
        for (std::uint32_t row = 0; row < kHeight; ++row) {
            const double y_lo = kOriginY + kResolution * row;
            const double y_hi = y_lo + kResolution;
            const bool drivable = y_lo >= -kLaneWidth && y_hi <= kLaneWidth;
            std::fill_n(cells_.begin() + static_cast<std::ptrdiff_t>(row) * kWidth, kWidth,
                        drivable ? std::uint8_t{1} : std::uint8_t{0});
        }
    }

    // The raster as lab2car borrows it (valid while this Road lives).
    l2c_map_input view() const
    {
        l2c_map_input m{};
        m.cells = cells_.data();
        m.cells_len = cells_.size();
        m.width = kWidth;
        m.height = kHeight;
        m.resolution = kResolution;
        m.origin_x = kOriginX;
        m.origin_y = kOriginY;
        return m;
    }

private:
    std::vector<std::uint8_t> cells_;
};

// The lead car: cruises at v0 until brake_time, then brakes at `decel` to a
// stop. Its future is known exactly (a perfect prediction).
struct LeadCar {
    double x0 = 40.0;          // centre x at t = 0 [m]
    double y = kEgoLaneY;      // centre y [m]
    double v0 = 12.0;          // [m/s]
    double brake_time = 5.0;   // [s]
    double decel = 6.0;        // [m/s^2]
    double length = 4.6;       // [m]
    double width = 1.9;        // [m]

    double x_at(double t) const
    {
        if (t <= brake_time) {
            return x0 + v0 * t;
        }
        const double tau = std::min(t - brake_time, v0 / decel);
        return x0 + v0 * brake_time + v0 * tau - 0.5 * decel * tau * tau;
    }
    double v_at(double t) const
    {
        return t <= brake_time ? v0 : std::max(0.0, v0 - decel * (t - brake_time));
    }
    double rear_at(double t) const { return x_at(t) - 0.5 * length; }
};

// An oriented rectangle: centre, heading, half extents.
struct Box {
    double cx, cy, heading, half_length, half_width;

    std::array<std::array<double, 2>, 4> corners() const
    {
        const double c = std::cos(heading), s = std::sin(heading);
        const double local[4][2] = {{-half_length, -half_width},
                                    {half_length, -half_width},
                                    {half_length, half_width},
                                    {-half_length, half_width}};
        std::array<std::array<double, 2>, 4> out{};
        for (int i = 0; i < 4; ++i) {
            out[i] = {cx + c * local[i][0] - s * local[i][1],
                      cy + s * local[i][0] + c * local[i][1]};
        }
        return out;
    }
};

// Separating-axis test of two oriented rectangles (touching counts as overlap).
bool overlap(const Box &a, const Box &b)
{
    const auto ca = a.corners(), cb = b.corners();
    for (const Box *box : {&a, &b}) {
        const double axes[2][2] = {{std::cos(box->heading), std::sin(box->heading)},
                                   {-std::sin(box->heading), std::cos(box->heading)}};
        for (const auto &ax : axes) {
            double amin = INFINITY, amax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
            for (int i = 0; i < 4; ++i) {
                const double pa = ca[i][0] * ax[0] + ca[i][1] * ax[1];
                const double pb = cb[i][0] * ax[0] + cb[i][1] * ax[1];
                amin = std::min(amin, pa);
                amax = std::max(amax, pa);
                bmin = std::min(bmin, pb);
                bmax = std::max(bmax, pb);
            }
            if (amax < bmin || bmax < amin) {
                return false;
            }
        }
    }
    return true;
}

// The ego's footprint from its rear-axle state.
Box ego_box(const l2c_ego_state &ego, const l2c_vehicle_params &veh)
{
    const double centre = 0.5 * (veh.front_length - veh.rear_length);  // ahead of the axle
    return Box{ego.x + centre * std::cos(ego.heading), ego.y + centre * std::sin(ego.heading),
               ego.heading, 0.5 * (veh.front_length + veh.rear_length), 0.5 * veh.width};
}

// ---------------------------------------------------------------------------
// The experimental planner: IDM car following on the lead car's future
// ---------------------------------------------------------------------------

class IdmPlanner {
public:
    static constexpr std::uint32_t kWaypoints = 16;
    static constexpr double kWaypointPeriod = 0.5;  // 2 Hz -> t = 0 .. 7.5 s

    IdmPlanner(double front_length, bool ignore_lead)
        : front_length_(front_length), ignore_lead_(ignore_lead)
    {
    }

    // Writes the sketch (times relative to `now`) for an ego at rear-axle x
    // with speed v. With `ignore_lead` it is a constant-speed planner.
    void sketch(double now, double x, double v, const LeadCar &lead, l2c_sketch &out) const
    {
        if (ignore_lead_) {
            out.count = kWaypoints;
            out.has_timestamps = 1;
            for (std::uint32_t k = 0; k < kWaypoints; ++k) {
                out.points[k].t = kWaypointPeriod * k;
                out.points[k].x = x + std::max(v, 1.0) * out.points[k].t;
                out.points[k].y = kEgoLaneY;
            }
            return;
        }
        constexpr double step = 0.05;  // internal integration step [s]
        constexpr int substeps = 10;   // per waypoint
        out.count = kWaypoints;
        out.has_timestamps = 1;
        for (std::uint32_t k = 0; k < kWaypoints; ++k) {
            out.points[k].x = x;
            out.points[k].y = kEgoLaneY;
            out.points[k].t = kWaypointPeriod * k;
            for (int i = 0; i < substeps; ++i) {
                const double t = now + kWaypointPeriod * k + step * i;
                const double gap = lead.rear_at(t) - (x + front_length_);
                const double a = accel(v, lead.v_at(t), gap);
                v = std::max(0.0, v + a * step);
                x += v * step;
            }
        }
    }

private:
    // Intelligent Driver Model acceleration [m/s^2].
    static double accel(double v, double v_lead, double gap)
    {
        constexpr double a_max = 1.5, b = 2.5, headway = 1.5, s0 = 4.0;
        const double s_star =
            s0 + std::max(0.0, v * headway + v * (v - v_lead) / (2.0 * std::sqrt(a_max * b)));
        const double ratio = s_star / std::max(gap, 0.1);
        const double a = a_max * (1.0 - std::pow(v / kSpeedLimit, 4) - ratio * ratio);
        return std::clamp(a, -9.0, a_max);
    }

    double front_length_;
    bool ignore_lead_;
};

double wrap_angle(double a)
{
    while (a > kPi) a -= 2.0 * kPi;
    while (a < -kPi) a += 2.0 * kPi;
    return a;
}

// The trajectory at time t (linear interpolation between its points).
l2c_ego_state sample(const l2c_output &out, double t)
{
    const std::uint32_t last = out.count - 1;
    std::uint32_t k = 0;
    while (k + 1 < last && out.points[k + 1].t <= t) {
        ++k;
    }
    const l2c_trajectory_point &p = out.points[k];
    const l2c_trajectory_point &q = out.points[k + 1];
    const double f = std::clamp((t - p.t) / (q.t - p.t), 0.0, 1.0);
    auto lerp = [f](double a, double b) { return a + f * (b - a); };
    l2c_ego_state e{};
    e.x = lerp(p.x, q.x);
    e.y = lerp(p.y, q.y);
    e.heading = wrap_angle(p.yaw + f * wrap_angle(q.yaw - p.yaw));
    e.v = lerp(p.v, q.v);
    e.a = lerp(p.a, q.a);
    e.steer = lerp(p.steer, q.steer);
    return e;
}

const char *cause_name(std::uint32_t cause)
{
    switch (cause) {
    case L2C_CAUSE_NONE: return "none";
    case L2C_CAUSE_JERK_LIMIT: return "jerk limit";
    case L2C_CAUSE_STEER_RATE_LIMIT: return "steer-rate limit";
    case L2C_CAUSE_ACCEL_LIMIT: return "accel limit";
    case L2C_CAUSE_STEER_LIMIT: return "steer limit";
    case L2C_CAUSE_SPEED: return "speed";
    case L2C_CAUSE_LATERAL_ACCEL_LIMIT: return "lateral-accel limit";
    case L2C_CAUSE_FRENET: return "frenet";
    case L2C_CAUSE_UPPER_BOUND: return "stay behind";
    case L2C_CAUSE_LOWER_BOUND: return "stay ahead";
    case L2C_CAUSE_TUBE_LEFT: return "left tube";
    case L2C_CAUSE_TUBE_RIGHT: return "right tube";
    default: return "?";
    }
}

std::string source_name(std::uint32_t source)
{
    switch (source) {
    case L2C_SOURCE_NONE: return "";
    case L2C_SOURCE_MAP: return " (map)";
    case L2C_SOURCE_DOMAIN: return " (baseline end)";
    case L2C_SOURCE_NARROW_TUBE: return " (narrow tube)";
    default:
        return source >= L2C_SOURCE_OBSTACLE
                   ? " (obstacle " + std::to_string(source - L2C_SOURCE_OBSTACLE) + ")"
                   : " (?)";
    }
}

// "cause (source) at +t s" of the first constrained step, "-" if none.
std::string first_deviation(const l2c_output &out)
{
    for (std::uint32_t k = 0; k < out.count; ++k) {
        const l2c_deviation &d = out.deviation[k];
        if (d.cause != L2C_CAUSE_NONE) {
            char at[32];
            std::snprintf(at, sizeof at, " at +%.1f s", out.dt * k);
            return cause_name(d.cause) + source_name(d.source) + at;
        }
    }
    return "-";
}

}  // namespace

int main(int argc, char **argv)
{
    // Planner: "idm" (default), whose sketch follows the lead car, or
    // "constant", whose sketch ignores it and keeps the current speed, so
    // that lab2car alone has to stop the car.
    // Configuration: "stay-ahead" (the library's default) or "stay-behind";
    // by default stay-ahead for idm and stay-behind for constant. In
    // stay-ahead lab2car takes the sketch's word for whether to end up
    // behind or ahead of an actor, so a sketch that drives through the
    // stopped lead car is not a stay-ahead use case (try
    // `plan_loop constant stay-ahead`).
    const std::string mode = argc > 1 ? argv[1] : "idm";
    const std::string config =
        argc > 2 ? argv[2] : (mode == "constant" ? "stay-behind" : "stay-ahead");
    if (argc > 3 || (mode != "idm" && mode != "constant") ||
        (config != "stay-ahead" && config != "stay-behind")) {
        std::fprintf(stderr, "usage: %s [idm|constant] [stay-ahead|stay-behind]\n", argv[0]);
        return EXIT_FAILURE;
    }

    // lab2car through its C++ wrapper (include/lab2car.hpp): the planner
    // owns its 512 KiB workspace on the heap; nothing throws.
    l2c_params params = lab2car::default_params();
    params.maneuver.configuration =
        config == "stay-ahead" ? L2C_CONFIG_STAY_AHEAD : L2C_CONFIG_STAY_BEHIND;
    const char *bad_field = nullptr;
    if (lab2car::check(params, &bad_field) != lab2car::Status::Ok) {
        std::fprintf(stderr, "invalid parameter %s\n", bad_field);
        return EXIT_FAILURE;
    }
    lab2car::Status init_status = lab2car::Status::Ok;
    std::unique_ptr<lab2car::Planner> planner = lab2car::Planner::create(params, &init_status);
    if (!planner) {
        std::fprintf(stderr, "l2c_init: %s\n", lab2car::to_string(init_status));
        return EXIT_FAILURE;
    }
    const l2c_vehicle_params &veh = params.vehicle;
    const double dt = params.maneuver.dt;

    const Road road;
    const LeadCar lead;
    const IdmPlanner idm(veh.front_length, mode == "constant");

    auto input = std::make_unique<l2c_input>();    // ~2 KB, zeroed
    auto output = std::make_unique<l2c_output>();  // ~5 KB
    // The predictions stay in the stack's own memory; the input points to them.
    auto predictions = std::make_unique<l2c_obstacle[]>(1);
    input->speed_limit = kSpeedLimit;
    input->map = road.view();
    input->obstacles = predictions.get();
    input->obstacle_count = 1;
    l2c_obstacle &lead_pred = predictions[0];
    lead_pred.id = 7;
    lead_pred.class_ = L2C_CLASS_VEHICLE;

    l2c_ego_state ego{};
    ego.x = 0.0;
    ego.y = kEgoLaneY;
    ego.heading = 0.0;
    ego.v = 12.0;

    std::printf("lab2car %s: 10 Hz loop, %d cycles, %s planner, %s; the lead car brakes at "
                "%.1f m/s^2 at t = %.1f s\n",
                l2c_version(), kCycles, mode == "idm" ? "IDM" : "constant-speed",
                config.c_str(), lead.decel, lead.brake_time);
    std::printf("sizeof: l2c_workspace %zu, l2c_input %zu, l2c_output %zu bytes\n\n",
                sizeof(l2c_workspace), sizeof(l2c_input), sizeof(l2c_output));
    std::printf("%6s %8s %7s %7s %4s  %-34s %s\n", "t [s]", "x [m]", "v [m/s]", "gap [m]",
                "sqp", "first deviation", "status");

    std::map<std::string, int> statuses;
    double min_gap = INFINITY, min_gap_time = 0.0;
    double max_jerk = 0.0, max_jerk_time = 0.0;
    double max_solve_us = 0.0, total_solve_us = 0.0;
    int clamped_speeds = 0;
    double most_negative_v = 0.0;
    bool collided = false;

    for (int cycle = 0; cycle < kCycles; ++cycle) {
        const double now = kCyclePeriod * cycle;

        // 1. The experimental planner's sketch.
        idm.sketch(now, ego.x, ego.v, lead, input->sketch);

        // 2. Prediction of the lead car on the grid t_k = now + k dt.
        for (int k = 0; k < L2C_TIME_POINTS; ++k) {
            const Box b{lead.x_at(now + dt * k), lead.y, 0.0, 0.5 * lead.length, 0.5 * lead.width};
            l2c_hull_step &h = lead_pred.steps[k];
            const auto c = b.corners();
            h.count = 4;
            for (int i = 0; i < 4; ++i) {
                h.points[i][0] = c[i][0];
                h.points[i][1] = c[i][1];
            }
        }

        // 3. Plan.
        input->ego = ego;
        input->time = now;
        const auto t0 = std::chrono::steady_clock::now();
        const lab2car::Status status = planner->plan(*input, *output);
        const l2c_status st = lab2car::to_c(status);
        const double us =
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
                .count();
        max_solve_us = std::max(max_solve_us, us);
        total_solve_us += us;
        if (!lab2car::is_success(status)) {
            std::fprintf(stderr, "t = %.1f s: l2c_plan failed: %s (%u)\n", now,
                         l2c_status_str(st), static_cast<unsigned>(st));
            return EXIT_FAILURE;
        }
        statuses[l2c_status_str(st)]++;

        const double gap_now = lead.rear_at(now) - (ego.x + veh.front_length);
        if (cycle % 10 == 0) {
            std::printf("%6.1f %8.2f %7.2f %7.2f %4u  %-34s %s\n", now, ego.x, ego.v, gap_now,
                        static_cast<unsigned>(output->stats.sqp_iterations),
                        first_deviation(*output).c_str(), l2c_status_str(st));
        }

        // 4. Execute the first 0.1 s.
        const double applied_jerk = std::fabs(output->points[0].jerk);
        if (applied_jerk > max_jerk) {
            max_jerk = applied_jerk;
            max_jerk_time = now;
        }
        ego = sample(*output, now + kCyclePeriod);
        if (ego.v < 0.0) {  // v >= 0 is a (softened) constraint of the MPC
            ++clamped_speeds;
            most_negative_v = std::min(most_negative_v, ego.v);
            ego.v = 0.0;
        }

        const double next = now + kCyclePeriod;
        const double gap = lead.rear_at(next) - (ego.x + veh.front_length);
        if (gap < min_gap) {
            min_gap = gap;
            min_gap_time = next;
        }
        const Box lead_box{lead.x_at(next), lead.y, 0.0, 0.5 * lead.length, 0.5 * lead.width};
        if (overlap(ego_box(ego, veh), lead_box)) {
            std::printf("COLLISION at t = %.1f s: ego x %.2f, lead rear %.2f\n", next, ego.x,
                        lead.rear_at(next));
            collided = true;
        }
    }

    const double end = kCyclePeriod * kCycles;
    std::printf("\nsummary over %.1f s (%d cycles):\n", end, kCycles);
    std::printf("  final ego        x %.2f m, v %.2f m/s; lead car x %.2f m, v %.2f m/s\n",
                ego.x, ego.v, lead.x_at(end), lead.v_at(end));
    std::printf("  min gap          %.2f m (t = %.1f s; longitudinal margin %.2f m)\n", min_gap,
                min_gap_time, params.maneuver.longitudinal_margin);
    std::printf("  max |jerk|       %.2f m/s^3 applied (t = %.1f s; limits [%.1f, %.1f])\n",
                max_jerk, max_jerk_time, params.mpc.jerk_min, params.mpc.jerk_max);
    std::printf("  statuses        ");
    for (const auto &[name, n] : statuses) {
        std::printf(" %s: %d;", name.c_str(), n);
    }
    std::printf("\n  l2c_plan time    mean %.0f us, max %.0f us (wall clock)\n",
                total_solve_us / kCycles, max_solve_us);
    if (clamped_speeds > 0) {
        std::printf("  NOTE: %d sampled speeds below 0 clamped (lowest %.3g m/s)\n",
                    clamped_speeds, most_negative_v);
    }
    std::printf("  collision        %s\n", collided ? "YES" : "no");
    return collided ? EXIT_FAILURE : EXIT_SUCCESS;
}
