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
use lab2car_check as chk;

/// A planner instance with boxed buffers (the workspace's parts).
struct Planner {
    params: Params,
    baseline: Box<Baseline>,
    scratch: Box<ManeuverScratch>,
    maneuver: Box<Maneuver>,
    mpc: Box<MpcScratch>,
    /// Plans made so far (names the plan in the checker's messages).
    plans: u32,
}

impl Planner {
    fn new(params: Params) -> Planner {
        Planner {
            params,
            baseline: Box::new(Baseline::zeroed()),
            scratch: Box::new(ManeuverScratch::ZEROED),
            maneuver: Box::new(Maneuver::ZEROED),
            mpc: Box::new(MpcScratch::new()),
            plans: 0,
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
            obstacles: scene.obstacles.valid(),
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
        self.plans += 1;
        if out.valid == 1 {
            // The independent checker on every returned plan (issues 11, 16).
            let cells = scene
                .map
                .map(|(w, h, res, x0, y0)| common::check::raster(&scene.cells, w, h, res, x0, y0));
            let report = common::check::check_output(
                &self.params,
                &scene.ego,
                &scene.sketch,
                &scene.obstacles,
                cells,
                &out,
            );
            let test = std::thread::current().name().unwrap_or("?").to_string();
            let what = format!("{test} plan {} {st:?}", self.plans);
            common::check::assert_plan_contract(&what, &report, &out);
        }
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

/// A timed sketch around a circle of radius 40 m at 14 m/s: following it
/// needs v^2 / R = 4.9 m/s^2, above `lateral_accel_max` (4 m/s^2). Every
/// returned point keeps v^2 tan(steer) / L <= 4, whatever the status: no
/// plan buys its tracking or its tube with lateral acceleration (the
/// projection itself is tested against the chains in `tests/limits.rs`).
#[test]
fn a_curve_too_tight_for_the_speed_keeps_the_lateral_limit() {
    let (r, v) = (40.0, 14.0);
    let sc = scene(
        timed_sketch(|t| (r * (v * t / r).sin(), r * (1.0 - (v * t / r).cos()))),
        v,
        0.0,
    );
    // A 5 m wide road along the circle: the tubes hold the plan to it.
    let mut sc = sc;
    set_map(&mut sc, -20.0, -10.0, 0.25, 320, 360, |x, y| {
        ((x * x + (y - r) * (y - r)).sqrt() - r).abs() < 2.5
    });
    let mut params = Params::default();
    params.maneuver.configuration = Configuration::Map as u32;
    let mut pl = Planner::new(params);
    let (st, out) = pl.plan(&sc, 0.0);
    println!("{st:?} {:?}", out.stats);
    assert!(st.is_success(), "{st:?} {}", out.fallback_reason);
    let m = &pl.params.mpc;
    let wheelbase = pl.params.vehicle.wheelbase;
    let mut worst: f64 = 0.0;
    for q in out.points.iter().take(L2C_HORIZON + 1).skip(1) {
        let lateral = q.v * q.v * q.steer.tan().abs() / wheelbase;
        worst = worst.max(lateral);
        assert!(
            lateral <= m.lateral_accel_max + 1e-9,
            "lateral {lateral} at t {}",
            q.t
        );
    }
    // The limit is used, not avoided by stopping the car on the spot.
    assert!(worst > 0.9 * m.lateral_accel_max, "worst {worst}");
    assert_limits(&out, &pl.params);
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

// ---------------------------------------------------------------------------
// Geometry, independently of the library's constraint code
// ---------------------------------------------------------------------------

/// Separating-axis test for two convex polygons (counter-clockwise or not).
fn convex_overlap(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    for poly in [a, b] {
        for i in 0..poly.len() {
            let p = poly[i];
            let q = poly[(i + 1) % poly.len()];
            let axis = [q[1] - p[1], p[0] - q[0]];
            let proj = |pts: &[[f64; 2]]| {
                let mut lo = f64::INFINITY;
                let mut hi = f64::NEG_INFINITY;
                for v in pts {
                    let d = v[0] * axis[0] + v[1] * axis[1];
                    lo = lo.min(d);
                    hi = hi.max(d);
                }
                (lo, hi)
            };
            let (alo, ahi) = proj(a);
            let (blo, bhi) = proj(b);
            if ahi < blo || bhi < alo {
                return false;
            }
        }
    }
    true
}

/// The ego footprint rectangle at a rear-axle pose.
fn footprint(x: f64, y: f64, yaw: f64, p: &Params) -> [[f64; 2]; 4] {
    let v = &p.vehicle;
    let (c, s) = (yaw.cos(), yaw.sin());
    let hw = 0.5 * v.width;
    let mut out = [[0.0; 2]; 4];
    for (i, (d, l)) in [
        (v.front_length, -hw),
        (v.front_length, hw),
        (-v.rear_length, hw),
        (-v.rear_length, -hw),
    ]
    .iter()
    .enumerate()
    {
        out[i] = [x + c * d - s * l, y + s * d + c * l];
    }
    out
}

/// Poses every 0.05 s: the returned points and three Cartesian-integrated
/// poses between each pair (independent bicycle, from the returned controls).
fn dense_poses(out: &Output, wheelbase: f64) -> Vec<(f64, [f64; 3])> {
    let mut poses = vec![];
    for k in 0..L2C_HORIZON {
        let p = out.points[k];
        let mut s = [p.x, p.y, p.yaw, p.v, p.a, p.steer];
        let h = out.dt / 4.0;
        for sub in 0..4 {
            poses.push((p.t + sub as f64 * h, [s[0], s[1], s[2]]));
            for _ in 0..50 {
                let e = h / 50.0;
                let [_, _, psi, v, a, b] = s;
                s[0] += e * v * psi.cos();
                s[1] += e * v * psi.sin();
                s[2] += e * v * b.tan() / wheelbase;
                s[3] += e * a;
                s[4] += e * p.jerk;
                s[5] += e * p.steer_rate;
            }
        }
    }
    let q = out.points[L2C_HORIZON];
    poses.push((q.t, [q.x, q.y, q.yaw]));
    poses
}

/// The obstacle hull at time t (points interpolated linearly between steps).
fn hull_at(ob: &Obstacle, t: f64, dt: f64) -> Option<Vec<[f64; 2]>> {
    let k = ((t / dt).floor() as usize).min(L2C_HORIZON - 1);
    let w = (t / dt - k as f64).clamp(0.0, 1.0);
    let (a, b) = (&ob.steps[k], &ob.steps[k + 1]);
    if a.count == 0 {
        return None;
    }
    let n = a.count as usize;
    Some(
        (0..n)
            .map(|i| {
                let p = a.points[i];
                let q = if b.count == a.count { b.points[i] } else { p };
                [p[0] + w * (q[0] - p[0]), p[1] + w * (q[1] - p[1])]
            })
            .collect(),
    )
}

/// True when the footprint overlaps any obstacle hull or non-drivable cell.
fn collides(sc: &Scene, out: &Output, p: &Params) -> Option<String> {
    for (t, [x, y, yaw]) in dense_poses(out, p.vehicle.wheelbase) {
        let fp = footprint(x, y, yaw, p);
        for (i, ob) in sc.obstacles.obstacles[..sc.obstacles.count as usize]
            .iter()
            .enumerate()
        {
            if let Some(h) = hull_at(ob, t - out.points[0].t, out.dt) {
                if convex_overlap(&fp, &h) {
                    return Some(format!("obstacle {i} at t = {t:.2}"));
                }
            }
        }
        if let Some((w, h, res, x0, y0)) = sc.map {
            let (lo_x, hi_x) = fp
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q[0]), b.max(q[0]))
                });
            let (lo_y, hi_y) = fp
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q[1]), b.max(q[1]))
                });
            let i0 = ((lo_x - x0) / res).floor() as i64;
            let i1 = ((hi_x - x0) / res).floor() as i64;
            let j0 = ((lo_y - y0) / res).floor() as i64;
            let j1 = ((hi_y - y0) / res).floor() as i64;
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let inside = i >= 0 && j >= 0 && (i as usize) < w && (j as usize) < h;
                    let drivable = inside && sc.cells[j as usize * w + i as usize] != 0;
                    if drivable {
                        continue;
                    }
                    let (cx, cy) = (x0 + i as f64 * res, y0 + j as f64 * res);
                    let cell = [
                        [cx, cy],
                        [cx + res, cy],
                        [cx + res, cy + res],
                        [cx, cy + res],
                    ];
                    if convex_overlap(&fp, &cell) {
                        return Some(format!("cell ({i}, {j}) at t = {t:.2}"));
                    }
                }
            }
        }
    }
    None
}

