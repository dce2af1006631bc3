//! The fallback trajectory: a controlled stop from the current state,
//! returned when the input is valid but the SQP fails (issue "MPC and the
//! whole plan", Outcomes), and for a stationary sketch.
//!
//! Steering: the steering angle beta is held (steer rate 0), so the stop
//! starts from the current n, omega and beta and follows the current arc.
//! Longitudinal: on the exact integrator chain v' = a, a' = jerk (the RK4
//! model integrates it exactly), each step either brakes towards
//! `fallback_accel` (jerk limited) or releases the brake so that v and a
//! reach 0 together at a grid point. A release over m >= 2 steps uses one
//! jerk j_A on its first step and a constant j_B on the other m - 1 (length
//! T = (m - 1) dt): from (v, a), after the first step a_1 = a + j_A dt and
//! v_1 = v + a dt + j_A dt^2 / 2, and a constant jerk j_B = -a_1 / T stops
//! both exactly when a_1 = -2 v_1 / T, which gives
//! j_A = (-a - 2 (v + a dt) / T) / (dt (1 + dt / T)).
//! The stop brakes while a release stays possible after the braking step
//! (j_A within the jerk limits, 0 <= j_B <= jerk_max for some m), and then
//! releases with the smallest such m. Once stopped, jerk 0 holds v = a = 0.
//!
//! The same release guards the SQP's plans at standstill
//! (`guard_standstill`): an ADMM solution stopped at its iteration cap may
//! let v dip slightly below 0 where the plan comes to a stop (v >= 0 is a
//! row of the QP, met only to its tolerance). Walking the plan's jerks on
//! the exact chain, the guard keeps each one while the state after it can
//! still stop with v >= 0 (v > 0 and a feasible release, or a >= 0), and
//! otherwise releases from the current step, so that v and a reach 0
//! together at a grid point, and holds the stop. Plans whose speed stays
//! above -`STANDSTILL_TOLERANCE` are not touched. The returned trajectory
//! then has v >= 0 exactly, within the jerk limits.
//!
//! Standstill (`rollout_standstill`): a state already braking too hard for
//! its speed (say v = 0.5 m/s at a = -5 m/s^2, where releasing the brake
//! within the jerk limit takes a^2 / (2 jerk_max) = 3.1 m/s of speed) has
//! no release at all, and on the integrator chain alone it reverses. A
//! braking car does not: it stops and its brakes hold it. The stop's
//! rollout models that: in the step where the chain's speed would cross
//! zero, the vehicle moves only until the crossing time tau (the smallest
//! root of v + a tau + jerk tau^2 / 2 = 0) and then stands, v = 0, while
//! the commanded acceleration and the steering follow their controls (the
//! brake pressure is released at the jerk limit with the car at rest). So
//! the fallback never reverses and never leaves the jerk limits.

use super::model::{
    Control, FrenetBicycle, State, IDX_A, IDX_BETA, IDX_JERK, IDX_STEER_RATE, IDX_V,
    L2C_MPC_CONTROLS,
};
use super::ocp::OcpContext;
use super::scalar::{chain_step, clip};
use crate::config::L2C_HORIZON;
use crate::Real;

const N: usize = L2C_HORIZON;

/// The two-phase release of m steps from (v, a): (j_A, j_B) when within
/// the jerk limits.
fn release(
    v: Real,
    a: Real,
    m: usize,
    dt: Real,
    jerk_min: Real,
    jerk_max: Real,
    accel_min: Real,
) -> Option<(Real, Real)> {
    if m < 2 {
        return None;
    }
    let t = (m - 1) as Real * dt;
    let ja = (-a - 2.0 * (v + a * dt) / t) / (dt * (1.0 + dt / t));
    let a1 = a + ja * dt;
    let jb = -a1 / t;
    // A release may first brake a little harder (j_A < 0), but never below
    // the acceleration limit (an ego already below it is not made worse).
    let a_floor = if a < accel_min { a } else { accel_min };
    let ok = ja >= jerk_min && ja <= jerk_max && jb >= 0.0 && jb <= jerk_max && a1 >= a_floor;
    if ok {
        Some((ja, jb))
    } else {
        None
    }
}

/// Smallest m in 2..=limit with a feasible release.
fn first_release(
    v: Real,
    a: Real,
    limit: usize,
    dt: Real,
    jmin: Real,
    jmax: Real,
    amin: Real,
) -> Option<(usize, Real)> {
    (2..=limit.max(2)).find_map(|m| release(v, a, m, dt, jmin, jmax, amin).map(|(ja, _)| (m, ja)))
}

