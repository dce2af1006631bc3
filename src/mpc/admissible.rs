//! The last gate before a plan leaves the library (DESIGN.md, "Every
//! constraint that can become infeasible is softened"): a trajectory
//! outside the vehicle's physical limits (a lateral acceleration well above
//! the limit, a loop relative to the baseline, a runaway lateral offset, a
//! state or actuator limit broken) is never returned; the braking fallback
//! replaces it and `l2c_output.fallback_reason` says why.
//!
//! The slack of the OCP's softened rows is what makes this necessary: an
//! exact-penalty solution of an infeasible scene may buy feasibility of
//! the other rows with metres of slack on the lateral-acceleration row or
//! by leaving the baseline (real traffic gave plans of 279 m/s^2 and 73 m
//! off the baseline before this gate).

use super::model::{Control, State, IDX_A, IDX_BETA, IDX_JERK, IDX_N, IDX_STEER_RATE, IDX_V};
use crate::config::{Params, L2C_HORIZON};
use crate::Real;

const N: usize = L2C_HORIZON;

/// `fallback_reason`: no fallback.
pub const L2C_FALLBACK_NONE: u32 = 0;
/// `fallback_reason`: the SQP failed or produced non-finite values.
pub const L2C_FALLBACK_SOLVER_FAILED: u32 = 1;
/// `fallback_reason`: the plan's lateral acceleration v^2 tan(beta) / L
/// exceeded `lateral_accel_max` by more than `L2C_ADMISSIBLE_RELATIVE`.
pub const L2C_FALLBACK_LATERAL_ACCEL: u32 = 2;
/// `fallback_reason`: the heading relative to the baseline left (-pi/2,
/// pi/2): the plan turns back or loops.
pub const L2C_FALLBACK_LOOP: u32 = 3;
/// `fallback_reason`: the lateral offset ran away from the baseline,
/// |n| > max(lateral_threshold, |n_0|) + vehicle width.
pub const L2C_FALLBACK_LATERAL_RUNAWAY: u32 = 4;
/// `fallback_reason`: a state or actuator limit (speed >= 0, acceleration,
/// steering angle, jerk, steering rate) broken by more than
/// `L2C_ADMISSIBLE_RELATIVE` of its range.
pub const L2C_FALLBACK_LIMITS: u32 = 5;

/// `fallback_reason`: the plan's map-frame points do not follow from one
/// another (consecutive points farther apart, or turned by more, than the
/// vehicle moves or turns in one step): its spline-space states left the
/// region where the baseline maps them one-to-one onto the map (a sharp
/// bend of the baseline with the plan on its inner side).
pub const L2C_FALLBACK_FRAME: u32 = 6;
/// `fallback_reason`: the first QP of the SQP was certified primal
/// infeasible by the QP solver (the interior-point method's or the ADMM's
/// infeasibility test). By construction no QP can be: every row that the
/// step cannot satisfy is an exact penalty, and the hard limit rows' boxes
/// hold the zero step; the event therefore reports the solver's numerics
/// failing (data far out of scale), distinct from other solver failures.
pub const L2C_FALLBACK_QP_INFEASIBLE: u32 = 7;

/// Relative tolerance of the admissibility gate on each limit (the QP
/// meets its rows to its own tolerance; beyond this the plan is not one
/// the vehicle can drive).
pub const L2C_ADMISSIBLE_RELATIVE: Real = 0.1;

/// Smallest speed accepted [m/s]: v >= 0 up to rounding.
const SPEED_FLOOR: Real = -1e-6;

/// Checks states `x` and controls `u` of a plan; `L2C_FALLBACK_NONE` when
/// the vehicle can drive it, else the first reason found (limits, then
/// lateral acceleration, loop, runaway, by time step).
pub fn check(params: &Params, x: &[State; N + 1], u: &[Control; N]) -> u32 {
    let mpc = &params.mpc;
    let veh = &params.vehicle;
    let tol = L2C_ADMISSIBLE_RELATIVE;
    let accel_range = mpc.accel_max - mpc.accel_min;
    let jerk_range = mpc.jerk_max - mpc.jerk_min;
    let lat_max = mpc.lateral_accel_max * (1.0 + tol);
    let n0 = x.first().map_or(0.0, |x0| x0[IDX_N].abs());
    let threshold = params.maneuver.lateral_threshold;
    let n_max = if n0 > threshold { n0 } else { threshold } + veh.width;
    for (k, xk) in x.iter().enumerate() {
        let (v, a, beta) = (xk[IDX_V], xk[IDX_A], xk[IDX_BETA]);
        let finite = xk.iter().all(|c| c.is_finite());
        // Step 0 is the ego's own state: it is not the plan's choice.
        if k > 0 {
            let limits_ok = finite
                && v >= SPEED_FLOOR
                && a >= mpc.accel_min - tol * accel_range
                && a <= mpc.accel_max + tol * accel_range
                && beta.abs() <= mpc.steer_max * (1.0 + tol);
            if !limits_ok {
                return L2C_FALLBACK_LIMITS;
            }
            let lateral = v * v * libm::tan(beta).abs() / veh.wheelbase;
            if !(lateral <= lat_max) {
                return L2C_FALLBACK_LATERAL_ACCEL;
            }
        }
        let omega = xk[super::model::IDX_OMEGA];
        if !(omega.abs() < core::f64::consts::FRAC_PI_2) {
            return L2C_FALLBACK_LOOP;
        }
        if !(xk[IDX_N].abs() <= n_max) {
            return L2C_FALLBACK_LATERAL_RUNAWAY;
        }
    }
    for uk in u.iter() {
        let (j, r) = (uk[IDX_JERK], uk[IDX_STEER_RATE]);
        let ok = j >= mpc.jerk_min - tol * jerk_range
            && j <= mpc.jerk_max + tol * jerk_range
            && r.abs() <= mpc.steer_rate_max * (1.0 + tol);
        if !ok {
            return L2C_FALLBACK_LIMITS;
        }
    }
    L2C_FALLBACK_NONE
}

