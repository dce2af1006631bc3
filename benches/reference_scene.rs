//! The maneuver extraction's reference problem (issue 3): shared by
//! `benches/maneuver.rs` and `examples/profile_maneuver.rs`.
#![allow(dead_code)]

use lab2car::config::L2C_TIME_POINTS;
use lab2car::maneuver::EgoState;
use lab2car::obstacles::{HullStep, Obstacle, ObstacleSet};
use lab2car::{Params, Sketch, Waypoint};

/// An octagon (a car with chamfered corners): 8 hull points.
fn car(cx: f64, cy: f64, h: f64) -> HullStep {
    let (l, w, c) = (4.6, 1.9, 0.3);
    let local = [
        (l / 2.0, -w / 2.0 + c),
        (l / 2.0, w / 2.0 - c),
        (l / 2.0 - c, w / 2.0),
        (-l / 2.0 + c, w / 2.0),
        (-l / 2.0, w / 2.0 - c),
        (-l / 2.0, -w / 2.0 + c),
        (-l / 2.0 + c, -w / 2.0),
        (l / 2.0 - c, -w / 2.0),
    ];
    let (co, si) = (h.cos(), h.sin());
    let mut step = HullStep::EMPTY;
    step.count = 8;
    for (i, (x, y)) in local.iter().enumerate() {
        step.points[i] = [cx + co * x - si * y, cy + si * x + co * y];
    }
    step
}

pub struct Reference {
    pub params: Params,
    pub sketch: Sketch,
    pub obstacles: Box<ObstacleSet>,
    pub cells: Vec<u8>,
    pub ego: EgoState,
}

/// The reference problem: a gently curving 10 m/s trajectory on a 10 m road
/// with islands; 16 cars in both lanes and parked at the sides.
pub fn reference() -> Reference {
    let pts: Vec<Waypoint> = (0..16)
        .map(|k| {
            let t = 0.5 * k as f64;
            let x = 10.0 * t;
            Waypoint {
                x,
                y: 1.5 * (x / 40.0).sin(),
                t,
            }
        })
        .collect();
    let sketch = Sketch::from_points(&pts, true).unwrap();
    let obstacles = reference_obstacles_at(0.0);
    let (w, h, res, x0, y0) = (800usize, 160usize, 0.25, -50.0, -20.0);
    let mut cells = vec![0u8; w * h];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (x0 + (i as f64 + 0.5) * res, y0 + (j as f64 + 0.5) * res);
            let island = (x - 60.0).hypot(y + 5.5) < 1.0 || (x - 110.0).hypot(y - 5.0) < 1.5;
            cells[j * w + i] = u8::from(y.abs() < 7.0 && !island);
        }
    }
    Reference {
        params: Params::default(),
        sketch,
        obstacles,
        cells,
        ego: EgoState {
            x: 0.0,
            y: 0.0,
            heading: 0.0375,
            v: 10.0,
            ..Default::default()
        },
    }
}

/// The reference obstacles' predictions from time `t0` [s] on (step k at t0 + 0.2 k).
pub fn reference_obstacles_at(t0: f64) -> Box<ObstacleSet> {
    let mut obstacles = Box::new(ObstacleSet::EMPTY);
    for i in 0..16 {
        let mut ob = Obstacle::EMPTY;
        ob.id = i;
        let lane = [-3.5, 3.5, 0.0, 6.0][i as usize % 4];
        let x0 = 8.0 + 9.0 * i as f64;
        let v = [6.0, -8.0, 4.0, 0.0][i as usize % 4];
        for k in 0..L2C_TIME_POINTS {
            let t = t0 + 0.2 * k as f64;
            ob.steps[k] = car(
                x0 + v * t,
                lane,
                if v < 0.0 { std::f64::consts::PI } else { 0.0 },
            );
        }
        obstacles.obstacles[i as usize] = ob;
    }
    obstacles.count = 16;
    obstacles
}

/// The extraction's input at full capacity (issue 13): what its cost is
/// bounded by.
pub struct FullCapacity {
    pub params: Params,
    pub sketch: Sketch,
    pub obstacles: Box<ObstacleSet>,
    pub cells: Vec<u8>,
    /// The raster's (width, height, resolution, origin x, origin y).
    pub map: (usize, usize, f64, f64, f64),
    pub ego: EgoState,
}