/// Writes the stop's controls into `u` (steer rate 0). Longest release
/// considered: 4 N steps beyond the horizon's end, so the plan keeps
/// braking smoothly when the stop lies beyond the horizon.
pub fn braking_controls(ctx: &OcpContext, u: &mut [Control; N]) {
    let p = &ctx.params.mpc;
    let dt = ctx.maneuver.dt;
    let (jmin, jmax, amin) = (p.jerk_min, p.jerk_max, p.accel_min);
    let mut v = ctx.x0[IDX_V];
    let mut a = ctx.x0[IDX_A];
    let horizon = 5 * N;
    for uk in u.iter_mut() {
        *uk = [0.0; L2C_MPC_CONTROLS];
        let stopped = v <= 1e-9 && a.abs() <= 1e-9;
        let j = if stopped {
            0.0
        } else {
            let brake = clip((p.fallback_accel - a) / dt, jmin, jmax);
            let (vb, ab) = (v + a * dt + 0.5 * brake * dt * dt, a + brake * dt);
            let can_brake =
                vb > 0.0 && first_release(vb, ab, horizon, dt, jmin, jmax, amin).is_some();
            if can_brake {
                brake
            } else if let Some((_, ja)) = first_release(v, a, horizon, dt, jmin, jmax, amin) {
                ja
            } else if v + a * dt + 0.5 * jmax * dt * dt <= 0.0 || a < 0.0 {
                // No exact release (state already braking too hard for its
                // speed): release as fast as the limit allows.
                jmax.min(-a / dt).max(0.0)
            } else {
                clip(-a / dt, jmin, jmax)
            }
        };
        uk[IDX_JERK] = j;
        (v, a) = chain_step(v, a, j, dt);
    }
}

/// Speed [m/s] below -this counts as a plan that reverses (rounding of an
/// exact stop stays far above it).
pub const STANDSTILL_TOLERANCE: Real = 1e-6;

/// Whether (v, a) can still come to rest with v >= 0 within the jerk limits:
/// not decelerating, or a feasible release.
fn can_stop(v: Real, a: Real, limit: usize, dt: Real, jmin: Real, jmax: Real, amin: Real) -> bool {
    if v < 0.0 {
        return false;
    }
    a >= 0.0 || (v > 0.0 && first_release(v, a, limit, dt, jmin, jmax, amin).is_some())
}

/// Replaces the plan's jerks from the first step after which it could no
/// longer stop with v >= 0 by the release to rest (module documentation).
/// Returns whether any control changed.
pub fn guard_standstill(ctx: &OcpContext, u: &mut [Control; N]) -> bool {
    let p = &ctx.params.mpc;
    let dt = ctx.maneuver.dt;
    let (jmin, jmax, amin) = (p.jerk_min, p.jerk_max, p.accel_min);
    let limit = 5 * N;
    // Only a plan whose speed does fall below 0 (beyond rounding) is
    // changed: the others already satisfy v >= 0 on the horizon.
    let (mut v, mut a) = (ctx.x0[IDX_V], ctx.x0[IDX_A]);
    let mut lowest = v;
    for uk in u.iter() {
        v += a * dt + 0.5 * uk[IDX_JERK] * dt * dt;
        a += uk[IDX_JERK] * dt;
        lowest = lowest.min(v);
    }
    if !(lowest < -STANDSTILL_TOLERANCE) {
        return false;
    }
    let mut v = ctx.x0[IDX_V];
    let mut a = ctx.x0[IDX_A];
    let mut releasing = false;
    let mut changed = false;
    for uk in u.iter_mut() {
        let planned = uk[IDX_JERK];
        if !releasing {
            let (vn, an) = (v + a * dt + 0.5 * planned * dt * dt, a + planned * dt);
            // Keep the plan while it can still stop; an initial state that
            // cannot (already braking too hard) is left to the plan.
            if can_stop(vn, an, limit, dt, jmin, jmax, amin)
                || !can_stop(v, a, limit, dt, jmin, jmax, amin)
            {
                v = vn;
                a = an;
                continue;
            }
            releasing = true;
        }
        let stopped = v <= 1e-9 && a.abs() <= 1e-9;
        let j = if stopped {
            0.0
        } else if let Some((_, ja)) = first_release(v, a, limit, dt, jmin, jmax, amin) {
            ja
        } else {
            // The last step of a release (a = -v / dt * 2 would need m = 1):
            // land on rest as closely as the limits allow.
            clip(-a / dt, jmin, jmax)
        };
        if j.to_bits() != planned.to_bits() {
            changed = true;
        }
        uk[IDX_JERK] = j;
        (v, a) = chain_step(v, a, j, dt);
    }
    changed
}

