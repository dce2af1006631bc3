//! Where the baseline has to reach besides the sketch (DESIGN.md,
//! "Conventions"): back to the ego wherever the sketch starts, and beyond
//! the last waypoint along its end tangent far enough for the front bumper
//! to reach every timed waypoint and for the horizon's reach at the current
//! speed. An ML planner's sketch starts at t = 0.5 s, 10-20 m ahead of the
//! ego at speed; the end of a sketch is where the planner's knowledge ends,
//! not a wall.
//!
//! This module only decides the layout of the extra fit points (pure
//! functions of the merged sketch and the ego); `fit` writes them.

use crate::config::{Params, DEFAULT_EXTENSION_MARGIN, L2C_HORIZON};
use crate::Real;

/// Speed [m/s] below which the last segment of a timed sketch counts as
/// standing still: the sketch asks for a stop at its last waypoint.
pub const L2C_SKETCH_STOP_SPEED: Real = 0.1;

/// The ego as the fit sees it: rear-axle pose, speed and the speed limit
/// that bounds how far the horizon can reach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitAnchor {
    /// Rear axle x [m], map frame.
    pub x: Real,
    /// Rear axle y [m], map frame.
    pub y: Real,
    /// Heading [rad], counter-clockwise from +x.
    pub heading: Real,
    /// Speed [m/s], >= 0.
    pub speed: Real,
    /// Speed limit [m/s], >= 0.
    pub speed_limit: Real,
}

/// How the ego relates to the sketch's polyline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EgoConnection {
    /// The polyline passes within the lateral threshold of the ego; its
    /// closest point lies `progress` metres along the polyline from the
    /// first waypoint.
    OnSketch {
        /// Polyline length from the first waypoint to the closest point [m].
        progress: Real,
    },
    /// The first waypoint lies ahead of the ego (and the sketch leaves it
    /// forwards): the baseline is connected from the ego to it.
    Ahead,
    /// Neither: the sketch starts behind the ego, far beside it, or points
    /// backwards. No baseline through the ego can follow it.
    NotConnected,
}

fn hypot(dx: Real, dy: Real) -> Real {
    libm::sqrt(dx * dx + dy * dy)
}

/// Closest point of segment a-b to q: (parameter u in [0, 1], distance,
/// whether q lies before a, i.e. the unclamped parameter is negative).
fn segment_closest(a: [Real; 2], b: [Real; 2], q: [Real; 2]) -> (Real, Real, bool) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        ((q[0] - a[0]) * dx + (q[1] - a[1]) * dy) / len2
    } else {
        0.0
    };
    let u = if t > 1.0 {
        1.0
    } else if t > 0.0 {
        t
    } else {
        0.0
    };
    let (cx, cy) = (a[0] + u * dx, a[1] + u * dy);
    (u, hypot(q[0] - cx, q[1] - cy), t < 0.0)
}

/// Locates the ego on the merged sketch polyline `pts` (at least one point).
///
/// The first run of consecutive segments that pass within `radius` [m] of
/// the ego is where the ego is (a looping sketch cannot capture it on a
/// later pass); inside that run the closest point wins. A closest point at
/// the very start of the polyline with the ego behind it is the `Ahead`
/// case; so is a first waypoint farther than `radius` that lies ahead of
/// the ego within the cone |lateral| <= longitudinal + radius, provided the
/// sketch leaves it forwards (its first segment within 90 degrees of the
/// ego heading). A closest segment that runs against the ego's heading
/// (more than 90 degrees off) connects nothing.
pub fn locate_ego(pts: &[[Real; 2]], anchor: &FitAnchor, radius: Real) -> EgoConnection {
    let q = [anchor.x, anchor.y];
    let (hx, hy) = (libm::cos(anchor.heading), libm::sin(anchor.heading));
    let first = match pts.first() {
        Some(p) => *p,
        None => return EgoConnection::NotConnected,
    };
    // Longitudinal / lateral offset of the first waypoint in the ego frame.
    let along = (first[0] - q[0]) * hx + (first[1] - q[1]) * hy;
    let beside = -(first[0] - q[0]) * hy + (first[1] - q[1]) * hx;
    let leaves_forwards = match pts.get(1) {
        Some(p) => (p[0] - first[0]) * hx + (p[1] - first[1]) * hy > 0.0,
        None => true,
    };
    let ahead_ok = along >= 0.0 && leaves_forwards && beside.abs() <= along + radius;

    // (progress, distance, clamped at the polyline's start, segment
    // forwards) of the best point of the first run within `radius`.
    let mut best: Option<(Real, Real, bool, bool)> = None;
    let mut walked = 0.0;
    if pts.len() == 1 {
        let d = hypot(first[0] - q[0], first[1] - q[1]);
        if d <= radius {
            best = Some((0.0, d, along > 0.0, true));
        }
    }
    for (i, pair) in pts.windows(2).enumerate() {
        let (a, b) = match (pair.first(), pair.get(1)) {
            (Some(a), Some(b)) => (*a, *b),
            _ => break,
        };
        let len = hypot(b[0] - a[0], b[1] - a[1]);
        let (u, d, before) = segment_closest(a, b, q);
        // A segment running against the ego's heading (more than 90 degrees
        // off) is no place for it: the car cannot reverse onto it.
        let forwards = (b[0] - a[0]) * hx + (b[1] - a[1]) * hy > 0.0;
        if d <= radius {
            let cand = (walked + u * len, d, i == 0 && before, forwards);
            best = match best {
                Some(bst) if bst.1 <= d => Some(bst),
                _ => Some(cand),
            };
        } else if best.is_some() {
            break; // the first run has ended
        }
        walked += len;
    }
    match best {
        Some((_, _, false, false)) => EgoConnection::NotConnected,
        Some((progress, _, false, true)) => EgoConnection::OnSketch { progress },
        // Before the start, or nowhere near the polyline.
        _ if ahead_ok => EgoConnection::Ahead,
        // Before the first segment but not ahead along the heading: the
        // first waypoint lies beside the ego (within `radius`), the first
        // segment leaving forwards: the ego is at the sketch's start, which
        // the extension behind the first waypoint covers.
        Some((_, _, true, _)) if leaves_forwards => EgoConnection::OnSketch { progress: 0.0 },
        _ => EgoConnection::NotConnected,
    }
}

