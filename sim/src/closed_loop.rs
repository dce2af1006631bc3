//! One closed-loop run (supplement "Scenarios"): 30 s at 10 Hz; for the
//! first 3 s the ego replays its log while the planner and lab2car run open
//! loop (their warm starts settle); afterwards the experimental planner
//! sketches, lab2car plans (or, in the Sketch-only mode, the sketch itself
//! is the reference), and the plant tracks the result for one step.
//! Perception is ground truth; predictions are the actors' true futures,
//! optionally perturbed.

use lab2car::config::{L2C_HORIZON, L2C_MAX_OBSTACLES, L2C_MAX_WAYPOINTS};
use lab2car::maneuver::{Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::mpc::output::Output;
use lab2car::mpc::solve::MpcScratch;
use lab2car::obstacles::{ObstacleClass, ObstacleSet};
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::{Baseline, Params, Sketch, Status, Waypoint};

use crate::frame::{Frame, FrameActor, FramePoint, ManeuverStep};
use crate::metrics::{evaluate, TraceSample};
use crate::planners::route::{Hint, Route};
use crate::planners::{Observation, Planner, PlannerKind, PlannerSketch};
use crate::plant::{control, step, PlantParams, Reference, ReferencePoint};
use crate::results::{Mode, PlanCounts, RunResult};
use crate::rng::Rng;
use crate::world::{ActorClass, EgoState, Grid, Scenario, SIM_DT, WARMUP};

/// What one run should record besides its metrics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// Scenario times [s] at which to keep a `Frame` for plots.
    pub frame_times: Vec<f64>,
    /// Standard deviation of the prediction error's growth [m/s]: each
    /// actor's predicted position at horizon t is offset by t times a
    /// seeded normal vector of this size per cycle (0: exact futures).
    pub prediction_noise: f64,
    /// Seed of the prediction noise.
    pub noise_seed: u64,
    /// Scenario time [s] of a cycle whose complete lab2car input to keep.
    pub record_time: Option<f64>,
}

/// The complete input of one lab2car cycle, with the output it produced
/// (see `record`): enough to reproduce the output bit for bit.
#[derive(Clone, Debug, PartialEq)]
pub struct CycleInput {
    /// Parameters.
    pub params: Params,
    /// Sketch waypoints (x, y, t).
    pub sketch: Vec<[f64; 3]>,
    /// Whether the sketch is timed.
    pub timed: bool,
    /// Ego state.
    pub ego: lab2car::maneuver::EgoState,
    /// Speed limit [m/s].
    pub speed_limit: f64,
    /// Obstacle predictions.
    pub obstacles: Box<ObstacleSet>,
    /// The drivable raster (None in configurations without the map).
    pub map: Option<Grid>,
    /// Cycle time [s].
    pub time: f64,
    /// The MPC's warm start before the cycle (the state carried between cycles).
    pub warm: lab2car::mpc::solve::WarmStartState,
    /// The status the cycle returned.
    pub status: Status,
    /// The output it wrote.
    pub output: Box<Output>,
}

/// A lab2car planner instance (the workspace's parts, boxed) and its I/O buffers.
pub struct Lab2Car {
    /// Parameters (validated at construction).
    pub params: Params,
    baseline: Box<Baseline>,
    scratch: Box<ManeuverScratch>,
    /// The maneuver of the latest successful cycle.
    pub maneuver: Box<Maneuver>,
    mpc: Box<MpcScratch>,
    /// The obstacle predictions of the latest cycle.
    pub obstacles: Box<ObstacleSet>,
    /// The output of the latest cycle.
    pub output: Box<Output>,
}

impl Lab2Car {
    /// A fresh instance; `None` when the parameters do not validate.
    pub fn new(params: Params) -> Option<Lab2Car> {
        if params.validate() != Status::Ok {
            return None;
        }
        Some(Lab2Car {
            params,
            baseline: Box::new(Baseline::zeroed()),
            scratch: Box::new(ManeuverScratch::ZEROED),
            maneuver: Box::new(Maneuver::ZEROED),
            mpc: Box::new(MpcScratch::new()),
            obstacles: Box::new(ObstacleSet::EMPTY),
            output: Box::new(Output::ZEROED),
        })
    }

    /// The MPC's warm start (carried between cycles).
    pub fn warm_start(&self) -> lab2car::mpc::solve::WarmStartState {
        self.mpc.warm_start_state()
    }

