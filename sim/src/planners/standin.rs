//! Imitation-style stand-in for a learned (ML) planner such as Urban Driver
//! or PPO (paper Sec. V-A). It is **not** a learned model: it is a
//! deliberately imperfect, deterministic imitation of one, so that the
//! evaluation exercises lab2car on sketches with the defects real learned
//! planners show. Its speed profile is IDM-like (the [`IdmParams`] of the IDM
//! planner along the route) and its path follows the route, but:
//!
//! * **lag**: it reacts to the world as observed [`LAG`] seconds earlier
//!   (each actor's state, current and predicted, is taken at `t - LAG`), so
//!   it brakes late for a lead that slows down;
//! * **lateral noise**: the path is offset from the route by an AR(1) process
//!   over scenario time (standard deviation [`NOISE_SIGMA`], correlation
//!   time [`NOISE_CORRELATION_TIME`], clipped to 3 sigma), seeded, and the
//!   same for every sketch that covers a given instant;
//! * **corner cutting**: each path point is pulled [`CORNER_CUT`] of the way
//!   towards the midpoint of the chord from [`CHORD_HALF`] metres behind to
//!   [`CHORD_HALF`] metres ahead of it along the route, i.e. towards the
//!   inside of curves;
//! * **ignored leads**: in seeded episodes (each [`IGNORE_WINDOW`]-second
//!   window of scenario time, with probability [`IGNORE_PROBABILITY`]) it
//!   plans as if there were no lead vehicle at all.
//!
//! Given the seed, the sketch is a function of the observation alone (the
//! planner's only state is a cache of the noise process and a projection hint).
//! The sketch has the paper's format for a learned planner (Urban Driver):
//! [`SKETCH_WAYPOINTS`] timed waypoints at 2 Hz from t = 0.5 s, so it starts
//! ahead of the ego (5 m at 10 m/s, 15 m at 30 m/s), never at it; an ego off
//! the path is blended onto it over the IDM's recentring time (the blend
//! starts from the ego's offset at t = 0).

use super::idm::{ego_is_finite, recentre_weight, rollout, IdmParams, Perception, SKETCH_DT};
use super::route::{Hint, Route};
use super::{Observation, Planner, PlannerSketch};
use crate::rng::{hash_uniform, Rng};

/// Waypoints of a sketch: 16 at 2 Hz, at t = 0.5, 1.0, ..., 8.0 s.
pub const SKETCH_WAYPOINTS: usize = 16;
/// Perception lag [s].
pub const LAG: f64 = 0.4;
/// Stationary standard deviation of the lateral noise [m].
pub const NOISE_SIGMA: f64 = 0.3;
/// Correlation time of the lateral noise [s].
pub const NOISE_CORRELATION_TIME: f64 = 2.0;
/// Fraction of the way towards the chord midpoint each path point is pulled.
pub const CORNER_CUT: f64 = 0.4;
/// Half length of the corner-cutting chord [m].
pub const CHORD_HALF: f64 = 8.0;
/// Length of a lead-ignoring episode window [s].
pub const IGNORE_WINDOW: f64 = 3.0;
/// Probability that a window is a lead-ignoring episode.
pub const IGNORE_PROBABILITY: f64 = 0.15;
/// Sample spacing of the noise process [s].
const NOISE_DT: f64 = 0.5;
/// Cap on cached noise samples (about 68 minutes); later times wrap around.
const MAX_NOISE_SAMPLES: usize = 8192;
/// Salt separating the noise stream from the episode hash.
const NOISE_SALT: u64 = 0x6c61_6232_6361_7221;

/// The ML stand-in planner (see the module documentation).
#[derive(Clone, Debug)]
pub struct StandIn {
    /// Episode seed.
    seed: u64,
    /// Noise stream (advanced only to extend `noise`).
    rng: Rng,
    /// The AR(1) lateral noise at scenario times 0, 0.5, 1, ... [m].
    noise: Vec<f64>,
    /// The ego's last projection onto the route.
    hint: Hint,
}

