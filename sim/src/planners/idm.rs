//! Intelligent driver model (Treiber et al. 2000) along the route (paper
//! Sec. V-A, supplement "IDM"): the ego's arc length along the route is
//! integrated for 8 s at 0.1 s with the IDM acceleration towards the
//! closest lead in the ego lane, using each actor's predicted state at each
//! integration time; the sketch is the route point at the integrated arc
//! length at 0.5 s intervals (16 waypoints at 2 Hz after the current one).
//!
//! As in the car-following model itself, the IDM follows the vehicles that
//! are in its lane *now*: an actor counts as a lead only if it is one at
//! the observation time (its predicted motion is then followed over the
//! horizon, and it stops counting once it leaves the lane). An actor about
//! to cut in is not anticipated until it reaches the lane, so a late cut-in
//! meets an IDM that brakes late; the wrapper sees the same predictions and
//! can constrain for them earlier.
//!
//! The lane corridor is 1.75 m either side of the route: an actor is a lead
//! when its footprint reaches into the corridor and its centre is ahead of
//! the ego's rear axle along the route (any class, static ones included).
//! The end of the route acts as a stopped lead once it is within three
//! desired gaps, so the ego stops before the lane ends rather than freezing
//! there. An ego off the route is blended back onto it over the first
//! [`RECENTRE_TIME`] seconds.

use super::route::{Hint, Route};
use super::{Observation, Planner, PlannerSketch};
use crate::world::EgoState;

/// Sketch waypoint spacing [s] (2 Hz).
pub const SKETCH_DT: f64 = 0.5;
/// Sketch waypoints, the current one included (16 at 2 Hz over 8 s, plus t = 0).
pub const SKETCH_POINTS: usize = 17;
/// Integration step [s].
pub const INTEGRATION_DT: f64 = 0.1;
/// Integration steps per sketch interval.
const STEPS_PER_POINT: usize = 5;
/// Half width of the ego lane corridor [m].
pub const HALF_LANE: f64 = 1.75;
/// Time [s] over which an ego off the route is blended back onto it.
pub const RECENTRE_TIME: f64 = 3.0;
/// Hardest deceleration the model may command [m/s^2] (the IDM's
/// interaction term is unbounded when the gap closes).
const MAX_DECEL: f64 = 9.0;
/// The route's end counts as a stopped lead within this multiple of the
/// desired gap to it (where its interaction term reaches a ninth of `a`).
const END_RANGE: f64 = 3.0;
/// Smallest gap [m] the interaction term is evaluated at.
const MIN_EVAL_GAP: f64 = 0.1;

/// IDM parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdmParams {
    /// Desired speed v0 [m/s].
    pub desired_speed: f64,
    /// Time headway T [s].
    pub time_headway: f64,
    /// Minimum (standstill) gap s0 [m].
    pub min_gap: f64,
    /// Maximum acceleration a [m/s^2].
    pub max_accel: f64,
    /// Comfortable deceleration b [m/s^2].
    pub comfort_decel: f64,
    /// Acceleration exponent delta.
    pub delta: f64,
}

impl IdmParams {
    /// The evaluation's parameters with desired speed `speed_limit`:
    /// T = 1.5 s, s0 = 2 m, a = 1.5 m/s^2, b = 2 m/s^2, delta = 4.
    pub fn with_desired_speed(speed_limit: f64) -> IdmParams {
        IdmParams {
            desired_speed: speed_limit,
            time_headway: 1.5,
            min_gap: 2.0,
            max_accel: 1.5,
            comfort_decel: 2.0,
            delta: 4.0,
        }
    }

    /// The IDM's desired gap s* [m] at speed `v` behind a lead at `v_lead`:
    /// s0 + max(0, v T + v (v - v_lead) / (2 sqrt(a b))).
    pub fn desired_gap(&self, v: f64, v_lead: f64) -> f64 {
        let v = v.max(0.0);
        let dynamic = v * self.time_headway
            + v * (v - v_lead) / (2.0 * (self.max_accel * self.comfort_decel).sqrt());
        self.min_gap + dynamic.max(0.0)
    }