/// Absolute slack of the frame check: 0.1 m of distance, 0.05 rad of turn
/// per step (the pose of a point is exact; this covers rounding and the
/// end-tangent extension beyond the baseline's ends).
const FRAME_SLACK_DISTANCE: Real = 0.1;
const FRAME_SLACK_TURN: Real = 0.05;

/// `L2C_FALLBACK_FRAME` unless every step of the plan moves its map-frame
/// pose (`pose` of each state: rear axle x, y [m], yaw [rad]) by no more
/// than the vehicle can: a chord of at most 1.1 dt max(v_k, v_{k+1}) +
/// `FRAME_SLACK_DISTANCE`, a turn of at most 1.1 dt max(v) tan(steer_max)
/// / L + `FRAME_SLACK_TURN` (independently of the spline space, whose
/// 1 - kappa n guard keeps the states finite where the map frame is not
/// followed). `L2C_FALLBACK_NONE` when it does.
pub fn check_frame(
    params: &Params,
    dt: Real,
    x: &[State; N + 1],
    pose: impl Fn(&State) -> (Real, Real, Real),
) -> u32 {
    let yaw_rate_per_speed = libm::tan(params.mpc.steer_max) / params.vehicle.wheelbase;
    let mut prev = pose(&x[0]);
    for k in 0..N {
        let next = pose(&x[k + 1]);
        let v = x[k][IDX_V].abs().max(x[k + 1][IDX_V].abs());
        let chord = libm::hypot(next.0 - prev.0, next.1 - prev.1);
        let turn = libm::remainder(next.2 - prev.2, 2.0 * core::f64::consts::PI).abs();
        let ok = chord <= 1.1 * dt * v + FRAME_SLACK_DISTANCE
            && turn <= 1.1 * dt * v * yaw_rate_per_speed + FRAME_SLACK_TURN;
        if !ok {
            return L2C_FALLBACK_FRAME;
        }
        prev = next;
    }
    L2C_FALLBACK_NONE
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mpc::model::IDX_OMEGA;

    /// A straight plan at 10 m/s along the baseline.
    fn cruise() -> ([State; N + 1], [Control; N]) {
        let mut x = [[0.0; 6]; N + 1];
        for (k, xk) in x.iter_mut().enumerate() {
            xk[0] = 2.0 * k as Real;
            xk[IDX_V] = 10.0;
        }
        (x, [[0.0; 2]; N])
    }

    #[test]
    fn a_jump_in_the_map_frame_is_named() {
        // Straight along x at 10 m/s, dt 0.2 s: 2 m per step passes; a
        // point 8 m off the line (a fold of the spline space) does not,
        // nor does a 2 rad turn within one step.
        let p = Params::default();
        let (x, _) = cruise();
        let straight = |s: &State| (s[0], s[IDX_N], 0.0);
        assert_eq!(check_frame(&p, 0.2, &x, straight), L2C_FALLBACK_NONE);
        let mut jump = x;
        jump[7][IDX_N] = 8.0;
        assert_eq!(check_frame(&p, 0.2, &jump, straight), L2C_FALLBACK_FRAME);
        let turned = |s: &State| (s[0], 0.0, if s[0] > 20.0 { 2.0 } else { 0.0 });
        assert_eq!(check_frame(&p, 0.2, &x, turned), L2C_FALLBACK_FRAME);
    }

    #[test]
    fn a_plain_cruise_passes() {
        let (x, u) = cruise();
        assert_eq!(check(&Params::default(), &x, &u), L2C_FALLBACK_NONE);
    }

    #[test]
    fn each_violation_is_named() {
        let p = Params::default();
        // Lateral acceleration: at 10 m/s, tan(beta) = 4.6 * 2.85 / 100
        // gives 4.6 m/s^2 > 4.4 (= 4 * 1.1); 4.3 m/s^2 passes.
        let (mut x, u) = cruise();
        x[7][IDX_BETA] = libm::atan(4.6 * 2.85 / 100.0);
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_LATERAL_ACCEL);
        x[7][IDX_BETA] = libm::atan(4.3 * 2.85 / 100.0);
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_NONE);
        // Turning back against the baseline.
        let (mut x, u) = cruise();
        x[20][IDX_OMEGA] = 1.6;
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_LOOP);
        // 4 m threshold + 1.85 m width: 5.9 m runs away, 5.8 m does not.
        let (mut x, u) = cruise();
        x[30][IDX_N] = -5.9;
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_LATERAL_RUNAWAY);
        x[30][IDX_N] = -5.8;
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_NONE);
        // Reversing, and a jerk beyond 10 % of its range (6 + 0.1 * 10 = 7).
        let (mut x, u) = cruise();
        x[12][IDX_V] = -0.01;
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_LIMITS);
        let (x, mut u) = cruise();
        u[3][IDX_JERK] = -7.1;
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_LIMITS);
        u[3][IDX_JERK] = -6.9;
        assert_eq!(check(&p, &x, &u), L2C_FALLBACK_NONE);
    }
}