impl StandIn {
    /// A stand-in whose noise and episodes derive from `seed`.
    pub fn new(seed: u64) -> StandIn {
        StandIn {
            seed,
            rng: Rng::new(seed ^ NOISE_SALT),
            noise: Vec::new(),
            hint: Hint::default(),
        }
    }

    /// Whether the planner ignores leads at scenario time `time`.
    pub fn ignores_leads_at(&self, time: f64) -> bool {
        let w = if time.is_finite() && time > 0.0 {
            (time / IGNORE_WINDOW).floor() as u64
        } else {
            0
        };
        hash_uniform(self.seed, w) < IGNORE_PROBABILITY
    }

    /// The noise sample `k`, extending the cached process as needed.
    fn noise_sample(&mut self, k: usize) -> f64 {
        let k = k % MAX_NOISE_SAMPLES;
        let rho = (-NOISE_DT / NOISE_CORRELATION_TIME).exp();
        let innovation = (1.0 - rho * rho).sqrt() * NOISE_SIGMA;
        let limit = 3.0 * NOISE_SIGMA;
        while self.noise.len() <= k {
            let next = match self.noise.last() {
                None => NOISE_SIGMA * self.rng.normal(),
                Some(&prev) => rho * prev + innovation * self.rng.normal(),
            };
            self.noise.push(next.clamp(-limit, limit));
        }
        self.noise[k]
    }

    /// The lateral noise [m] at scenario time `time` (linear between samples).
    pub fn lateral_noise(&mut self, time: f64) -> f64 {
        let u = if time.is_finite() && time > 0.0 {
            time / NOISE_DT
        } else {
            0.0
        };
        let k = u.floor();
        let f = u - k;
        let k = k.min((MAX_NOISE_SAMPLES - 1) as f64) as usize;
        let a = self.noise_sample(k);
        let b = self.noise_sample(k + 1);
        a + f * (b - a)
    }
}

/// The corner-cut path point at arc length `s`.
fn cut_point(route: &Route, s: f64) -> [f64; 2] {
    let p = route.point_at(s);
    let a = route.point_at(s - CHORD_HALF);
    let b = route.point_at(s + CHORD_HALF);
    let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    [
        p[0] + CORNER_CUT * (mid[0] - p[0]),
        p[1] + CORNER_CUT * (mid[1] - p[1]),
    ]
}

impl Planner for StandIn {
    fn name(&self) -> &'static str {
        "ML stand-in"
    }

    fn sketch(&mut self, obs: &Observation) -> Option<PlannerSketch> {
        let route = Route::new(&obs.scenario.route)?;
        let ego = obs.ego;
        if !ego_is_finite(&ego) || !obs.time.is_finite() {
            return None;
        }
        let proj = self.hint.project(&route, [ego.x, ego.y]);
        let params = IdmParams::with_desired_speed(obs.scenario.speed_limit);
        let perception = Perception {
            lag: LAG,
            leads: !self.ignores_leads_at(obs.time),
            anticipate: true,
        };
        let s = rollout(&route, obs, &params, proj.s, ego.v, perception);
        // The ego's offset from the corner-cut path, blended out like the IDM's.
        let start = cut_point(&route, proj.s);
        let (sn, cs) = route.heading_at(proj.s).sin_cos();
        let l0 = -(ego.x - start[0]) * sn + (ego.y - start[1]) * cs;
        let mut points = Vec::with_capacity(SKETCH_WAYPOINTS);
        // The rollout's state at t = 0 is the ego itself: not part of the sketch.
        for (k, &sk) in s.iter().enumerate().skip(1).take(SKETCH_WAYPOINTS) {
            let t = k as f64 * SKETCH_DT;
            let w = recentre_weight(t);
            let lateral = w * l0 + (1.0 - w) * self.lateral_noise(obs.time + t);
            let c = cut_point(&route, sk);
            let (sn, cs) = route.heading_at(sk).sin_cos();
            points.push([c[0] - lateral * sn, c[1] + lateral * cs, t]);
        }
        Some(PlannerSketch {
            points,
            timed: true,
        })
    }
}
