//! The supplement's metrics ("Metrics"), computed from a run's trace of ego
//! states against the replayed actors and the drivable map.
//!
//! The supplement does not define an "instance"; here an instance is one
//! unbroken run of violating samples. A collision counts once per actor,
//! and is a front collision (Coll) when the first contact lies on the ego's
//! front half (the centroid of the footprints' intersection at the first
//! overlapping sample lies ahead of the ego's geometric centre); rear
//! contacts are not counted, as in the paper (its footnote: replayed,
//! non-reactive actors make them misleading).

use crate::geometry::{convex_overlap, OrientedBox};
use crate::results::Metrics;
use crate::world::{EgoShape, EgoState, Grid, Scenario};

/// One sample of a run: time, state, and the longitudinal acceleration
/// over the step that ended at it [m/s^2].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSample {
    /// Scenario time [s].
    pub t: f64,
    /// Ego state.
    pub ego: EgoState,
    /// Longitudinal acceleration [m/s^2] (dv/dt over the last step).
    pub accel: f64,
}

/// The supplement's acceleration threshold [m/s^2] at speed v [m/s]:
/// decelerating, 2.5 below 10 m/s and 1.5 above 20 m/s; accelerating, 2.0
/// below 10 m/s and 1.0 above 15 m/s; linear in between.
pub fn accel_threshold(v: f64, decelerating: bool) -> f64 {
    let lerp = |v0: f64, v1: f64, a0: f64, a1: f64| {
        let f = ((v - v0) / (v1 - v0)).clamp(0.0, 1.0);
        a0 + f * (a1 - a0)
    };
    if decelerating {
        lerp(10.0, 20.0, 2.5, 1.5)
    } else {
        lerp(10.0, 15.0, 2.0, 1.0)
    }
}

/// Whether a sample violates the acceleration threshold at its speed.
pub fn accel_violation(v: f64, accel: f64) -> bool {
    accel.abs() > accel_threshold(v, accel < 0.0)
}

/// Number of unbroken runs of `true`.
pub fn count_runs(flags: impl IntoIterator<Item = bool>) -> u32 {
    let mut runs = 0;
    let mut inside = false;
    for f in flags {
        if f && !inside {
            runs += 1;
        }
        inside = f;
    }
    runs
}

