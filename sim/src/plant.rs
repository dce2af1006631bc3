//! The simulated vehicle (supplement "Scenarios": the open-loop trajectory
//! of each cycle is tracked by a controller mimicking the real AV's
//! dynamics): a kinematic bicycle about the rear axle with first-order
//! actuator lag on acceleration and steering, actuator limits, and a
//! tracking controller (speed feedback plus feedforward, pure pursuit).

use crate::world::{EgoShape, EgoState};

/// Plant and controller constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams {
    /// Time constant of the acceleration actuator [s].
    pub accel_lag: f64,
    /// Time constant of the steering actuator [s].
    pub steer_lag: f64,
    /// Largest acceleration the powertrain delivers [m/s^2].
    pub max_accel: f64,
    /// Largest deceleration the brakes deliver [m/s^2] (> 0).
    pub max_decel: f64,
    /// Steering limit [rad].
    pub max_steer: f64,
    /// Steering rate limit [rad/s].
    pub max_steer_rate: f64,
    /// Integration substep [s].
    pub substep: f64,
    /// Speed error gain [1/s].
    pub speed_gain: f64,
    /// Along-track position error gain [1/s^2].
    pub position_gain: f64,
    /// Preview of the trajectory's speed and acceleration [s]: the
    /// controller commands what the trajectory asks for this much later,
    /// which covers the actuator lag and the step (a trajectory that starts
    /// at the measured state asks for nothing new at its first point).
    pub preview: f64,
    /// Pure-pursuit lookahead: constant part [m].
    pub lookahead_min: f64,
    /// Pure-pursuit lookahead: per unit speed [s].
    pub lookahead_time: f64,
}

impl Default for PlantParams {
    fn default() -> PlantParams {
        PlantParams {
            accel_lag: 0.25,
            steer_lag: 0.1,
            max_accel: 3.0,
            max_decel: 8.0,
            max_steer: 0.6,
            max_steer_rate: 0.8,
            substep: 0.01,
            speed_gain: 1.2,
            position_gain: 0.4,
            preview: 0.3,
            lookahead_min: 3.0,
            lookahead_time: 0.5,
        }
    }
}

/// One point of the trajectory the controller tracks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferencePoint {
    /// Scenario time [s] (unused for a path).
    pub t: f64,
    /// Rear-axle x [m].
    pub x: f64,
    /// Rear-axle y [m].
    pub y: f64,
    /// Speed [m/s] (for a path: unused).
    pub v: f64,
    /// Acceleration [m/s^2] (for a path: unused).
    pub a: f64,
}

/// What the controller tracks: a trajectory (timed points, lab2car's output
/// or a timed sketch) or a path (a sketch without timestamps, driven at the
/// speed a comfortable stop at its end allows, up to the speed limit).
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// Points, >= 1.
    pub points: Vec<ReferencePoint>,
    /// Whether the points are timed.
    pub timed: bool,
    /// Speed limit for a path [m/s].
    pub speed_limit: f64,
}

impl Reference {
    /// The reference of a sketch driven directly (the Sketch-only mode):
    /// speeds and accelerations by finite differences of a timed sketch.
    /// `points` are (x, y, t) with t relative to `time`.
    pub fn from_sketch(points: &[[f64; 3]], timed: bool, time: f64, speed_limit: f64) -> Reference {
        let n = points.len();
        let mut out: Vec<ReferencePoint> = points
            .iter()
            .map(|p| ReferencePoint {
                t: time + p[2],
                x: p[0],
                y: p[1],
                v: 0.0,
                a: 0.0,
            })
            .collect();
        if timed && n >= 2 {
            for i in 0..n {
                let (a, b) = if i + 1 < n { (i, i + 1) } else { (i - 1, i) };
                let dt = points[b][2] - points[a][2];
                let d = ((points[b][0] - points[a][0]).powi(2)
                    + (points[b][1] - points[a][1]).powi(2))
                .sqrt();
                out[i].v = if dt > 1e-9 { d / dt } else { 0.0 };
            }
            for i in 0..n {
                let (a, b) = if i + 1 < n { (i, i + 1) } else { (i - 1, i) };
                let dt = out[b].t - out[a].t;
                out[i].a = if dt > 1e-9 {
                    (out[b].v - out[a].v) / dt
                } else {
                    0.0
                };
            }
        }
        Reference {
            points: out,
            timed,
            speed_limit,
        }
    }

