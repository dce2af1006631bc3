//! Per-scenario results and their aggregation into the paper's tables
//! (Table I: planner x configuration; Table II: stay-ahead with / without
//! tracking).

use crate::planners::PlannerKind;
use crate::world::Family;

/// How the ego is driven: the raw sketch without lab2car, or lab2car in a
/// configuration (supplement "Ablations", Table II).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Mode {
    /// The plant tracks the sketch itself (no wrapper).
    SketchOnly,
    /// lab2car `Baseline`.
    Baseline,
    /// lab2car `Tracking`.
    Tracking,
    /// lab2car `Map`.
    Map,
    /// lab2car `StayBehind`.
    StayBehind,
    /// lab2car `StayAhead`.
    StayAhead,
    /// lab2car `StayAhead` without the tracking cost.
    StayAheadNoTracking,
}

impl Mode {
    /// Every mode, in order.
    pub const ALL: [Mode; 7] = [
        Mode::SketchOnly,
        Mode::Baseline,
        Mode::Tracking,
        Mode::Map,
        Mode::StayBehind,
        Mode::StayAhead,
        Mode::StayAheadNoTracking,
    ];

    /// Row label as in the paper's tables.
    pub fn label(self) -> &'static str {
        match self {
            Mode::SketchOnly => "Sketch only",
            Mode::Baseline => "Baseline",
            Mode::Tracking => "Tracking",
            Mode::Map => "Map",
            Mode::StayBehind => "Stay-behind",
            Mode::StayAhead => "Stay-ahead",
            Mode::StayAheadNoTracking => "Stay-ahead w/o tracking",
        }
    }

    /// The lab2car configuration, None for `SketchOnly`.
    pub fn configuration(self) -> Option<lab2car::config::Configuration> {
        use lab2car::config::Configuration as C;
        match self {
            Mode::SketchOnly => None,
            Mode::Baseline => Some(C::Baseline),
            Mode::Tracking => Some(C::Tracking),
            Mode::Map => Some(C::Map),
            Mode::StayBehind => Some(C::StayBehind),
            Mode::StayAhead => Some(C::StayAhead),
            Mode::StayAheadNoTracking => Some(C::StayAheadNoTracking),
        }
    }
}

/// The supplement's metrics of one closed-loop run ("Metrics").
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Metrics {
    /// Front collisions (Coll): once per actor, first contact on the ego's front half.
    pub collisions: u32,
    /// Off-road instances (Road): unbroken runs of samples with a footprint point off the drivable area.
    pub off_road: u32,
    /// Longitudinal acceleration violations (Accel): unbroken runs above the speed-dependent threshold.
    pub accel: u32,
    /// Distance travelled (Dist) [m].
    pub distance: f64,
}