/// First time [s] in (0, left] at which the speed v + a tau + jerk tau^2 / 2
/// of a moving state (v > 0, or v = 0 with a > 0) falls below 0, or None.
/// Roots in the cancellation-free form 2 v / (-a + sqrt(a^2 - 2 jerk v)).
fn crossing(v: Real, a: Real, jerk: Real, left: Real) -> Option<Real> {
    let at = |t: Real| v + a * t + 0.5 * jerk * t * t;
    let tau = if v > 0.0 {
        // v(left) < 0, or a dip inside the step (a < 0 < jerk, minimum
        // at -a / jerk): then the smaller positive root is the crossing.
        let dips = a < 0.0 && jerk > 0.0 && -a < jerk * left && at(-a / jerk) < 0.0;
        if !(at(left) < 0.0 || dips) {
            return None;
        }
        let disc = a * a - 2.0 * jerk * v;
        2.0 * v / (-a + libm::sqrt(disc.max(0.0)))
    } else if a > 0.0 && jerk < 0.0 {
        // From rest, accelerating: back through 0 at -2 a / jerk.
        -2.0 * a / jerk
    } else {
        return None;
    };
    (tau > 0.0 && tau < left).then_some(tau)
}

/// At rest with the brake applied: v <= 0 and the acceleration below 0, or
/// at 0 and not rising (the car stands; `rollout_standstill`, `MapPose`).
fn at_rest_braking(v: Real, a: Real, jerk: Real) -> bool {
    v <= 0.0 && (a < 0.0 || (a == 0.0 && jerk <= 0.0))
}

/// Most phases (moving, standing) within one step: move, stand, move.
const STEP_PHASES: usize = 3;

/// The next phase of a step from speed `v` and acceleration `a` under
/// `jerk` with `left` seconds of the step to go (`standstill_step`,
/// `standstill_speed`).
enum Phase {
    /// At rest with the brake applied for this long (until the acceleration
    /// turns positive, or the step's end).
    Rest(Real),
    /// Moving for this long, to the speed's zero crossing.
    ToStop(Real),
    /// Moving to the step's end.
    Move,
}

fn next_phase(v: Real, a: Real, jerk: Real, left: Real) -> Phase {
    if at_rest_braking(v, a, jerk) && v >= -STANDSTILL_TOLERANCE {
        if jerk > 0.0 && -a < jerk * left {
            Phase::Rest(-a / jerk)
        } else {
            Phase::Rest(left)
        }
    } else if let Some(tau) = crossing(v, a, jerk, left) {
        Phase::ToStop(tau)
    } else {
        Phase::Move
    }
}

/// The speed [m/s] after `dt` from speed `v` and acceleration `a` under a
/// constant `jerk`, with the vehicle's standstill: the speed part of
/// `standstill_step` in closed form (the chain to its first zero crossing,
/// at rest while braking, moving again once the acceleration turns
/// positive). Without a crossing it is the plain chain v + dt a + dt^2
/// jerk / 2, bit for bit. The SQP's limit projection follows the speeds
/// of the returned states with it.
pub fn standstill_speed(v: Real, a: Real, jerk: Real, dt: Real) -> Real {
    let (mut v, mut a) = (v, a);
    let mut left = dt;
    for _ in 0..STEP_PHASES {
        if !(left > 0.0) {
            break;
        }
        match next_phase(v, a, jerk, left) {
            Phase::Rest(tau) => {
                v = 0.0;
                a = if tau < left { 0.0 } else { a + jerk * tau };
                left -= tau;
            }
            Phase::ToStop(tau) => {
                v = 0.0;
                a += jerk * tau;
                left -= tau;
            }
            Phase::Move => {
                v += left * a + 0.5 * left * left * jerk;
                left = 0.0;
            }
        }
    }
    v
}