/// Points on the footprint's boundary: the corners and points every <= `step` metres along its edges.
pub fn footprint_boundary(fp: &OrientedBox, step: f64) -> Vec<[f64; 2]> {
    let c = fp.corners();
    let mut out = Vec::new();
    for i in 0..4 {
        let a = c[i];
        let b = c[(i + 1) % 4];
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let n = (len / step).ceil().max(1.0) as usize;
        for k in 0..n {
            let f = k as f64 / n as f64;
            out.push([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
        }
    }
    out
}

/// Whether any footprint point lies outside the drivable area.
pub fn is_off_road(fp: &OrientedBox, map: &Grid) -> bool {
    footprint_boundary(fp, 0.5 * map.resolution)
        .iter()
        .any(|p| !map.is_drivable(p[0], p[1]))
}

/// The intersection of two convex polygons (counter-clockwise `clip`), by
/// Sutherland-Hodgman clipping of `subject` against each edge of `clip`.
pub fn convex_intersection(subject: &[[f64; 2]], clip: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = subject.to_vec();
    let n = clip.len();
    for i in 0..n {
        if out.is_empty() {
            break;
        }
        let a = clip[i];
        let b = clip[(i + 1) % n];
        let side = |p: [f64; 2]| (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let p = input[j];
            let q = input[(j + 1) % input.len()];
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                let f = sp / (sp - sq);
                out.push([p[0] + f * (q[0] - p[0]), p[1] + f * (q[1] - p[1])]);
            }
        }
    }
    out
}

/// Where on the ego's body the contact with `other` lies: the body offset
/// ahead of the rear axle [m] of the intersection's centroid (vertex mean),
/// or None when they do not overlap.
pub fn contact_offset(ego: &OrientedBox, other: &[[f64; 2]]) -> Option<f64> {
    let ego_poly = ego.corners();
    if !convex_overlap(&ego_poly, other) {
        return None;
    }
    // `corners()` is counter-clockwise; orient `other` the same way.
    let mut o = other.to_vec();
    let area2: f64 = (0..o.len())
        .map(|i| {
            let (p, q) = (o[i], o[(i + 1) % o.len()]);
            p[0] * q[1] - q[0] * p[1]
        })
        .sum();
    if area2 < 0.0 {
        o.reverse();
    }
    let region = convex_intersection(&o, &ego_poly);
    let pts = if region.is_empty() { o } else { region };
    let k = pts.len() as f64;
    let cx = pts.iter().map(|p| p[0]).sum::<f64>() / k;
    let cy = pts.iter().map(|p| p[1]).sum::<f64>() / k;
    Some(ego.to_body([cx, cy]).0)
}

/// Front collisions: per actor, the first sample at which its footprint
/// overlaps the ego's; counted when that contact lies on the front half.
pub fn front_collisions(trace: &[TraceSample], shape: &EgoShape, scenario: &Scenario) -> u32 {
    let centre = 0.5 * (shape.front - shape.rear);
    let mut count = 0;
    for actor in &scenario.actors {
        for s in trace {
            let Some(fp) = actor.footprint_at(s.t) else {
                continue;
            };
            let ego = shape.footprint(&s.ego);
            if let Some(d) = contact_offset(&ego, &fp.corners()) {
                if d >= centre {
                    count += 1;
                }
                break;
            }
        }
    }
    count
}

/// Distance travelled [m]: the length of the rear axle's polyline.
pub fn distance(trace: &[TraceSample]) -> f64 {
    trace
        .windows(2)
        .map(|w| ((w[1].ego.x - w[0].ego.x).powi(2) + (w[1].ego.y - w[0].ego.y).powi(2)).sqrt())
        .sum()
}

/// All metrics of a run.
pub fn evaluate(trace: &[TraceSample], scenario: &Scenario) -> Metrics {
    let shape = &scenario.ego_shape;
    Metrics {
        collisions: front_collisions(trace, shape, scenario),
        off_road: count_runs(
            trace
                .iter()
                .map(|s| is_off_road(&shape.footprint(&s.ego), &scenario.map)),
        ),
        accel: count_runs(trace.iter().map(|s| accel_violation(s.ego.v, s.accel))),
        distance: distance(trace),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{Actor, ActorClass, ActorState, Family};

    fn sample(t: f64, x: f64, y: f64, v: f64, accel: f64) -> TraceSample {
        TraceSample {
            t,
            ego: EgoState {
                x,
                y,
                v,
                ..EgoState::default()
            },
            accel,
        }
    }

    fn scenario(map: Grid, actors: Vec<Actor>) -> Scenario {
        Scenario {
            name: "hand-built".into(),
            family: Family::LaneFollow,
            map,
            route: vec![[0.0, 0.0], [100.0, 0.0]],
            speed_limit: 10.0,
            ego_log: vec![],
            ego_shape: EgoShape {
                front: 3.8,
                rear: 1.0,
                width: 2.0,
                wheelbase: 2.8,
            },
            goal: None,
            actors,
            duration: 3.0,
        }
    }

    fn parked(id: u32, x: f64, y: f64) -> Actor {
        Actor {
            id,
            class: ActorClass::Vehicle,
            length: 4.0,
            width: 2.0,
            t_start: 0.0,
            track: vec![
                ActorState {
                    x,
                    y,
                    yaw: 0.0,
                    v: 0.0
                };
                40
            ],
        }
    }

    #[test]
    fn thresholds_just_under_and_over_at_5_15_25_mps() {
        // Deceleration: 2.5 at 5 m/s, 2.0 at 15 m/s (midway 10..20), 1.5 at 25 m/s.
        // Acceleration: 2.0 at 5 m/s, 1.0 at 15 and 25 m/s.
        for (v, dec, acc) in [(5.0, 2.5, 2.0), (15.0, 2.0, 1.0), (25.0, 1.5, 1.0)] {
            assert!(!accel_violation(v, -(dec - 0.01)), "v {v}");
            assert!(accel_violation(v, -(dec + 0.01)), "v {v}");
            assert!(!accel_violation(v, acc - 0.01), "v {v}");
            assert!(accel_violation(v, acc + 0.01), "v {v}");
        }
        // Linear in between: accelerating at 12.5 m/s the threshold is 1.5.
        assert!((accel_threshold(12.5, false) - 1.5).abs() < 1e-12);
        // Two separate violations in a trace are two instances.
        let trace: Vec<TraceSample> = [0.0, -3.0, -3.0, 0.0, 2.5, 0.0]
            .iter()
            .enumerate()
            .map(|(k, &a)| sample(0.1 * k as f64, 0.0, 0.0, 5.0, a))
            .collect();
        let m = evaluate(&trace, &scenario(full_map(), vec![]));
        assert_eq!(m.accel, 2);
    }

    fn full_map() -> Grid {
        let mut g = Grid::new(1000, 100, 0.1, -10.0, -5.0);
        g.fill_where(1, |_, _| true);
        g
    }

    #[test]
    fn collision_ahead_counts_and_rear_contact_does_not() {
        // Ego rear axle at x; its front bumper at x + 3.8. A car centred at 7
        // (rear at 5): the ego at x = 1.3 touches it with its front.
        let trace: Vec<TraceSample> = (0..20)
            .map(|k| sample(0.1 * k as f64, 0.1 * k as f64, 0.0, 1.0, 0.0))
            .collect();
        let front = scenario(full_map(), vec![parked(1, 7.0, 0.0)]);
        assert_eq!(front_collisions(&trace, &front.ego_shape, &front), 1);
        // Stays in contact for many samples: still one collision.
        let long: Vec<TraceSample> = (0..30)
            .map(|k| sample(0.1 * k as f64, 1.5 + 0.01 * k as f64, 0.0, 0.1, 0.0))
            .collect();
        assert_eq!(front_collisions(&long, &front.ego_shape, &front), 1);
        // A car overlapping the ego's rear bumper (rear at -1): not a front collision.
        let rear = scenario(full_map(), vec![parked(2, -2.5, 0.0)]);
        let still: Vec<TraceSample> = (0..5)
            .map(|k| sample(0.1 * k as f64, 0.0, 0.0, 0.0, 0.0))
            .collect();
        assert_eq!(front_collisions(&still, &rear.ego_shape, &rear), 0);
        // A car 0.1 m beside the ego: no contact at all.
        let beside = scenario(full_map(), vec![parked(3, 1.4, 2.1)]);
        assert_eq!(front_collisions(&still, &beside.ego_shape, &beside), 0);
        // Two different actors hit: two collisions.
        let two = scenario(full_map(), vec![parked(1, 7.0, 0.0), parked(4, 7.0, 1.5)]);
        assert_eq!(front_collisions(&trace, &two.ego_shape, &two), 2);
    }

    #[test]
    fn two_off_road_episodes_are_two_instances() {
        // Road |y| <= 2; ego 2 m wide: off-road when |y| > 1 (cells 0.1 m).
        let mut g = Grid::new(1000, 100, 0.1, -10.0, -5.0);
        g.fill_where(1, |_, y| y.abs() <= 2.0);
        let ys = [0.0, 0.5, 1.2, 1.3, 0.5, 0.0, -1.2, -0.2];
        let trace: Vec<TraceSample> = ys
            .iter()
            .enumerate()
            .map(|(k, &y)| sample(0.1 * k as f64, k as f64, y, 10.0, 0.0))
            .collect();
        let m = evaluate(&trace, &scenario(g, vec![]));
        assert_eq!(m.off_road, 2);
        assert!(
            (m.distance
                - (0..7)
                    .map(|k| (1.0 + (ys[k + 1] - ys[k]) * (ys[k + 1] - ys[k])).sqrt())
                    .sum::<f64>())
            .abs()
                < 1e-12
        );
    }

    #[test]
    fn intersection_of_two_squares_is_their_overlap() {
        let a = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        let b = [[1.0, 1.0], [3.0, 1.0], [3.0, 3.0], [1.0, 3.0]];
        let r = convex_intersection(&a, &b);
        let area2: f64 = (0..r.len())
            .map(|i| r[i][0] * r[(i + 1) % r.len()][1] - r[(i + 1) % r.len()][0] * r[i][1])
            .sum();
        assert!((0.5 * area2 - 1.0).abs() < 1e-12, "{r:?}");
    }
}
