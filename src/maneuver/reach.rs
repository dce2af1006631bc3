//! How far the ego can and must travel from its current state (DESIGN.md,
//! "Conventions": never impose an upper bound the ego cannot meet from its
//! current state within its braking limits). For each grid time t_k the
//! shortest distance the ego can cover (the hardest stop its jerk and
//! acceleration limits allow, ending at v = a = 0) and the longest (full
//! acceleration up to the larger of its speed and the speed limit).
//!
//! Both profiles are integrated in continuous time, exactly for piecewise
//! constant jerk on `SUBSTEPS` substeps per grid step: the MPC, whose jerk
//! is constant over a whole grid step, cannot stop sooner nor go farther,
//! so a bound outside these profiles is one the MPC cannot meet.

use crate::config::{MpcParams, L2C_TIME_POINTS};
use crate::Real;

/// Substeps per grid step of the reach integration.
const SUBSTEPS: usize = 8;

/// `v` limited to [lo, hi] (lo for NaN); no panic for any input, unlike `f64::clamp`.
fn clip(v: Real, lo: Real, hi: Real) -> Real {
    if v > hi {
        hi
    } else if v >= lo {
        v
    } else {
        lo
    }
}

/// Longitudinal state (distance travelled [m], speed [m/s], acceleration [m/s^2]).
#[derive(Clone, Copy)]
struct Chain {
    d: Real,
    v: Real,
    a: Real,
}

impl Chain {
    /// Exact step of length h under constant jerk j.
    fn step(self, j: Real, h: Real) -> Chain {
        Chain {
            d: self.d + self.v * h + 0.5 * self.a * h * h + j * h * h * h / 6.0,
            v: self.v + self.a * h + 0.5 * j * h * h,
            a: self.a + j * h,
        }
    }
}

/// Shortest distance travelled by each t_k = k dt: brake with the jerk
/// limit down to `accel_min`, releasing (jerk_max) in time so that the
/// speed reaches 0 with a = 0 (v >= a^2 / (2 jerk_max) while braking).
pub fn braking_distance(
    v0: Real,
    a0: Real,
    mpc: &MpcParams,
    dt: Real,
    out: &mut [Real; L2C_TIME_POINTS],
) {
    let h = dt / SUBSTEPS as Real;
    let (a_min, j_min, j_max) = (mpc.accel_min, mpc.jerk_min, mpc.jerk_max);
    let mut c = Chain {
        d: 0.0,
        v: v0,
        a: clip(a0, a_min, mpc.accel_max),
    };
    let mut stopped = !(v0 > 0.0);
    for (k, slot) in out.iter_mut().enumerate() {
        if k > 0 {
            for _ in 0..SUBSTEPS {
                if stopped {
                    break;
                }
                // Room left to release the brake before v reaches 0.
                let release_room = c.v - c.a * c.a / (2.0 * j_max);
                let j = if c.a < 0.0 && release_room <= 0.0 {
                    // Release: a towards 0, never past it.
                    j_max.min(-c.a / h)
                } else {
                    // Brake: a towards a_min, never past it.
                    j_min.max((a_min - c.a) / h)
                };
                let next = c.step(j, h);
                if next.v <= 0.0 {
                    // Standstill inside the substep: the distance to it is at
                    // most this substep's (v > 0 before it).
                    c.d = c.d.max(next.d.min(c.d + c.v * h));
                    c.v = 0.0;
                    c.a = 0.0;
                    stopped = true;
                } else {
                    c = next;
                }
            }
        }
        *slot = c.d;
    }
}

/// Longest distance travelled by each t_k: full acceleration (jerk-limited
/// up to `accel_max`) until the speed reaches `v_top` = max(v0, speed
/// limit), then that speed.
pub fn accelerating_distance(
    v0: Real,
    a0: Real,
    speed_limit: Real,
    mpc: &MpcParams,
    dt: Real,
    out: &mut [Real; L2C_TIME_POINTS],
) {
    let h = dt / SUBSTEPS as Real;
    let top = if speed_limit > v0 { speed_limit } else { v0 };
    let mut c = Chain {
        d: 0.0,
        v: v0,
        a: clip(a0, mpc.accel_min, mpc.accel_max),
    };
    for (k, slot) in out.iter_mut().enumerate() {
        if k > 0 {
            for _ in 0..SUBSTEPS {
                if c.v >= top {
                    // Cruise at the top speed (optimistic: no release phase).
                    c.d += c.v * h;
                    c.a = 0.0;
                    continue;
                }
                let j = mpc.jerk_max.min((mpc.accel_max - c.a) / h);
                let next = c.step(j, h);
                c = if next.v > top {
                    Chain {
                        d: c.d + top * h,
                        v: top,
                        a: 0.0,
                    }
                } else {
                    next
                };
                if c.v < 0.0 {
                    c.v = 0.0;
                }
            }
        }
        *slot = c.d;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Params;

    #[test]
    fn braking_from_rest_at_zero_acceleration_stays_put() {
        let p = Params::default();
        let mut d = [1.0; L2C_TIME_POINTS];
        braking_distance(0.0, 0.0, &p.mpc, 0.2, &mut d);
        assert!(d.iter().all(|&x| x == 0.0));
    }

    #[test]
    fn braking_distance_brackets_the_hand_computed_stop() {
        // 20 m/s, a0 = 0, jerk -6 down to -6 m/s^2 (1 s, 20 - 1 = 19 m, v = 17 m/s),
        // release at jerk +4 needs v >= a^2 / 8 = 4.5 m/s: brake at -6 until
        // v = 4.5 (12.5 / 6 s, covering (17^2 - 4.5^2) / 12 = 22.396 m),
        // then release over 1.5 s (4.5 * 1.5 - 6 * 1.5^2 / 2 + 4 * 1.5^3 / 6
        // = 2.25 m). Total 43.646 m.
        let p = Params::default();
        let mut d = [0.0; L2C_TIME_POINTS];
        braking_distance(20.0, 0.0, &p.mpc, 0.2, &mut d);
        let total = 19.0 + (17.0 * 17.0 - 4.5 * 4.5) / 12.0 + 2.25;
        let last = d[L2C_TIME_POINTS - 1];
        // The substep discretisation decides the release a little early or
        // late: within 0.2 m of the continuous optimum.
        assert!((last - total).abs() < 0.2, "{last} vs {total}");
        // Monotone, and the first second is the jerk ramp: 20 t - t^3.
        assert!(d.windows(2).all(|w| w[1] >= w[0]));
        assert!((d[5] - (20.0 - 1.0)).abs() < 1e-9, "{}", d[5]);
    }

    #[test]
    fn acceleration_reaches_the_limit_then_cruises() {
        // From 10 m/s at a0 = 3 (no ramp), limit 16: 2 s at 3 m/s^2 (26 m),
        // then 16 m/s.
        let p = Params::default();
        let mut d = [0.0; L2C_TIME_POINTS];
        accelerating_distance(10.0, 3.0, 16.0, &p.mpc, 0.2, &mut d);
        assert!((d[10] - 26.0).abs() < 1e-9, "{}", d[10]);
        assert!((d[20] - (26.0 + 32.0)).abs() < 1e-9, "{}", d[20]);
    }
}