/// One step of `dt` from `x` under `u` with the standstill (module
/// documentation), in at most `STEP_PHASES` phases; also whether the
/// standstill changed anything against the plain model step.
fn standstill_step(
    ctx: &OcpContext,
    model: &FrenetBicycle,
    x: &State,
    u: &Control,
    dt: Real,
) -> (State, bool) {
    let sub = ctx.params.mpc.rk4_substeps;
    let (jerk, rate) = (u[IDX_JERK], u[IDX_STEER_RATE]);
    let mut x = *x;
    let mut left = dt;
    let mut changed = false;
    for _ in 0..STEP_PHASES {
        if !(left > 0.0) {
            break;
        }
        let (v, a) = (x[IDX_V], x[IDX_A]);
        match next_phase(v, a, jerk, left) {
            Phase::Rest(tau) => {
                // At rest with the brake applied: only the actuators move,
                // until the acceleration turns positive (at -a / jerk).
                x[IDX_V] = 0.0;
                x[IDX_A] = if tau < left { 0.0 } else { a + jerk * tau };
                x[IDX_BETA] += rate * tau;
                left -= tau;
                changed = true;
            }
            Phase::ToStop(tau) => {
                x = model.step_substeps(&x, u, tau, sub, ctx.curvature);
                x[IDX_V] = 0.0;
                left -= tau;
                changed = true;
            }
            Phase::Move => {
                x = model.step_substeps(&x, u, left, sub, ctx.curvature);
                left = 0.0;
            }
        }
    }
    (x, changed)
}

/// The rollout of controls `u` from `ctx.x0` into `x`, with the vehicle's
/// standstill (module documentation): no state reverses by braking; a
/// plan that never reaches v = 0 is the model's plain rollout, bit for
/// bit. Used for the stop and the fallback, whose controls are not the
/// SQP's (the SQP's plans keep v >= 0 at the grid points by their speed
/// row and `guard_standstill`). Returns whether the standstill changed any
/// step.
pub fn rollout_standstill(
    ctx: &OcpContext,
    model: &FrenetBicycle,
    u: &[Control; N],
    x: &mut [State; N + 1],
) -> bool {
    let dt = ctx.maneuver.dt;
    x[0] = ctx.x0;
    let mut changed = false;
    for k in 0..N {
        let (next, c) = standstill_step(ctx, model, &x[k], &u[k], dt);
        changed |= c;
        x[k + 1] = next;
    }
    changed
}

/// The map-frame pose (rear axle x, y [m], yaw [rad]) of a returned plan,
/// integrated in the map frame rather than through the baseline's spline
/// space, so every returned plan is exactly kinematic. A stop follows the
/// ego's own arc (steering held, or reduced
/// to the lateral-acceleration limit), which may leave the region where
/// the Frenet frame is regular (1 - kappa n near its guard) or run past
/// the baseline's end; the map-frame bicycle x' = v cos(yaw), y' = v
/// sin(yaw), yaw' = v tan(beta) / L has no such limit. Within step k the
/// speed is the chain's, v(t) = v_k + a_k t + jerk_k t^2 / 2, up to its
/// first zero crossing (the standstill of `rollout_standstill`), the car
/// at rest after it while the acceleration is <= 0 and moving again from
/// rest when the jerk turns it positive within the step (the phases of
/// `standstill_step`), and beta(t) = beta_k + rate_k t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapPose {
    /// Rear axle x [m].
    pub x: Real,
    /// Rear axle y [m].
    pub y: Real,
    /// Heading [rad].
    pub yaw: Real,
}

impl MapPose {
    /// One step of `dt` from state `xk` under `uk` (RK4 in `substeps`
    /// pieces per moving phase; wheelbase `wheelbase` [m]), in the phases
    /// of `standstill_step` (at most `STEP_PHASES`): moving on the chain
    /// until its first zero crossing (exact), standing while the
    /// acceleration a + jerk t is <= 0, and moving again from rest when it
    /// turns positive within the step (a brake released at a positive
    /// jerk), so that the pose moves whenever the step's speed does.
    pub fn advance(&mut self, xk: &State, uk: &Control, dt: Real, wheelbase: Real, substeps: u32) {
        let (jerk, rate) = (uk[IDX_JERK], uk[IDX_STEER_RATE]);
        let (mut v, mut a, mut t0) = (xk[IDX_V], xk[IDX_A], 0.0);
        let b0 = xk[IDX_BETA];
        for _ in 0..STEP_PHASES {
            let left = dt - t0;
            if !(left > 0.0) {
                break;
            }
            if at_rest_braking(v, a, jerk) {
                // Standing: only the actuators move, until the
                // acceleration turns positive (at -a / jerk) or to the end.
                let tau = if jerk > 0.0 && -a < jerk * left {
                    -a / jerk
                } else {
                    left
                };
                v = 0.0;
                a = if tau < left { 0.0 } else { a + jerk * tau };
                t0 += tau;
            } else {
                let tau = crossing(v, a, jerk, left).unwrap_or(left);
                self.arc(v, a, jerk, b0 + rate * t0, rate, tau, wheelbase, substeps);
                (v, a) = (0.0, a + jerk * tau);
                t0 += tau;
            }
        }
    }

