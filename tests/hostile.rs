//! Valid but hostile input (issue 16): inputs inside the documented ranges
//! for which a success status must not hide a wrong or unsafe result. Every
//! expectation is computed here, independently of the library's code paths.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use lab2car::{fit_baseline, Params, Sketch, Status};

// ---------------------------------------------------------------------------
// Item 5: the fit stays accurate for every accepted c_reg.

/// Eq. 1-3 solved another way: dense B from the closed-form basis
/// (`common::cardinal`), the supplement's second-order R, the stacked
/// [B; c_reg R] solved by dense Householder QR. `fit_xy` are the fit
/// points in order (extension points, then the distinct waypoints).
fn dense_reference(fit_xy: &[(f64, f64)], dist: f64, c_reg: f64) -> (Vec<f64>, Vec<f64>) {
    let mut p = vec![1.5];
    let mut cum = 0.0;
    for k in 1..fit_xy.len() {
        cum += (fit_xy[k].0 - fit_xy[k - 1].0).hypot(fit_xy[k].1 - fit_xy[k - 1].1);
        p.push(1.5 + cum / dist);
    }
    let n = (cum / dist).ceil() as usize + 4;
    let (ox, oy) = fit_xy[0];
    let mut a: Vec<Vec<f64>> = p
        .iter()
        .map(|&pk| (0..n).map(|i| cardinal(pk - i as f64, 0)).collect())
        .collect();
    for r in 0..n - 2 {
        let mut row = vec![0.0; n];
        row[r] = -c_reg;
        row[r + 1] = 2.0 * c_reg;
        row[r + 2] = -c_reg;
        a.push(row);
    }
    let mut bx: Vec<f64> = fit_xy.iter().map(|q| q.0 - ox).collect();
    let mut by: Vec<f64> = fit_xy.iter().map(|q| q.1 - oy).collect();
    bx.resize(a.len(), 0.0);
    by.resize(a.len(), 0.0);
    let cx = least_squares(a.clone(), bx)
        .iter()
        .map(|v| v + ox)
        .collect();
    let cy = least_squares(a, by).iter().map(|v| v + oy).collect();
    (cx, cy)
}

fn fit(params: &Params, sketch: &Sketch, heading: Option<f64>) -> (Box<lab2car::Baseline>, Status) {
    let mut b = new_baseline();
    let st = fit_baseline(&mut b, params, sketch, heading);
    (b, st)
}

/// Issue 16 item 5: sketch (0,0), (10,0), (20,0). The fit points are
/// collinear and equally spaced in Eq. 1's progress, so the exact least
/// squares solution is the straight line x(p) = x_first + (p - p_first) *
/// dist with zero residual and zero regularisation cost, for every c_reg
/// (B-splines reproduce linear functions; R annihilates linear sequences).
#[test]
fn small_c_reg_still_fits_the_exact_straight_line() {
    let sk = sketch_from_xy(&[(0.0, 0.0), (10.0, 0.0), (20.0, 0.0)], false);
    let mut worst: f64 = 0.0;
    for &c_reg in &[1e-3, 1e-5, 1e-6, 1e-7, 1e-8] {
        let mut params = Params::default();
        params.baseline.c_reg = c_reg;
        let ext = params.baseline.extension_behind;
        let dist = params.baseline.dist_max;
        for heading in [None, Some(0.0)] {
            let (b, st) = fit(&params, &sk, heading);
            assert_eq!(st, Status::Ok, "c_reg {c_reg}");
            let curve = RefCurve::from_baseline(&b);
            // Fit points run from x = -ext to 20 at p = 1.5 + (x + ext) / dist.
            let total = 20.0 + ext;
            let n = (total / dist).ceil() as usize + 4;
            assert_eq!(b.n_ctrl as usize, n);
            let mut p = curve.p_min;
            while p <= curve.p_max {
                let (x, y) = curve.eval(p, 0);
                let (dx, dy) = curve.eval(p, 1);
                let want_x = -ext + (p - 1.5) * dist;
                let err = (x - want_x).abs().max(y.abs());
                worst = worst.max(err);
                // 1e-6 m: the condition number of the stacked matrix grows
                // like 1 / c_reg (about 1e8 at 1e-8), times the rounding 1e-16
                // of ~20 m coordinates.
                assert!(
                    err < 1e-6,
                    "c_reg {c_reg} p {p}: x {x} want {want_x}, y {y}"
                );
                assert!(
                    (dx - dist).abs() < 1e-5 && dy.abs() < 1e-5,
                    "tangent ({dx}, {dy})"
                );
                p += 0.05;
            }
            // The valid domain spans (n - 4) progress units of dist metres each.
            let want_len = (n - 4) as f64 * dist;
            assert!(
                (b.length - want_len).abs() < 1e-6,
                "length {} want {want_len}",
                b.length
            );
        }
    }
    println!("worst deviation from the exact line: {worst:e} m");
}

