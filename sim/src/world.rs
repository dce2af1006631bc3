//! The simulated world of one scenario: the drivable raster, the route the
//! ego is meant to follow, the replayed (non-reactive) actors, the ego's
//! logged initial motion, and the goal (supplement "Scenarios").

use crate::geometry::{OrientedBox, Pose};

/// Simulation step [s] (10 Hz, as the paper's scenarios).
pub const SIM_DT: f64 = 0.1;
/// Scenario length [s].
pub const SCENARIO_DURATION: f64 = 30.0;
/// Warm-up [s]: the ego replays its logged motion, lab2car runs open loop.
pub const WARMUP: f64 = 3.0;
/// Prediction horizon [s] the actors' tracks extend past the scenario end.
pub const PREDICTION_HORIZON: f64 = 8.0;

/// Row-major occupancy raster: `cells[j * width + i]` is 1 where drivable,
/// 0 where not; cell (i, j) covers x in origin_x + [i, i+1) resolution,
/// y in origin_y + [j, j+1) resolution. Outside the raster is not drivable.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// Cell edge [m].
    pub resolution: f64,
    /// Map-frame x of the raster's lower-left corner [m].
    pub origin_x: f64,
    /// Map-frame y of the raster's lower-left corner [m].
    pub origin_y: f64,
    /// Cell values, `width * height`, 1 = drivable.
    pub cells: Vec<u8>,
}

impl Grid {
    /// A raster of `width x height` cells, all not drivable.
    pub fn new(width: usize, height: usize, resolution: f64, origin_x: f64, origin_y: f64) -> Grid {
        Grid {
            width,
            height,
            resolution,
            origin_x,
            origin_y,
            cells: vec![0; width * height],
        }
    }

    /// The cell containing (x, y), if inside the raster.
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let fi = ((x - self.origin_x) / self.resolution).floor();
        let fj = ((y - self.origin_y) / self.resolution).floor();
        if !(fi >= 0.0 && fj >= 0.0 && fi < self.width as f64 && fj < self.height as f64) {
            return None;
        }
        Some((fi as usize, fj as usize))
    }

    /// Whether the point (x, y) lies on a drivable cell.
    pub fn is_drivable(&self, x: f64, y: f64) -> bool {
        match self.cell_of(x, y) {
            Some((i, j)) => self.cells[j * self.width + i] != 0,
            None => false,
        }
    }

    /// Sets every cell whose centre satisfies `f(x, y)` to `value`.
    pub fn fill_where(&mut self, value: u8, f: impl Fn(f64, f64) -> bool) {
        for j in 0..self.height {
            let y = self.origin_y + (j as f64 + 0.5) * self.resolution;
            for i in 0..self.width {
                let x = self.origin_x + (i as f64 + 0.5) * self.resolution;
                if f(x, y) {
                    self.cells[j * self.width + i] = value;
                }
            }
        }
    }
}

/// Kind of an actor (mirrors lab2car's obstacle classes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActorClass {
    /// Car, truck or bus.
    Vehicle,
    /// Pedestrian.
    Pedestrian,
    /// Cyclist.
    Cyclist,
    /// Static object (cone, barrier).
    Static,
}

/// One sample of an actor's track: centre, heading, speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActorState {
    /// Centre x [m].
    pub x: f64,
    /// Centre y [m].
    pub y: f64,
    /// Heading [rad].
    pub yaw: f64,
    /// Speed [m/s].
    pub v: f64,
}

/// A replayed actor: its recorded track at `SIM_DT` from t = 0, covering
/// the scenario and the prediction horizon past its end. Parked cars and
/// cones have constant tracks.
#[derive(Clone, Debug, PartialEq)]
pub struct Actor {
    /// Identifier, unique within the scenario.
    pub id: u32,
    /// Kind.
    pub class: ActorClass,
    /// Length [m].
    pub length: f64,
    /// Width [m].
    pub width: f64,
    /// Time of `track[0]` [s] (absent before it).
    pub t_start: f64,
    /// Samples at `SIM_DT` from `t_start` (absent after the last one).
    pub track: Vec<ActorState>,
}

impl Actor {
    /// The state at time t [s], linearly interpolated, or `None` when the
    /// actor is absent then.
    pub fn state_at(&self, t: f64) -> Option<ActorState> {
        let u = (t - self.t_start) / SIM_DT;
        if !(u >= -1e-9) || self.track.is_empty() {
            return None;
        }
        let last = self.track.len() - 1;
        let i = u.floor().max(0.0) as usize;
        if i >= last {
            return if u <= last as f64 + 1e-9 {
                Some(self.track[last])
            } else {
                None
            };
        }
        let f = (u - i as f64).clamp(0.0, 1.0);
        let a = self.track[i];
        let b = self.track[i + 1];
        let dyaw = crate::geometry::wrap_angle(b.yaw - a.yaw);
        Some(ActorState {
            x: a.x + f * (b.x - a.x),
            y: a.y + f * (b.y - a.y),
            yaw: a.yaw + f * dyaw,
            v: a.v + f * (b.v - a.v),
        })
    }

    /// The footprint at time t, if present.
    pub fn footprint_at(&self, t: f64) -> Option<OrientedBox> {
        self.state_at(t).map(|s| {
            OrientedBox::centred(
                Pose {
                    x: s.x,
                    y: s.y,
                    yaw: s.yaw,
                },
                self.length,
                self.width,
            )
        })
    }
}

/// The ego's state in the simulation (rear axle reference, as lab2car).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct EgoState {
    /// Rear-axle x [m].
    pub x: f64,
    /// Rear-axle y [m].
    pub y: f64,
    /// Heading [rad].
    pub yaw: f64,
    /// Speed [m/s], >= 0.
    pub v: f64,
    /// Longitudinal acceleration [m/s^2].
    pub a: f64,
    /// Steering angle [rad].
    pub steer: f64,
}