    /// Moves the pose over `span` [s] on the speed v + a t + jerk t^2 / 2
    /// and the steering beta + rate t (t from the phase's start), RK4 in
    /// `substeps` pieces (clamped to 1..=64).
    #[allow(clippy::too_many_arguments)]
    fn arc(
        &mut self,
        v0: Real,
        a0: Real,
        jerk: Real,
        b0: Real,
        rate: Real,
        span: Real,
        wheelbase: Real,
        substeps: u32,
    ) {
        if !(span > 0.0) {
            return;
        }
        let speed = |t: Real| v0 + a0 * t + 0.5 * jerk * t * t;
        let deriv = |t: Real, yaw: Real| {
            let v = speed(t);
            (
                v * libm::cos(yaw),
                v * libm::sin(yaw),
                v * libm::tan(b0 + rate * t) / wheelbase,
            )
        };
        let m = substeps.clamp(1, 64);
        let h = span / m as Real;
        for i in 0..m {
            let t = i as Real * h;
            let (x1, y1, w1) = deriv(t, self.yaw);
            let (x2, y2, w2) = deriv(t + 0.5 * h, self.yaw + 0.5 * h * w1);
            let (x3, y3, w3) = deriv(t + 0.5 * h, self.yaw + 0.5 * h * w2);
            let (x4, y4, w4) = deriv(t + h, self.yaw + h * w3);
            self.x += h / 6.0 * (x1 + 2.0 * x2 + 2.0 * x3 + x4);
            self.y += h / 6.0 * (y1 + 2.0 * y2 + 2.0 * y3 + y4);
            self.yaw += h / 6.0 * (w1 + 2.0 * w2 + 2.0 * w3 + w4);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pose of a plan step from rest braking gently (v = 0, a = -0.04
    /// m/s^2) whose jerk 4 m/s^3 releases the brake within the step (the
    /// `plan` fuzz finding `plan-restart-heading-56e2a0e3`, dt 0.2 s,
    /// steering 0.6 held): the car stands until a turns positive at tau =
    /// 0.01 s and then moves from rest, d = 4 (0.19)^3 / 6 = 4.573 mm, on
    /// the arc of curvature tan(0.6) / L. Closed form of that arc against
    /// `MapPose` to 1e-10 m (RK4, 8 pieces) and 1e-12 rad (it stood for the whole step, 4.5 mm and
    /// 1.09e-3 rad short of the speed chain's restart to 0.072 m/s).
    #[test]
    fn a_restart_from_rest_within_the_step_moves_the_pose() {
        let (a0, jerk, beta, dt, wheelbase) = (-0.04, 4.0, 0.6, 0.2, 2.85);
        let mut xk: State = [0.0; 6];
        xk[IDX_A] = a0;
        xk[IDX_BETA] = beta;
        let mut uk: Control = [0.0; L2C_MPC_CONTROLS];
        uk[IDX_JERK] = jerk;
        let (x0, y0, yaw0) = (-40.44, -39.12, -2.956);
        let mut p = MapPose {
            x: x0,
            y: y0,
            yaw: yaw0,
        };
        p.advance(&xk, &uk, dt, wheelbase, 8);
        let tau: Real = -a0 / jerk;
        let d = jerk * libm::pow(dt - tau, 3.0) / 6.0;
        let kappa = libm::tan(beta) / wheelbase;
        let yaw1 = yaw0 + d * kappa;
        let x1 = x0 + (libm::sin(yaw1) - libm::sin(yaw0)) / kappa;
        let y1 = y0 - (libm::cos(yaw1) - libm::cos(yaw0)) / kappa;
        assert!((p.yaw - yaw1).abs() < 1e-12, "yaw {} vs {yaw1}", p.yaw);
        assert!((p.x - x1).abs() < 1e-10, "x {} vs {x1}", p.x);
        assert!((p.y - y1).abs() < 1e-10, "y {} vs {y1}", p.y);
        // The same step without the release (jerk 0) stands.
        uk[IDX_JERK] = 0.0;
        let mut q = MapPose {
            x: x0,
            y: y0,
            yaw: yaw0,
        };
        q.advance(&xk, &uk, dt, wheelbase, 8);
        assert_eq!((q.x, q.y, q.yaw), (x0, y0, yaw0));
    }
}
