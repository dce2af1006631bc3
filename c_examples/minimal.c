/*
 * minimal.c: the lab2car C API in one page.
 *
 * A planner hands us a rough sketch of where the car should go (waypoints
 * with timestamps). lab2car fits a smooth "baseline" spline through it; the
 * rest of the stack then works in the baseline's spline space: s = arc length
 * along the baseline [m], n = signed lateral offset [m], positive to the left.
 *
 * Build and run:   make -C c_examples run
 *
 * Then the whole pipeline on the same sketch: l2c_plan fits the baseline,
 * extracts the maneuver and solves the MPC, and returns a trajectory the
 * car can drive (see c_examples/plan_loop.cpp for a 10 Hz loop).
 *
 * Conventions of the whole API (see include/lab2car.h):
 *   - every function returns an l2c_status: L2C_OK (0) on success, values
 *     below 100 are successful outcomes worth knowing about, values >= 100
 *     are errors; l2c_status_str() turns any of them into text;
 *   - outputs are written only on success;
 *   - all memory belongs to the caller: the library never allocates.
 */

#include "lab2car.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* A fitted baseline is a large struct (tens of KiB, see sizeof below). Give
 * it static storage; never put it on a small stack (think of an MCU). */
static l2c_baseline baseline;

/* The same for the planner: the workspace (hundreds of KiB, it holds every
 * buffer of the pipeline and the warm start of the next cycle) and the
 * input (~180 KiB, mostly obstacle predictions) belong in static storage. */
static l2c_workspace workspace;
static l2c_input input;
static l2c_output output;

/* Returns 1 when `st` is a success, printing any noteworthy outcome (such as
 * L2C_STATIONARY_SKETCH); prints the error and returns 0 otherwise. */
static int ok(l2c_status st, const char *what)
{
    if (st >= L2C_ERR_NULL_POINTER) {
        fprintf(stderr, "%s failed: %s (status %u)\n", what, l2c_status_str(st), (unsigned)st);
        return 0;
    }
    if (st != L2C_OK) {
        printf("%s: %s\n", what, l2c_status_str(st));
    }
    return 1;
}

static const char *domain_name(uint32_t domain)
{
    switch (domain) {
    case L2C_DOMAIN_INSIDE: return "inside";
    case L2C_DOMAIN_BEFORE_START: return "before start (clamped to s = 0)";
    case L2C_DOMAIN_AFTER_END: return "after end (clamped to s = length)";
    default: return "?";
    }
}