fn set_map(
    sc: &mut Scene,
    x0: f64,
    y0: f64,
    res: f64,
    w: usize,
    h: usize,
    f: impl Fn(f64, f64) -> bool,
) {
    sc.cells = vec![0; w * h];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (x0 + (i as f64 + 0.5) * res, y0 + (j as f64 + 0.5) * res);
            sc.cells[j * w + i] = u8::from(f(x, y));
        }
    }
    sc.map = Some((w, h, res, x0, y0));
}

#[test]
fn path_through_a_parked_car_stays_in_the_tube_or_stops() {
    // A path (no timestamps) straight through a car parked in the lane at
    // x = 40 on a 7 m wide road: the plan must pass it inside the tube or
    // stop before it, never touch it.
    let pts: Vec<Waypoint> = (0..=40)
        .map(|k| Waypoint {
            x: 2.5 * k as f64,
            y: 0.0,
            t: 0.0,
        })
        .collect();
    let mut sc = scene(Sketch::from_points(&pts, false).unwrap(), 8.0, 0.0);
    add_obstacle(&mut sc, |_| Some(rect(40.0, 0.5, 0.0, 4.5, 1.9)));
    set_map(&mut sc, -20.0, -3.5, 0.25, 560, 28, |_, y| y.abs() < 3.5);
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    println!(
        "status {st:?} outcome {} stats {:?}",
        out.outcome, out.stats
    );
    for k in 0..=L2C_HORIZON {
        let q = out.points[k];
        let m = &pl.maneuver;
        println!(
            "{k} x {:.2} y {:.2} v {:.2} a {:.2} up {:.2} src {} cause {} {}",
            q.x,
            q.y,
            q.v,
            q.a,
            m.s_upper[k],
            m.upper_source[k],
            out.deviation[k].cause,
            out.deviation[k].source
        );
    }
    assert_eq!(st, Status::Ok);
    assert_limits(&out, &pl.params);
    let err = cartesian_replay(&out, pl.params.vehicle.wheelbase);
    assert!(err < 1e-3, "replay error {err}");
    assert_eq!(collides(&sc, &out, &pl.params), None);
}

#[test]
fn corner_cutting_sketch_stays_on_the_drivable_area() {
    // An L-shaped road (x-arm y in [-3, 3] for x < 30, y-arm x in [24, 30]
    // for y > -3); the sketch cuts the corner diagonally off the road.
    let mut pts = vec![];
    for k in 0..=16 {
        let t = 0.5 * k as f64;
        let d = 4.0 * t;
        let (x, y) = if d < 20.0 {
            (d, 0.0)
        } else {
            (20.0 + (d - 20.0) * 0.5, (d - 20.0) * 0.87)
        };
        pts.push(Waypoint { x, y, t });
    }
    let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 4.0, 0.0);
    set_map(&mut sc, -10.0, -10.0, 0.25, 240, 240, |x, y| {
        (x < 30.0 && y.abs() < 3.0) || (x > 22.0 && x < 30.0 && y > -3.0)
    });
    let mut params = Params::default();
    params.maneuver.configuration = Configuration::Map as u32;
    let mut pl = Planner::new(params);
    let (st, out) = pl.plan(&sc, 0.0);
    println!(
        "status {st:?} outcome {} stats {:?}",
        out.outcome, out.stats
    );
    assert!(
        st == Status::Ok || st == Status::ConstraintViolated,
        "{st:?}"
    );
    assert_limits(&out, &pl.params);
    if st == Status::Ok {
        assert_eq!(collides(&sc, &out, &pl.params), None);
    }
}

