//! The whole plan (Sec. III + IV) checked independently of the library's
//! constraint code: dynamics against a Cartesian bicycle written here,
//! limits, geometry against exact hulls, scenario outcomes.
#![allow(clippy::needless_range_loop)]

mod common;
use lab2car::config::{Configuration, L2C_HORIZON, L2C_TIME_POINTS};
use lab2car::maneuver::{EgoState, Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::mpc::output::{Output, L2C_OUTCOME_CONVERGED, L2C_OUTCOME_MAX_ITERATIONS};
use lab2car::mpc::solve::MpcScratch;
use lab2car::obstacles::{HullStep, Obstacle, ObstacleSet};
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::{Baseline, Params, Sketch, Status, Waypoint};

/// A planner instance with boxed buffers (the workspace's parts).
struct Planner {
    params: Params,
    baseline: Box<Baseline>,
    scratch: Box<ManeuverScratch>,
    maneuver: Box<Maneuver>,
    mpc: Box<MpcScratch>,
}

impl Planner {
    fn new(params: Params) -> Planner {
        Planner {
            params,
            baseline: Box::new(Baseline::zeroed()),
            scratch: Box::new(ManeuverScratch::ZEROED),
            maneuver: Box::new(Maneuver::ZEROED),
            mpc: Box::new(MpcScratch::new()),
        }
    }

    fn plan(&mut self, scene: &Scene, time: f64) -> (Status, Box<Output>) {
        let mut out = Box::new(Output::ZEROED);
        let map = scene
            .map
            .map(|(w, h, res, x0, y0)| RasterView::new(&scene.cells, w, h, res, x0, y0).unwrap());
        let input = ManeuverInput {
            ego: scene.ego,
            speed_limit: scene.speed_limit,
            obstacles: &scene.obstacles,
            map,
        };
        let mut b = PlanBuffers {
            params: &self.params,
            baseline: &mut self.baseline,
            maneuver_scratch: &mut self.scratch,
            maneuver: &mut self.maneuver,
            mpc: &mut self.mpc,
        };
        let st = plan(&mut b, &scene.sketch, &input, time, &mut out);
        (st, out)
    }
}

struct Scene {
    sketch: Sketch,
    obstacles: Box<ObstacleSet>,
    cells: Vec<u8>,
    map: Option<(usize, usize, f64, f64, f64)>,
    ego: EgoState,
    speed_limit: f64,
}

/// A sketch along the curve (x(t), y(t)) sampled at 2 Hz over 8 s (16 waypoints, the paper's ML format).
fn timed_sketch(f: impl Fn(f64) -> (f64, f64)) -> Sketch {
    let pts: Vec<Waypoint> = (0..=16)
        .map(|k| {
            let t = 0.5 * k as f64;
            let (x, y) = f(t);
            Waypoint { x, y, t }
        })
        .collect();
    Sketch::from_points(&pts, true).unwrap()
}

fn scene(sketch: Sketch, v0: f64, heading: f64) -> Scene {
    let p0 = sketch.points[0];
    Scene {
        sketch,
        obstacles: Box::new(ObstacleSet::EMPTY),
        cells: Vec::new(),
        map: None,
        ego: EgoState {
            x: p0.x,
            y: p0.y,
            heading,
            v: v0,
            ..Default::default()
        },
        speed_limit: 15.0,
    }
}

/// Rectangle hull (centre, heading, length, width), counter-clockwise.
fn rect(cx: f64, cy: f64, h: f64, l: f64, w: f64) -> HullStep {
    let (c, s) = (h.cos(), h.sin());
    let mut step = HullStep::EMPTY;
    step.count = 4;
    for (i, (a, b)) in [(0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5)]
        .iter()
        .enumerate()
    {
        let (dx, dy) = (a * l, b * w);
        step.points[i] = [cx + c * dx - s * dy, cy + s * dx + c * dy];
    }
    step
}

fn add_obstacle(sc: &mut Scene, steps: impl Fn(usize) -> Option<HullStep>) {
    let i = sc.obstacles.count as usize;
    let mut ob = Obstacle::EMPTY;
    ob.id = 1000 + i as u32;
    for k in 0..L2C_TIME_POINTS {
        if let Some(h) = steps(k) {
            ob.steps[k] = h;
        }
    }
    sc.obstacles.obstacles[i] = ob;
    sc.obstacles.count += 1;
}

/// Independent Cartesian kinematic bicycle (rear axle): integrates the
/// returned controls (zero-order hold) with 200 RK4 substeps per step and
/// returns the worst position error against the returned points [m].
fn cartesian_replay(out: &Output, wheelbase: f64) -> f64 {
    let f = |s: [f64; 6], j: f64, r: f64| -> [f64; 6] {
        let [_, _, psi, v, a, b] = s;
        [
            v * psi.cos(),
            v * psi.sin(),
            v * b.tan() / wheelbase,
            a,
            j,
            r,
        ]
    };
    let p0 = out.points[0];
    let mut s = [p0.x, p0.y, p0.yaw, p0.v, p0.a, p0.steer];
    let mut worst: f64 = 0.0;
    for k in 0..L2C_HORIZON {
        let (j, r) = (out.points[k].jerk, out.points[k].steer_rate);
        let h = out.dt / 200.0;
        for _ in 0..200 {
            let add = |s: [f64; 6], d: [f64; 6], c: f64| -> [f64; 6] {
                let mut o = s;
                for i in 0..6 {
                    o[i] += c * d[i];
                }
                o
            };
            let k1 = f(s, j, r);
            let k2 = f(add(s, k1, h / 2.0), j, r);
            let k3 = f(add(s, k2, h / 2.0), j, r);
            let k4 = f(add(s, k3, h), j, r);
            for i in 0..6 {
                s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        let q = out.points[k + 1];
        let e = ((s[0] - q.x).powi(2) + (s[1] - q.y).powi(2)).sqrt();
        worst = worst.max(e);
    }
    worst
}

/// Every returned state and control within its limits (tolerance 1e-9).
fn assert_limits(out: &Output, p: &Params) {
    let m = &p.mpc;
    let e = 1e-9;
    for k in 0..=L2C_HORIZON {
        let q = out.points[k];
        if k < L2C_HORIZON {
            assert!(
                q.jerk >= m.jerk_min - e && q.jerk <= m.jerk_max + e,
                "jerk {k}: {}",
                q.jerk
            );
            assert!(q.steer_rate.abs() <= m.steer_rate_max + e, "steer rate {k}");
        }
        if k >= 1 {
            assert!(
                q.a >= m.accel_min - e && q.a <= m.accel_max + e,
                "accel {k}: {}",
                q.a
            );
            assert!(q.steer.abs() <= m.steer_max + e, "steer {k}");
            assert!(q.v >= -1e-3, "v {k}: {}", q.v);
        }
    }
}

#[test]
fn straight_cruise_follows_the_sketch_and_obeys_the_dynamics() {
    let sc = scene(timed_sketch(|t| (10.0 * t, 0.0)), 10.0, 0.0);
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    assert_eq!(st, Status::Ok, "stats {:?}", out.stats);
    assert!(out.outcome == L2C_OUTCOME_CONVERGED || out.outcome == L2C_OUTCOME_MAX_ITERATIONS);
    let err = cartesian_replay(&out, pl.params.vehicle.wheelbase);
    assert!(err < 1e-3, "replay error {err}");
    assert_limits(&out, &pl.params);
    // References from 5 m-spaced waypoints at 10 m/s (regression: a plain
    // warm-started refine lagged behind them, giving 6 m/s).
    for k in 0..=L2C_HORIZON {
        assert!(
            (pl.maneuver.v_ref[k] - 10.0).abs() < 1e-6,
            "v_ref {k}: {}",
            pl.maneuver.v_ref[k]
        );
    }
    for k in 0..=L2C_HORIZON {
        let q = out.points[k];
        assert!(q.y.abs() < 1e-6, "y {k}: {}", q.y);
        assert!((q.v - 10.0).abs() < 0.5, "v {k}: {}", q.v);
    }
    println!("stats {:?}", out.stats);
}

#[test]
fn curved_sketch_replays_within_a_millimetre() {
    let r = 40.0;
    let sc = scene(
        timed_sketch(|t| {
            let a = 8.0 * t / r;
            (r * a.sin(), r * (1.0 - a.cos()))
        }),
        8.0,
        0.0,
    );
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    assert_eq!(st, Status::Ok, "stats {:?}", out.stats);
    let err = cartesian_replay(&out, pl.params.vehicle.wheelbase);
    assert!(err < 1e-3, "replay error {err}");
    assert_limits(&out, &pl.params);
    println!("stats {:?} replay {err:.2e}", out.stats);
}

#[test]
fn lead_car_braking_hard_stays_behind() {
    let mut sc = scene(timed_sketch(|t| (12.0 * t, 0.0)), 12.0, 0.0);
    // Lead car 30 m ahead at 12 m/s braking at 6 m/s^2 to a stop.
    add_obstacle(&mut sc, |k| {
        let t = 0.2 * k as f64;
        let tb = 2.0;
        let x = 30.0 + 12.0 * t.min(tb) * 1.0 - 3.0 * t.min(tb).powi(2) * 1.0;
        Some(rect(x + 2.5, 0.0, 0.0, 4.5, 1.9))
    });
    let mut params = Params::default();
    params.maneuver.configuration = Configuration::StayBehind as u32;
    let mut pl = Planner::new(params);
    let (st, out) = pl.plan(&sc, 0.0);
    println!("status {st:?} stats {:?}", out.stats);
    for k in 0..=L2C_HORIZON {
        let q = out.points[k];
        println!(
            "{k} x {:.2} v {:.2} a {:.2} j {:.2} cause {}",
            q.x, q.v, q.a, q.jerk, out.deviation[k].cause
        );
    }
    assert_eq!(st, Status::Ok);
    let last = out.points[L2C_HORIZON];
    // The lead car stops with its rear at 30 + 12 * 2 - 3 * 4 + 0.25 =
    // 42.25 m; the ego's front bumper (rear axle + 3.85 m) stays behind it
    // minus the 1 m margin, and can still stop there at 4 m/s^2.
    for k in 0..=L2C_HORIZON {
        let q = out.points[k];
        assert!(
            q.x + 3.85 <= 41.25 + 1e-3,
            "front at {} (step {k})",
            q.x + 3.85
        );
    }
    assert!(last.x + 3.85 + last.v * last.v / 8.0 <= 41.25 + 1e-3);
    assert_limits(&out, &pl.params);
}