/// Point at parameter u in [0, 1] of the cubic Hermite curve from `a` with
/// tangent `ta` to `b` with tangent `tb` (tangents in metres per unit u).
pub fn hermite(a: [Real; 2], ta: [Real; 2], b: [Real; 2], tb: [Real; 2], u: Real) -> [Real; 2] {
    let u2 = u * u;
    let u3 = u2 * u;
    let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
    let h10 = u3 - 2.0 * u2 + u;
    let h01 = -2.0 * u3 + 3.0 * u2;
    let h11 = u3 - u2;
    [
        h00 * a[0] + h10 * ta[0] + h01 * b[0] + h11 * tb[0],
        h00 * a[1] + h10 * ta[1] + h01 * b[1] + h11 * tb[1],
    ]
}

/// Longest distance [m] the ego can cover within `horizon` [s] from speed
/// `v0`, accelerating at `accel_max` until `v_top` (no faster than
/// max(v0, v_top)).
pub fn horizon_reach(v0: Real, accel_max: Real, v_top: Real, horizon: Real) -> Real {
    let top = if v_top > v0 { v_top } else { v0 };
    if !(accel_max > 0.0) || top <= v0 {
        return v0 * horizon;
    }
    let t_acc = (top - v0) / accel_max;
    if t_acc >= horizon {
        v0 * horizon + 0.5 * accel_max * horizon * horizon
    } else {
        v0 * t_acc + 0.5 * accel_max * t_acc * t_acc + top * (horizon - t_acc)
    }
}

/// Whether the sketch asks for a stop at its last waypoint: a timed sketch
/// whose last segment is slower than `L2C_SKETCH_STOP_SPEED`, or any path
/// when `stop_at_path_end` is set.
pub fn sketch_ends_in_stop(sketch: &crate::sketch::Sketch, stop_at_path_end: bool) -> bool {
    let pts = sketch.valid_points();
    if sketch.has_timestamps != 1 {
        return stop_at_path_end;
    }
    match (
        pts.len().checked_sub(2).and_then(|i| pts.get(i)),
        pts.last(),
    ) {
        (Some(a), Some(b)) if b.t > a.t => {
            hypot(b.x - a.x, b.y - a.y) / (b.t - a.t) < L2C_SKETCH_STOP_SPEED
        }
        _ => false,
    }
}