/// Length [m], width [m] and corner chamfer [m] of the full-capacity
/// scene's obstacles: 30 m articulated trucks, whose perimeter (62 m) needs
/// nearly all `L2C_MAX_OBSTACLE_SAMPLES` samples at the default 0.25 m
/// spacing; 1.7 m wide, so that with the chords of their long sides (which
/// leave the curving road by up to 0.1 m) every point stays between the
/// longitudinal and the lateral threshold.
pub const FULL_TRUCK: (f64, f64, f64) = (30.0, 1.7, 0.3);

/// The full-capacity input: a sketch of `L2C_MAX_WAYPOINTS` = 64 waypoints
/// (15.75 s at 15 m/s, 236 m, gently curving: the longest baseline, every
/// tube knot and every ray station), `L2C_MAX_OBSTACLES` = 64 obstacles
/// present at all 41 steps with all 8 hull points, each moving (no step
/// reuses the one before), all of it lateral: every hull lies between 2.15
/// and 3.85 m of the baseline at its vertices (2.06 and 3.94 m between them) (beyond the longitudinal threshold, within
/// the lateral one), half on each side, spread over the whole baseline; a
/// raster at the reference's 0.25 m that is drivable everywhere, so that
/// every ray walks its whole range. The hulls are placed in spline space
/// (through a baseline fitted to the sketch with the default parameters).
pub fn full_capacity() -> FullCapacity {
    use lab2car::config::{L2C_MAX_HULL_POINTS, L2C_MAX_OBSTACLES, L2C_MAX_WAYPOINTS};
    let curve = |x: f64| 3.0 * (x / 60.0).sin();
    let pts: Vec<Waypoint> = (0..L2C_MAX_WAYPOINTS)
        .map(|k| {
            let t = 0.25 * k as f64;
            let x = 15.0 * t;
            Waypoint { x, y: curve(x), t }
        })
        .collect();
    let sketch = Sketch::from_points(&pts, true).unwrap();
    let params = Params::default();
    let ego = EgoState {
        x: 0.0,
        y: 0.0,
        heading: (3.0f64 / 60.0).atan(),
        v: 15.0,
        ..Default::default()
    };
    let mut baseline = Box::new(lab2car::Baseline::zeroed());
    lab2car::fit_baseline(&mut baseline, &params, &sketch, Some(ego.heading));
    let (l, w, c) = FULL_TRUCK;
    // Corners in the truck's (along, across) frame, in order around it.
    let local = [
        (l / 2.0, -w / 2.0 + c),
        (l / 2.0, w / 2.0 - c),
        (l / 2.0 - c, w / 2.0),
        (-l / 2.0 + c, w / 2.0),
        (-l / 2.0, w / 2.0 - c),
        (-l / 2.0, -w / 2.0 + c),
        (-l / 2.0 + c, -w / 2.0),
        (l / 2.0 - c, -w / 2.0),
    ];
    let half = L2C_MAX_OBSTACLES / 2;
    // Over the horizon every truck moves v 8 s <= 12 m and stays on the
    // baseline (on [5, length - 5] m).
    let span = baseline.length - l - 22.0;
    let mut obstacles = Box::new(ObstacleSet::EMPTY);
    for i in 0..L2C_MAX_OBSTACLES {
        let mut ob = Obstacle::EMPTY;
        ob.id = i as u32;
        let side = if i % 2 == 0 { 1.0 } else { -1.0 };
        let s0 = 5.0 + l / 2.0 + span * (i / 2) as f64 / half as f64;
        let v = 0.2 + 0.02 * i as f64;
        for k in 0..L2C_TIME_POINTS {
            let s = s0 + v * 0.2 * k as f64;
            let mut step = HullStep::EMPTY;
            step.count = L2C_MAX_HULL_POINTS as u32;
            for (j, (a, b)) in local.iter().enumerate() {
                let (x, y) = baseline.to_cartesian(s + a, side * (3.0 + b));
                step.points[j] = [x, y];
            }
            ob.steps[k] = step;
        }
        obstacles.obstacles[i] = ob;
    }
    obstacles.count = L2C_MAX_OBSTACLES as u32;
    let (res, x0, y0) = (0.25, -20.0, -20.0);
    let (width, height) = (1120usize, 180usize);
    FullCapacity {
        params,
        sketch,
        obstacles,
        cells: vec![1u8; width * height],
        map: (width, height, res, x0, y0),
        ego,
    }
}