/// The same accuracy on curved sketches against the dense Householder
/// reference, over c_reg down to the accepted minimum.
#[test]
fn small_c_reg_matches_dense_householder_on_curved_sketches() {
    let mut rng = Lcg(1616);
    let mut params = Params::default();
    params.baseline.extension_behind = 0.0;
    for (case, &c_reg) in [1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
        .iter()
        .cycle()
        .take(25)
        .enumerate()
    {
        let k = 3 + (case * 5) % 30;
        let sk = random_sketch(&mut rng, k, (2.0, 9.0), 0.3);
        params.baseline.c_reg = c_reg;
        let (b, st) = fit(&params, &sk, None);
        assert_eq!(st, Status::Ok, "case {case}");
        let xy: Vec<(f64, f64)> = sk.valid_points().iter().map(|w| (w.x, w.y)).collect();
        let (rx, ry) = dense_reference(&xy, params.baseline.dist_max, c_reg);
        assert_eq!(b.n_ctrl as usize, rx.len());
        let mut worst: f64 = 0.0;
        for i in 0..rx.len() {
            worst = worst.max((b.ctrl_x[i] - rx[i]).abs().max((b.ctrl_y[i] - ry[i]).abs()));
        }
        println!("case {case} c_reg {c_reg:e}: {worst:e} m");
        // Both solves see the condition number of the stacked matrix
        // (~1 / c_reg): 1e-5 m at 1e-8 over sketches of ~150 m.
        assert!(worst < 1e-5, "case {case} c_reg {c_reg}: {worst:e} m");
    }
}

#[test]
fn c_reg_range_is_bounded_below_by_the_validated_minimum() {
    use lab2car::config::L2C_MIN_C_REG;
    let mut p = Params::default();
    p.baseline.c_reg = L2C_MIN_C_REG;
    assert_eq!(p.validate(), Status::Ok);
    p.baseline.c_reg = L2C_MIN_C_REG * (1.0 - 1e-12);
    assert_eq!(p.validate(), Status::ErrInvalidParams);
}

// ---------------------------------------------------------------------------
// The C ABI, called as a C caller does (items 2, 3, 6 and the map length).

mod capi {
    use lab2car::ffi::WorkspaceStorage as Workspace;
    use lab2car::ffi::{
        l2c_extract_maneuver, l2c_init, l2c_plan, l2c_solve_mpc, MapInput, PlanInput,
    };
    use lab2car::maneuver::{EgoState, Maneuver};
    use lab2car::mpc::output::Output;
    use lab2car::obstacles::Obstacle;
    use lab2car::{Params, Status};
    use std::alloc::{alloc_zeroed, dealloc, Layout};

    /// A heap `l2c_workspace`, initialised by `l2c_init`.
    pub struct Ws(*mut Workspace);

    impl Ws {
        pub fn new(params: &Params) -> Ws {
            // SAFETY: non-zero size; checked for NULL below.
            let ptr = unsafe { alloc_zeroed(Layout::new::<Workspace>()) }.cast::<Workspace>();
            assert!(!ptr.is_null());
            // SAFETY: writable, aligned, exclusively ours.
            assert_eq!(unsafe { l2c_init(ptr, params) }, Status::Ok);
            Ws(ptr)
        }
        pub fn plan(&mut self, input: &PlanInput, out: &mut Output) -> Status {
            // SAFETY: live, aligned objects; the input's pointers outlive the call.
            unsafe { l2c_plan(self.0, input, out) }
        }
        pub fn extract(&mut self, input: &PlanInput, out: &mut Maneuver) -> Status {
            // SAFETY: as in `plan`.
            unsafe { l2c_extract_maneuver(self.0, input, out) }
        }
        pub fn solve(
            &mut self,
            m: &Maneuver,
            ego: &EgoState,
            time: f64,
            out: &mut Output,
        ) -> Status {
            // SAFETY: as in `plan`.
            unsafe { l2c_solve_mpc(self.0, m, ego, time, out) }
        }
    }

    impl Drop for Ws {
        fn drop(&mut self) {
            // SAFETY: allocated in `new` with this layout, freed once.
            unsafe { dealloc(self.0.cast::<u8>(), Layout::new::<Workspace>()) }
        }
    }

    pub const NO_MAP: MapInput = MapInput {
        cells: std::ptr::null(),
        cells_len: 0,
        width: 0,
        height: 0,
        resolution: 0.0,
        origin_x: 0.0,
        origin_y: 0.0,
    };

    /// The "straight sketch from x0": 30 timed waypoints x_k = x0 +
    /// 3k, y = 0, t_k = 0.3 k + (x0 - 0.5) / 10; ego at the origin, heading
    /// 0, 10 m/s; speed limit 15 m/s; no obstacles, no map.
    pub fn straight_input(x0: f64) -> PlanInput {
        let mut sketch = lab2car::Sketch {
            count: 30,
            has_timestamps: 1,
            ..Default::default()
        };
        for (k, w) in sketch.points.iter_mut().take(30).enumerate() {
            w.x = x0 + 3.0 * k as f64;
            w.y = 0.0;
            w.t = 0.3 * k as f64 + (x0 - 0.5) / 10.0;
        }
        PlanInput {
            ego: EgoState {
                v: 10.0,
                ..Default::default()
            },
            speed_limit: 15.0,
            sketch,
            obstacles: std::ptr::null(),
            obstacle_count: 0,
            reserved: 0,
            map: NO_MAP,
            time: 0.0,
        }
    }

    /// The lead car: 4.5 m x 1.8 m on y = 0, rear at x = 40 + 1.0 k
    /// at step k.
    pub fn lead_car() -> Box<Obstacle> {
        let mut ob = Box::new(Obstacle::EMPTY);
        for (k, st) in ob.steps.iter_mut().enumerate() {
            let rear = lead_rear(k);
            st.count = 4;
            st.points[0] = [rear, -0.9];
            st.points[1] = [rear + 4.5, -0.9];
            st.points[2] = [rear + 4.5, 0.9];
            st.points[3] = [rear, 0.9];
        }
        ob
    }

    pub fn lead_rear(k: usize) -> f64 {
        40.0 + 1.0 * k as f64
    }
}

use capi::*;
use lab2car::config::{L2C_MAX_OBSTACLES, L2C_TIME_POINTS};
use lab2car::ffi::PlanInput;
use lab2car::maneuver::Maneuver;
use lab2car::mpc::output::Output;
use lab2car::obstacles::Obstacle;

/// Item 6: `weights.hard_slack = 0` prices the slack of a hard row at
/// nothing; the plan then drives into the lead car. The violation is
/// measured here from the returned points and the car's hull: a plan whose
/// front bumper passes the car's rear minus the margin is never `L2C_OK`,
/// and its reported `max_violation` is at least the overlap.
#[test]
fn zero_hard_slack_weight_does_not_hide_a_collision() {
    let car = lead_car();
    for hard_slack in [0.0, 5e-324, 1e3] {
        let mut params = Params::default();
        params.mpc.weights.hard_slack = hard_slack;
        assert_eq!(params.validate(), Status::Ok);
        let mut ws = Ws::new(&params);
        let mut input = straight_input(0.5);
        input.obstacles = &*car;
        input.obstacle_count = 1;
        let mut out = Box::new(Output::ZEROED);
        let st = ws.plan(&input, &mut out);
        assert!(st.is_success(), "hard_slack {hard_slack}: {st:?}");
        let fl = params.vehicle.front_length;
        let margin = params.maneuver.longitudinal_margin;
        let mut overlap: f64 = 0.0;
        for (k, q) in out.points.iter().enumerate().take(L2C_TIME_POINTS) {
            let front = q.x + fl * q.yaw.cos();
            overlap = overlap.max(front - (lead_rear(k) - margin));
        }
        println!(
            "hard_slack {hard_slack:e}: {st:?}, overlap {overlap:.3} m, max_violation {:e}",
            out.stats.max_violation
        );
        if overlap > params.mpc.violation_tolerance {
            assert_ne!(
                st,
                Status::Ok,
                "hard_slack {hard_slack}: overlap {overlap} m with L2C_OK"
            );
            // The lateral rows may bound it as well; the bound on the front
            // bumper alone already needs the overlap (less the smoothing of
            // the corner term, 1e-3 m).
            assert!(
                out.stats.max_violation >= overlap - 1e-3,
                "hard_slack {hard_slack}: max_violation {} < overlap {overlap}",
                out.stats.max_violation
            );
        }
    }
}

/// Item 3: an extraction refused for its input keeps the workspace's
/// baseline, so the first maneuver still solves as it did before the
/// refused call (compared with the same solve on a workspace that never
/// saw the bad input; and the straight sketch's plan ends on y = 0).
#[test]
fn refused_extraction_keeps_the_baseline() {
    let params = Params::default();
    let good = straight_input(0.5);
    let mut reference = Box::new(Output::ZEROED);
    {
        let mut ws = Ws::new(&params);
        let mut m = Box::new(Maneuver::ZEROED);
        assert_eq!(ws.extract(&good, &mut m), Status::Ok);
        assert_eq!(ws.solve(&m, &good.ego, 0.0, &mut reference), Status::Ok);
    }
    let last = reference.points[L2C_TIME_POINTS - 1];
    assert!(
        last.y.abs() < 1e-6,
        "straight sketch, plan ends at y = {}",
        last.y
    );

    // Another sketch (bending to the left), with one bad field each.
    let mut other = straight_input(0.5);
    for w in other.sketch.points.iter_mut().take(30) {
        w.y = 0.02 * w.x * w.x;
    }
    let mut obstacles = vec![Obstacle::EMPTY; L2C_MAX_OBSTACLES + 1];
    obstacles[0] = *lead_car();
    type Spoil = fn(&mut PlanInput, &mut [Obstacle]);
    let cases: [(&str, Spoil, Status); 6] = [
        (
            "speed limit -1",
            |i, _| i.speed_limit = -1.0,
            Status::ErrOutOfRange,
        ),
        (
            "speed limit NaN",
            |i, _| i.speed_limit = f64::NAN,
            Status::ErrNonFinite,
        ),
        (
            "obstacle NaN",
            |_, o| o[0].steps[3].points[1][0] = f64::NAN,
            Status::ErrNonFinite,
        ),
        (
            "too many obstacles",
            |i, _| i.obstacle_count = L2C_MAX_OBSTACLES as u32 + 1,
            Status::ErrInvalidArgument,
        ),
        (
            "hull count 9",
            |_, o| o[0].steps[2].count = 9,
            Status::ErrInvalidArgument,
        ),
        ("class 7", |_, o| o[0].class = 7, Status::ErrInvalidArgument),
    ];
    for (what, spoil, want) in cases {
        let mut ws = Ws::new(&params);
        let mut m = Box::new(Maneuver::ZEROED);
        assert_eq!(ws.extract(&good, &mut m), Status::Ok);
        let mut bad = other;
        let mut obs = obstacles.clone();
        bad.obstacle_count = 1;
        spoil(&mut bad, &mut obs);
        bad.obstacles = obs.as_ptr();
        let mut m2 = Box::new(Maneuver::ZEROED);
        assert_eq!(ws.extract(&bad, &mut m2), want, "{what}");
        let mut out = Box::new(Output::ZEROED);
        assert_eq!(ws.solve(&m, &good.ego, 0.0, &mut out), Status::Ok, "{what}");
        let end = out.points[L2C_TIME_POINTS - 1];
        assert!(
            end.x.to_bits() == last.x.to_bits() && end.y.to_bits() == last.y.to_bits(),
            "{what}: plan ends at ({}, {}), before the refused call at ({}, {})",
            end.x,
            end.y,
            last.x,
            last.y
        );
    }
}

/// Item 2 and the map's byte length: an all-blocked 200 x 40 raster. A
/// resolution for which no ray can be cast is refused at validation (it
/// used to disable the map with `L2C_OK`); at the smallest accepted
/// resolution the map is used (everything around the ego is blocked, so
/// the plan cannot be `L2C_OK`). A buffer shorter than width * height is
/// refused without a read.
#[test]
fn raster_resolution_and_length_are_checked() {
    use lab2car::config::L2C_MIN_RASTER_RESOLUTION;
    let params = Params::default();
    let cells = vec![0u8; 200 * 40];
    let with_map = |res: f64, len: usize| {
        let mut input = straight_input(0.5);
        input.map = lab2car::ffi::MapInput {
            cells: cells.as_ptr(),
            cells_len: len,
            width: 200,
            height: 40,
            resolution: res,
            origin_x: -100.0 * res,
            origin_y: -20.0 * res,
        };
        let mut ws = Ws::new(&params);
        let mut out = Box::new(Output::ZEROED);
        out.valid = 7; // untouched on an error
        let st = ws.plan(&input, &mut out);
        (st, out.valid)
    };
    for res in [
        4.94e-324,
        9.88e-324,
        1e-300,
        0.5 * L2C_MIN_RASTER_RESOLUTION,
    ] {
        assert_eq!(
            with_map(res, cells.len()),
            (Status::ErrOutOfRange, 7),
            "resolution {res:e}"
        );
    }
    for res in [L2C_MIN_RASTER_RESOLUTION, 0.25] {
        let (st, valid) = with_map(res, cells.len());
        assert!(st.is_success() && valid == 1, "resolution {res}: {st:?}");
        assert_ne!(
            st,
            Status::Ok,
            "resolution {res}: all-blocked map planned through"
        );
    }
    assert_eq!(
        with_map(0.25, cells.len() - 1),
        (Status::ErrInvalidArgument, 7)
    );
    assert_eq!(with_map(0.25, 0), (Status::ErrInvalidArgument, 7));
    let (st, _) = with_map(0.25, usize::MAX);
    assert_eq!(st, Status::ErrInvalidArgument);
}

/// Issue 16 item 4: a "fallback" braking at -1e-12 m/s^2 (or less) does not
/// brake, and its statistics were 5e13, NaN or infinite. Such values are
/// refused, naming the field. At the weakest accepted deceleration, -0.5
/// m/s^2, a stationary sketch's stop (the fallback's braking controls)
/// from 10 m/s brakes, by hand: one 0.2 s step at jerk -0.5 / 0.2 = -2.5
/// m/s^3 (-0.05 m/s), then 7.8 s at -0.5 m/s^2 (-3.9 m/s): 6.05 m/s at
/// 8 s; every statistic is finite, with the lead car ahead.
#[test]
fn a_fallback_that_does_not_brake_is_refused() {
    use lab2car::config::L2C_MIN_FALLBACK_DECEL;
    for weak in [-1e-12, -1e-20, -4.94e-324, -0.4999] {
        let mut params = Params::default();
        params.mpc.fallback_accel = weak;
        let (st, field) = params.check();
        assert_eq!(st, Status::ErrInvalidParams, "{weak}");
        assert_eq!(field.to_str().unwrap(), "mpc.fallback_accel");
    }
    let mut params = Params::default();
    params.mpc.fallback_accel = -L2C_MIN_FALLBACK_DECEL;
    assert_eq!(params.validate(), Status::Ok);
    let mut ws = Ws::new(&params);
    let mut input = straight_input(0.5);
    input.sketch.count = 3;
    for (k, w) in input.sketch.points.iter_mut().take(3).enumerate() {
        w.x = 0.0;
        w.y = 0.0;
        w.t = k as f64;
    }
    let car = lead_car();
    input.obstacles = &*car;
    input.obstacle_count = 1;
    let mut out = Box::new(Output::ZEROED);
    let st = ws.plan(&input, &mut out);
    assert!(
        matches!(st, Status::StationarySketch | Status::ConstraintViolated),
        "{st:?}"
    );
    let v_end = out.points[L2C_TIME_POINTS - 1].v;
    assert!((v_end - 6.05).abs() < 1e-9, "v at 8 s: {v_end}");
    let s = out.stats;
    for v in [
        s.max_violation,
        s.slack,
        s.cost,
        s.merit,
        s.primal_residual,
        s.dual_residual,
    ] {
        assert!(v.is_finite(), "{s:?}");
    }
}

// ---------------------------------------------------------------------------
// Item "ranges that mean what they say": an ego state beyond the vehicle's
// limits. The bands, by hand from the defaults (accel [-6, 3] m/s^2,
// steer_max 0.6 rad, lateral 4 m/s^2, wheelbase 2.85 m) and
// L2C_EGO_LIMIT_RELATIVE = 0.1: a <= 3 + 0.1 (9) = 3.9, |steer| <= 0.66,
// v^2 tan|steer| / 2.85 <= 4.4.

/// Bytes of a value, to show that an error wrote nothing.
fn raw<T>(v: &T) -> Vec<u8> {
    // SAFETY: reads size_of::<T>() initialised bytes of a live object (the
    // output and maneuver structs hold only numbers and arrays of them).
    unsafe { std::slice::from_raw_parts((v as *const T).cast::<u8>(), std::mem::size_of::<T>()) }
        .to_vec()
}

type EgoCase = (&'static str, fn(&mut PlanInput));

/// Before (main at 9562512): `FALLBACK` for each of these, with the speed
/// rising to 43 m/s against the 15 m/s limit (a = +20: released at -6
/// m/s^3 it keeps accelerating for 3.3 s) or a plan turning a loop at 55
/// m/s^2 (steer 1.0 at 10 m/s). Now each is refused with the status naming
/// the field, by `l2c_plan`, `l2c_extract_maneuver` and `l2c_solve_mpc`
/// alike, and nothing is written.
#[test]
fn an_ego_beyond_the_limits_is_refused_naming_the_field() {
    let cases: [(EgoCase, Status, &str); 7] = [
        (("a +20", |i| i.ego.a = 20.0), Status::ErrEgoAccel, "ego.a"),
        (
            ("a just above the band", |i| i.ego.a = 3.9 + 1e-9),
            Status::ErrEgoAccel,
            "ego.a",
        ),
        (
            ("steer -1.4 at 10 m/s", |i| i.ego.steer = -1.4),
            Status::ErrEgoSteer,
            "ego.steer",
        ),
        (
            ("steer just above the band at rest", |i| {
                i.ego.v = 0.0;
                i.ego.steer = 0.66 + 1e-9;
            }),
            Status::ErrEgoSteer,
            "ego.steer",
        ),
        (
            ("steer 1.0 at 10 m/s", |i| i.ego.steer = 1.0),
            Status::ErrEgoSteer,
            "ego.steer",
        ),
        (
            ("steer 0.6 at 30 m/s (216 m/s^2)", |i| {
                i.ego.v = 30.0;
                i.ego.steer = 0.6;
            }),
            Status::ErrEgoLateralAccel,
            "lateral acceleration",
        ),
        (
            ("lateral just above the band at 10 m/s", |i| {
                i.ego.steer = (4.4f64 * 2.85 / 100.0).atan() + 1e-9;
            }),
            Status::ErrEgoLateralAccel,
            "lateral acceleration",
        ),
    ];
    let params = Params::default();
    let good = straight_input(0.5);
    for ((what, spoil), want, field) in cases {
        assert!(want.as_str().contains(field), "{what}: {}", want.as_str());
        let mut bad = good;
        spoil(&mut bad);
        let mut ws = Ws::new(&params);
        let mut out = Box::new(Output::ZEROED);
        out.valid = 7;
        let before = raw(&*out);
        assert_eq!(ws.plan(&bad, &mut out), want, "{what}: l2c_plan");
        assert!(raw(&*out) == before, "{what}: l2c_plan wrote its output");
        let mut m = Box::new(Maneuver::ZEROED);
        m.valid = 7;
        let before = raw(&*m);
        assert_eq!(ws.extract(&bad, &mut m), want, "{what}: extract");
        assert!(raw(&*m) == before, "{what}: extract wrote its maneuver");
        let mut m = Box::new(Maneuver::ZEROED);
        assert_eq!(ws.extract(&good, &mut m), Status::Ok);
        let before = raw(&*out);
        assert_eq!(ws.solve(&m, &bad.ego, 0.0, &mut out), want, "{what}: solve");
        assert!(
            raw(&*out) == before,
            "{what}: l2c_solve_mpc wrote its output"
        );
    }
}

/// Within the bands an ego beyond a limit is planned back inside it: point
/// 0 is the ego, the independent checker's limits widened only by a return
/// at the rate limits (`lab2car_check::Report::accel`, `steer`,
/// `lateral_accel`, `speed_max`) hold, with the input's 15 m/s speed limit
/// as `speed_max` (never accelerating away above it), and each point
/// follows from the one before. By hand besides:
/// - a = -50 m/s^2 at 10 m/s, released at jerk_max = 4: v = 10 - 50 t + 2
///   t^2 reaches 0 at t = 0.2008 s; from point 2 (0.4 s) on the car stands
///   (v = 0), it never reverses;
/// - a = 3.9 at 15 m/s (the band's edge): released at -6 m/s^3 it gains at
///   most 3.9^2 / 12 = 1.2675 m/s: v <= 16.2675;
/// - v = 57 against 15: the speed never rises while above the limit;
/// - steer 0.66 at 2 m/s (1.09 m/s^2) and steer 0.12 at 10 m/s (4.23 m/s^2
///   against 4): the steering returns at most at 0.5 rad/s.
#[test]
fn an_ego_beyond_a_limit_within_the_band_is_planned_back() {
    use lab2car_check::lab2car::{sketch_points, Checked};
    let cases: [EgoCase; 6] = [
        ("a -50", |i| i.ego.a = -50.0),
        ("a -12", |i| i.ego.a = -12.0),
        ("a 3.9 at the speed limit", |i| {
            i.ego.a = 3.9;
            i.ego.v = 15.0;
        }),
        ("v 57 against 15", |i| i.ego.v = 57.0),
        ("steer 0.66 at 2 m/s", |i| {
            i.ego.v = 2.0;
            i.ego.steer = 0.66;
        }),
        ("steer 0.12 at 10 m/s", |i| i.ego.steer = 0.12),
    ];
    let params = Params::default();
    for (what, setup) in cases {
        let mut input = straight_input(0.5);
        setup(&mut input);
        let mut ws = Ws::new(&params);
        let mut out = Box::new(Output::ZEROED);
        let st = ws.plan(&input, &mut out);
        assert!(st.is_success(), "{what}: {st:?}");
        let xy = sketch_points(&input.sketch);
        let mut c = Checked::new(&params, &input.ego, &xy);
        c.speed_max = input.speed_limit;
        let report = c.check(&out);
        common::check::assert_plan_contract(what, &report, &out);
        let pts = &out.points[..L2C_TIME_POINTS];
        for w in pts.windows(2) {
            assert!(
                w[1].v <= w[0].v.max(input.speed_limit) + 1e-9 || input.ego.a > 0.0,
                "{what}: accelerates above the limit at t = {}: {} -> {}",
                w[0].t,
                w[0].v,
                w[1].v
            );
        }
        match what {
            "a -50" => {
                assert!(pts[1].v < 0.08 + 1e-9, "{what}: v(0.2) = {}", pts[1].v);
                assert!(
                    pts[2..].iter().all(|q| q.v == 0.0),
                    "{what}: does not stand"
                );
            }
            "a 3.9 at the speed limit" => {
                let peak = pts.iter().map(|q| q.v).fold(0.0, f64::max);
                assert!(peak <= 16.2675 + 1e-9, "{what}: peak {peak}");
            }
            _ => {}
        }
        for w in pts.windows(2) {
            let rate = (w[1].steer - w[0].steer).abs() / (w[1].t - w[0].t);
            assert!(rate <= 0.5 + 1e-9, "{what}: steering at {rate} rad/s");
        }
    }
}
