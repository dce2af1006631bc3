/*
 * lab2car.hpp: a header-only C++17 wrapper of the lab2car C ABI (lab2car.h).
 *
 * - lab2car::Planner owns one l2c_workspace (512 KiB): place it in static
 *   storage or create it on the heap with Planner::create(); it is neither
 *   copied nor moved (the workspace never moves in memory).
 * - lab2car::Status is an enum class over l2c_status; every function is
 *   noexcept and reports failure by its status (no exceptions required:
 *   builds with -fno-exceptions).
 * - lab2car::Span<T> is a non-owning view of a fixed array with its count
 *   (C++17 has no std::span); points() and deviations() view an output.
 *
 * The C contract holds unchanged: SI units, one map frame, caller-owned
 * memory, outputs untouched on an error. Link exactly as for lab2car.h.
 */
#ifndef LAB2CAR_HPP
#define LAB2CAR_HPP

#include "lab2car.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>

namespace lab2car {

/* Outcome of a call: the values of l2c_status. */
enum class Status : std::uint32_t {
    Ok = L2C_OK,
    StationarySketch = L2C_STATIONARY_SKETCH,
    ConstraintViolated = L2C_CONSTRAINT_VIOLATED,
    Fallback = L2C_FALLBACK,
    ErrNullPointer = L2C_ERR_NULL_POINTER,
    ErrInvalidParams = L2C_ERR_INVALID_PARAMS,
    ErrNonFinite = L2C_ERR_NON_FINITE,
    ErrEmptySketch = L2C_ERR_EMPTY_SKETCH,
    ErrTooManyWaypoints = L2C_ERR_TOO_MANY_WAYPOINTS,
    ErrUnsortedTimestamps = L2C_ERR_UNSORTED_TIMESTAMPS,
    ErrInvalidBaseline = L2C_ERR_INVALID_BASELINE,
    ErrOutOfDomain = L2C_ERR_OUT_OF_DOMAIN,
    ErrNumerical = L2C_ERR_NUMERICAL,
    ErrInvalidArgument = L2C_ERR_INVALID_ARGUMENT,
    ErrOutOfRange = L2C_ERR_OUT_OF_RANGE,
    ErrNotInitialised = L2C_ERR_NOT_INITIALISED,
    ErrSketchNotConnected = L2C_ERR_SKETCH_NOT_CONNECTED,
    ErrAbiMismatch = L2C_ERR_ABI_MISMATCH,
    ErrStaleManeuver = L2C_ERR_STALE_MANEUVER,
    ErrEgoAccel = L2C_ERR_EGO_ACCEL,
    ErrEgoSteer = L2C_ERR_EGO_STEER,
    ErrEgoLateralAccel = L2C_ERR_EGO_LATERAL_ACCEL,
};

/* The C value of a status and back. */
constexpr Status from_c(l2c_status s) noexcept { return static_cast<Status>(s); }
constexpr l2c_status to_c(Status s) noexcept { return static_cast<l2c_status>(s); }

/* True for L2C_OK and the outcomes below 100 (the output is valid). */
constexpr bool is_success(Status s) noexcept
{
    return static_cast<std::uint32_t>(s) < static_cast<std::uint32_t>(Status::ErrNullPointer);
}

/* Static description of a status (never NULL, never freed). */
inline const char *to_string(Status s) noexcept
{
    return l2c_status_str(static_cast<std::uint32_t>(s));
}

/* A non-owning view of `size` consecutive T (a fixed array and its count). */
template <class T>
class Span {
public:
    constexpr Span() noexcept = default;
    constexpr Span(T *data, std::size_t size) noexcept : data_(data), size_(size) {}
    constexpr T *data() const noexcept { return data_; }
    constexpr std::size_t size() const noexcept { return size_; }
    constexpr bool empty() const noexcept { return size_ == 0; }
    constexpr T *begin() const noexcept { return data_; }
    constexpr T *end() const noexcept { return data_ + size_; }
    /* Unchecked, as for an array: i < size(). */
    constexpr T &operator[](std::size_t i) const noexcept { return data_[i]; }

private:
    T *data_ = nullptr;
    std::size_t size_ = 0;
};

/* The trajectory of an output: out.count points at time + k dt. */
inline Span<const l2c_trajectory_point> points(const l2c_output &out) noexcept
{
    const std::size_t n = out.count <= L2C_TIME_POINTS ? out.count : 0;
    return {out.points, n};
}

/* The deviation report of an output, one entry per point. */
inline Span<const l2c_deviation> deviations(const l2c_output &out) noexcept
{
    const std::size_t n = out.count <= L2C_TIME_POINTS ? out.count : 0;
    return {out.deviation, n};
}

/* The default parameters (every field set from the library's constants). */
inline l2c_params default_params() noexcept
{
    l2c_params p{};
    (void)l2c_params_default(&p);
    return p;
}

/* l2c_params_check: the status of the parameters and, on an error, the
 * dotted name of the offending field ("" on Ok; static, never freed). */
inline Status check(const l2c_params &params, const char **field = nullptr) noexcept
{
    return from_c(l2c_params_check(&params, field));
}

/* Points an input at the caller's obstacle predictions (read during
 * each call; keep them alive). More than L2C_MAX_OBSTACLES is refused by
 * the library, never truncated. */
inline void set_obstacles(l2c_input &in, Span<const l2c_obstacle> obstacles) noexcept
{
    in.obstacles = obstacles.data();
    in.obstacle_count = static_cast<std::uint32_t>(obstacles.size());
}

/* The map of an input: `cells` is width x height bytes, row-major, row 0
 * at origin_y (nonzero = drivable); `cells.size()` is its length. */
inline void set_map(l2c_input &in, Span<const std::uint8_t> cells, std::uint32_t width,
                    std::uint32_t height, double resolution, double origin_x,
                    double origin_y) noexcept
{
    in.map.cells = cells.data();
    in.map.cells_len = cells.size();
    in.map.width = width;
    in.map.height = height;
    in.map.resolution = resolution;
    in.map.origin_x = origin_x;
    in.map.origin_y = origin_y;
}

/* No map (the Map configurations then see no static obstacles). */
inline void clear_map(l2c_input &in) noexcept { in.map = l2c_map_input{}; }

/* One planner instance: an l2c_workspace and the calls on it. */
class Planner {
public:
    /* An uninitialised planner (all-zero workspace): for static storage,
     * e.g. `static lab2car::Planner planner;`, then init(). */
    Planner() noexcept = default;
    Planner(const Planner &) = delete;
    Planner &operator=(const Planner &) = delete;
    Planner(Planner &&) = delete;
    Planner &operator=(Planner &&) = delete;
    ~Planner() = default; /* nothing to release: the library never allocates */