    /// Replaces the warm start (for replaying a recorded cycle); the status
    /// of `MpcScratch::set_warm_start_state`.
    pub fn set_warm_start(&mut self, warm: &lab2car::mpc::solve::WarmStartState) -> Status {
        self.mpc.set_warm_start_state(warm)
    }

    /// The baseline of the latest cycle.
    pub fn baseline(&self) -> &Baseline {
        &self.baseline
    }

    /// One cycle on `self.obstacles` (fill it first) -> `self.output`.
    pub fn plan(
        &mut self,
        sketch: &Sketch,
        ego: lab2car::maneuver::EgoState,
        speed_limit: f64,
        map: Option<&Grid>,
        time: f64,
    ) -> Status {
        let view = match map {
            Some(g) => match RasterView::new(
                &g.cells,
                g.width,
                g.height,
                g.resolution,
                g.origin_x,
                g.origin_y,
            ) {
                Ok(v) => Some(v),
                Err(e) => return e,
            },
            None => None,
        };
        let input = ManeuverInput {
            ego,
            speed_limit,
            obstacles: self.obstacles.valid(),
            map: view,
        };
        let mut buffers = PlanBuffers {
            params: &self.params,
            baseline: &mut self.baseline,
            maneuver_scratch: &mut self.scratch,
            maneuver: &mut self.maneuver,
            mpc: &mut self.mpc,
        };
        plan(&mut buffers, sketch, &input, time, &mut self.output)
    }
}

/// lab2car's obstacle class of an actor class.
fn obstacle_class(c: ActorClass) -> ObstacleClass {
    match c {
        ActorClass::Vehicle => ObstacleClass::Vehicle,
        ActorClass::Pedestrian => ObstacleClass::Pedestrian,
        ActorClass::Cyclist => ObstacleClass::Cyclist,
        ActorClass::Static => ObstacleClass::StaticObject,
    }
}

/// Fills `set` with the predictions (hull = footprint corners at t + k dt)
/// of the `L2C_MAX_OBSTACLES` actors closest to the ego at `time` (ties by
/// id); returns how many actors were present (more than the capacity: the
/// farthest were dropped).
pub fn fill_obstacles(
    set: &mut ObstacleSet,
    scenario: &Scenario,
    ego: &EgoState,
    time: f64,
    dt: f64,
    noise: Option<(&mut Rng, f64)>,
) -> usize {
    let mut present: Vec<(f64, usize)> = scenario
        .actors
        .iter()
        .enumerate()
        .filter_map(|(i, a)| {
            a.state_at(time)
                .map(|s| (((s.x - ego.x).powi(2) + (s.y - ego.y).powi(2)).sqrt(), i))
        })
        .collect();
    present.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then(scenario.actors[a.1].id.cmp(&scenario.actors[b.1].id))
    });
    let count = present.len();
    present.truncate(L2C_MAX_OBSTACLES);
    let mut noise = noise;
    set.count = present.len() as u32;
    for (slot, &(_, i)) in set.obstacles.iter_mut().zip(present.iter()) {
        let actor = &scenario.actors[i];
        slot.id = actor.id;
        slot.class = obstacle_class(actor.class) as u32;
        let drift = match noise.as_mut() {
            Some((rng, sigma)) if *sigma > 0.0 => [rng.normal() * *sigma, rng.normal() * *sigma],
            _ => [0.0, 0.0],
        };
        for (k, step) in slot.steps.iter_mut().enumerate() {
            let t = k as f64 * dt;
            match actor.footprint_at(time + t) {
                Some(mut fp) => {
                    fp.pose.x += drift[0] * t;
                    fp.pose.y += drift[1] * t;
                    step.count = 4;
                    for (dst, c) in step.points.iter_mut().zip(fp.corners()) {
                        *dst = c;
                    }
                }
                None => step.count = 0,
            }
        }
    }
    count
}

/// The sketch as lab2car's `Sketch`: a path longer than the waypoint
/// capacity is resampled evenly (the capacity is an error in the library;
/// the simulation's adapter respects it).
pub fn to_sketch(s: &PlannerSketch) -> Option<Sketch> {
    let pts: Vec<[f64; 3]> = if s.points.len() > L2C_MAX_WAYPOINTS {
        let n = L2C_MAX_WAYPOINTS;
        let last = s.points.len() - 1;
        (0..n)
            .map(|i| s.points[(i * last + (n - 1) / 2) / (n - 1)])
            .collect()
    } else {
        s.points.clone()
    };
    let wps: Vec<Waypoint> = pts
        .iter()
        .map(|p| Waypoint {
            x: p[0],
            y: p[1],
            t: if s.timed { p[2] } else { 0.0 },
        })
        .collect();
    Sketch::from_points(&wps, s.timed)
}

