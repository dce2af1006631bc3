//! Maneuver extraction benchmark on the reference problem: a
//! 16-waypoint trajectory sketch (8 s at 2 Hz), 16 obstacles x 41 steps x 8
//! hull points, an 800 x 160 raster at 0.25 m. Prints medians for the whole
//! extraction and a breakdown by stage.
//!
//! Run: `cargo bench --bench maneuver`.

use criterion::{criterion_group, criterion_main, Criterion};
use lab2car::config::Configuration;
use lab2car::maneuver::{extract_maneuver, Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::obstacles::ObstacleSet;
use lab2car::raster::RasterView;
use lab2car::{fit_baseline, Baseline};
use std::hint::black_box;

#[path = "reference_scene.rs"]
mod reference_scene;
use reference_scene::reference;

fn benches(c: &mut Criterion) {
    let r = reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut baseline = Box::new(Baseline::zeroed());
    fit_baseline(&mut baseline, &r.params, &r.sketch, Some(r.ego.heading));
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut out = Box::new(Maneuver::ZEROED);
    let empty = Box::new(ObstacleSet::EMPTY);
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
            obstacles: if with_obstacles { &r.obstacles } else { &empty },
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
    g.finish();
}

criterion_group! {
    name = maneuver;
    config = Criterion::default().sample_size(30).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(maneuver);
