//! Constant-velocity baseline: the ego keeps its current heading and speed
//! for 8 s (a trajectory of 17 waypoints at 2 Hz, the current one included).
//! It ignores the route, the map and every actor.

use super::idm::{ego_is_finite, SKETCH_DT, SKETCH_POINTS};
use super::{Observation, Planner, PlannerSketch};

/// The constant-velocity planner.
#[derive(Clone, Copy, Debug, Default)]
pub struct ConstantVelocity;

impl ConstantVelocity {
    /// A constant-velocity planner.
    pub fn new() -> ConstantVelocity {
        ConstantVelocity
    }
}

impl Planner for ConstantVelocity {
    fn name(&self) -> &'static str {
        "Constant velocity"
    }

    fn sketch(&mut self, obs: &Observation) -> Option<PlannerSketch> {
        let e = obs.ego;
        if !ego_is_finite(&e) {
            return None;
        }
        let v = e.v.max(0.0);
        let (s, c) = e.yaw.sin_cos();
        let points = (0..SKETCH_POINTS)
            .map(|k| {
                let t = k as f64 * SKETCH_DT;
                [e.x + v * t * c, e.y + v * t * s, t]
            })
            .collect();
        Some(PlannerSketch {
            points,
            timed: true,
        })
    }
}