    /// Speed, acceleration and position of a timed reference at time t
    /// (linear interpolation, held at the ends).
    fn sample(&self, t: f64) -> (f64, f64, f64, f64) {
        let p = &self.points;
        let i = p.partition_point(|q| q.t <= t);
        if i == 0 {
            return (p[0].x, p[0].y, p[0].v, p[0].a);
        }
        if i >= p.len() {
            let q = p[p.len() - 1];
            return (q.x, q.y, q.v, q.a);
        }
        let (a, b) = (p[i - 1], p[i]);
        let f = if b.t > a.t {
            (t - a.t) / (b.t - a.t)
        } else {
            0.0
        };
        (
            a.x + f * (b.x - a.x),
            a.y + f * (b.y - a.y),
            a.v + f * (b.v - a.v),
            a.a + f * (b.a - a.a),
        )
    }

    /// The acceleration of a timed reference at time t [m/s^2] (0 for a path).
    pub fn acceleration_at(&self, t: f64) -> f64 {
        if !self.timed || self.points.is_empty() {
            return 0.0;
        }
        self.sample(t).3
    }

    /// The index of the segment closest to (x, y) and the path length from
    /// that projection to the end [m].
    fn closest(&self, x: f64, y: f64) -> (usize, f64, f64) {
        let p = &self.points;
        let mut best = (0usize, 0.0f64, f64::INFINITY);
        for i in 0..p.len().saturating_sub(1) {
            let (ax, ay, bx, by) = (p[i].x, p[i].y, p[i + 1].x, p[i + 1].y);
            let (dx, dy) = (bx - ax, by - ay);
            let l2 = dx * dx + dy * dy;
            let f = if l2 > 0.0 {
                (((x - ax) * dx + (y - ay) * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (px, py) = (ax + f * dx, ay + f * dy);
            let d2 = (x - px).powi(2) + (y - py).powi(2);
            if d2 < best.2 {
                best = (i, f, d2);
            }
        }
        let (i, f, _) = best;
        let mut remaining = 0.0;
        for j in i..p.len().saturating_sub(1) {
            let l = ((p[j + 1].x - p[j].x).powi(2) + (p[j + 1].y - p[j].y).powi(2)).sqrt();
            remaining += if j == i { (1.0 - f) * l } else { l };
        }
        (i, f, remaining)
    }

    /// The point `ahead` metres along the path from the projection of (x, y);
    /// extrapolated along the last segment past the end.
    fn lookahead(&self, x: f64, y: f64, ahead: f64) -> Option<[f64; 2]> {
        let p = &self.points;
        if p.len() < 2 {
            return None;
        }
        let (i, f, _) = self.closest(x, y);
        let mut left = ahead;
        let mut j = i;
        let mut from = [
            p[i].x + f * (p[i + 1].x - p[i].x),
            p[i].y + f * (p[i + 1].y - p[i].y),
        ];
        loop {
            let to = [p[j + 1].x, p[j + 1].y];
            let l = ((to[0] - from[0]).powi(2) + (to[1] - from[1]).powi(2)).sqrt();
            if l >= left || j + 2 >= p.len() {
                // Along this segment (or its extension past the path's end).
                let (dx, dy) = (p[j + 1].x - p[j].x, p[j + 1].y - p[j].y);
                let seg = (dx * dx + dy * dy).sqrt();
                if seg <= 1e-9 {
                    return if l > 1e-9 { Some(to) } else { None };
                }
                return Some([from[0] + left * dx / seg, from[1] + left * dy / seg]);
            }
            left -= l;
            from = to;
            j += 1;
        }
    }
}

/// The controller's commands (acceleration [m/s^2], steering angle [rad]) for
/// tracking `reference` from `ego` at time t.
pub fn control(
    reference: &Reference,
    ego: &EgoState,
    shape: &EgoShape,
    t: f64,
    params: &PlantParams,
) -> (f64, f64) {
    let (yaw_s, yaw_c) = ego.yaw.sin_cos();
    let accel = if reference.timed {
        // Feedforward plus speed and along-track position feedback.
        let (rx, ry, _, _) = reference.sample(t);
        let (_, _, rv, ra) = reference.sample(t + params.preview);
        let along = (rx - ego.x) * yaw_c + (ry - ego.y) * yaw_s;
        ra + params.speed_gain * (rv - ego.v) + params.position_gain * along
    } else {
        // A path: the speed limit until a stop 1.5 m before the path's end
        // needs 1.2 m/s^2, then the constant deceleration v^2 / (2 d) that
        // ends there (it stays about constant as the car slows).
        let (_, _, remaining) = reference.closest(ego.x, ego.y);
        let to_stop = (remaining - 1.5).max(0.05);
        let needed = ego.v * ego.v / (2.0 * to_stop);
        let cruise = params.speed_gain * (reference.speed_limit - ego.v);
        if needed >= 1.2 || remaining < 1.5 {
            (-needed).min(cruise)
        } else {
            cruise
        }
    };
    let moving = reference.points.iter().any(|p| p.v > 0.05) || !reference.timed;
    let ahead = params.lookahead_min + params.lookahead_time * ego.v;
    let steer = match reference.lookahead(ego.x, ego.y, ahead) {
        Some(target) if moving => {
            // Pure pursuit about the rear axle: curvature 2 sin(alpha) / l_d.
            let dx = target[0] - ego.x;
            let dy = target[1] - ego.y;
            let ld = (dx * dx + dy * dy).sqrt().max(1e-3);
            let lateral = -dx * yaw_s + dy * yaw_c;
            (2.0 * shape.wheelbase * lateral / (ld * ld)).atan()
        }
        _ => ego.steer,
    };
    (accel, steer)
}

/// Advances the plant by `dt` [s] under constant commands. Returns the new
/// state; the speed never becomes negative (the car stops, it does not reverse).
pub fn step(
    ego: &EgoState,
    shape: &EgoShape,
    command: (f64, f64),
    dt: f64,
    params: &PlantParams,
) -> EgoState {
    let a_cmd = command.0.clamp(-params.max_decel, params.max_accel);
    let steer_cmd = command.1.clamp(-params.max_steer, params.max_steer);
    let mut s = *ego;
    let n = (dt / params.substep).round().max(1.0) as usize;
    let h = dt / n as f64;
    for _ in 0..n {
        // First-order actuators (exact discretisation of the lag over h).
        let ga = 1.0 - (-h / params.accel_lag).exp();
        s.a += ga * (a_cmd - s.a);
        if s.v <= 0.0 && s.a < 0.0 {
            s.a = 0.0;
        }
        let gs = 1.0 - (-h / params.steer_lag).exp();
        let dsteer = (gs * (steer_cmd - s.steer))
            .clamp(-params.max_steer_rate * h, params.max_steer_rate * h);
        s.steer = (s.steer + dsteer).clamp(-params.max_steer, params.max_steer);
        // Kinematic bicycle about the rear axle, midpoint in speed and heading.
        let v0 = s.v;
        let v1 = (s.v + s.a * h).max(0.0);
        let vm = 0.5 * (v0 + v1);
        let yaw_rate = vm * s.steer.tan() / shape.wheelbase;
        let yaw_m = s.yaw + 0.5 * h * yaw_rate;
        s.x += h * vm * yaw_m.cos();
        s.y += h * vm * yaw_m.sin();
        s.yaw += h * yaw_rate;
        s.v = v1;
    }
    s.yaw = crate::geometry::wrap_angle(s.yaw);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight_reference(v: f64) -> Reference {
        Reference {
            points: (0..=80)
                .map(|k| {
                    let t = 0.1 * k as f64;
                    ReferencePoint {
                        t,
                        x: v * t,
                        y: 0.0,
                        v,
                        a: 0.0,
                    }
                })
                .collect(),
            timed: true,
            speed_limit: 20.0,
        }
    }

    #[test]
    fn constant_steering_drives_the_bicycle_circle() {
        // Steady state of the lag: steering held at 0.1 rad, speed 5 m/s:
        // radius L / tan(0.1); after a quarter circle's time the heading is pi/2.
        let shape = EgoShape::lab2car_default();
        let p = PlantParams::default();
        let mut s = EgoState {
            v: 5.0,
            steer: 0.1,
            ..EgoState::default()
        };
        let radius = shape.wheelbase / 0.1f64.tan();
        let quarter = 0.5 * std::f64::consts::PI * radius / 5.0;
        let steps = (quarter / 0.1).round() as usize;
        for _ in 0..steps {
            s = step(&s, &shape, (0.0, 0.1), 0.1, &p);
        }
        let t = steps as f64 * 0.1;
        let angle = 5.0 * t / radius;
        assert!((s.yaw - angle).abs() < 1e-9, "{} vs {angle}", s.yaw);
        assert!((s.x - radius * angle.sin()).abs() < 1e-3, "{s:?}");
        assert!((s.y - radius * (1.0 - angle.cos())).abs() < 1e-3, "{s:?}");
    }

    #[test]
    fn acceleration_lags_by_its_time_constant_and_speed_stays_non_negative() {
        let shape = EgoShape::lab2car_default();
        let p = PlantParams::default();
        let s0 = EgoState {
            v: 10.0,
            ..EgoState::default()
        };
        // After one time constant a step command is 1 - 1/e reached.
        let s = step(&s0, &shape, (-2.0, 0.0), p.accel_lag, &p);
        assert!(
            (s.a + 2.0 * (1.0 - (-1.0f64).exp())).abs() < 1e-9,
            "{}",
            s.a
        );
        // Braking at the limit for 3 s from 10 m/s stops the car; it never reverses.
        let mut s = s0;
        for _ in 0..30 {
            s = step(&s, &shape, (-20.0, 0.0), 0.1, &p);
            assert!(s.v >= 0.0);
        }
        assert_eq!(s.v, 0.0);
    }

    #[test]
    fn controller_converges_onto_an_offset_straight_trajectory() {
        let shape = EgoShape::lab2car_default();
        let p = PlantParams::default();
        let r = straight_reference(8.0);
        // Start 1 m to the left and 2 m/s slow.
        let mut s = EgoState {
            x: 0.0,
            y: 1.0,
            v: 6.0,
            ..EgoState::default()
        };
        for k in 0..60 {
            let cmd = control(&r, &s, &shape, 0.1 * k as f64, &p);
            s = step(&s, &shape, cmd, 0.1, &p);
        }
        assert!(s.y.abs() < 0.05, "lateral {}", s.y);
        assert!((s.v - 8.0).abs() < 0.1, "speed {}", s.v);
        assert!((s.x - 8.0 * 6.0).abs() < 0.5, "along {}", s.x);
    }

    #[test]
    fn a_path_is_driven_to_a_stop_before_its_end() {
        let shape = EgoShape::lab2car_default();
        let p = PlantParams::default();
        let pts: Vec<[f64; 3]> = (0..=30).map(|k| [k as f64, 0.0, 0.0]).collect();
        let r = Reference::from_sketch(&pts, false, 0.0, 5.0);
        let mut s = EgoState {
            v: 3.0,
            ..EgoState::default()
        };
        for k in 0..400 {
            let cmd = control(&r, &s, &shape, 0.1 * k as f64, &p);
            s = step(&s, &shape, cmd, 0.1, &p);
        }
        assert!(s.v < 0.05, "{s:?}");
        assert!(s.x > 26.0 && s.x < 30.0, "{s:?}");
    }
}
