//! The one adapter from lab2car's types to the checker's (feature
//! `lab2car`, off by default): the integration tests, the closed-loop
//! simulation and the fuzz targets all check plans through it, so the
//! mapping of lab2car's parameters, ego, obstacles and output onto the
//! checker's plain types exists once.
//!
//! Only this module reads lab2car's types; the checks themselves (the rest
//! of the crate) use none of lab2car's code.

use crate::{
    EgoState, Limits, Obstacle, PlanPoint, Point, Raster, Report, Scene, Tolerances, Vehicle,
};
use lab2car::maneuver::EgoState as L2cEgo;
use lab2car::mpc::output::Output;
use lab2car::obstacles::ObstacleSet;
use lab2car::{Params, Sketch};

/// The checker's vehicle geometry from lab2car's parameters.
pub fn vehicle(p: &Params) -> Vehicle {
    Vehicle {
        front_length: p.vehicle.front_length,
        rear_length: p.vehicle.rear_length,
        width: p.vehicle.width,
        wheelbase: p.vehicle.wheelbase,
    }
}

/// The checker's limits from lab2car's MPC parameters, with the speed
/// unchecked (`speed_max` infinite): the input's speed limit is a cost term
/// in lab2car, which a plan tracking a faster sketch may exceed.
pub fn limits(p: &Params) -> Limits {
    let m = &p.mpc;
    Limits {
        accel_min: m.accel_min,
        accel_max: m.accel_max,
        jerk_min: m.jerk_min,
        jerk_max: m.jerk_max,
        steer_max: m.steer_max,
        steer_rate_max: m.steer_rate_max,
        lateral_accel_max: m.lateral_accel_max,
        speed_max: f64::INFINITY,
    }
}

/// The checker's ego state.
pub fn ego(e: &L2cEgo) -> EgoState {
    EgoState {
        x: e.x,
        y: e.y,
        heading: e.heading,
        v: e.v,
        a: e.a,
        steer: e.steer,
    }
}

/// The plan's points (the first `count` of them, at most the capacity).
pub fn plan_points(out: &Output) -> Vec<PlanPoint> {
    let n = (out.count as usize).min(out.points.len());
    out.points[..n]
        .iter()
        .map(|q| PlanPoint {
            t: q.t,
            x: q.x,
            y: q.y,
            yaw: q.yaw,
            v: q.v,
            a: q.a,
            steer: q.steer,
            jerk: q.jerk,
            steer_rate: q.steer_rate,
        })
        .collect()
}

/// The obstacle predictions: lab2car's step k is at the time of plan point k.
pub fn obstacles(set: &ObstacleSet) -> Vec<Obstacle> {
    set.valid()
        .iter()
        .map(|ob| Obstacle {
            id: ob.id,
            steps: ob.steps.iter().map(|s| s.valid_points().to_vec()).collect(),
        })
        .collect()
}

/// The sketch's waypoints (x, y), the first `count` of them (at most the
/// capacity), for [`Tolerances::following`].
pub fn sketch_points(sketch: &Sketch) -> Vec<Point> {
    let n = (sketch.count as usize).min(sketch.points.len());
    sketch.points[..n].iter().map(|w| [w.x, w.y]).collect()
}

/// One lab2car plan to check and what it is checked against. Build it with
/// [`Checked::new`], set what applies, then [`Checked::check`].
#[derive(Clone, Copy, Debug)]
pub struct Checked<'a> {
    /// The parameters the plan was made with (geometry and limits).
    pub params: &'a Params,
    /// The ego state of the input (point 0 must equal it).
    pub ego: &'a L2cEgo,
    /// The planner's sketch (x, y): a plan may turn as much as it does
    /// (the loop bound of [`Tolerances::following`]).
    pub sketch: &'a [Point],
    /// The obstacles to check the footprint against (None: not checked).
    pub obstacles: Option<&'a ObstacleSet>,
    /// The raster to check the footprint against (None: not checked).
    pub raster: Option<Raster<'a>>,
    /// The speed the plan may not accelerate beyond [m/s] (infinite: not
    /// checked; an ego above it may keep its speed, see `Report::speed_max`).
    pub speed_max: f64,
    /// The tolerances; [`Checked::check`] replaces `heading_range` by the
    /// sketch's (`Tolerances::following`).
    pub tolerances: Tolerances,
}

impl<'a> Checked<'a> {
    /// A plan from `ego` with `params` for `sketch`: no obstacles, no
    /// raster, no speed limit, the default tolerances.
    pub fn new(params: &'a Params, ego: &'a L2cEgo, sketch: &'a [Point]) -> Checked<'a> {
        Checked {
            params,
            ego,
            sketch,
            obstacles: None,
            raster: None,
            speed_max: f64::INFINITY,
            tolerances: Tolerances::default(),
        }
    }

    /// Runs every check on `out`'s points.
    pub fn check(&self, out: &Output) -> Report {
        let obs = self.obstacles.map(obstacles).unwrap_or_default();
        let scene = Scene {
            ego: ego(self.ego),
            vehicle: vehicle(self.params),
            limits: Limits {
                speed_max: self.speed_max,
                ..limits(self.params)
            },
            obstacles: &obs,
            raster: self.raster,
        };
        let tol = Tolerances {
            heading_range: Tolerances::following(self.sketch).heading_range,
            ..self.tolerances
        };
        crate::check(&scene, &plan_points(out), &tol)
    }
}