    /// The IDM acceleration [m/s^2] at speed `v` with an optional lead
    /// given as (bumper-to-bumper gap [m], lead speed along the route [m/s]),
    /// clamped to [-9, a]. A non-positive desired speed brakes at b to a stop.
    pub fn accel(&self, v: f64, lead: Option<(f64, f64)>) -> f64 {
        let v = v.max(0.0);
        let free = if self.desired_speed > 0.0 {
            self.max_accel * (1.0 - (v / self.desired_speed).powf(self.delta))
        } else if v > 0.0 {
            -self.comfort_decel
        } else {
            0.0
        };
        let interaction = match lead {
            Some((gap, v_lead)) => {
                let ratio = self.desired_gap(v, v_lead) / gap.max(MIN_EVAL_GAP);
                self.max_accel * ratio * ratio
            }
            None => 0.0,
        };
        let a = free - interaction;
        if a.is_nan() {
            -MAX_DECEL
        } else {
            a.clamp(-MAX_DECEL, self.max_accel)
        }
    }
}

/// Whether `actor` is a lead in the ego lane at scenario time `t_abs`:
/// (arc length of its rear [m], its speed along the route [m/s]), for an
/// ego rear axle at arc length `ego_s`; `hint` is its projection hint.
fn actor_lead(
    route: &Route,
    actor: &crate::world::Actor,
    t_abs: f64,
    ego_s: f64,
    hint: &mut Option<usize>,
) -> Option<(f64, f64)> {
    let st = actor.state_at(t_abs)?;
    if !(st.x.is_finite() && st.y.is_finite() && st.yaw.is_finite()) {
        return None;
    }
    let c = route.project([st.x, st.y], *hint);
    *hint = Some(c.segment);
    if !(c.s > ego_s) {
        return None;
    }
    let half_diag = 0.5 * actor.length.hypot(actor.width);
    if !(c.lateral.abs() < HALF_LANE + half_diag) {
        return None;
    }
    let fp = actor.footprint_at(t_abs)?;
    let (mut lmin, mut lmax, mut rear) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY);
    for corner in fp.corners() {
        let q = route.project(corner, Some(c.segment));
        lmin = lmin.min(q.lateral);
        lmax = lmax.max(q.lateral);
        rear = rear.min(q.s);
    }
    if !(lmax > -HALF_LANE && lmin < HALF_LANE) {
        return None;
    }
    let along = st.v * (st.yaw - route.heading_at(c.s)).cos();
    Some((rear, if along.is_finite() { along } else { 0.0 }))
}

/// The closest lead in the ego lane at scenario time `t_abs` (see
/// `actor_lead`) among the actors whose entry of `consider` is true;
/// `hints` holds one projection hint per actor.
pub fn lane_lead(
    route: &Route,
    obs: &Observation,
    t_abs: f64,
    ego_s: f64,
    hints: &mut [Option<usize>],
    consider: &[bool],
) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64)> = None;
    for ((actor, hint), &wanted) in obs
        .scenario
        .actors
        .iter()
        .zip(hints.iter_mut())
        .zip(consider)
    {
        if !wanted {
            continue;
        }
        if let Some((rear, v)) = actor_lead(route, actor, t_abs, ego_s, hint) {
            if best.map_or(true, |(r, _)| rear < r) {
                best = Some((rear, v));
            }
        }
    }
    best
}

/// How a longitudinal rollout perceives the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Perception {
    /// The actors are seen as they were this long ago [s] (0: as they are).
    pub lag: f64,
    /// Whether leads are considered at all (the route end always is).
    pub leads: bool,
    /// Whether actors that will enter the lane later count as leads (the
    /// predictions anticipate cut-ins); false: only actors in the lane at
    /// the start of the rollout do (the classical car-following IDM).
    pub anticipate: bool,
}