    /* A heap planner initialised with `params`; nullptr when the memory is
     * not available or l2c_init refuses (then *status, if given, says why). */
    static std::unique_ptr<Planner> create(const l2c_params &params,
                                           Status *status = nullptr) noexcept
    {
        std::unique_ptr<Planner> p(new (std::nothrow) Planner());
        Status st = p ? p->init(params) : Status::ErrNullPointer;
        if (status != nullptr) {
            *status = st;
        }
        if (st != Status::Ok) {
            p.reset();
        }
        return p;
    }

    /* l2c_init (checks this header against the library). */
    Status init(const l2c_params &params) noexcept { return from_c(l2c_init(&ws_, &params)); }

    /* l2c_update_params; *warm_start_kept (if given) says whether the warm
     * start survived. */
    Status update_params(const l2c_params &params, bool *warm_start_kept = nullptr) noexcept
    {
        std::uint32_t kept = 0;
        const Status st = from_c(l2c_update_params(&ws_, &params, &kept));
        if (st == Status::Ok && warm_start_kept != nullptr) {
            *warm_start_kept = kept == 1u;
        }
        return st;
    }

    /* l2c_plan: one whole cycle. */
    Status plan(const l2c_input &in, l2c_output &out) noexcept
    {
        return from_c(l2c_plan(&ws_, &in, &out));
    }

    /* l2c_extract_maneuver and l2c_solve_mpc: the two halves of a cycle. */
    Status extract_maneuver(const l2c_input &in, l2c_maneuver &out) noexcept
    {
        return from_c(l2c_extract_maneuver(&ws_, &in, &out));
    }
    Status solve_mpc(const l2c_maneuver &maneuver, const l2c_ego_state &ego, double time,
                     l2c_output &out) noexcept
    {
        return from_c(l2c_solve_mpc(&ws_, &maneuver, &ego, time, &out));
    }

    /* l2c_get_warm_start / l2c_set_warm_start (record and replay). */
    Status warm_start(l2c_warm_start &out) const noexcept
    {
        return from_c(l2c_get_warm_start(&ws_, &out));
    }
    Status set_warm_start(const l2c_warm_start &warm) noexcept
    {
        return from_c(l2c_set_warm_start(&ws_, &warm));
    }

    /* The parameters in use (l2c_get_params). */
    Status params(l2c_params &out) const noexcept { return from_c(l2c_get_params(&ws_, &out)); }

    /* The last baseline and the last plan's maneuver (owned by the planner,
     * valid until its next call; nullptr before init). */
    const l2c_baseline *baseline() const noexcept { return l2c_workspace_baseline(&ws_); }
    const l2c_maneuver *last_maneuver() const noexcept
    {
        return l2c_workspace_last_maneuver(&ws_);
    }

    /* The C object, for calls this wrapper does not cover. */
    l2c_workspace *get() noexcept { return &ws_; }
    const l2c_workspace *get() const noexcept { return &ws_; }

private:
    l2c_workspace ws_{};
};

} // namespace lab2car

#endif /* LAB2CAR_HPP */