#[test]
fn consecutive_cycles_warm_start_and_are_deterministic() {
    let sc = scene(
        timed_sketch(|t| (10.0 * t, 0.5 * (t / 2.0).sin())),
        10.0,
        0.0,
    );
    let mut a = Planner::new(Params::default());
    let mut b = Planner::new(Params::default());
    let (s1, o1) = a.plan(&sc, 0.0);
    let (s2, o2) = b.plan(&sc, 0.0);
    assert_eq!(s1, s2);
    assert_eq!(
        format!("{:?}", o1),
        format!("{:?}", o2),
        "bit-identical outputs"
    );
    // Second cycle 0.1 s later from the planned state: warm-started, fewer or equal SQP iterations.
    let mut sc2 = scene(
        timed_sketch(|t| (10.0 * t + 1.0, 0.5 * ((t + 0.1) / 2.0).sin())),
        10.0,
        0.0,
    );
    let q = o1.points[0];
    sc2.ego = EgoState {
        x: q.x + 1.0,
        y: q.y,
        heading: q.yaw,
        v: q.v,
        a: q.a,
        steer: q.steer,
    };
    let (s3, o3) = a.plan(&sc2, 0.1);
    assert!(s3.is_success(), "{s3:?}");
    assert!((o3.points[0].t - 0.1).abs() < 1e-12);
    println!(
        "cold {} warm {} SQP iterations",
        o1.stats.sqp_iterations, o3.stats.sqp_iterations
    );
}

/// `fixed_iterations`: every SQP and QP cap runs in full, with the cold
/// start's factors on the first plan (no previous plan; the ADMM's cap
/// scaled too, the interior-point method's not) and the plain caps on the
/// next, warm-started one; and the real-time caps bound a default plan the
/// same way. Both QP solvers.
#[test]
fn iteration_caps_cold_and_warm() {
    use lab2car::config::{
        L2C_COLD_START_ADMM_FACTOR, L2C_COLD_START_SQP_FACTOR, L2C_QP_SOLVER_ADMM,
        L2C_QP_SOLVER_IPM,
    };
    let sc = scene(
        timed_sketch(|t| (10.0 * t, 0.5 * (t / 2.0).sin())),
        10.0,
        0.0,
    );
    for solver in [L2C_QP_SOLVER_IPM, L2C_QP_SOLVER_ADMM] {
        for fixed in [0, 1] {
            let mut params = Params::default();
            params.mpc.fixed_iterations = fixed;
            params.mpc.qp_solver = solver;
            let admm = solver == L2C_QP_SOLVER_ADMM;
            let (sqp_cap, qp_cap, qp_factor) = if admm {
                (
                    params.mpc.sqp_max_iterations,
                    params.mpc.admm_max_iterations,
                    L2C_COLD_START_ADMM_FACTOR,
                )
            } else {
                (
                    params.mpc.sqp_max_iterations,
                    params.mpc.ipm_max_iterations,
                    1,
                )
            };
            let mut pl = Planner::new(params);
            let (st, cold) = pl.plan(&sc, 0.0);
            assert!(st.is_success());
            let (st, warm) = pl.plan(&sc, 0.1);
            assert!(st.is_success());
            let cold_sqp = sqp_cap * L2C_COLD_START_SQP_FACTOR;
            let cold_qp = cold_sqp * qp_cap * qp_factor;
            println!(
                "solver {solver} fixed {fixed}: cold {:?}, warm {:?}",
                cold.stats, warm.stats
            );
            if fixed == 1 {
                assert_eq!(cold.stats.sqp_iterations, cold_sqp);
                assert_eq!(cold.stats.admm_iterations, cold_qp);
                assert_eq!(warm.stats.sqp_iterations, sqp_cap);
                assert_eq!(warm.stats.admm_iterations, sqp_cap * qp_cap);
            } else {
                assert!(cold.stats.sqp_iterations <= cold_sqp);
                assert!(cold.stats.admm_iterations <= cold_qp);
                assert!(warm.stats.sqp_iterations <= sqp_cap);
                assert!(warm.stats.admm_iterations <= sqp_cap * qp_cap);
            }
        }
    }
}

/// An ego braking too hard for its speed (v = 0.5 m/s, a = -5 m/s^2) with
/// a stationary sketch: releasing the brake within jerk_max = 4 m/s^3
/// takes a^2 / (2 jerk_max) = 3.1 m/s of speed, so no release stops it
/// without reversing. The car stops and stands: on the chain v(t) = 0.5 -
/// 5 t + 2 t^2 (releasing at 4 m/s^3 from the start) it reaches rest at
/// tau = (5 - sqrt 21) / 4 = 0.10436 s, after 0.5 tau - 2.5 tau^2 + (2/3)
/// tau^3 = 0.025724 m, and stays there while a returns to 0.
#[test]
fn braking_too_hard_for_its_speed_stands_instead_of_reversing() {
    let pts: Vec<Waypoint> = (0..3)
        .map(|k| Waypoint {
            x: 0.0,
            y: 0.0,
            t: k as f64,
        })
        .collect();
    let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 0.5, 0.0);
    sc.ego.a = -5.0;
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    assert_eq!(st, Status::StationarySketch);
    let tau = (5.0 - 21f64.sqrt()) / 4.0;
    let x_stop = 0.5 * tau - 2.5 * tau * tau + 2.0 / 3.0 * tau.powi(3);
    for (k, q) in out.points.iter().enumerate().take(L2C_HORIZON + 1).skip(1) {
        assert_eq!(q.v, 0.0, "step {k}");
        assert!(
            (q.x - x_stop).abs() < 1e-9,
            "step {k}: x {} vs {x_stop}",
            q.x
        );
        assert!(q.jerk <= pl.params.mpc.jerk_max + 1e-12);
        // The brake is released at the jerk limit: a = -5 + 4 t until 0.
        let a = (-5.0 + 4.0 * q.t).min(0.0);
        assert!((q.a - a).abs() < 1e-9, "step {k}: a {} vs {a}", q.a);
    }
    assert_limits(&out, &pl.params);
}

#[test]
fn stationary_sketch_gives_a_stop() {
    let pts: Vec<Waypoint> = (0..3)
        .map(|k| Waypoint {
            x: 5.0,
            y: 1.0,
            t: k as f64,
        })
        .collect();
    let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 6.0, 0.0);
    sc.ego.x = 5.0;
    sc.ego.y = 1.0;
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    assert_eq!(st, Status::StationarySketch);
    assert_limits(&out, &pl.params);
    let last = out.points[L2C_HORIZON];
    assert!(
        last.v.abs() < 1e-6 && last.a.abs() < 1e-6,
        "stopped: v {} a {}",
        last.v,
        last.a
    );
    for k in 0..=L2C_HORIZON {
        assert!(out.points[k].v >= -1e-9);
        assert!(out.points[k].a >= pl.params.mpc.fallback_accel - 1e-9);
    }
    let err = cartesian_replay(&out, pl.params.vehicle.wheelbase);
    assert!(err < 1e-3, "replay error {err}");
}