/// The ego's geometry (matches lab2car's default vehicle unless a scenario says otherwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EgoShape {
    /// Rear axle to front bumper [m].
    pub front: f64,
    /// Rear axle to rear bumper [m].
    pub rear: f64,
    /// Width [m].
    pub width: f64,
    /// Wheelbase [m].
    pub wheelbase: f64,
}

impl EgoShape {
    /// lab2car's default vehicle.
    pub fn lab2car_default() -> EgoShape {
        let v = lab2car::Params::default().vehicle;
        EgoShape {
            front: v.front_length,
            rear: v.rear_length,
            width: v.width,
            wheelbase: v.wheelbase,
        }
    }

    /// The footprint of the ego in state `s`.
    pub fn footprint(&self, s: &EgoState) -> OrientedBox {
        OrientedBox {
            pose: Pose {
                x: s.x,
                y: s.y,
                yaw: s.yaw,
            },
            front: self.front,
            rear: self.rear,
            width: self.width,
        }
    }
}

/// Scenario families (supplement "Scenarios": nominal lane follow / ACC,
/// and unstructured pick-up/drop-off lots), plus files read from CommonRoad.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Lane follow on a curved road, no lead vehicle.
    LaneFollow,
    /// Lead car cruising.
    AccCruise,
    /// Lead car braking hard.
    AccBrake,
    /// Lead car in stop-and-go traffic.
    StopAndGo,
    /// A car from the next lane cuts in ahead.
    CutIn,
    /// A parked car in the lane, overtaken through the free lane beside it.
    ParkedCar,
    /// A parked car with oncoming traffic: yield, then overtake.
    YieldOvertake,
    /// A gap between obstacles barely wider than the ego.
    NarrowGap,
    /// Unstructured pick-up/drop-off lot (parked cars, slow traffic, cones, pedestrians).
    Lot,
    /// Read from a CommonRoad file.
    CommonRoad,
    /// Faster traffic from behind: overtakers in the adjacent lane, and a
    /// follower in the ego's lane that pulls out, passes and may cut back in.
    Overtakers,
    /// Dense three-lane highway traffic (the ego in the middle lane), with
    /// cut-ins from both sides; 30 to 45 actors (more than 32, fewer than 64).
    DenseHighway,
}

impl Family {
    /// Short lower-case name for tables and file names.
    pub fn name(self) -> &'static str {
        match self {
            Family::LaneFollow => "lane_follow",
            Family::AccCruise => "acc_cruise",
            Family::AccBrake => "acc_brake",
            Family::StopAndGo => "stop_and_go",
            Family::CutIn => "cut_in",
            Family::ParkedCar => "parked_car",
            Family::YieldOvertake => "yield_overtake",
            Family::NarrowGap => "narrow_gap",
            Family::Lot => "lot",
            Family::CommonRoad => "commonroad",
            Family::Overtakers => "overtakers",
            Family::DenseHighway => "dense_highway",
        }
    }

    /// Whether the family is structured (lane follow / ACC / cut-in), the
    /// set of the trajectory planners, or unstructured (A*'s lots).
    pub fn is_structured(self) -> bool {
        !matches!(self, Family::Lot)
    }
}

/// One scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Unique name (family and seed for generated ones, the file stem for CommonRoad).
    pub name: String,
    /// Family.
    pub family: Family,
    /// The drivable area.
    pub map: Grid,
    /// The ego's lane centreline (dense polyline, >= 2 points, spacing <= 1 m),
    /// the route lane-following planners follow.
    pub route: Vec<[f64; 2]>,
    /// Speed limit [m/s].
    pub speed_limit: f64,
    /// The ego's logged motion during the warm-up, at `SIM_DT` from t = 0
    /// (`WARMUP / SIM_DT + 1` samples); the closed loop starts from the last.
    pub ego_log: Vec<EgoState>,
    /// Ego geometry.
    pub ego_shape: EgoShape,
    /// Goal pose (rear axle), for goal-directed planners (A*).
    pub goal: Option<Pose>,
    /// Replayed actors.
    pub actors: Vec<Actor>,
    /// Scenario length [s].
    pub duration: f64,
}

impl Scenario {
    /// The actors present at time t with their footprints.
    pub fn actors_at(&self, t: f64) -> impl Iterator<Item = (&Actor, OrientedBox)> + '_ {
        self.actors
            .iter()
            .filter_map(move |a| a.footprint_at(t).map(|f| (a, f)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn actor_interpolates_and_is_absent_outside_its_track() {
        let a = Actor {
            id: 1,
            class: ActorClass::Vehicle,
            length: 4.0,
            width: 2.0,
            t_start: 1.0,
            track: (0..3)
                .map(|k| ActorState {
                    x: k as f64,
                    y: 0.0,
                    yaw: 0.0,
                    v: 10.0,
                })
                .collect(),
        };
        assert!(a.state_at(0.95).is_none());
        assert!((a.state_at(1.15).unwrap().x - 1.5).abs() < 1e-12);
        assert!((a.state_at(1.2).unwrap().x - 2.0).abs() < 1e-12);
        assert!(a.state_at(1.25).is_none());
    }

    #[test]
    fn grid_cells_cover_half_open_squares() {
        let mut g = Grid::new(4, 2, 0.5, -1.0, 0.0);
        g.fill_where(1, |x, _| x > 0.0);
        assert!(!g.is_drivable(-0.01, 0.2));
        assert!(g.is_drivable(0.0, 0.2));
        assert!(!g.is_drivable(1.0, 0.2));
        assert!(!g.is_drivable(0.5, 1.0));
    }
}
