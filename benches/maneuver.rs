//! Maneuver extraction benchmark on the reference problem: a
//! 16-waypoint trajectory sketch (8 s at 2 Hz), 16 obstacles x 41 steps x 8
//! hull points, an 800 x 160 raster at 0.25 m. Prints medians for the whole
//! extraction and a breakdown by stage, and the whole extraction of the
//! full-capacity input (`reference_scene::full_capacity`).
//!
//! Run: `cargo bench --bench maneuver`.

use criterion::{criterion_group, criterion_main, Criterion};
use lab2car::config::Configuration;
use lab2car::config::{L2C_MAX_TUBE_KNOTS, L2C_TIME_POINTS};
use lab2car::maneuver::{extract_maneuver, Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::obstacles::ObstacleSet;
use lab2car::raster::{cast_baseline_rays, RasterView, RaySamples};
use lab2car::tube_qp::{solve_tube, BoundSide, TubeProblem, TubeSolution};
use lab2car::{fit_baseline, Baseline};
use std::hint::black_box;

#[path = "reference_scene.rs"]
mod reference_scene;
use reference_scene::{full_capacity, reference};

fn benches(c: &mut Criterion) {
    let r = reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut baseline = Box::new(Baseline::zeroed());
    fit_baseline(&mut baseline, &r.params, &r.sketch, Some(r.ego.heading));
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut out = Box::new(Maneuver::ZEROED);
    let run = |config: Configuration,
               with_map: bool,
               with_obstacles: bool,
               scratch: &mut ManeuverScratch,
               out: &mut Maneuver| {
        let mut params = r.params;
        params.maneuver.configuration = config as u32;
        let input = ManeuverInput {
            ego: r.ego,
            speed_limit: 15.0,
            obstacles: if with_obstacles {
                r.obstacles.valid()
            } else {
                &[]
            },
            map: if with_map { Some(map) } else { None },
        };
        extract_maneuver(black_box(&baseline), &params, &input, scratch, out)
    };
    run(Configuration::StayAhead, true, true, &mut scratch, &mut out);
    println!(
        "reference: N = {} control points, {} knots, stats {:?}",
        baseline.n_ctrl, out.knot_count, out.stats
    );
    println!(
        "sizes: l2c_maneuver {} B, maneuver scratch {} B, l2c_obstacle_set {} B",
        std::mem::size_of::<Maneuver>(),
        std::mem::size_of::<ManeuverScratch>(),
        std::mem::size_of::<ObstacleSet>()
    );
    let mut g = c.benchmark_group("extraction");
    g.bench_function("full_stay_ahead_map_obstacles", |b| {
        b.iter(|| run(Configuration::StayAhead, true, true, &mut scratch, &mut out))
    });
    g.bench_function("stage_fit_baseline_16_waypoints", |b| {
        b.iter(|| {
            fit_baseline(
                &mut baseline.clone(),
                &r.params,
                black_box(&r.sketch),
                Some(0.0),
            )
        })
    });
    g.bench_function(
        "stage_references_and_tubes_only (Tracking, no map/obstacles)",
        |b| {
            b.iter(|| {
                run(
                    Configuration::Tracking,
                    false,
                    false,
                    &mut scratch,
                    &mut out,
                )
            })
        },
    );
    g.bench_function("stage_map_rays_plus_tube_qps (Map)", |b| {
        b.iter(|| run(Configuration::Map, true, false, &mut scratch, &mut out))
    });
    g.bench_function("stage_obstacles_plus_tube_qps (StayAhead, no map)", |b| {
        b.iter(|| {
            run(
                Configuration::StayAhead,
                false,
                true,
                &mut scratch,
                &mut out,
            )
        })
    });
    // Stages on their own (the full extraction's breakdown): the map rays
    // as the extraction casts them, and the tube QPs of the full reference
    // maneuver re-solved exactly as the extraction solves them (from the
    // knots bounded below the cap, both sides, every step).
    let mut rays = Box::new(RaySamples::zeroed());
    let cap = r.params.maneuver.lateral_threshold;
    let res = map.resolution();
    g.bench_function(
        "stage_map_rays_only (both sides, half-cell stations)",
        |b| {
            b.iter(|| {
                cast_baseline_rays(
                    black_box(&baseline),
                    &map,
                    r.params.maneuver.ray_spacing.min(0.5 * res),
                    cap + res,
                    &mut rays,
                )
            })
        },
    );
    run(Configuration::StayAhead, true, true, &mut scratch, &mut out);
    let knots = out.knot_count;
    let mut problem = Box::new(TubeProblem::new(knots, BoundSide::Upper));
    problem.smoothing = r.params.maneuver.tube_smoothing;
    for j in 0..knots as usize {
        problem.target[j] = cap;
    }
    let mut solution = Box::new(TubeSolution::zeroed());
    let mut warm = Box::new([[0u8; L2C_MAX_TUBE_KNOTS]; 2]);
    let mut qps = 0;
    g.bench_function(
        "stage_tube_qps_only (the reference maneuver's, both sides, all steps)",
        |b| {
            b.iter(|| {
                qps = 0;
                for k in 0..L2C_TIME_POINTS {
                    for side in 0..2 {
                        let sign = if side == 0 { 1.0 } else { -1.0 };
                        for j in 0..knots as usize {
                            problem.bound[j] = sign * out.tube_bound[k][side][j];
                            warm[side][j] = u8::from(problem.bound[j] < cap);
                        }
                        solve_tube(
                            &problem,
                            BoundSide::Upper,
                            Some(&warm[side]),
                            r.params.maneuver.tube_qp_max_iterations,
                            &mut solution,
                        );
                        qps += 1;
                    }
                }
                black_box(solution.gamma[0])
            })
        },
    );
    println!("tube QPs per extraction: {qps}");
    g.finish();

    // The full-capacity input (`reference_scene::full_capacity`): what the
    // extraction's worst case is bounded by.
    let f = full_capacity();
    let (w, h, res, x0, y0) = f.map;
    let full_map = RasterView::new(&f.cells, w, h, res, x0, y0).unwrap();
    let mut full_baseline = Box::new(Baseline::zeroed());
    fit_baseline(
        &mut full_baseline,
        &f.params,
        &f.sketch,
        Some(f.ego.heading),
    );
    let full_input = ManeuverInput {
        ego: f.ego,
        speed_limit: 15.0,
        obstacles: f.obstacles.valid(),
        map: Some(full_map),
    };
    let st = extract_maneuver(
        &full_baseline,
        &f.params,
        &full_input,
        &mut scratch,
        &mut out,
    );
    assert_eq!(st, lab2car::Status::Ok);
    println!(
        "full capacity: N = {} control points, {} knots, {} ray stations, stats {:?}",
        full_baseline.n_ctrl,
        out.knot_count,
        scratch.rays.len(),
        out.stats
    );
    let mut g = c.benchmark_group("extraction_full_capacity");
    g.sample_size(10);
    g.bench_function(
        "full_64_obstacles_x_41_steps_x_8_points_all_lateral_1024_stations",
        |b| {
            b.iter(|| {
                extract_maneuver(
                    black_box(&full_baseline),
                    &f.params,
                    &full_input,
                    &mut scratch,
                    &mut out,
                )
            })
        },
    );
    g.finish();
}

criterion_group! {
    name = maneuver;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(maneuver);