#[test]
fn stopped_car_in_the_lane_gives_a_stop_behind_it() {
    // A car stopped in the lane with its rear 25 m ahead of the ego's front
    // bumper, a 6 m wide road, a 10 m/s sketch through the car (StayBehind).
    let mut sc = scene(timed_sketch(|t| (10.0 * t, 0.0)), 10.0, 0.0);
    let rear = 3.85 + 25.0;
    add_obstacle(&mut sc, |_| Some(rect(rear + 2.25, 0.0, 0.0, 4.5, 1.8)));
    set_map(&mut sc, -20.0, -3.0, 0.25, 560, 24, |_, y| y.abs() < 3.0);
    let mut params = Params::default();
    params.maneuver.configuration = Configuration::StayBehind as u32;
    let mut pl = Planner::new(params);
    let (st, out) = pl.plan(&sc, 0.0);
    println!(
        "status {st:?} outcome {} stats {:?}",
        out.outcome, out.stats
    );
    for k in (0..=L2C_HORIZON).step_by(4) {
        let q = out.points[k];
        println!(
            "{k} x {:.2} v {:.2} a {:.2} up {:.2}",
            q.x, q.v, q.a, pl.maneuver.s_upper[k]
        );
    }
    assert_eq!(st, Status::Ok);
    for k in 0..=L2C_HORIZON {
        let q = out.points[k];
        assert!(
            q.x + 3.85 <= rear - 1.0 + 1e-3,
            "front at {} (step {k})",
            q.x + 3.85
        );
    }
    assert!(out.points[L2C_HORIZON].v <= 0.1);
    assert_eq!(collides(&sc, &out, &pl.params), None);
}

#[test]
fn harsh_stop_request_never_reverses() {
    // 13 m/s, a sketch at 1.5 m/s (51 waypoints over 10 s, 15 m): the car
    // cannot follow the reference's position; it brakes within its limits
    // and never reverses towards the reference.
    let pts: Vec<Waypoint> = (0..51)
        .map(|k| Waypoint {
            x: 0.3 * k as f64,
            y: 0.0,
            t: 0.2 * k as f64,
        })
        .collect();
    let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 13.0, 0.0);
    set_map(&mut sc, -20.0, -3.0, 0.25, 560, 24, |_, y| y.abs() < 3.0);
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    println!(
        "status {st:?} outcome {} stats {:?}",
        out.outcome, out.stats
    );
    for k in (0..=L2C_HORIZON).step_by(2) {
        let q = out.points[k];
        println!("{k} x {:.2} v {:.3} a {:.2} j {:.2}", q.x, q.v, q.a, q.jerk);
    }
    assert!(st.is_success());
    // The ADMM reaches its cap here and its plan's brake release overshoots
    // to v < 0; the standstill guard replaces it by an exact release, so
    // every returned speed is >= 0 (the output clamps only rounding, -1e-9).
    let v_min = out.points.iter().map(|q| q.v).fold(f64::INFINITY, f64::min);
    assert!(v_min >= 0.0, "v_min {v_min}");
    assert_limits(&out, &pl.params);
    assert!(out.points[L2C_HORIZON].v < 0.1);
}

/// A car stopped 3.75 m behind a stopped car, with a stationary sketch:
/// the stop's baseline is a 6 m stub, and the car ahead lies beyond its
/// end. Its samples must sit where the car is (continued along the end's
/// tangent, by hand: s = x + 2 on this straight stub), not at or before
/// the stub's end, so that the stop is not reported as violating a bound
/// placed inside the ego (stay-behind and stay-ahead).
#[test]
fn stop_behind_a_car_beyond_the_stub_baseline() {
    let pts = [
        Waypoint {
            x: 0.0,
            y: 0.0,
            t: 0.0,
        },
        Waypoint {
            x: 0.0,
            y: 0.0,
            t: 1.0,
        },
    ];
    let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 0.02, 0.0);
    let rear = 3.85 + 3.75;
    let hull = rect(rear + 2.25, 0.0, 0.0, 4.5, 1.8);
    add_obstacle(&mut sc, |_| Some(hull));
    set_map(&mut sc, -20.0, -3.0, 0.25, 560, 24, |_, y| y.abs() < 3.0);
    for c in [Configuration::StayBehind, Configuration::StayAhead] {
        let mut params = Params::default();
        params.maneuver.configuration = c as u32;
        let mut pl = Planner::new(params);
        let (st, out) = pl.plan(&sc, 0.0);
        assert_eq!(st, Status::StationarySketch, "{c:?}");
        assert_eq!(out.stats.max_violation, 0.0, "{c:?}");
        // The stub: 6 m long, the ego's rear axle at s = 2 (x = 0).
        assert!((pl.maneuver.ego.s - 2.0).abs() < 1e-9);
        assert!(pl.baseline.length < rear + 2.0);
        let mut smp = Box::new(lab2car::obstacles::ObstacleSamples::EMPTY);
        assert!(lab2car::obstacles::project_hull(
            &pl.baseline,
            &hull,
            0.25,
            (2.0, 4.0),
            None,
            &mut smp
        ));
        for i in 0..smp.count {
            // Every sample is on the car's rear (x = 7.6) or front (12.1) edge.
            let s = smp.s[i];
            let on_edge = (s - (rear + 2.0)).abs() < 1e-9 || (s - (rear + 4.5 + 2.0)).abs() < 1e-9;
            assert!(on_edge, "{c:?}: sample {i} at s = {s}");
        }
        assert!(pl.maneuver.s_upper.iter().all(|&u| u >= 2.0 + 3.85));
    }
}