/// The ego's arc length along the route at t = 0, 0.5, ..., 8 s, from arc
/// length `s0` and speed `v0`, integrated with the IDM at 0.1 s
/// (semi-implicit Euler, speed clamped at zero).
pub fn rollout(
    route: &Route,
    obs: &Observation,
    params: &IdmParams,
    s0: f64,
    v0: f64,
    perception: Perception,
) -> [f64; SKETCH_POINTS] {
    let front = obs.scenario.ego_shape.front;
    let mut hints = vec![None; obs.scenario.actors.len()];
    // Without anticipation, only the actors in the lane at the rollout's
    // start are leads.
    let candidates: Vec<bool> = if perception.anticipate {
        vec![true; obs.scenario.actors.len()]
    } else {
        let t0 = obs.time - perception.lag;
        obs.scenario
            .actors
            .iter()
            .map(|a| actor_lead(route, a, t0, s0, &mut None).is_some())
            .collect()
    };
    let mut out = [s0; SKETCH_POINTS];
    let (mut s, mut v) = (s0, v0.max(0.0));
    let end = route.length();
    for (k, slot) in out.iter_mut().enumerate().skip(1) {
        for j in 0..STEPS_PER_POINT {
            let t = ((k - 1) * STEPS_PER_POINT + j) as f64 * INTEGRATION_DT;
            let mut lead = if perception.leads {
                lane_lead(
                    route,
                    obs,
                    obs.time - perception.lag + t,
                    s,
                    &mut hints,
                    &candidates,
                )
            } else {
                None
            };
            // The route's end is a stopped lead once it is near enough to
            // matter (a distant one would only shave the cruising speed).
            let near_end = end - (s + front) < END_RANGE * params.desired_gap(v, 0.0);
            if near_end && lead.map_or(true, |(rear, _)| rear > end) {
                lead = Some((end, 0.0));
            }
            let lead = lead.map(|(rear, vl)| (rear - (s + front), vl));
            let a = params.accel(v, lead);
            v = (v + a * INTEGRATION_DT).max(0.0);
            s += v * INTEGRATION_DT;
        }
        *slot = s;
    }
    out
}

/// Whether the ego state is usable (finite pose and speed).
pub(crate) fn ego_is_finite(e: &EgoState) -> bool {
    e.x.is_finite() && e.y.is_finite() && e.yaw.is_finite() && e.v.is_finite()
}

/// The weight [0, 1] of the ego's current lateral offset at sketch time t:
/// 1 at t = 0, falling smoothly to 0 at [`RECENTRE_TIME`].
pub fn recentre_weight(t: f64) -> f64 {
    if t >= RECENTRE_TIME {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * t / RECENTRE_TIME).cos())
    }
}

/// The IDM planner (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct Idm {
    /// The ego's last projection onto the route.
    hint: Hint,
}

impl Idm {
    /// A fresh IDM planner.
    pub fn new() -> Idm {
        Idm::default()
    }
}

impl Planner for Idm {
    fn name(&self) -> &'static str {
        "IDM"
    }

    fn sketch(&mut self, obs: &Observation) -> Option<PlannerSketch> {
        let route = Route::new(&obs.scenario.route)?;
        let ego = obs.ego;
        if !ego_is_finite(&ego) {
            return None;
        }
        let proj = self.hint.project(&route, [ego.x, ego.y]);
        let params = IdmParams::with_desired_speed(obs.scenario.speed_limit);
        let perception = Perception {
            lag: 0.0,
            leads: true,
            anticipate: false,
        };
        let s = rollout(&route, obs, &params, proj.s, ego.v, perception);
        let mut points = Vec::with_capacity(SKETCH_POINTS);
        for (k, &sk) in s.iter().enumerate() {
            let t = k as f64 * SKETCH_DT;
            let p = if k == 0 {
                [ego.x, ego.y]
            } else {
                route.offset_point(sk, proj.lateral * recentre_weight(t))
            };
            points.push([p[0], p[1], t]);
        }
        Some(PlannerSketch {
            points,
            timed: true,
        })
    }
}
