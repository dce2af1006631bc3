//! The SQP's limit projection (`mpc::sqp::project_limits`) against the
//! integrator chains integrated here by hand: every projected control
//! sequence keeps jerk, steering rate, acceleration, steering and the
//! lateral acceleration v^2 tan|beta| / L within their limits at every grid
//! point (issue 11, item 4), and the lateral limit is reached, not avoided.

#![allow(dead_code)]

#[path = "nlp_reference/scenes.rs"]
mod scenes;

use lab2car::config::L2C_HORIZON;
use lab2car::mpc::model::Control;
use lab2car::mpc::ocp::OcpContext;
use lab2car::mpc::sqp::project_limits;
use lab2car::Params;

const N: usize = L2C_HORIZON;

/// Worst lateral acceleration [m/s^2] over steps 1..=N of `u` from
/// (v0, a0, beta0), and whether every other limit holds (1e-12).
fn chain_check(params: &Params, dt: f64, x0: (f64, f64, f64), u: &[Control; N]) -> (f64, bool) {
    let m = &params.mpc;
    let wheelbase = params.vehicle.wheelbase;
    let (mut v, mut a, mut beta) = x0;
    let mut worst: f64 = 0.0;
    let mut ok = true;
    let e = 1e-12;
    for uk in u {
        let (j, r) = (uk[0], uk[1]);
        ok &= j >= m.jerk_min - e && j <= m.jerk_max + e && r.abs() <= m.steer_rate_max + e;
        v += a * dt + 0.5 * j * dt * dt;
        a += j * dt;
        beta += r * dt;
        ok &= a >= m.accel_min - e && a <= m.accel_max + e && beta.abs() <= m.steer_max + e;
        worst = worst.max(v * v * beta.tan().abs() / wheelbase);
    }
    (worst, ok)
}

#[test]
fn full_throttle_and_full_lock_are_projected_onto_the_lateral_limit() {
    let params = Params::default();
    let scenes = scenes::scenes();
    let mut tested = 0;
    for sc in &scenes {
        let r = scenes::run(sc, &params);
        if r.maneuver.valid != 1 {
            continue;
        }
        let x0 = r.x0(sc);
        if x0[3] <= 3.0 {
            continue;
        }
        let ctx = OcpContext::new(&r.maneuver, &r.mpc.curvature, &params, x0);
        let m = &params.mpc;
        let dt = r.maneuver.dt;
        let lat = m.lateral_accel_max;
        // Unprojected: full jerk and full steering rate, to either side.
        for side in [1.0, -1.0] {
            let raw = [[m.jerk_max, side * m.steer_rate_max]; N];
            let (worst_raw, _) = chain_check(&params, dt, (x0[3], x0[4], x0[5]), &raw);
            let mut u = raw;
            project_limits(&ctx, &mut u);
            let (worst, ok) = chain_check(&params, dt, (x0[3], x0[4], x0[5]), &u);
            assert!(
                worst_raw > 2.0 * lat,
                "{}: the raw controls {worst_raw}",
                sc.name
            );
            assert!(ok, "{}: a linear limit broken", sc.name);
            assert!(
                worst <= lat * (1.0 + 1e-12),
                "{}: lateral {worst} > {lat}",
                sc.name
            );
            // Tight: the projection steers up to the limit, not short of it.
            assert!(worst >= lat * 0.999, "{}: lateral {worst} only", sc.name);
        }
        tested += 1;
    }
    assert!(tested >= 5, "only {tested} scenes above 3 m/s");
}

/// The mechanism of the fuzz finding `plan-lateral-rate-8d495264` (a
/// CONSTRAINT_VIOLATED plan at 4.053 m/s^2 against 4, accelerating while
/// its steering returns from the limit at the rate limit): the ego at 2
/// m/s, accelerating at the limit 3 m/s^2, steering 0.3 rad; the raw
/// controls hold the acceleration (jerk 0) and steer at the rate limit
/// 0.5 rad/s. The steering reaches the lock 0.6 rad at step 3 (v = 3.8
/// m/s); from there the lateral bound atan(4 (2.85) / v^2) falls faster
/// than the rate limit turns the steering back: 0.532 rad at 4.4 m/s, 0.428
/// rad at 5.0 m/s where the steering can only be back to 0.432 rad, and a
/// projection that bounds the steering alone gives 5^2 tan(0.432) / 2.85 =
/// 4.045 m/s^2. The projection must lower the jerk until the steering can
/// follow, so that the hand-integrated chain keeps the lateral limit at
/// every grid point (1e-12 relative) with every linear limit holding;
/// tight (>= 0.999 of the limit), by braking (some jerk < 0).
#[test]
fn accelerating_at_full_lock_slows_to_the_speed_the_steering_can_follow() {
    let params = Params::default();
    let m = &params.mpc;
    let lat = m.lateral_accel_max;
    let scenes = scenes::scenes();
    let mut tested = 0;
    for sc in &scenes {
        let r = scenes::run(sc, &params);
        if r.maneuver.valid != 1 {
            continue;
        }
        let dt = r.maneuver.dt;
        let mut x0 = r.x0(sc);
        for side in [1.0, -1.0] {
            x0[3] = 2.0;
            x0[4] = m.accel_max;
            x0[5] = side * 0.3;
            let ctx = OcpContext::new(&r.maneuver, &r.mpc.curvature, &params, x0);
            let raw = [[0.0, side * m.steer_rate_max]; N];
            let (worst_raw, _) = chain_check(&params, dt, (x0[3], x0[4], x0[5]), &raw);
            assert!(worst_raw > 2.0 * lat, "{}: raw {worst_raw}", sc.name);
            let mut u = raw;
            project_limits(&ctx, &mut u);
            let (worst, ok) = chain_check(&params, dt, (x0[3], x0[4], x0[5]), &u);
            assert!(ok, "{}: a linear limit broken", sc.name);
            assert!(
                worst <= lat * (1.0 + 1e-12),
                "{} side {side}: lateral {worst} > {lat}",
                sc.name
            );
            assert!(worst >= lat * 0.999, "{}: lateral {worst} only", sc.name);
            assert!(u.iter().any(|uk| uk[0] < 0.0), "{}: no braking", sc.name);
        }
        tested += 1;
    }
    assert!(tested >= 5, "only {tested} scenes");
}