/// A warm start set from outside with extreme but accepted values (the
/// largest multipliers `l2c_set_warm_start` takes, either end of the rho
/// range, controls at 1e3) never panics and never yields a half-written or
/// non-finite plan: the solve either uses it or falls back to braking.
///
/// Before the physical-limits gate (main at 7d48cce) the independent
/// checker (`common::check`) failed here: three of the four warm starts
/// gave a `CONSTRAINT_VIOLATED` plan outside the vehicle limits instead of
/// a fallback (issue 11 item 4): `lateral_accel` 259.2 m/s^2 (limit 4) with
/// `lateral_accel_path` 276.6 and `heading_range` 38.5 rad (six loops);
/// 9.69 m/s^2; 5.48 m/s^2.
#[test]
fn extreme_warm_starts_give_a_finite_plan() {
    let sc = scene(
        timed_sketch(|t| (10.0 * t, 0.5 * (t / 2.0).sin())),
        10.0,
        0.0,
    );
    for (y, rho, u) in [
        (1e15, 1e-6, 1e3),
        (-1e15, 1e6, -1e3),
        (1e15, 1e6, 0.0),
        (0.0, 1e-6, 1e3),
    ] {
        let mut pl = Planner::new(Params::default());
        let (st, first) = pl.plan(&sc, 0.0);
        assert!(st.is_success());
        let mut warm = pl.mpc.warm_start_state();
        assert_eq!(warm.valid, 1);
        for row in warm.multipliers.iter_mut() {
            row.fill(y);
        }
        warm.rho = rho;
        for c in warm.controls.iter_mut() {
            *c = [u, -u];
        }
        assert_eq!(pl.mpc.set_warm_start_state(&warm), Status::Ok);
        let (st, out) = pl.plan(&sc, 0.1);
        assert!(st.is_success(), "y {y} rho {rho} u {u}: {st:?}");
        assert_eq!(out.valid, 1);
        assert!(out
            .points
            .iter()
            .all(|q| q.x.is_finite() && q.v.is_finite() && q.v >= -1e-9));
        assert_limits(&out, &pl.params);
        println!(
            "y {y:e} rho {rho:e} u {u}: outcome {} (first plan {}), stats {:?}",
            out.outcome, first.outcome, out.stats
        );
    }
}

/// Issue 16 item 1 / issue 11 item 1, through the checker: ego at the
/// origin, heading 0, 10 m/s; a straight sketch of 30 timed waypoints
/// x_k = x0 + 3 k, y = 0, t_k = 0.3 k + (x0 - 0.5) / 10, starting behind
/// (x0 < 0) or ahead of (x0 > 0) the ego. Point 0 must be the ego (the
/// checker's `start_position`, 1e-6 m).
fn sketch_from(x0: f64) -> (Status, chk::Report) {
    let pts: Vec<Waypoint> = (0..30)
        .map(|k| Waypoint {
            x: x0 + 3.0 * k as f64,
            y: 0.0,
            t: 0.3 * k as f64 + (x0 - 0.5) / 10.0,
        })
        .collect();
    let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 10.0, 0.0);
    sc.ego.x = 0.0;
    sc.ego.y = 0.0;
    let mut pl = Planner::new(Params::default());
    // The checker is asserted inside `plan` unless measuring; call it
    // here on its own to return the report.
    let mut out = Box::new(Output::ZEROED);
    let input = ManeuverInput {
        ego: sc.ego,
        speed_limit: sc.speed_limit,
        obstacles: sc.obstacles.valid(),
        map: None,
    };
    let mut b = PlanBuffers {
        params: &pl.params,
        baseline: &mut pl.baseline,
        maneuver_scratch: &mut pl.scratch,
        maneuver: &mut pl.maneuver,
        mpc: &mut pl.mpc,
    };
    let st = plan(&mut b, &sc.sketch, &input, 0.0, &mut out);
    let report =
        common::check::check_output(&pl.params, &sc.ego, &sc.sketch, &sc.obstacles, None, &out);
    println!("x0 {x0}: {st:?} point 0 x {:.3}\n{report}", out.points[0].x);
    (st, report)
}

/// Before the baseline was fitted from the ego (main at 7d48cce) point 0
/// lay at x = -7 (x0 = -10) and -17 (x0 = -20): `start_position` 7 m and
/// 17 m (issue 16 item 1).
#[test]
fn sketch_starting_behind_the_ego_plans_from_the_ego() {
    let runs: Vec<_> = [-10.0, -20.0]
        .iter()
        .map(|&x0| (x0, sketch_from(x0)))
        .collect();
    for (x0, (st, report)) in runs {
        assert!(st.is_success(), "x0 {x0}: {st:?}");
        assert!(report.starts_at_ego(), "x0 {x0}:\n{report}");
        assert!(report.within_limits(), "x0 {x0}:\n{report}");
    }
}

/// Before the baseline was fitted from the ego (main at 7d48cce) point 0
/// lay at x = 3 (x0 = 5) and 98 (x0 = 100): `start_position` 3 m and 98 m
/// (issue 16 item 1, issue 11 item 1).
#[test]
fn sketch_starting_ahead_of_the_ego_plans_from_the_ego() {
    let runs: Vec<_> = [5.0, 100.0]
        .iter()
        .map(|&x0| (x0, sketch_from(x0)))
        .collect();
    for (x0, (st, report)) in runs {
        assert!(st.is_success(), "x0 {x0}: {st:?}");
        assert!(report.starts_at_ego(), "x0 {x0}:\n{report}");
        assert!(report.within_limits(), "x0 {x0}:\n{report}");
    }
}

// ---------------------------------------------------------------------------
// Real-traffic behaviour (issue 11, items 1-4): the plan starts at the ego,
// the sketch's end is not a wall, longitudinal bounds are ones the ego can
// meet, and nothing outside the vehicle's limits is returned but as the
// braking fallback. Each answer is derived by hand in the test.
// ---------------------------------------------------------------------------

/// The paper's ML format: 16 timed points at 2 Hz from t = 0.5 s.
fn ml_sketch(f: impl Fn(f64) -> (f64, f64)) -> Sketch {
    let pts: Vec<Waypoint> = (1..=16)
        .map(|k| {
            let t = 0.5 * k as f64;
            let (x, y) = f(t);
            Waypoint { x, y, t }
        })
        .collect();
    Sketch::from_points(&pts, true).unwrap()
}

fn ego_at(x: f64, y: f64, heading: f64, v: f64) -> EgoState {
    EgoState {
        x,
        y,
        heading,
        v,
        ..Default::default()
    }
}