/// lab2car's ego state of the simulation's.
pub fn to_lab2car_ego(e: &EgoState) -> lab2car::maneuver::EgoState {
    lab2car::maneuver::EgoState {
        x: e.x,
        y: e.y,
        heading: e.yaw,
        v: e.v.max(0.0),
        a: e.a.clamp(-49.0, 49.0),
        steer: e.steer,
    }
}

/// The tracking reference of a lab2car output (its times are absolute).
fn reference_of(out: &Output, speed_limit: f64) -> Reference {
    let n = (out.count as usize).min(out.points.len());
    Reference {
        points: out.points[..n]
            .iter()
            .map(|p| ReferencePoint {
                t: p.t,
                x: p.x,
                y: p.y,
                v: p.v,
                a: p.a,
            })
            .collect(),
        timed: true,
        speed_limit,
    }
}

/// Parameters of lab2car for a mode.
pub fn params_for(mode: Mode) -> Params {
    let mut p = Params::default();
    if let Some(c) = mode.configuration() {
        p.maneuver.configuration = c as u32;
    }
    p
}

/// The frame of the current cycle.
#[allow(clippy::too_many_arguments)]
fn make_frame(
    scenario: &Scenario,
    planner: &str,
    mode: Mode,
    time: f64,
    ego: &EgoState,
    sketch: &PlannerSketch,
    l2c: Option<(&Lab2Car, Status)>,
    dt: f64,
) -> Frame {
    let mut frame = Frame {
        scenario: scenario.name.clone(),
        planner: planner.to_string(),
        mode: mode.label().to_string(),
        time,
        ego: *ego,
        ego_shape: scenario.ego_shape,
        sketch: sketch.clone(),
        baseline: Vec::new(),
        maneuver: Vec::new(),
        trajectory: Vec::new(),
        status: "sketch only".to_string(),
        actors: scenario
            .actors_at(time)
            .map(|(a, fp)| FrameActor {
                id: a.id,
                footprint: fp,
                prediction: (0..=L2C_HORIZON)
                    .map(|k| a.footprint_at(time + k as f64 * dt))
                    .collect(),
            })
            .collect(),
    };
    if let Some((l, status)) = l2c {
        frame.status = format!("{status:?}");
        let b = l.baseline();
        if b.is_valid() {
            let len = b.length;
            let n = (len.max(0.0) / 0.5).ceil() as usize;
            for i in 0..=n {
                let s = (i as f64 * 0.5).min(len);
                if let Some(p) = b.point_at_s(s) {
                    frame.baseline.push([s, p.x, p.y]);
                }
            }
        }
        let m = &l.maneuver;
        if m.valid == 1 {
            let knots = m.knot_count as usize;
            for k in 0..=L2C_HORIZON {
                let tube = (0..knots)
                    .map(|j| {
                        let v = |t: usize| m.tube_knot(k, t, j).unwrap_or(f64::NAN);
                        [m.knot_s(j), v(0), v(1), v(2), v(3)]
                    })
                    .collect();
                frame.maneuver.push(ManeuverStep {
                    t: k as f64 * m.dt,
                    s_lower: m.s_lower[k],
                    s_upper: m.s_upper[k],
                    s_ref: (m.has_references == 1).then_some(m.s_ref[k]),
                    tube,
                });
            }
        }
        let out = &l.output;
        if out.valid == 1 {
            frame.trajectory = out.points[..(out.count as usize).min(out.points.len())]
                .iter()
                .map(|p| FramePoint {
                    t: p.t - time,
                    x: p.x,
                    y: p.y,
                    yaw: p.yaw,
                    v: p.v,
                    s: p.s,
                    n: p.n,
                })
                .collect();
        }
    }
    frame
}

/// What a run returns besides its result.
pub struct RunOutput {
    /// Metrics and plan counts.
    pub result: RunResult,
    /// The trace of ego states (one per 0.1 s, from t = 0).
    pub trace: Vec<TraceSample>,
    /// Frames at the requested times.
    pub frames: Vec<Frame>,
    /// The recorded cycle, when requested.
    pub record: Option<CycleInput>,
}

