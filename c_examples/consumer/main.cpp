// Quickstart: one whole planning cycle through the C++17 wrapper (the
// README's C++ example; CI builds it against the installed package).
#include <lab2car.hpp>

#include <cstdio>
#include <memory>

int main()
{
    lab2car::Status st = lab2car::Status::Ok;
    auto planner = lab2car::Planner::create(lab2car::default_params(), &st);
    if (!planner) {
        std::fprintf(stderr, "l2c_init: %s\n", lab2car::to_string(st));
        return 1;
    }
    auto input = std::make_unique<l2c_input>();   // zeroed: no obstacles, no map
    auto output = std::make_unique<l2c_output>();
    input->ego.v = 10.0;
    input->speed_limit = 13.9;
    input->sketch.has_timestamps = 1;
    input->sketch.count = 16;
    for (std::uint32_t k = 0; k < input->sketch.count; ++k) {
        input->sketch.points[k] = l2c_waypoint{5.0 * k, 0.0, 0.5 * k};
    }
    st = planner->plan(*input, *output);
    std::printf("l2c_plan -> %s\n", lab2car::to_string(st));
    if (!lab2car::is_success(st)) {
        return 1;
    }
    for (const l2c_trajectory_point &p : lab2car::points(*output)) {
        if (p.t >= 4.0 - 1e-9) {
            std::printf("t = %.1f s: x %.2f m, v %.2f m/s\n", p.t, p.x, p.v);
            break;
        }
    }
    return st == lab2car::Status::Ok ? 0 : 2;
}