int main(void)
{
    const double pi = 3.14159265358979323846;
    printf("lab2car %s, sizeof(l2c_baseline) = %zu bytes\n\n", l2c_version(),
           sizeof(l2c_baseline));

    /* 1. Parameters: start from the defaults, change what you need, validate. */
    l2c_params params;
    if (!ok(l2c_params_default(&params), "l2c_params_default")) {
        return EXIT_FAILURE;
    }
    params.baseline.dist_max = 2.0; /* control point spacing [m] (the default) */
    if (!ok(l2c_params_validate(&params), "l2c_params_validate")) {
        return EXIT_FAILURE;
    }

    /* 2. The sketch: a gentle S-curve (a 3.5 m lane change to the left over
     *    38 m), 20 waypoints, driven at 8 m/s. has_timestamps = 1 says that
     *    points[k].t are times [s]; they must then strictly increase. */
    l2c_sketch sketch = {0};
    const double lane = 3.5, span = 38.0, speed = 8.0;
    sketch.count = 20;
    sketch.has_timestamps = 1;
    for (uint32_t k = 0; k < sketch.count; k++) {
        double x = span * (double)k / (double)(sketch.count - 1);
        sketch.points[k].x = x;
        sketch.points[k].y = 0.5 * lane * (1.0 - cos(pi * x / span));
        sketch.points[k].t = x / speed;
    }

    /* 3. Fit the baseline. The ego heading (yaw of the car, here along +x)
     *    orients the short extension of the baseline behind the first
     *    waypoint, so that the whole car lies on the baseline's domain.
     *    Pass NULL instead to use the direction of the first segment. */
    const l2c_real ego_heading = 0.0;
    if (!ok(l2c_fit_baseline(&baseline, &params, &sketch, &ego_heading), "l2c_fit_baseline")) {
        return EXIT_FAILURE;
    }
    const l2c_fit_report *r = &baseline.report;
    printf("fit: %u control points, effective dist_max %.3f m%s\n", (unsigned)baseline.n_ctrl,
           r->effective_dist_max, r->stretched ? " (stretched)" : "");
    printf("     %u fit points (%u behind the first waypoint), %u merged\n",
           (unsigned)r->fit_points, (unsigned)r->extension_points,
           (unsigned)r->merged_waypoints);
    printf("     residuals: max %.4f m, rms %.4f m\n", r->max_residual, r->rms_residual);
    printf("     length %.3f m; the first waypoint is at s = %.3f m\n\n", baseline.length,
           r->first_waypoint_s);

    /* 4. Local geometry halfway along: l2c_spline_eval takes s in [0, length]. */
    l2c_spline_point mid;
    if (!ok(l2c_spline_eval(&baseline, 0.5 * baseline.length, &mid), "l2c_spline_eval")) {
        return EXIT_FAILURE;
    }
    printf("at s = %.3f m: (x, y) = (%.3f, %.3f), heading %.4f rad, curvature %.5f 1/m\n\n",
           mid.s, mid.x, mid.y, mid.heading, mid.curvature);

    /* 5. Project map points into spline space. Points whose closest baseline
     *    point would lie past an end are clamped to that end and flagged. */
    static const struct {
        const char *label;
        double x, y;
    } queries[] = {
        {"left of the start", 2.0, 1.5},
        {"right, mid-curve", 19.0, 0.5},
        {"behind the start", -10.0, 0.0},
        {"beyond the end", 50.0, 3.5},
    };
    l2c_frenet_point first = {0};
    for (size_t i = 0; i < sizeof queries / sizeof queries[0]; i++) {
        l2c_frenet_point fp;
        if (!ok(l2c_spline_project(&baseline, queries[i].x, queries[i].y, &fp),
                "l2c_spline_project")) {
            return EXIT_FAILURE;
        }
        printf("(%6.2f, %5.2f) %-18s -> s = %7.3f m, n = %+7.3f m, %s\n", queries[i].x,
               queries[i].y, queries[i].label, fp.s, fp.n, domain_name(fp.domain));
        if (i == 0) {
            first = fp;
        }
    }

    /* 6. And back: spline space (s, n) to the map frame. */
    double x = 0.0, y = 0.0;
    if (!ok(l2c_spline_to_cartesian(&baseline, first.s, first.n, &x, &y),
            "l2c_spline_to_cartesian")) {
        return EXIT_FAILURE;
    }
    printf("\n(s, n) = (%.3f, %+.3f) -> (x, y) = (%.6f, %.6f)  [was (%.1f, %.1f)]\n", first.s,
           first.n, x, y, queries[0].x, queries[0].y);

    /* Errors are values, not crashes: e.g. an s past the end of the baseline. */
    l2c_status st = l2c_spline_to_cartesian(&baseline, baseline.length + 1.0, 0.0, &x, &y);
    printf("s = length + 1 m -> status %u: %s\n\n", (unsigned)st, l2c_status_str(st));
    if (st != L2C_ERR_OUT_OF_DOMAIN) {
        return EXIT_FAILURE;
    }

    /* 7. The whole plan. A workspace is initialised once with the
     *    parameters; each cycle then fills an l2c_input (ego state, sketch,
     *    obstacle predictions, map) and calls l2c_plan. Here: no obstacles
     *    and no map, the ego at the first waypoint at the sketch's speed.
     *    Sketch timestamps are relative to the ego state; `time` is the
     *    clock of the ego state, and the plan's points are at time + k dt. */
    if (!ok(l2c_init(&workspace, &params), "l2c_init")) {
        return EXIT_FAILURE;
    }
    input.ego.x = sketch.points[0].x;
    input.ego.y = sketch.points[0].y;
    input.ego.heading = ego_heading;
    input.ego.v = speed;
    input.speed_limit = 13.9;
    input.sketch = sketch;
    input.obstacles = NULL; /* no obstacle predictions (an array of */
    input.obstacle_count = 0; /* l2c_obstacle in your memory otherwise) */
    input.map.cells = NULL; /* no map */
    input.time = 100.0;
    st = l2c_plan(&workspace, &input, &output);
    if (!ok(st, "l2c_plan")) {
        return EXIT_FAILURE;
    }
    printf("l2c_plan: status %u (%s), outcome %u, %u points every %.2f s, "
           "%u SQP / %u ADMM iterations\n",
           (unsigned)st, l2c_status_str(st), (unsigned)output.outcome, (unsigned)output.count,
           output.dt, (unsigned)output.stats.sqp_iterations,
           (unsigned)output.stats.admm_iterations);
    printf("      t [s]   x [m]   y [m] yaw [rad] v [m/s] a [m/s2] steer [rad]\n");
    for (uint32_t k = 0; k < output.count; k += 5) {
        const l2c_trajectory_point *q = &output.points[k];
        printf("    %7.2f %7.3f %7.3f %9.4f %7.3f %8.3f %11.4f\n", q->t, q->x, q->y, q->yaw, q->v,
               q->a, q->steer);
    }
    return output.valid == 1 && output.count == L2C_TIME_POINTS ? EXIT_SUCCESS : EXIT_FAILURE;
}
