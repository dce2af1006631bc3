//! The experimental planner's trajectory sketch tau = {(x_k, y_k[, t_k])} (Sec. II).

use crate::config::L2C_MAX_WAYPOINTS;
use crate::Real;

/// One sketch waypoint in the map frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Waypoint {
    /// x position [m], map frame.
    pub x: Real,
    /// y position [m], map frame.
    pub y: Real,
    /// Timestamp [s], relative to the planning instant; ignored unless the
    /// sketch's `has_timestamps` is 1.
    pub t: Real,
}

/// A path or trajectory sketch. The caller fills `points[0..count]`; entries
/// past `count` are ignored.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sketch {
    /// Number of valid waypoints, 1..=`L2C_MAX_WAYPOINTS`.
    pub count: u32,
    /// 1 when `points[k].t` are timestamps (a trajectory, strictly
    /// increasing), 0 for a path. Any other value is `L2C_ERR_INVALID_ARGUMENT`.
    pub has_timestamps: u32,
    /// Waypoints, ordered along the sketch.
    pub points: [Waypoint; L2C_MAX_WAYPOINTS],
}

impl Default for Sketch {
    fn default() -> Self {
        Sketch {
            count: 0,
            has_timestamps: 0,
            points: [Waypoint::default(); L2C_MAX_WAYPOINTS],
        }
    }
}

impl Sketch {
    /// Builds a sketch from a slice of waypoints. Returns `None` when the
    /// slice is longer than `L2C_MAX_WAYPOINTS`.
    pub fn from_points(points: &[Waypoint], has_timestamps: bool) -> Option<Sketch> {
        if points.len() > L2C_MAX_WAYPOINTS {
            return None;
        }
        let mut sketch = Sketch {
            count: points.len() as u32,
            has_timestamps: u32::from(has_timestamps),
            ..Sketch::default()
        };
        for (dst, src) in sketch.points.iter_mut().zip(points) {
            *dst = *src;
        }
        Some(sketch)
    }

    /// The valid waypoints, or an empty slice when `count` exceeds the capacity.
    pub fn valid_points(&self) -> &[Waypoint] {
        self.points.get(..self.count as usize).unwrap_or(&[])
    }
}
