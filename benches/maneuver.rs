//! Maneuver extraction benchmark on the reference problem: a
//! 16-waypoint trajectory sketch (8 s at 2 Hz), 16 obstacles x 41 steps x 8
//! hull points, an 800 x 160 raster at 0.25 m. Prints medians for the whole
//! extraction and a breakdown by stage.
//!
//! Run: `cargo bench --bench maneuver`.

use criterion::{criterion_group, criterion_main, Criterion};
use lab2car::config::{Configuration, L2C_TIME_POINTS};
use lab2car::maneuver::{extract_maneuver, EgoState, Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::obstacles::{HullStep, Obstacle, ObstacleSet};
use lab2car::raster::RasterView;
use lab2car::{fit_baseline, Baseline, Params, Sketch, Waypoint};
use std::hint::black_box;

/// An octagon (a car with chamfered corners): 8 hull points.
fn car(cx: f64, cy: f64, h: f64) -> HullStep {
    let (l, w, c) = (4.6, 1.9, 0.3);
    let local = [
        (l / 2.0, -w / 2.0 + c),
        (l / 2.0, w / 2.0 - c),
        (l / 2.0 - c, w / 2.0),
        (-l / 2.0 + c, w / 2.0),
        (-l / 2.0, w / 2.0 - c),
        (-l / 2.0, -w / 2.0 + c),
        (-l / 2.0 + c, -w / 2.0),
        (l / 2.0 - c, -w / 2.0),
    ];
    let (co, si) = (h.cos(), h.sin());
    let mut step = HullStep::EMPTY;
    step.count = 8;
    for (i, (x, y)) in local.iter().enumerate() {
        step.points[i] = [cx + co * x - si * y, cy + si * x + co * y];
    }
    step
}

pub struct Reference {
    pub params: Params,
    pub sketch: Sketch,
    pub obstacles: Box<ObstacleSet>,
    pub cells: Vec<u8>,
    pub ego: EgoState,
}

/// The reference problem: a gently curving 10 m/s trajectory on a 10 m road
/// with islands; 16 cars in both lanes and parked at the sides.
pub fn reference() -> Reference {
    let pts: Vec<Waypoint> = (0..16)
        .map(|k| {
            let t = 0.5 * k as f64;
            let x = 10.0 * t;
            Waypoint {
                x,
                y: 1.5 * (x / 40.0).sin(),
                t,
            }
        })
        .collect();
    let sketch = Sketch::from_points(&pts, true).unwrap();
    let mut obstacles = Box::new(ObstacleSet::EMPTY);
    for i in 0..16 {
        let mut ob = Obstacle::EMPTY;
        ob.id = i;
        let lane = [-3.5, 3.5, 0.0, 6.0][i as usize % 4];
        let x0 = 8.0 + 9.0 * i as f64;
        let v = [6.0, -8.0, 4.0, 0.0][i as usize % 4];
        for k in 0..L2C_TIME_POINTS {
            let t = 0.2 * k as f64;
            ob.steps[k] = car(
                x0 + v * t,
                lane,
                if v < 0.0 { std::f64::consts::PI } else { 0.0 },
            );
        }
        obstacles.obstacles[i as usize] = ob;
    }
    obstacles.count = 16;
    let (w, h, res, x0, y0) = (800usize, 160usize, 0.25, -50.0, -20.0);
    let mut cells = vec![0u8; w * h];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (x0 + (i as f64 + 0.5) * res, y0 + (j as f64 + 0.5) * res);
            let island = (x - 60.0).hypot(y + 5.5) < 1.0 || (x - 110.0).hypot(y - 5.0) < 1.5;
            cells[j * w + i] = u8::from(y.abs() < 7.0 && !island);
        }
    }
    Reference {
        params: Params::default(),
        sketch,
        obstacles,
        cells,
        ego: EgoState {
            x: 0.0,
            y: 0.0,
            heading: 0.0375,
            v: 10.0,
            ..Default::default()
        },
    }
}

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