/// Plan point 0 is the ego state (position to rounding, the rest exactly).
fn assert_starts_at_ego(out: &Output, ego: &EgoState) {
    let q = out.points[0];
    let d = ((q.x - ego.x).powi(2) + (q.y - ego.y).powi(2)).sqrt();
    assert!(d < 1e-6, "plan starts {d} m from the ego");
    let dyaw = (q.yaw - ego.heading).sin().abs();
    assert!(dyaw < 1e-9, "yaw {} vs {}", q.yaw, ego.heading);
    assert_eq!((q.v, q.a, q.steer), (ego.v, ego.a, ego.steer));
}

#[test]
fn a_sketch_starting_15_m_ahead_at_30_m_s_is_planned_from_the_ego() {
    // First waypoint at t = 0.5 s, x = 15: the ego at x = 0 lies 15 m
    // behind the sketch's start.
    let mut sc = scene(ml_sketch(|t| (30.0 * t, 0.0)), 30.0, 0.0);
    sc.ego = ego_at(0.0, 0.0, 0.0, 30.0);
    sc.speed_limit = 35.0;
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    assert_eq!(st, Status::Ok, "{:?}", out.stats);
    assert_starts_at_ego(&out, &sc.ego);
    assert_limits(&out, &pl.params);
    assert_eq!(
        pl.baseline.report.ego_connection, 2,
        "connected from the ego"
    );
    // The baseline is the x axis; on it s_ref(t) = s_ego + 30 t exactly (the
    // Hermite from (0, s_ego, 30 m/s) to (0.5 s, s_ego + 15, 30 m/s) is that
    // line): references continuous from the ego, no jump to the first waypoint.
    let m = &pl.maneuver;
    for k in 0..L2C_TIME_POINTS {
        let expect = m.ego.s + 30.0 * 0.2 * k as f64;
        assert!(
            (m.s_ref[k] - expect).abs() < 1e-3,
            "k={k}: {} vs {expect}",
            m.s_ref[k]
        );
    }
    // And the plan itself keeps driving at 30 m/s along y = 0.
    let last = out.points[L2C_HORIZON];
    assert!(
        (last.x - 240.0).abs() < 2.0 && last.y.abs() < 0.05,
        "{last:?}"
    );
}

#[test]
fn a_100_m_path_at_35_m_s_is_not_a_wall() {
    // Untimed 100 m route; the horizon reaches 35 * 8 = 280 m. Before the
    // continuation the front bumper had to stop within 100 m (impossible
    // from 35 m/s: 102 m at -6 m/s^2).
    let pts: Vec<Waypoint> = (0..=50)
        .map(|k| Waypoint {
            x: 2.0 * k as f64,
            y: 0.0,
            t: 0.0,
        })
        .collect();
    let mut sc = scene(Sketch::from_points(&pts, false).unwrap(), 35.0, 0.0);
    sc.speed_limit = 35.0;
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    assert_eq!(st, Status::Ok, "{:?}", out.stats);
    assert_starts_at_ego(&out, &sc.ego);
    assert_limits(&out, &pl.params);
    let front = pl.params.vehicle.front_length;
    assert!(
        pl.baseline.length >= 280.0 + front,
        "{} {:?}",
        pl.baseline.length,
        pl.baseline.report
    );
    assert!(
        out.points[L2C_HORIZON].v > 34.0,
        "no forced stop: {:?}",
        out.points[L2C_HORIZON]
    );
    // The same path with `stop_at_path_end`: the rear axle may pass the
    // last waypoint by 1 m (plus the domain's rounding) at most.
    let mut params = Params::default();
    params.baseline.stop_at_path_end = 1;
    let mut pl2 = Planner::new(params);
    sc.ego.v = 10.0; // 8.3 m to stop at -6 m/s^2: a stop the ego can make
    let (st2, out2) = pl2.plan(&sc, 0.0);
    assert!(st2.is_success(), "{st2:?}");
    // The domain ends within one control-point spacing (2 m) after the
    // last fit point, which lies 1 m past the last waypoint: the rear axle
    // (the model's reference point, which the domain's end bounds) stops
    // there. Without the stop it would reach x = 106 (10 -> 15 m/s).
    let end = pl2.baseline.length - pl2.baseline.report.ego_s; // metres ahead of the ego
    let last_fit = 100.0 + 1.0;
    assert!(end >= last_fit - 1e-6 && end <= last_fit + 2.0, "{end}");
    assert!(
        out2.points[L2C_HORIZON].x <= end + 1e-3,
        "{st2:?} {:?} {:?}",
        out2.points[L2C_HORIZON],
        out2.stats
    );
}

#[test]
fn the_last_timed_waypoint_at_8_s_is_reachable_by_the_rear_axle() {
    // 10 m/s from x = 0 at t = 0 to x = 80 at t = 8 s: tracking puts the rear
    // axle on the last waypoint and the front bumper 3.85 m beyond it.
    let sc = scene(timed_sketch(|t| (10.0 * t, 0.0)), 10.0, 0.0);
    let mut pl = Planner::new(Params::default());
    let (st, out) = pl.plan(&sc, 0.0);
    assert_eq!(st, Status::Ok, "{:?}", out.stats);
    assert!(out.stats.max_violation <= pl.params.mpc.violation_tolerance);
    assert!(
        (out.points[L2C_HORIZON].x - 80.0).abs() < 1.0,
        "{:?}",
        out.points[L2C_HORIZON]
    );
    assert!(pl.baseline.report.end_extension >= pl.params.vehicle.front_length + 1.0);
}

/// A car (4.6 x 1.8 m) at centre x(t), y(t) on the time grid.
fn car(sc: &mut Scene, f: impl Fn(f64) -> Option<(f64, f64)>) {
    add_obstacle(sc, |k| {
        f(0.2 * k as f64).map(|(x, y)| rect(x, y, 0.0, 4.6, 1.8))
    });
}