/// Counts of lab2car's per-cycle statuses in one run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct PlanCounts {
    /// Cycles planned.
    pub cycles: u32,
    /// `Ok`.
    pub ok: u32,
    /// `ConstraintViolated`.
    pub violated: u32,
    /// `Fallback`.
    pub fallback: u32,
    /// Stops for a stationary sketch.
    pub stationary: u32,
    /// Any error status (the previous trajectory was kept).
    pub error: u32,
    /// Plans checked by the independent checker (`crate::check`): every
    /// valid output of a cycle counted in `cycles`.
    pub checked: u32,
    /// Checked plans whose point 0 is not the ego state (position 1e-6 m,
    /// heading, speed, acceleration, steering 1e-6).
    pub off_ego: u32,
    /// Checked plans with a non-finite field.
    pub non_finite: u32,
    /// Checked plans with v < 0 (beyond 1e-6 m/s).
    pub limit_speed: u32,
    /// Checked plans with an acceleration outside [accel_min, accel_max].
    pub limit_accel: u32,
    /// Checked plans with a jerk outside [jerk_min, jerk_max].
    pub limit_jerk: u32,
    /// Checked plans with |steer| > steer_max.
    pub limit_steer: u32,
    /// Checked plans with |steer rate| > steer_rate_max.
    pub limit_steer_rate: u32,
    /// Checked plans whose lateral acceleration (v^2 tan(steer) / L, or
    /// from the path's geometry) exceeds lateral_accel_max.
    pub limit_lateral: u32,
    /// Checked plans that turn by more than pi (a loop).
    pub limit_loop: u32,
    /// Checked plans whose points do not follow the kinematic bicycle.
    pub non_kinematic: u32,
    /// Plans reported as success (`Ok`, a stop) whose footprint overlaps
    /// an obstacle by more than 5 cm (configurations with obstacles).
    pub overlap_obstacle: u32,
    /// Plans reported as success whose footprint overlaps a blocked cell
    /// by more than 5 cm (configurations with the map).
    pub overlap_map: u32,
    /// Cycles with more actors present than `L2C_MAX_OBSTACLES` (the
    /// nearest to the ego were passed on, the rest dropped).
    pub truncated: u32,
    /// Most actors present in one cycle.
    pub max_obstacles: u32,
    /// Cycles refused with `ErrSketchNotConnected` (the sketch starts behind
    /// the ego and never comes near it, or runs against its heading).
    pub not_connected: u32,
    /// Fallbacks because the plan's lateral acceleration exceeded the
    /// limit (`L2C_FALLBACK_LATERAL_ACCEL`).
    pub fallback_lateral: u32,
    /// Fallbacks because the plan turned back or looped (`L2C_FALLBACK_LOOP`).
    pub fallback_loop: u32,
    /// Fallbacks because the plan ran away laterally (`L2C_FALLBACK_LATERAL_RUNAWAY`).
    pub fallback_runaway: u32,
    /// Fallbacks because a state or actuator limit was broken
    /// (`L2C_FALLBACK_LIMITS`) or the solver failed (`L2C_FALLBACK_SOLVER_FAILED`).
    pub fallback_other: u32,
    /// Sum over the cycles of the maneuver's `clamped_upper_steps`: upper
    /// bounds moved to the ego's hardest stop.
    pub clamped_upper: u32,
    /// Sum of `dropped_lower_steps`: lower bounds beyond the ego's reach.
    pub dropped_lower: u32,
    /// Sum of `dropped_narrow_bounds`: unmeetable map-narrowing bounds.
    pub dropped_narrow: u32,
}

/// The time step of a recorded scenario file: declared in the file, and used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeStep {
    /// The file's `timeStepSize` [s].
    pub declared: f64,
    /// The step the replay used [s] (differs when the recorded motion contradicts the file).
    pub used: f64,
}

/// One scenario x planner x mode run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunResult {
    /// Scenario name.
    pub scenario: String,
    /// Scenario family.
    pub family: Family,
    /// Planner.
    pub planner: PlannerKind,
    /// Mode.
    pub mode: Mode,
    /// Metrics.
    pub metrics: Metrics,
    /// lab2car statuses (all zero for `SketchOnly`).
    pub plans: PlanCounts,
    /// The file's time step, for scenarios read from files.
    pub time_step: Option<TimeStep>,
}

/// One table row: the mean metrics of a planner x mode over its runs.
#[derive(Clone, Debug, PartialEq)]
pub struct TableRow {
    /// Planner.
    pub planner: PlannerKind,
    /// Mode.
    pub mode: Mode,
    /// Number of scenarios averaged.
    pub scenarios: usize,
    /// Mean front collisions per scenario.
    pub collisions: f64,
    /// Mean off-road instances per scenario.
    pub off_road: f64,
    /// Mean acceleration violations per scenario.
    pub accel: f64,
    /// Mean distance travelled [m].
    pub distance: f64,
}

/// Averages runs per planner x mode, rows ordered by planner then mode
/// (deterministic: the order of `runs` does not matter).
pub fn aggregate(runs: &[RunResult]) -> Vec<TableRow> {
    let mut keys: Vec<(PlannerKind, Mode)> = runs.iter().map(|r| (r.planner, r.mode)).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .map(|(planner, mode)| {
            let mut sel: Vec<&RunResult> = runs
                .iter()
                .filter(|r| r.planner == planner && r.mode == mode)
                .collect();
            // Sum in scenario-name order so that the floating-point sum is order independent.
            sel.sort_by(|a, b| a.scenario.cmp(&b.scenario));
            let n = sel.len() as f64;
            let mean = |f: &dyn Fn(&RunResult) -> f64| sel.iter().map(|r| f(r)).sum::<f64>() / n;
            TableRow {
                planner,
                mode,
                scenarios: sel.len(),
                collisions: mean(&|r| r.metrics.collisions as f64),
                off_road: mean(&|r| r.metrics.off_road as f64),
                accel: mean(&|r| r.metrics.accel as f64),
                distance: mean(&|r| r.metrics.distance),
            }
        })
        .collect()
}
