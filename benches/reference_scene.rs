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
