//! The closed loop of the plan benchmark (`benches/plan.rs`) and of its
//! deterministic instruction count (`examples/plan_loop.rs`): the reference
//! scene's sketch re-drawn from the ego each cycle, the ego advanced along
//! the plan, and the feasible-by-construction lead-car obstacle set.
#![allow(dead_code)]

use lab2car::config::{Configuration, L2C_TIME_POINTS};
use lab2car::maneuver::{EgoState, Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::mpc::output::Output;
use lab2car::mpc::solve::MpcScratch;
use lab2car::obstacles::{HullStep, Obstacle, ObstacleSet};
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::{Baseline, Params, Sketch, Status, Waypoint};

/// The plan's memory, boxed (the parts of an `l2c_workspace`) and its output.
pub struct Buffers {
    pub baseline: Box<Baseline>,
    pub scratch: Box<ManeuverScratch>,
    pub maneuver: Box<Maneuver>,
    pub mpc: Box<MpcScratch>,
    pub out: Box<Output>,
}

impl Default for Buffers {
    fn default() -> Buffers {
        Buffers::new()
    }
}

impl Buffers {
    /// Zeroed buffers: the first plan is a cold start.
    pub fn new() -> Buffers {
        Buffers {
            baseline: Box::new(Baseline::zeroed()),
            scratch: Box::new(ManeuverScratch::ZEROED),
            maneuver: Box::new(Maneuver::ZEROED),
            mpc: Box::new(MpcScratch::new()),
            out: Box::new(Output::ZEROED),
        }
    }

    /// One whole cycle (`plan`, what `l2c_plan` wraps) at time `t` from
    /// `ego` with the sketch drawn from the ego's x; the plan in `self.out`.
    pub fn plan_cycle(
        &mut self,
        params: &Params,
        map: RasterView,
        ego: EgoState,
        t: f64,
        obstacles: &ObstacleSet,
    ) -> Status {
        let input = ManeuverInput {
            ego,
            speed_limit: 15.0,
            obstacles: obstacles.valid(),
            map: Some(map),
        };
        let mut b = PlanBuffers {
            params,
            baseline: &mut self.baseline,
            maneuver_scratch: &mut self.scratch,
            maneuver: &mut self.maneuver,
            mpc: &mut self.mpc,
        };
        plan(&mut b, &sketch_from(ego.x), &input, t, &mut self.out)
    }
}

/// `base` in `configuration` (when given), with the SQP, ADMM and IPM caps
/// from `PLAN_SQP_CAP`, `PLAN_ADMM_CAP` and `PLAN_IPM_CAP`, the RK4 substeps
/// from `PLAN_RK4` and the IPM
/// tolerance from `PLAN_IPM_TOL` when set, and
/// the ADMM (the IPM) as the QP solver when `PLAN_QP_SOLVER=admm` (`ipm`).
pub fn loop_params(base: Params, configuration: Option<Configuration>) -> Params {
    let mut params = base;
    if let Some(c) = configuration {
        params.maneuver.configuration = c as u32;
    }
    let cap = |name: &str| std::env::var(name).ok().and_then(|v| v.parse().ok());
    if let Some(v) = cap("PLAN_ADMM_CAP") {
        params.mpc.admm_max_iterations = v;
    }
    if let Some(v) = cap("PLAN_SQP_CAP") {
        params.mpc.sqp_max_iterations = v;
    }
    if let Some(v) = cap("PLAN_IPM_CAP") {
        params.mpc.ipm_max_iterations = v;
    }
    if let Some(v) = cap("PLAN_RK4") {
        params.mpc.rk4_substeps = v;
    }
    if let Some(v) = std::env::var("PLAN_IPM_TOL")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.mpc.ipm_tolerance = v;
    }
    match std::env::var("PLAN_QP_SOLVER").as_deref() {
        Ok("admm") => params.mpc.qp_solver = lab2car::config::L2C_QP_SOLVER_ADMM,
        Ok("ipm") => params.mpc.qp_solver = lab2car::config::L2C_QP_SOLVER_IPM,
        _ => {}
    }
    params
}

/// The reference sketch shape from the ego's x forward: 16 waypoints at 2 Hz, 10 m/s.
pub fn sketch_from(x0: f64) -> Sketch {
    let pts: Vec<Waypoint> = (0..16)
        .map(|k| {
            let t = 0.5 * k as f64;
            let x = x0 + 10.0 * t;
            Waypoint {
                x,
                y: 1.5 * (x / 40.0).sin(),
                t,
            }
        })
        .collect();
    Sketch::from_points(&pts, true).unwrap()
}

/// The ego state 0.1 s into the plan (linear interpolation between points).
pub fn advance(out: &Output, dt_cycle: f64) -> EgoState {
    let dt = out.dt;
    let k = ((dt_cycle / dt) as usize).min(L2C_TIME_POINTS - 2);
    let w = (dt_cycle - k as f64 * dt) / dt;
    let (a, b) = (out.points[k], out.points[k + 1]);
    let lerp = |p: f64, q: f64| p + w * (q - p);
    let mut dyaw = b.yaw - a.yaw;
    dyaw -= (dyaw / std::f64::consts::TAU).round() * std::f64::consts::TAU;
    EgoState {
        x: lerp(a.x, b.x),
        y: lerp(a.y, b.y),
        heading: a.yaw + w * dyaw,
        v: lerp(a.v, b.v).max(0.0),
        a: lerp(a.a, b.a),
        steer: lerp(a.steer, b.steer),
    }
}

pub fn percentile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[((v.len() as f64 - 1.0) * q).round() as usize]
}

/// A lead car 30 m ahead at 12 m/s braking at 6 m/s^2 to a stop from
/// t = 5 s, in the ego's lane of the reference road: a feasible closed loop.
pub fn lead_car_at(t0: f64) -> Box<ObstacleSet> {
    let mut set = Box::new(ObstacleSet::EMPTY);
    let mut ob = Obstacle::EMPTY;
    ob.id = 1;
    for k in 0..L2C_TIME_POINTS {
        let t = t0 + 0.2 * k as f64;
        let tb = (t - 5.0).clamp(0.0, 2.0);
        let x = 30.0 + 12.0 * t.min(5.0) + 12.0 * tb - 3.0 * tb * tb;
        let mut h = HullStep::EMPTY;
        h.count = 4;
        h.points = [[0.0; 2]; 8];
        for (i, (dx, dy)) in [(2.3, -0.95), (2.3, 0.95), (-2.3, 0.95), (-2.3, -0.95)]
            .iter()
            .enumerate()
        {
            h.points[i] = [x + dx, 1.5 * (x / 40.0).sin() + dy];
        }
        ob.steps[k] = h;
    }
    set.obstacles[0] = ob;
    set.count = 1;
    set
}
