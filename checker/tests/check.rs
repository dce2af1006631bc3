//! The checker against hand-computed answers.

use lab2car_check::geometry::{convex_hull, footprint, penetration_depth, signed_distance};
use lab2car_check::*;

const DT: f64 = 0.2;
const L: f64 = 2.85;

fn ego_at(x: f64, v: f64) -> EgoState {
    EgoState {
        x,
        v,
        ..EgoState::default()
    }
}

fn scene<'a>(ego: EgoState, obstacles: &'a [Obstacle], raster: Option<Raster<'a>>) -> Scene<'a> {
    Scene {
        ego,
        vehicle: Vehicle::EXAMPLE,
        limits: Limits::EXAMPLE,
        obstacles,
        raster,
    }
}

/// A straight plan along +x from x = 0 at v0, jerk `jerk(k)` held on step
/// k, in closed form: x(t) = x0 + v t + a t^2 / 2 + j t^3 / 6 per step.
fn straight(v0: f64, jerk: impl Fn(usize) -> f64) -> Vec<PlanPoint> {
    let mut out = Vec::new();
    let (mut x, mut v, mut a) = (0.0, v0, 0.0);
    for k in 0..=40 {
        let j = if k < 40 { jerk(k) } else { 0.0 };
        out.push(PlanPoint {
            t: DT * k as f64,
            x,
            v,
            a,
            jerk: j,
            ..PlanPoint::default()
        });
        x += v * DT + a * DT * DT / 2.0 + j * DT.powi(3) / 6.0;
        v += a * DT + j * DT * DT / 2.0;
        a += j * DT;
    }
    out
}

/// A circle of radius r to the left from the origin (heading 0) at speed v.
fn circle(r: f64, v: f64) -> Vec<PlanPoint> {
    let w = v / r;
    (0..=40)
        .map(|k| {
            let t = DT * k as f64;
            PlanPoint {
                t,
                x: r * (w * t).sin(),
                y: r * (1.0 - (w * t).cos()),
                yaw: w * t,
                v,
                steer: (L / r).atan(),
                ..PlanPoint::default()
            }
        })
        .collect()
}

/// The ego at the start of `circle(r, v)`.
fn circle_ego(r: f64, v: f64) -> EgoState {
    EgoState {
        v,
        steer: (L / r).atan(),
        ..EgoState::default()
    }
}

fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Vec<Point> {
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

#[test]
fn rectangles_overlapping_by_half_a_metre() {
    // Ego footprint at the origin: x in [-1, 3.85], y in [-0.925, 0.925].
    let fp = footprint(0.0, 0.0, 0.0, 3.85, 1.0, 1.85);
    let car = rect(3.35, 7.85, -0.9, 0.9);
    // Overlap 3.85 - 3.35 = 0.5 along x, 1.8 along y: depth 0.5.
    assert!((penetration_depth(&fp, &car) - 0.5).abs() < 1e-12);
    assert!((signed_distance(&fp, &car) + 0.5).abs() < 1e-12);
    // Moved 2.5 m ahead: 2 m apart.
    let ahead = rect(5.85, 10.35, -0.9, 0.9);
    assert!((signed_distance(&fp, &ahead) - 2.0).abs() < 1e-12);
    // A diamond (square rotated 45 degrees, half diagonal 1) whose left
    // vertex pokes 0.3 m into the front bumper: along the diamond's own
    // normals the overlap is (3.85 + 0.925 - 4.55) / sqrt 2 + 1 / sqrt 2
    // = 0.866 m, so the depth is the 0.3 m along x.
    let c = 3.85 + 0.7;
    let diamond = vec![[c - 1.0, 0.0], [c, -1.0], [c + 1.0, 0.0], [c, 1.0]];
    assert!((penetration_depth(&fp, &diamond) - 0.3).abs() < 1e-12);
    // Its vertex 0.5 m ahead of the bumper: 0.5 m clearance.
    let c = 3.85 + 1.5;
    let diamond = vec![[c - 1.0, 0.0], [c, -1.0], [c + 1.0, 0.0], [c, 1.0]];
    assert!((signed_distance(&fp, &diamond) - 0.5).abs() < 1e-12);

    // The same through `check`: a one-point plan at the ego.
    let obstacles = [Obstacle {
        id: 7,
        steps: vec![car.clone()],
    }];
    let plan = [PlanPoint::default()];
    let r = check(
        &scene(EgoState::default(), &obstacles, None),
        &plan,
        &Tolerances::default(),
    );
    assert!(!r.obstacle.pass);
    assert!((r.obstacle.excess - 0.5).abs() < 1e-12, "{r}");
    assert!((r.obstacle_clearance + 0.5).abs() < 1e-12);
    assert_eq!(r.obstacle_id, Some(7));
    assert_eq!(r.obstacle_overlaps, 1);
    assert!(r.starts_at_ego() && r.within_limits() && !r.collision_free());
}

#[test]
fn hull_of_scattered_points() {
    let pts = [
        [0.0, 0.0],
        [2.0, 0.0],
        [1.0, 1.0],
        [2.0, 2.0],
        [0.0, 2.0],
        [1.0, 0.0],
        [f64::NAN, 3.0],
    ];
    let h = convex_hull(&pts);
    assert_eq!(h, vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
    // Collinear points give the segment's ends; a segment across the
    // footprint overlaps it.
    let seg = convex_hull(&[[0.0, -3.0], [0.0, 0.0], [0.0, 3.0]]);
    assert_eq!(seg, vec![[0.0, -3.0], [0.0, 3.0]]);
    let fp = footprint(0.0, 0.0, 0.0, 3.85, 1.0, 1.85);
    // The segment x = 0 crosses the footprint: moving it out costs 1 m
    // backwards (to the rear bumper at x = -1).
    assert!((penetration_depth(&fp, &seg) - 1.0).abs() < 1e-12);
}

#[test]
fn straight_plan_at_constant_speed_passes() {
    let plan = straight(10.0, |_| 0.0);
    let r = check(
        &scene(ego_at(0.0, 10.0), &[], None),
        &plan,
        &Tolerances::default(),
    );
    assert!(r.passed(), "{r}");
    assert_eq!(r.start_position.excess, 0.0);
    assert!(r.kinematic_position.excess < 1e-12, "{r}");
    assert_eq!(r.lateral_accel_path.excess, -4.0);
    assert_eq!(r.heading_range.value, 0.0);
    assert_eq!(r.obstacle_clearance, f64::INFINITY);
}

#[test]
fn twice_the_jerk_limit_fails_only_the_jerk() {
    // 8 m/s^3 (2 x jerk_max) on step 0, -8 on step 1: a peaks at 1.6 m/s^2.
    let plan = straight(10.0, |k| match k {
        0 => 8.0,
        1 => -8.0,
        _ => 0.0,
    });
    let r = check(
        &scene(ego_at(0.0, 10.0), &[], None),
        &plan,
        &Tolerances::default(),
    );
    assert_eq!(r.failures(), vec!["jerk"], "{r}");
    assert!((r.jerk.excess - 4.0).abs() < 1e-12);
    assert_eq!(r.jerk.value, 8.0);
    assert_eq!(r.jerk.at, Some(0));
    assert!(r.kinematically_consistent(), "{r}");
    assert!(!r.within_limits());
}

#[test]
fn plan_starting_three_metres_ahead_of_the_ego_fails() {
    let plan = straight(10.0, |_| 0.0);
    let r = check(
        &scene(ego_at(-3.0, 10.0), &[], None),
        &plan,
        &Tolerances::default(),
    );
    assert_eq!(r.failures(), vec!["start_position"], "{r}");
    assert!((r.start_position.excess - 3.0).abs() < 1e-12);
    assert!(!r.starts_at_ego() && r.within_limits());
}

#[test]
fn start_state_heading_modulo_two_pi() {
    let plan = straight(10.0, |_| 0.0);
    // A heading of 2 pi is the same as 0.
    let mut ego = ego_at(0.0, 10.0);
    ego.heading = 2.0 * std::f64::consts::PI;
    let r = check(&scene(ego, &[], None), &plan, &Tolerances::default());
    assert!(r.starts_at_ego(), "{r}");
    // An ego at 12 m/s and a = 1: the speed and acceleration differ.
    ego.v = 12.0;
    ego.a = 1.0;
    let r = check(&scene(ego, &[], None), &plan, &Tolerances::default());
    assert_eq!(r.failures(), vec!["start_speed", "start_accel"], "{r}");
    assert!((r.start_speed.value + 2.0).abs() < 1e-12);
}

#[test]
fn lateral_acceleration_on_a_circle() {
    // R = 40 m at 14 m/s: v^2 / R = 4.9 m/s^2 against 4; the heading turns
    // by 8 * 14 / 40 = 2.8 rad < pi.
    let r = check(
        &scene(circle_ego(40.0, 14.0), &[], None),
        &circle(40.0, 14.0),
        &Tolerances::default(),
    );
    assert_eq!(
        r.failures(),
        vec!["lateral_accel", "lateral_accel_path"],
        "{r}"
    );
    assert!((r.lateral_accel.value - 4.9).abs() < 1e-9, "{r}");
    // Chords: the heading turns by theta = 14 * 0.2 / 40 = 0.07 rad per
    // step over a chord of 80 sin(0.035): kappa = 0.07 / (80 sin 0.035).
    let kappa = 0.07 / (80.0 * 0.035f64.sin());
    assert!((r.lateral_accel_path.value - 196.0 * kappa).abs() < 1e-9);
    assert!((r.heading_range.value - 2.8).abs() < 1e-9);
    assert!(r.kinematic_position.excess < 1e-6, "{r}");
    // At 12 m/s: 3.6 m/s^2, inside.
    let r = check(
        &scene(circle_ego(40.0, 12.0), &[], None),
        &circle(40.0, 12.0),
        &Tolerances::default(),
    );
    assert!(r.passed(), "{r}");
    assert!((r.lateral_accel.value - 3.6).abs() < 1e-9);
}

#[test]
fn a_loop_fails_the_heading_range() {
    // R = 15 m at 7.5 m/s: 3.75 m/s^2 (inside), but 8 * 7.5 / 15 = 4 rad of turn.
    let r = check(
        &scene(circle_ego(15.0, 7.5), &[], None),
        &circle(15.0, 7.5),
        &Tolerances::default(),
    );
    assert_eq!(r.failures(), vec!["heading_range"], "{r}");
    assert!((r.heading_range.value - 4.0).abs() < 1e-9);
}

#[test]
fn a_millimetre_back_at_standstill_is_not_a_half_turn() {
    // A stopped plan whose point 20 lies 2 mm behind the others: the chords
    // (19, 20) and (20, 21) point backwards and forwards, but as vehicle
    // headings both are 0 (no loop); the 2 mm are within the kinematic
    // tolerance of 1 cm.
    let mut plan: Vec<PlanPoint> = (0..=40)
        .map(|k| PlanPoint {
            t: DT * k as f64,
            x: 5.0,
            ..PlanPoint::default()
        })
        .collect();
    plan[20].x -= 2e-3;
    let r = check(
        &scene(ego_at(5.0, 0.0), &[], None),
        &plan,
        &Tolerances::default(),
    );
    assert!(r.passed(), "{r}");
    assert_eq!(r.heading_range.value, 0.0);
    assert!((r.kinematic_position.excess - 2e-3).abs() < 1e-12);
}

#[test]
fn a_teleport_fails_the_kinematics() {
    let mut plan = straight(10.0, |_| 0.0);
    plan[20].y += 2.0;
    let r = check(
        &scene(ego_at(0.0, 10.0), &[], None),
        &plan,
        &Tolerances::default(),
    );
    assert!(!r.kinematically_consistent());
    assert!((r.kinematic_position.excess - 2.0).abs() < 1e-9, "{r}");
    assert_eq!(r.kinematic_position.at, Some(19));
    // The detour also turns the chords: a geometric lateral acceleration.
    assert!(!r.lateral_accel_path.pass);
}

#[test]
fn non_finite_and_empty_plans_fail() {
    let mut plan = straight(10.0, |_| 0.0);
    plan[5].v = f64::NAN;
    let r = check(
        &scene(ego_at(0.0, 10.0), &[], None),
        &plan,
        &Tolerances::default(),
    );
    assert!(!r.finite.pass && !r.within_limits());
    assert_eq!(r.finite.excess, 1.0);
    let r = check(
        &scene(ego_at(0.0, 10.0), &[], None),
        &[],
        &Tolerances::default(),
    );
    assert!(!r.passed());
}

#[test]
fn one_blocked_cell_under_the_footprint() {
    // 0.5 m cells from (-10, -5), 40 x 20, all drivable but the cell
    // [2.0, 2.5] x [0.0, 0.5] (column 24, row 10), inside the footprint
    // x in [-1, 3.85], y in [-0.925, 0.925]: depth min(3.85 - 2.0,
    // 2.5 + 1, 0.925 - 0, 0.5 + 0.925) = 0.925.
    let (w, h) = (40, 20);
    let mut cells = vec![1u8; w * h];
    cells[10 * w + 24] = 0;
    let raster = Raster {
        cells: &cells,
        width: w,
        height: h,
        resolution: 0.5,
        origin_x: -10.0,
        origin_y: -5.0,
    };
    let plan = [PlanPoint::default()];
    let r = check(
        &scene(EgoState::default(), &[], Some(raster)),
        &plan,
        &Tolerances::default(),
    );
    assert_eq!(r.failures(), vec!["map"], "{r}");
    assert_eq!(r.map_blocked_cells, 1);
    assert!((r.map.excess - 0.925).abs() < 1e-12, "{r}");

    // The cell [4.0, 4.5] x [0, 0.5] only touches a front bumper at x = 4.0.
    let mut cells = vec![1u8; w * h];
    cells[10 * w + 28] = 0;
    let raster = Raster {
        cells: &cells,
        ..raster
    };
    let ego = ego_at(0.15, 0.0);
    let plan = [PlanPoint {
        x: 0.15,
        ..PlanPoint::default()
    }];
    let r = check(
        &scene(ego, &[], Some(raster)),
        &plan,
        &Tolerances::default(),
    );
    assert!(r.passed(), "{r}");
    assert_eq!(r.map_blocked_cells, 0);

    // Everything outside the raster is blocked: a raster starting at
    // x = 0 leaves the rear overhang x in [-1, 0) on blocked ground, 2
    // columns x 4 rows of 0.5 m cells (y from -1.0 to 1.0). The deepest,
    // [-0.5, 0] x [0, 0.5], overlaps by min(3.85 + 0.5, 0 + 1) = 1.0 along
    // x and 0.925 along y: its depth (the smallest push that separates it)
    // is 0.925.
    let cells = vec![1u8; w * h];
    let raster = Raster {
        cells: &cells,
        origin_x: 0.0,
        ..raster
    };
    let r = check(
        &scene(EgoState::default(), &[], Some(raster)),
        &[PlanPoint::default()],
        &Tolerances::default(),
    );
    assert_eq!(r.map_blocked_cells, 8, "{r}");
    assert!((r.map.excess - 0.925).abs() < 1e-12, "{r}");
}

#[test]
fn obstacles_follow_the_plan_points_in_time() {
    // A car present only at plan point 15 (t = 3 s), when the straight
    // plan at 10 m/s has its rear axle at x = 30: footprint x in [29,
    // 33.85], y in [-0.925, 0.925] against the car [29, 31] x [0, 1.8]:
    // overlaps min(33.85 - 29, 31 - 29) = 2.0 along x and min(0.925 - 0,
    // 1.8 + 0.925) = 0.925 along y, depth 0.925.
    let mut steps = vec![Vec::new(); 41];
    steps[15] = rect(29.0, 31.0, 0.0, 1.8);
    let obstacles = [Obstacle { id: 3, steps }];
    let r = check(
        &scene(ego_at(0.0, 10.0), &obstacles, None),
        &straight(10.0, |_| 0.0),
        &Tolerances::default(),
    );
    assert_eq!(r.failures(), vec!["obstacle"], "{r}");
    assert_eq!(r.obstacle.at, Some(15));
    assert_eq!(r.obstacle_overlaps, 1);
    assert!((r.obstacle.excess - 0.925).abs() < 1e-9, "{r}");
}

#[test]
fn an_ego_beyond_the_limits_may_return_at_the_rate_limits() {
    // Ego braking at -8 (beyond accel_min -6), returning at jerk_max 4:
    // a = -8 + 4 t reaches -6 at t = 0.5 s and 0 at t = 2 s.
    let mut out = Vec::new();
    let (mut x, mut v, mut a) = (0.0, 20.0, -8.0);
    for k in 0..=40 {
        let j = if a < 0.0 && k < 40 { 4.0 } else { 0.0 };
        out.push(PlanPoint {
            t: DT * k as f64,
            x,
            v,
            a,
            jerk: j,
            ..PlanPoint::default()
        });
        x += v * DT + a * DT * DT / 2.0 + j * DT.powi(3) / 6.0;
        v += a * DT + j * DT * DT / 2.0;
        a += j * DT;
    }
    let mut ego = ego_at(0.0, 20.0);
    ego.a = -8.0;
    let r = check(&scene(ego, &[], None), &out, &Tolerances::default());
    assert!(r.passed(), "{r}");
    // Holding -8 for one more step than the jerk limit allows fails.
    out[1].a = -8.0;
    let r = check(&scene(ego, &[], None), &out, &Tolerances::default());
    assert!(!r.accel.pass);
    assert!((r.accel.excess - 0.8).abs() < 1e-9, "{r}");
}

/// v = 0.5 m/s at a = -5 m/s^2, releasing at jerk_max = 4 m/s^3: the chain
/// v(t) = 0.5 - 5 t + 2 t^2 reaches 0 at tau = (5 - sqrt 21) / 4 = 0.10436 s
/// after x = 0.5 tau - 2.5 tau^2 + (2/3) tau^3 = 0.025724 m; then the car
/// stands while the brake pressure is released (a = -5 + 4 t until 0).
fn braking_to_standstill() -> Vec<PlanPoint> {
    let tau = (5.0 - 21f64.sqrt()) / 4.0;
    let x_stop = 0.5 * tau - 2.5 * tau * tau + 2.0 / 3.0 * tau.powi(3);
    (0..=40)
        .map(|k| {
            let t = DT * k as f64;
            let a = (-5.0 + 4.0 * t).min(0.0);
            // Jerk held on [t, t + DT]: 4 while a stays below 0, then the
            // remainder that lands on 0, then 0.
            let jerk = ((0.0 - a) / DT).min(4.0);
            PlanPoint {
                t,
                x: if k == 0 { 0.0 } else { x_stop },
                v: if k == 0 { 0.5 } else { 0.0 },
                a,
                jerk: if k < 40 { jerk } else { 0.0 },
                ..PlanPoint::default()
            }
        })
        .collect()
}

#[test]
fn a_braking_car_stands_rather_than_reverses() {
    let ego = EgoState {
        a: -5.0,
        ..ego_at(0.0, 0.5)
    };
    let plan = braking_to_standstill();
    let r = check(&scene(ego, &[], None), &plan, &Tolerances::default());
    assert!(r.passed(), "{r}");
    // The stop is located exactly (closed form), RK4 of a cubic path.
    assert!(r.kinematic_position.excess < 1e-12, "{r}");
    // The same brake on the pure integrator chain reverses to
    // 0.5 - 5 (0.2) + 2 (0.04) = -0.42 m/s: speed_min fails.
    let mut reversing = plan.clone();
    reversing[1].v = -0.42;
    reversing[1].x = 0.5 * 0.2 - 2.5 * 0.04 + 2.0 / 3.0 * 0.008;
    let r = check(&scene(ego, &[], None), &reversing, &Tolerances::default());
    assert!(!r.speed_min.pass);
    assert!((r.speed_min.value + 0.42).abs() < 1e-12, "{r}");
    // A standing plan whose position still moves is not kinematic.
    let mut creeping = plan;
    for p in creeping.iter_mut().skip(10) {
        p.x += 0.1;
    }
    let r = check(&scene(ego, &[], None), &creeping, &Tolerances::default());
    assert!(!r.kinematically_consistent(), "{r}");
}

#[test]
fn a_u_turn_that_its_sketch_asks_for_is_no_loop() {
    // A circle of radius 10 m to the left at 4.5 m/s for 8 s turns the
    // heading by 8 * 4.5 / 10 = 3.6 rad > pi (2.0 m/s^2 lateral, within
    // the limit); the sketch is the same arc, sampled every 0.1 rad.
    let (r, v) = (10.0, 4.5);
    let plan = circle(r, v);
    let turn = 8.0 * v / r;
    let sketch: Vec<Point> = (0..=36)
        .map(|k| {
            let phi = k as f64 * 0.1;
            [r * phi.sin(), r * (1.0 - phi.cos())]
        })
        .collect();
    // Its chords head at the mid-angles 0.05, 0.15, ..., 3.55 rad.
    assert!((path_turn(&sketch) - 3.5).abs() < 1e-12);
    let limits = Limits {
        lateral_accel_max: 4.0,
        ..Limits::EXAMPLE
    };
    let sc = Scene {
        limits,
        ..scene(circle_ego(r, v), &[], None)
    };
    // Against a straight sketch (the defaults: pi) the 3.6 rad are a loop.
    let plain = check(&sc, &plan, &Tolerances::default());
    assert!(!plain.heading_range.pass);
    assert!((plain.heading_range.value - turn).abs() < 1e-6, "{plain}");
    // Following a sketch that turns by 3.5 rad itself: up to 3.5 + pi / 2.
    let following = check(&sc, &plan, &Tolerances::following(&sketch));
    assert!(following.heading_range.pass, "{following}");
    let straight_sketch = [[0.0, 0.0], [50.0, 0.0]];
    assert_eq!(path_turn(&straight_sketch), 0.0);
    let t = Tolerances::following(&straight_sketch);
    assert_eq!(t.heading_range, std::f64::consts::PI);
}

/// `straight` from acceleration `a0`: the same closed form per step.
fn straight_from(v0: f64, a0: f64, jerk: impl Fn(usize) -> f64) -> Vec<PlanPoint> {
    let mut out = Vec::new();
    let (mut x, mut v, mut a) = (0.0, v0, a0);
    for k in 0..=40 {
        let j = if k < 40 { jerk(k) } else { 0.0 };
        out.push(PlanPoint {
            t: DT * k as f64,
            x,
            v,
            a,
            jerk: j,
            ..PlanPoint::default()
        });
        x += v * DT + a * DT * DT / 2.0 + j * DT.powi(3) / 6.0;
        v += a * DT + j * DT * DT / 2.0;
        a += j * DT;
    }
    out
}

/// "An ego beyond a limit may return at the rate limits", for the speed:
/// with speed_max 15 and the ego at 15 m/s accelerating at 3 m/s^2,
/// releasing at jerk_min = -6 gains 3^2 / 12 = 0.75 m/s over 0.5 s (v =
/// 15.75 at its peak): allowed. Holding a = 3 for one 0.2 s step first,
/// then releasing, gives v = 15.6 + 3 t' - 3 t'^2 (t' = t - 0.2): 16.32 at
/// t = 0.6 and 0.8, against the bound 15.75 there: 0.57 m/s over it,
/// accelerating away. An ego at 20 m/s holding its
/// speed is not accelerating away (bound 20); 0.1 m/s more is.
#[test]
fn an_ego_above_the_speed_limit_may_not_accelerate_away() {
    let lim = Limits {
        speed_max: 15.0,
        ..Limits::EXAMPLE
    };
    let ego = EgoState {
        v: 15.0,
        a: 3.0,
        ..EgoState::default()
    };
    let run = |ego: EgoState, plan: &[PlanPoint]| {
        let mut sc = scene(ego, &[], None);
        sc.limits = lim;
        check(&sc, plan, &Tolerances::default())
    };
    // Released at -6 m/s^3 from the start: v = 15.72 at t = 0.4 and 0.6.
    let release = straight_from(15.0, 3.0, |_| -6.0);
    let r = run(ego, &release);
    assert!(r.speed_max.pass, "{r}");
    let peak = release.iter().map(|p| p.v).fold(0.0, f64::max);
    assert!(
        peak > 15.0 + 1e-3,
        "the plan does go above speed_max: {peak}"
    );
    let hold = straight_from(15.0, 3.0, |k| if k == 0 { 0.0 } else { -6.0 });
    let r = run(ego, &hold);
    assert!(!r.speed_max.pass);
    assert!((r.speed_max.excess - 0.57).abs() < 1e-9, "{r}");
    assert!(matches!(r.speed_max.at, Some(3 | 4)), "{r}");

    let fast = ego_at(0.0, 20.0);
    let r = run(fast, &straight(20.0, |_| 0.0));
    assert!(r.speed_max.pass, "{r}");
    let r = run(fast, &straight(20.0, |k| if k == 0 { 2.5 } else { 0.0 }));
    // One step at 2.5 m/s^3: v(0.2) = 20 + 2.5 (0.04) / 2 = 20.05, then a
    // = 0.5 for the remaining steps: +0.1 per step.
    assert!(!r.speed_max.pass);
    assert!(
        (r.speed_max.excess - (0.05 + 0.1 * 39.0)).abs() < 1e-9,
        "{r}"
    );
}

/// The lateral acceleration of an ego beyond it: at 10 m/s with steering
/// 0.3 rad (100 tan(0.3) / 2.85 = 10.85 m/s^2 against 4) a plan that
/// steers back at the rate limit 0.5 rad/s passes (the bound at t is 100
/// tan(0.3 - 0.5 t) / 2.85 until that is below 4); one that holds the
/// steering one step longer fails by 100 (tan(0.3) - tan(0.2)) / 2.85 at
/// point 1. (Only the lateral checks are asserted: the plan's positions
/// are not integrated here.)
#[test]
fn an_ego_beyond_the_lateral_limit_may_steer_back_at_the_rate_limit() {
    let ego = EgoState {
        v: 10.0,
        steer: 0.3,
        ..EgoState::default()
    };
    let plan = |delay: usize| -> Vec<PlanPoint> {
        (0..=40usize)
            .map(|k| {
                let t = DT * k as f64;
                let back = DT * k.saturating_sub(delay) as f64;
                let steer = (0.3 - 0.5 * back).max(0.0);
                PlanPoint {
                    t,
                    x: 10.0 * t,
                    v: 10.0,
                    steer,
                    steer_rate: if steer > 0.0 && k >= delay { -0.5 } else { 0.0 },
                    ..PlanPoint::default()
                }
            })
            .collect()
    };
    let r = check(&scene(ego, &[], None), &plan(0), &Tolerances::default());
    assert!(r.lateral_accel.pass && r.steer.pass, "{r}");
    let r = check(&scene(ego, &[], None), &plan(1), &Tolerances::default());
    assert!(!r.lateral_accel.pass);
    let want = 100.0 * (0.3f64.tan() - 0.2f64.tan()) / L;
    assert!((r.lateral_accel.excess - want).abs() < 1e-9, "{r}");
    assert_eq!(r.lateral_accel.at, Some(1));
}

/// The `placement` fuzz finding `placement-standstill-heading-ce9cc0dd`: a
/// stop from v = 0.0005 m/s at a = -6 m/s^2, jerk 4 m/s^3, steering -0.6
/// held, over one step of 0.77 s. The chain 0.0005 - 6 t + 2 t^2 reaches 0
/// at tau = (6 - sqrt(36 - 0.004)) / 4 = 8.3345e-5 s (the smaller root),
/// after d = 0.0005 tau - 3 tau^2 + (2/3) tau^3 = 2.08e-8 m; on the arc of
/// curvature tan(-0.6) / L the heading turns by d tan(-0.6) / L, then the
/// car stands (a = -6 + 4 t stays below 0 to t = 1.5 s). The checker's
/// bicycle puts the stop within the step exactly: its pose after the step
/// is the closed form's to 1e-12 (locating the stop to one of its 20 RK4
/// substeps instead integrated 4.4 mm of reversing and turned the heading
/// by 1.05e-3 rad, failing `kinematic_heading`).
#[test]
fn a_stop_within_a_long_step_is_located_exactly() {
    let (v0, a0, jerk, steer, dt) = (0.0005, -6.0, 4.0, -0.6f64, 0.77);
    let tau = (6.0 - (36.0f64 - 8.0 * v0).sqrt()) / 4.0;
    let d = v0 * tau - 3.0 * tau * tau + 2.0 / 3.0 * tau.powi(3);
    let kappa = steer.tan() / L;
    let (yaw0, x0, y0) = (-0.25, 100.0, -20.0);
    let yaw1 = yaw0 + d * kappa;
    // The arc's chord: x = x0 + (sin yaw1 - sin yaw0) / kappa, y likewise.
    let x1 = x0 + (yaw1.sin() - yaw0.sin()) / kappa;
    let y1 = y0 - (yaw1.cos() - yaw0.cos()) / kappa;
    let ego = EgoState {
        x: x0,
        y: y0,
        heading: yaw0,
        v: v0,
        a: a0,
        steer,
    };
    let plan = [
        PlanPoint {
            t: 0.0,
            x: x0,
            y: y0,
            yaw: yaw0,
            v: v0,
            a: a0,
            steer,
            jerk,
            steer_rate: 0.0,
        },
        PlanPoint {
            t: dt,
            x: x1,
            y: y1,
            yaw: yaw1,
            v: 0.0,
            a: a0 + jerk * dt,
            steer,
            ..PlanPoint::default()
        },
    ];
    let r = check(&scene(ego, &[], None), &plan, &Tolerances::default());
    assert!(r.passed(), "{r}");
    assert!(r.kinematic_position.excess < 1e-12, "{r}");
    assert!(r.kinematic_heading.excess < 1e-12, "{r}");
    assert!(r.kinematic_speed.excess == 0.0, "{r}");
    assert!(r.kinematic_actuator.excess < 1e-12, "{r}");
}

/// A stop, a stand and a restart within one step, straight: v = 0.1 m/s,
/// a = -3 m/s^2, jerk 2.5 m/s^3 over 1.5 s. The chain ends at 0.1 - 4.5 +
/// 2.8125 < 0, so the car stops at tau = (3 - sqrt(9 - 0.5)) / 2.5 (the
/// smaller root), stands until a = -3 + 2.5 t turns positive at 1.2 s, and
/// then moves 2.5 (0.3)^3 / 6 = 0.01125 m from rest, ending at v = 2.5
/// (0.3)^2 / 2 = 0.1125 m/s.
#[test]
fn a_stop_and_a_restart_within_one_step() {
    let (v0, a0, jerk, dt) = (0.1, -3.0, 2.5, 1.5);
    let tau = (3.0 - (9.0f64 - 0.5).sqrt()) / 2.5;
    let d1 = v0 * tau + 0.5 * a0 * tau * tau + jerk * tau.powi(3) / 6.0;
    let d2 = jerk * 0.3f64.powi(3) / 6.0;
    let ego = EgoState {
        v: v0,
        a: a0,
        ..EgoState::default()
    };
    let plan = [
        PlanPoint {
            v: v0,
            a: a0,
            jerk,
            ..PlanPoint::default()
        },
        PlanPoint {
            t: dt,
            x: d1 + d2,
            v: 0.5 * jerk * 0.09,
            a: a0 + jerk * dt,
            ..PlanPoint::default()
        },
    ];
    let r = check(&scene(ego, &[], None), &plan, &Tolerances::default());
    assert!(r.kinematic_position.excess < 1e-12, "{r}");
    assert!(r.kinematic_speed.excess < 1e-12, "{r}");
    assert!(r.kinematic_actuator.excess < 1e-12, "{r}");
}
