/* Quickstart: one whole planning cycle through the C API (the README's C
 * example; CI builds it against the installed package). */
#include <lab2car.h>

#include <stdio.h>

static l2c_workspace ws; /* 512 KiB, static: never on a small stack */
static l2c_input input;  /* zero-initialised: no obstacles, no map */
static l2c_output output;

int main(void)
{
    l2c_params params;
    l2c_params_default(&params);
    l2c_status st = l2c_init(&ws, &params); /* checks header vs library */
    if (st != L2C_OK) {
        fprintf(stderr, "l2c_init: %s\n", l2c_status_str(st));
        return 1;
    }

    /* The ego at the origin, heading +x, 10 m/s; a sketch straight ahead:
     * 16 waypoints at 2 Hz (what an ML planner emits). */
    input.ego.v = 10.0;
    input.speed_limit = 13.9;
    input.sketch.has_timestamps = 1;
    input.sketch.count = 16;
    for (uint32_t k = 0; k < input.sketch.count; k++) {
        input.sketch.points[k].t = 0.5 * k;
        input.sketch.points[k].x = 5.0 * k;
        input.sketch.points[k].y = 0.0;
    }
    input.time = 0.0;

    st = l2c_plan(&ws, &input, &output);
    printf("lab2car %s: l2c_plan -> %s\n", l2c_version(), l2c_status_str(st));
    if (st >= L2C_ERR_NULL_POINTER) {
        return 1; /* an error: output untouched */
    }
    /* L2C_OK, or an outcome with a valid trajectory: read it. */
    const l2c_trajectory_point *end = &output.points[output.count - 1];
    printf("%u points, dt %.2f s; at t = %.1f s: x %.2f m, y %.2f m, v %.2f m/s\n",
           output.count, output.dt, end->t, end->x, end->y, end->v);
    printf("SQP iterations %u, max violation %.2g m\n", output.stats.sqp_iterations,
           output.stats.max_violation);
    return st == L2C_OK ? 0 : 2;
}