/// Length [m] of the continuation beyond the last waypoint. A sketch that
/// asks for a stop gets 1 m (the domain's end bounds the rear axle, the
/// model's reference point, which a timed sketch's waypoints describe: the
/// rear axle stops at the last waypoint). Otherwise at least the front
/// bumper's length + 1 m (tracking may put the rear axle on the last
/// waypoint), and the horizon's reach from the ego plus the front bumper
/// and 1 m, less the polyline length `ahead_of_ego` [m] from the ego to the
/// last waypoint.
pub fn end_extension(params: &Params, anchor: &FitAnchor, ahead_of_ego: Real, stops: bool) -> Real {
    let bumper = params.vehicle.front_length + DEFAULT_EXTENSION_MARGIN;
    if stops {
        return DEFAULT_EXTENSION_MARGIN;
    }
    let horizon = params.maneuver.dt * L2C_HORIZON as Real;
    let reach = horizon_reach(
        anchor.speed,
        params.mpc.accel_max,
        anchor.speed_limit,
        horizon,
    );
    let needed = reach + bumper - ahead_of_ego;
    if needed > bumper {
        needed
    } else {
        bumper
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn anchor(x: Real, y: Real, heading: Real) -> FitAnchor {
        FitAnchor {
            x,
            y,
            heading,
            speed: 10.0,
            speed_limit: 10.0,
        }
    }

    #[test]
    fn a_sketch_through_the_ego_is_located_by_its_closest_point() {
        let pts = [[-10.0, 0.0], [0.0, 1.0], [10.0, 1.0]];
        // Ego at (2, 0): closest point (2, 1) on the second segment, 1 m away;
        // progress = |(-10,0)-(0,1)| + 2.
        let c = locate_ego(&pts, &anchor(2.0, 0.0, 0.0), 4.0);
        let expect = libm::sqrt(101.0) + 2.0;
        match c {
            EgoConnection::OnSketch { progress } => assert!((progress - expect).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_sketch_ahead_is_connected_and_one_behind_or_backwards_is_not() {
        let ahead = [[15.0, 0.5], [20.0, 0.5]];
        assert_eq!(
            locate_ego(&ahead, &anchor(0.0, 0.0, 0.0), 4.0),
            EgoConnection::Ahead
        );
        // The same sketch pointing back at the ego.
        let backwards = [[15.0, 0.5], [10.0, 0.5]];
        assert_eq!(
            locate_ego(&backwards, &anchor(0.0, 0.0, 0.0), 4.0),
            EgoConnection::NotConnected
        );
        // Entirely behind the ego, 20 m back.
        let behind = [[-30.0, 0.0], [-20.0, 0.0]];
        assert_eq!(
            locate_ego(&behind, &anchor(0.0, 0.0, 0.0), 4.0),
            EgoConnection::NotConnected
        );
        // Far beside the ego (10 m left, 1 m ahead): outside the cone.
        let beside = [[1.0, 10.0], [11.0, 10.0]];
        assert_eq!(
            locate_ego(&beside, &anchor(0.0, 0.0, 0.0), 4.0),
            EgoConnection::NotConnected
        );
    }

    #[test]
    fn a_first_waypoint_beside_the_ego_is_its_start() {
        // The ego heading slightly right, the sketch starting 0.53 m to its
        // left: before the first segment, not ahead along the heading.
        let pts = [[0.0, 0.53], [5.0, 0.7]];
        assert_eq!(
            locate_ego(&pts, &anchor(0.0, 0.0, -0.13), 4.0),
            EgoConnection::OnSketch { progress: 0.0 }
        );
    }

    #[test]
    fn the_first_pass_of_a_loop_is_where_the_ego_is() {
        // Out along y = 0, back along y = 0.5 (closer to an ego at y = 0.4).
        let pts = [[-5.0, 0.0], [20.0, 0.0], [20.0, 0.5], [-5.0, 0.5]];
        match locate_ego(&pts, &anchor(0.0, 0.4, 0.0), 4.0) {
            EgoConnection::OnSketch { progress } => assert!((progress - 5.0).abs() < 1e-12),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn hermite_meets_its_ends_and_tangents() {
        let (a, b) = ([0.0, 0.0], [10.0, 3.0]);
        let (ta, tb) = ([10.0, 0.0], [8.0, 6.0]);
        assert_eq!(hermite(a, ta, b, tb, 0.0), a);
        let e = hermite(a, ta, b, tb, 1.0);
        assert!((e[0] - b[0]).abs() < 1e-12 && (e[1] - b[1]).abs() < 1e-12);
        // Tangent by a central difference at u = 0.5 against the analytic
        // derivative 6u^2-6u (a-b)... at u = 1/2: -1.5 (a - b) - 0.25 ta - 0.25 tb.
        let h = 1e-6;
        let (p, m) = (
            hermite(a, ta, b, tb, 0.5 + h),
            hermite(a, ta, b, tb, 0.5 - h),
        );
        let d = [(p[0] - m[0]) / (2.0 * h), (p[1] - m[1]) / (2.0 * h)];
        let expect = [1.5 * 10.0 - 0.25 * 18.0, 1.5 * 3.0 - 0.25 * 6.0];
        assert!((d[0] - expect[0]).abs() < 1e-6 && (d[1] - expect[1]).abs() < 1e-6);
    }

    #[test]
    fn reach_follows_constant_acceleration_then_cruise() {
        // 10 -> 20 m/s at 2 m/s^2 takes 5 s (75 m), then 3 s at 20 m/s (60 m).
        assert!((horizon_reach(10.0, 2.0, 20.0, 8.0) - 135.0).abs() < 1e-12);
        // Already above the limit: cruise.
        assert!((horizon_reach(30.0, 2.0, 20.0, 8.0) - 240.0).abs() < 1e-12);
        // Limit out of reach: pure acceleration, 0 + 0.5 * 3 * 64.
        assert!((horizon_reach(0.0, 3.0, 50.0, 8.0) - 96.0).abs() < 1e-12);
    }
}
