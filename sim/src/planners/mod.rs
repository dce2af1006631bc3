//! Experimental planners (paper Sec. V-A, supplement "Planners"): each turns
//! what it observes into a sketch in the paper's formats, a trajectory
//! (waypoints with timestamps) or a path (no timestamps). lab2car never
//! sees how a sketch was made.

use crate::world::{EgoState, Scenario};

/// What a planner observes at one cycle: perception is ground truth, and the
/// actors' predictions are their true futures (`Actor::state_at(t)` for
/// t > time), as in the supplement's closed-loop resimulation.
pub struct Observation<'a> {
    /// Scenario time [s].
    pub time: f64,
    /// The ego's current state.
    pub ego: EgoState,
    /// The world: map, route, goal, actors.
    pub scenario: &'a Scenario,
}

/// A sketch: map-frame waypoints (x, y, t); t is seconds from the cycle's
/// time when `timed`, and ignored (0) for a path.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerSketch {
    /// Waypoints (x [m], y [m], t [s]).
    pub points: Vec<[f64; 3]>,
    /// Whether the waypoints carry timestamps (a trajectory) or not (a path).
    pub timed: bool,
}

/// An experimental planner. Implementations are deterministic functions of
/// their construction seed and the observations they were given.
pub trait Planner: Send {
    /// Name for tables ("IDM", "A*", ...).
    fn name(&self) -> &'static str;
    /// How often the planner produces a new sketch [s]; between its cycles
    /// lab2car replans on the latest sketch (A* may run at 2 Hz).
    fn replan_period(&self) -> f64 {
        0.1
    }
    /// The sketch for this observation, or `None` when the planner has none
    /// (lab2car then keeps the previous sketch).
    fn sketch(&mut self, obs: &Observation) -> Option<PlannerSketch>;
}

/// The planners of the evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PlannerKind {
    /// Intelligent driver model along the route (trajectory, 16 waypoints at 2 Hz).
    Idm,
    /// Imitation-style stand-in for the ML planner (realistically imperfect trajectories).
    StandIn,
    /// Constant velocity along the current heading (trajectory).
    ConstantVelocity,
    /// A* over (x, y, heading) on the occupancy grid to the goal (path).
    AStar,
}

impl PlannerKind {
    /// Name for tables.
    pub fn name(self) -> &'static str {
        match self {
            PlannerKind::Idm => "IDM",
            PlannerKind::StandIn => "ML stand-in",
            PlannerKind::ConstantVelocity => "Constant velocity",
            PlannerKind::AStar => "A*",
        }
    }
}

pub mod astar;
pub mod constvel;
pub mod idm;
pub mod route;
pub mod standin;

/// A fresh planner of `kind`; `seed` drives the stand-in's noise and
/// episodes (the other planners are deterministic and ignore it).
pub fn make(kind: PlannerKind, seed: u64) -> Box<dyn Planner> {
    match kind {
        PlannerKind::Idm => Box::new(idm::Idm::new()),
        PlannerKind::StandIn => Box::new(standin::StandIn::new(seed)),
        PlannerKind::ConstantVelocity => Box::new(constvel::ConstantVelocity::new()),
        PlannerKind::AStar => Box::new(astar::AStar::new()),
    }
}