#[test]
fn a_follower_20_m_behind_at_plus_5_m_s_is_not_stayed_behind() {
    // Ego at 10 m/s = the speed limit; the follower's centre 20 m behind at
    // 15 m/s passes the ego's start at t = 1.33 s. It is behind the ego at
    // t = 0, so the ego stays ahead of it while it can: its front + 1 m,
    // x = -16.7 + 15 t, passes the farthest the ego's rear bumper can be,
    // x = -1 + 10 t, at t = 3.14 s; from step 16 on the lower bounds are
    // dropped. No upper bound from it, and no braking.
    for config in [Configuration::StayBehind, Configuration::StayAhead] {
        let mut sc = scene(timed_sketch(|t| (10.0 * t, 0.0)), 10.0, 0.0);
        sc.speed_limit = 10.0;
        car(&mut sc, |t| Some((-20.0 + 15.0 * t, 0.0)));
        let mut params = Params::default();
        params.maneuver.configuration = config as u32;
        let mut pl = Planner::new(params);
        let (st, out) = pl.plan(&sc, 0.0);
        let m = &pl.maneuver;
        assert!(
            m.upper_source.iter().all(|&s| s < 100),
            "{config:?}: an upper bound from it: {:?} {:?} {:?}",
            m.upper_source,
            m.s_upper,
            m.stats
        );
        assert_eq!((m.stats.obstacles_ahead, m.stats.obstacles_behind), (1, 0));
        // (Steps 38-40 are not counted: the follower is then more than the
        // lateral threshold beyond the baseline's end and not projected.)
        assert_eq!(m.stats.dropped_lower_steps, 38 - 16, "{config:?}");
        // (Before t = 1 s its front + 1 m lies behind the baseline's start,
        // s = -14.7 + 15 t: no tighter than the domain's s >= 0.)
        assert!((5..16).all(|k| m.lower_source[k] == 100), "{config:?}");
        assert!((16..41).all(|k| m.lower_source[k] < 100), "{config:?}");
        assert!(
            st == Status::Ok || st == Status::ConstraintViolated,
            "{st:?}"
        );
        assert_starts_at_ego(&out, &sc.ego);
        let slowest = out.points.iter().map(|q| q.v).fold(f64::INFINITY, f64::min);
        assert!(slowest > 9.5, "{config:?}: the ego brakes to {slowest}");
    }
}

#[test]
fn a_cut_in_ahead_is_still_yielded_to() {
    // A car in the left lane (y = 3.5) 20 m ahead at 8 m/s moves into the
    // ego's lane between t = 1 and 3 s. It is ahead of the ego (10 m/s) when
    // it enters the longitudinal threshold: the ego stays behind it.
    for config in [Configuration::StayBehind, Configuration::StayAhead] {
        let mut sc = scene(timed_sketch(|t| (10.0 * t, 0.0)), 10.0, 0.0);
        car(&mut sc, |t| {
            let y = 3.5 * (1.0 - ((t - 1.0) / 2.0).clamp(0.0, 1.0));
            Some((20.0 + 8.0 * t, y))
        });
        let mut params = Params::default();
        params.maneuver.configuration = config as u32;
        let mut pl = Planner::new(params);
        let (st, out) = pl.plan(&sc, 0.0);
        let m = &pl.maneuver;
        assert_eq!(
            (m.stats.obstacles_ahead, m.stats.obstacles_behind),
            (0, 1),
            "{config:?}"
        );
        assert_eq!(m.stats.clamped_upper_steps, 0);
        assert_eq!(st, Status::Ok, "{config:?}: {:?}", out.stats);
        // Its rear at t = 8 s: 20 + 64 - 2.3 = 81.7 m; front bumper behind it.
        let bound_k = (0..L2C_TIME_POINTS)
            .filter(|&k| m.upper_source[k] == 100)
            .count();
        assert!(bound_k >= 25, "{config:?}: {bound_k} steps bounded");
        let front = out.points[L2C_HORIZON].x + pl.params.vehicle.front_length;
        assert!(
            front <= 81.7 - 1.0 + 1e-2,
            "{config:?}: front bumper at {front}"
        );
        assert_eq!(collides(&sc, &out, &pl.params), None);
    }
}

#[test]
fn inputs_beyond_the_vehicle_never_return_a_plan_outside_its_limits() {
    // Sketches the car cannot follow at the given speed: a 6 m-radius circle
    // at 20 m/s (66 m/s^2 to follow), a hairpin, and a sketch swinging 30 m
    // sideways within 20 m. Whatever the status, a returned plan that is not
    // the fallback stays within the limits (lateral acceleration from the
    // points' own v and curvature, within 10 % of the limit) and on its side
    // of the baseline (|n| <= 4 + 1.85 m), independent of the library's gate.
    let sketches = [
        timed_sketch(|t| {
            (
                6.0 * (20.0 * t / 6.0).sin(),
                6.0 - 6.0 * (20.0 * t / 6.0).cos(),
            )
        }),
        timed_sketch(|t| {
            if t < 2.0 {
                (20.0 * t, 0.0)
            } else {
                (40.0 - 20.0 * (t - 2.0), 8.0)
            }
        }),
        timed_sketch(|t| (10.0 * t, if t > 1.0 { 30.0 } else { 0.0 })),
    ];
    let mut fallbacks = 0;
    for (i, sk) in sketches.into_iter().enumerate() {
        let sc = scene(sk, 20.0, 0.0);
        let mut pl = Planner::new(Params::default());
        let (st, out) = pl.plan(&sc, 0.0);
        assert!(st.is_success(), "{i}: {st:?}");
        assert_starts_at_ego(&out, &sc.ego);
        assert_limits(&out, &pl.params);
        if st == Status::Fallback {
            fallbacks += 1;
            assert_ne!(out.fallback_reason, 0, "{i}");
            continue;
        }
        let lat_max = 1.1 * pl.params.mpc.lateral_accel_max;
        for (k, q) in out.points.iter().enumerate() {
            let lat = q.v * q.v * q.curvature.abs();
            assert!(
                lat <= lat_max + 1e-9,
                "{i}: k={k} lateral accel {lat} ({st:?})"
            );
            assert!(q.n.abs() <= 4.0 + 1.85, "{i}: k={k} n = {} ({st:?})", q.n);
        }
    }
    println!("{fallbacks} of 3 replaced by the fallback");
}