/// How far past the goal [m] (along the route) the ego's rear axle may be
/// before an A* run's task is over: the A* planner's goal tolerance.
pub const GOAL_PASSED_MARGIN: f64 = 1.5;

/// Route progress [m] at which the run's task is over (the run ends
/// there, for every mode alike): the end of the route for the lane-follow
/// planners (beyond it the scenario has no road and no planner a route);
/// for A*, its goal passed by `GOAL_PASSED_MARGIN` (the planner has no
/// path to a goal behind the ego). `None`: no route, the run goes on.
fn task_end(scenario: &Scenario, kind: PlannerKind, route: Option<&Route>) -> Option<f64> {
    let route = route?;
    Some(match (kind, scenario.goal) {
        (PlannerKind::AStar, Some(g)) => route.project([g.x, g.y], None).s + GOAL_PASSED_MARGIN,
        _ => route.length(),
    })
}

/// Runs `scenario` with `planner` (made by the caller from `kind`) in `mode`.
/// The run ends after `scenario.duration`, or earlier when the ego's rear
/// axle passes the end of its task (`task_end`).
pub fn run(
    scenario: &Scenario,
    kind: PlannerKind,
    planner: &mut dyn Planner,
    mode: Mode,
    options: &RunOptions,
) -> RunOutput {
    let plant = PlantParams::default();
    let params = params_for(mode);
    let dt_plan = params.maneuver.dt;
    let mut l2c = match mode {
        Mode::SketchOnly => None,
        _ => Lab2Car::new(params),
    };
    let uses_map = mode.configuration().is_some_and(|c| c as u32 >= 2);
    let uses_obstacles = mode.configuration().is_some_and(|c| c.uses_obstacles());
    let steps = (scenario.duration / SIM_DT).round() as usize;
    let warm_steps = (WARMUP / SIM_DT).round() as usize;
    let mut ego = scenario.ego_log.first().copied().unwrap_or_default();
    let mut trace = Vec::with_capacity(steps + 1);
    let mut frames = Vec::new();
    let mut record = None;
    let mut counts = PlanCounts::default();
    let mut sketch: Option<PlannerSketch> = None;
    let mut next_sketch_time = 0.0;
    let mut reference: Option<Reference> = None;
    let mut noise_rng = Rng::new(options.noise_seed);
    let mut last_v = ego.v;
    let route = Route::new(&scenario.route);
    let end_of_task = task_end(scenario, kind, route.as_ref());
    let mut route_hint = Hint::default();
    for k in 0..=steps {
        let t = k as f64 * SIM_DT;
        if k <= warm_steps {
            if let Some(e) = scenario.ego_log.get(k) {
                ego = *e;
            }
        }
        trace.push(TraceSample {
            t,
            ego,
            accel: if k == 0 {
                0.0
            } else {
                (ego.v - last_v) / SIM_DT
            },
        });
        last_v = ego.v;
        if k == steps {
            break;
        }
        if let (Some(r), Some(end)) = (route.as_ref(), end_of_task) {
            if k >= warm_steps && route_hint.project(r, [ego.x, ego.y]).s > end {
                break;
            }
        }
        // The experimental planner, at its own rate.
        if t + 1e-9 >= next_sketch_time {
            let obs = Observation {
                time: t,
                ego,
                scenario,
            };
            if let Some(s) = planner.sketch(&obs) {
                sketch = Some(s);
            }
            next_sketch_time = t + planner.replan_period();
        }
        let in_loop = k >= warm_steps;
        let want_frame = options
            .frame_times
            .iter()
            .any(|&ft| (ft - t).abs() < 0.5 * SIM_DT);
        let mut cycle_status = None;
        if let (Some(l), Some(sk)) = (l2c.as_mut(), sketch.as_ref()) {
            let noise = Some((&mut noise_rng, options.prediction_noise));
            let present = fill_obstacles(&mut l.obstacles, scenario, &ego, t, dt_plan, noise);
            let map = if uses_map { Some(&scenario.map) } else { None };
            // The warm start before the cycle, only for the cycle recorded.
            let recording = options
                .record_time
                .is_some_and(|rt| (rt - t).abs() < 0.5 * SIM_DT);
            let warm = recording.then(|| l.warm_start());
            // The AV stack's usual initialisation: measured pose, speed and
            // steering, but the acceleration the previous plan commands now
            // (the measured one lags behind the actuator, and replanning from
            // it would restart every deceleration from zero).
            let mut l2c_ego = to_lab2car_ego(&ego);
            if let Some(r) = reference.as_ref().filter(|_| in_loop) {
                l2c_ego.a = r.acceleration_at(t).clamp(-49.0, 49.0);
            }
            let converted = to_sketch(sk);
            let status = match converted.as_ref() {
                Some(s) => l.plan(s, l2c_ego, scenario.speed_limit, map, t),
                None => Status::ErrTooManyWaypoints,
            };
            if in_loop {
                counts.cycles += 1;
                counts.truncated += u32::from(present > L2C_MAX_OBSTACLES);
                counts.max_obstacles = counts.max_obstacles.max(present as u32);
                match status {
                    Status::Ok => counts.ok += 1,
                    Status::ConstraintViolated => counts.violated += 1,
                    Status::Fallback => counts.fallback += 1,
                    Status::StationarySketch => counts.stationary += 1,
                    Status::ErrSketchNotConnected => {
                        counts.error += 1;
                        counts.not_connected += 1;
                    }
                    _ => counts.error += 1,
                }
                if status == Status::Fallback {
                    use lab2car::mpc::admissible as gate;
                    match l.output.fallback_reason {
                        gate::L2C_FALLBACK_LATERAL_ACCEL => counts.fallback_lateral += 1,
                        gate::L2C_FALLBACK_LOOP => counts.fallback_loop += 1,
                        gate::L2C_FALLBACK_LATERAL_RUNAWAY => counts.fallback_runaway += 1,
                        _ => counts.fallback_other += 1,
                    }
                }
                if status.is_success() && l.maneuver.valid == 1 {
                    let st = &l.maneuver.stats;
                    counts.clamped_upper += st.clamped_upper_steps;
                    counts.dropped_lower += st.dropped_lower_steps;
                    counts.dropped_narrow += st.dropped_narrow_bounds;
                }
            }
            if l.output.valid == 1 && (status as u32) < 100 {
                reference = Some(reference_of(&l.output, scenario.speed_limit));
                // The independent checker, against what this configuration uses.
                if in_loop {
                    let obstacles = uses_obstacles.then_some(&*l.obstacles);
                    let sketch_xy: Vec<[f64; 2]> = sk.points.iter().map(|p| [p[0], p[1]]).collect();
                    let report = crate::check::check_output(
                        &sketch_xy, &l.params, &l2c_ego, obstacles, map, &l.output,
                    );
                    crate::check::tally(&mut counts, &report, status);
                }
            }
            if let Some(warm) = warm {
                record = Some(CycleInput {
                    params: l.params,
                    sketch: converted
                        .as_ref()
                        .map(|c| c.valid_points().iter().map(|w| [w.x, w.y, w.t]).collect())
                        .unwrap_or_default(),
                    timed: sk.timed,
                    ego: l2c_ego,
                    speed_limit: scenario.speed_limit,
                    obstacles: l.obstacles.clone(),
                    map: map.cloned(),
                    time: t,
                    warm,
                    status,
                    output: l.output.clone(),
                });
            }
            cycle_status = Some(status);
        } else if let Some(sk) = sketch.as_ref() {
            reference = Some(Reference::from_sketch(
                &sk.points,
                sk.timed,
                t,
                scenario.speed_limit,
            ));
        }
        if want_frame {
            if let Some(sk) = sketch.as_ref() {
                let l2c_cycle = l2c.as_ref().zip(cycle_status);
                frames.push(make_frame(
                    scenario,
                    kind.name(),
                    mode,
                    t,
                    &ego,
                    sk,
                    l2c_cycle,
                    dt_plan,
                ));
            }
        }
        if in_loop {
            let cmd = match reference.as_ref() {
                Some(r) if !r.points.is_empty() => control(r, &ego, &scenario.ego_shape, t, &plant),
                // No plan yet: brake gently with the wheel held.
                _ => (-2.0, ego.steer),
            };
            ego = step(&ego, &scenario.ego_shape, cmd, SIM_DT, &plant);
        }
    }
    let metrics = evaluate(&trace, scenario);
    RunOutput {
        result: RunResult {
            scenario: scenario.name.clone(),
            family: scenario.family,
            planner: kind,
            mode,
            metrics,
            plans: counts,
            time_step: None,
        },
        trace,
        frames,
        record,
    }
}
