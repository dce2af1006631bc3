//! Planar geometry of the simulation: poses, oriented boxes (vehicle
//! footprints), and the separating-axis overlap test of convex polygons.

/// A planar pose in the map frame: position [m], heading [rad] counter-clockwise from +x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// x [m].
    pub x: f64,
    /// y [m].
    pub y: f64,
    /// Heading [rad].
    pub yaw: f64,
}

/// An oriented rectangle given by its reference point, heading and the
/// extents ahead of / behind / beside the reference point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientedBox {
    /// Reference point and heading.
    pub pose: Pose,
    /// Extent ahead of the reference point [m] (front bumper).
    pub front: f64,
    /// Extent behind the reference point [m] (rear bumper), >= 0.
    pub rear: f64,
    /// Full width [m].
    pub width: f64,
}

impl OrientedBox {
    /// A box centred on its pose (an actor: length and width about its centre).
    pub fn centred(pose: Pose, length: f64, width: f64) -> OrientedBox {
        OrientedBox {
            pose,
            front: 0.5 * length,
            rear: 0.5 * length,
            width,
        }
    }

    /// The four corners, counter-clockwise: front-right, front-left, rear-left, rear-right.
    pub fn corners(&self) -> [[f64; 2]; 4] {
        let (s, c) = self.pose.yaw.sin_cos();
        let h = 0.5 * self.width;
        let at = |d: f64, l: f64| [self.pose.x + d * c - l * s, self.pose.y + d * s + l * c];
        [
            at(self.front, -h),
            at(self.front, h),
            at(-self.rear, h),
            at(-self.rear, -h),
        ]
    }

    /// The point at body offsets (d ahead, l left) of the reference point.
    pub fn body_point(&self, d: f64, l: f64) -> [f64; 2] {
        let (s, c) = self.pose.yaw.sin_cos();
        [self.pose.x + d * c - l * s, self.pose.y + d * s + l * c]
    }

    /// Body coordinates (d ahead, l left) of a map point.
    pub fn to_body(&self, p: [f64; 2]) -> (f64, f64) {
        let (s, c) = self.pose.yaw.sin_cos();
        let dx = p[0] - self.pose.x;
        let dy = p[1] - self.pose.y;
        (dx * c + dy * s, -dx * s + dy * c)
    }
}

/// Whether two convex polygons (vertices in order, either orientation)
/// overlap, by the separating-axis theorem; touching counts as overlap.
pub fn convex_overlap(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    if a.is_empty() || b.is_empty() {
        return false;
    }
    !(has_separating_edge(a, b) || has_separating_edge(b, a))
}

/// Whether an edge normal of `a` separates the two polygons.
fn has_separating_edge(a: &[[f64; 2]], b: &[[f64; 2]]) -> bool {
    let n = a.len();
    for i in 0..n {
        let p = a[i];
        let q = a[(i + 1) % n];
        let axis = [q[1] - p[1], p[0] - q[0]];
        if axis[0] == 0.0 && axis[1] == 0.0 {
            continue;
        }
        let (amin, amax) = project(a, axis);
        let (bmin, bmax) = project(b, axis);
        if amax < bmin || bmax < amin {
            return true;
        }
    }
    false
}

/// The interval of a polygon's projections onto an axis.
fn project(poly: &[[f64; 2]], axis: [f64; 2]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for p in poly {
        let d = p[0] * axis[0] + p[1] * axis[1];
        lo = lo.min(d);
        hi = hi.max(d);
    }
    (lo, hi)
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut r = a % two_pi;
    if r <= -std::f64::consts::PI {
        r += two_pi;
    } else if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_overlap_exactly_when_their_gap_closes() {
        // Two axis-aligned 4 x 2 boxes whose centres are 4 + gap apart.
        let a = OrientedBox::centred(
            Pose {
                x: 0.0,
                y: 0.0,
                yaw: 0.0,
            },
            4.0,
            2.0,
        );
        for (gap, hit) in [(0.01, false), (-0.01, true), (1.0, false), (-3.0, true)] {
            let b = OrientedBox::centred(
                Pose {
                    x: 4.0 + gap,
                    y: 0.0,
                    yaw: 0.0,
                },
                4.0,
                2.0,
            );
            assert_eq!(convex_overlap(&a.corners(), &b.corners()), hit, "gap {gap}");
        }
        // A box rotated by 45 degrees whose corner reaches x = 2 + 0.5 * 2 sqrt(2) - d.
        let r = std::f64::consts::FRAC_PI_4;
        let half_diag = 2f64.sqrt();
        for (d, hit) in [(0.02, true), (-0.02, false)] {
            let c = OrientedBox::centred(
                Pose {
                    x: 2.0 + half_diag - d,
                    y: 0.0,
                    yaw: r,
                },
                2.0,
                2.0,
            );
            assert_eq!(convex_overlap(&a.corners(), &c.corners()), hit, "d {d}");
        }
    }

    #[test]
    fn body_coordinates_invert_body_points() {
        let b = OrientedBox {
            pose: Pose {
                x: 3.0,
                y: -2.0,
                yaw: 0.7,
            },
            front: 3.8,
            rear: 1.0,
            width: 1.9,
        };
        let p = b.body_point(1.25, -0.4);
        let (d, l) = b.to_body(p);
        assert!((d - 1.25).abs() < 1e-12 && (l + 0.4).abs() < 1e-12);
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
    }
}