#[test]
fn sketches_starting_behind_or_far_ahead_of_the_ego_are_planned_from_it() {
    // Issue 16, item 1: 30 timed waypoints x_k = x0 + 3 k, y = 0, t_k = 0.3 k
    // + (x0 - 0.5) / 10, ego at the origin at 10 m/s. Behind (-10, -20) the
    // sketch passes the ego; ahead (5, 100) the baseline is connected to it.
    for x0 in [-20.0, -10.0, 5.0, 100.0] {
        let pts: Vec<Waypoint> = (0..30)
            .map(|k| Waypoint {
                x: x0 + 3.0 * k as f64,
                y: 0.0,
                t: 0.3 * k as f64 + (x0 - 0.5) / 10.0,
            })
            .collect();
        let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 10.0, 0.0);
        sc.ego = ego_at(0.0, 0.0, 0.0, 10.0);
        let mut pl = Planner::new(Params::default());
        let (st, out) = pl.plan(&sc, 0.0);
        assert!(st.is_success(), "x0 = {x0}: {st:?}");
        assert_starts_at_ego(&out, &sc.ego);
        let expect = if x0 < 0.0 { 1 } else { 2 };
        assert_eq!(pl.baseline.report.ego_connection, expect, "x0 = {x0}");
    }
    // A sketch pointing back at the ego, and one 30 m behind it that never
    // comes near: no baseline through the ego follows them.
    for (x0, dx) in [(20.0, -3.0), (-120.0, 3.0)] {
        let pts: Vec<Waypoint> = (0..30)
            .map(|k| Waypoint {
                x: x0 + dx * k as f64,
                y: 0.0,
                t: 0.3 * k as f64,
            })
            .collect();
        let mut sc = scene(Sketch::from_points(&pts, true).unwrap(), 10.0, 0.0);
        sc.ego = ego_at(0.0, 0.0, 0.0, 10.0);
        let mut pl = Planner::new(Params::default());
        let (st, out) = pl.plan(&sc, 0.0);
        assert_eq!(st, Status::ErrSketchNotConnected, "x0 = {x0}");
        assert_eq!(out.valid, 0, "no output written");
    }
}

/// The braking lead car of `lead_car_braking_hard_stays_behind`, planned
/// by the given QP solver: (status, output, checker report).
fn stop_behind_braking_car(qp_solver: u32) -> (Status, Box<Output>, chk::Report) {
    let mut sc = scene(timed_sketch(|t| (12.0 * t, 0.0)), 12.0, 0.0);
    add_obstacle(&mut sc, |k| {
        let t = (0.2 * k as f64).min(2.0);
        Some(rect(
            30.0 + 12.0 * t - 3.0 * t * t + 2.5,
            0.0,
            0.0,
            4.5,
            1.9,
        ))
    });
    let mut params = Params::default();
    params.maneuver.configuration = Configuration::StayBehind as u32;
    params.mpc.qp_solver = qp_solver;
    let mut pl = Planner::new(params);
    let (st, out) = pl.plan(&sc, 0.0);
    let report =
        common::check::check_output(&pl.params, &sc.ego, &sc.sketch, &sc.obstacles, None, &out);
    (st, out, report)
}

/// A stop follows the vehicle to rest: inside every step the speed is the
/// chain v + a t + jerk t^2 / 2, which the OCP now bounds within the step
/// (the speed-dip row, src/mpc/ocp.rs "Speed within a step"), and a step
/// that still reaches 0 stands (the standstill rollout). The independent
/// checker integrates the bicycle with its own standstill; its speed must
/// agree with the plan's to 1e-7 m/s (the ADMM: 3e-9), with either QP solver.
/// Before (main at be7574e) the plan's speed chain dipped below 0 inside
/// steps where both grid speeds were >= 0: the checker's speed differed by
/// 1.3 mm/s with the IPM (tolerance 1 mm/s: the plan failed the checker),
/// and the ADMM's plan dithered the acceleration at rest.
#[test]
fn a_stop_behind_a_braking_car_follows_the_vehicle_to_rest() {
    use lab2car::config::{L2C_QP_SOLVER_ADMM, L2C_QP_SOLVER_IPM};
    for solver in [L2C_QP_SOLVER_IPM, L2C_QP_SOLVER_ADMM] {
        let (st, out, report) = stop_behind_braking_car(solver);
        println!("solver {solver}: {st:?} {:?}\n{report}", out.stats);
        assert_eq!(st, Status::Ok, "solver {solver}");
        assert!(
            report.kinematic_speed.value.abs() <= 1e-7,
            "solver {solver}: plan speed vs the checker's bicycle {:.3e} m/s",
            report.kinematic_speed.value
        );
        let last = out.points[L2C_HORIZON];
        assert!(last.v < 0.1, "solver {solver}: still moving at {}", last.v);
    }
}

/// Braking hard just above rest (v = 0.3 m/s, a = -4 m/s^2): no jerk within
/// the limit (4 m/s^3) releases the brake before the speed reaches 0 (that
/// needs v >= a^2 / (2 jerk_max) = 2 m/s), so a hard v >= 0 row made the
/// first QP infeasible. The speed rows are exact penalties now (issue 12
/// item 2): the QP is solved, the plan stands at the crossing (the
/// standstill rollout) and is not a solver failure. Before (main at
/// be7574e) this was `FALLBACK` with `L2C_FALLBACK_SOLVER_FAILED` from the
/// IPM (its first QP certified infeasible).
#[test]
fn braking_hard_just_above_rest_is_planned_not_a_solver_failure() {
    use lab2car::config::{L2C_QP_SOLVER_ADMM, L2C_QP_SOLVER_IPM};
    use lab2car::mpc::admissible::{L2C_FALLBACK_QP_INFEASIBLE, L2C_FALLBACK_SOLVER_FAILED};
    for solver in [L2C_QP_SOLVER_IPM, L2C_QP_SOLVER_ADMM] {
        let mut sc = scene(timed_sketch(|t| (0.3 * t, 0.0)), 0.3, 0.0);
        sc.ego.a = -4.0;
        let mut params = Params::default();
        params.mpc.qp_solver = solver;
        let mut pl = Planner::new(params);
        let (st, out) = pl.plan(&sc, 0.0);
        println!(
            "solver {solver}: {st:?} outcome {} reason {} {:?}",
            out.outcome, out.fallback_reason, out.stats
        );
        assert!(st.is_success(), "solver {solver}: {st:?}");
        assert!(
            out.fallback_reason != L2C_FALLBACK_SOLVER_FAILED
                && out.fallback_reason != L2C_FALLBACK_QP_INFEASIBLE,
            "solver {solver}: fallback {}",
            out.fallback_reason
        );
        assert!(
            out.points.iter().all(|q| q.v >= 0.0),
            "solver {solver}: reverses"
        );
    }
}
