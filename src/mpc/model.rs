//! The MPC's vehicle model: a kinematic bicycle in the baseline's Frenet
//! frame (Sec. IV; DESIGN.md, "Model").
//!
//! State x = [s, n, omega, v, a, beta]: arc length along the baseline [m],
//! lateral offset [m] (> 0 left), heading relative to the baseline tangent
//! [rad], speed [m/s], acceleration [m/s^2], steering angle [rad]. The
//! reference point is the rear axle. Control u = [jerk [m/s^3],
//! steer rate [rad/s]]. The continuous dynamics are
//!
//! ```text
//! ds/dt     = v cos(omega) / (1 - kappa(s) n)
//! dn/dt     = v sin(omega)
//! domega/dt = v tan(beta) / L - kappa(s) ds/dt
//! dv/dt     = a
//! da/dt     = jerk
//! dbeta/dt  = steer rate
//! ```
//!
//! with L the wheelbase. Guard: the factor 1 - kappa n is replaced by
//! max(1 - kappa n, `MIN_FRENET_FACTOR` = 0.1), so ds/dt stays finite when
//! the ego reaches the baseline's centre of curvature; in the clamped region
//! the factor is constant, so its derivatives are zero there. The MPC keeps
//! 1 - kappa n >= 0.1 as a constraint (DESIGN.md), so feasible plans never
//! see the clamp.
//!
//! Discretisation: zero-order hold on u over a step dt, classical RK4. The
//! Jacobians A = dx_next/dx and B = dx_next/du returned by
//! [`FrenetBicycle::step_with_jacobians`] are the exact derivatives of that
//! RK4 map (chain rule through the four stages), not a linearisation of the
//! continuous model. Because kappa(s) is only C1 (the quartic baseline's
//! kappa'' jumps at its knots), one RK4 step per 0.2 s grid interval is
//! only accurate to about 1e-2 m over 8 s on curvy baselines;
//! [`FrenetBicycle::step_substeps_with_jacobians`] composes several RK4
//! substeps (4 keep the drift below 1e-3 m) with the same exact Jacobians.
//!
//! Matrices are plain row-major arrays: `Mat6[i][j]` = d(row quantity i) /
//! d(column quantity j).

use crate::config::VehicleParams;
use crate::mpc::curvature::CurvatureTable;
use crate::spline::Baseline;
use crate::Real;

/// Number of states (`nx`).
///
/// cbindgen:ignore
pub const L2C_MPC_STATES: usize = 6;
/// Number of controls (`nu`).
///
/// cbindgen:ignore
pub const L2C_MPC_CONTROLS: usize = 2;

/// Index of s (arc length [m]) in the state.
///
/// cbindgen:ignore
pub const IDX_S: usize = 0;
/// Index of n (lateral offset [m], > 0 left) in the state.
///
/// cbindgen:ignore
pub const IDX_N: usize = 1;
/// Index of omega (heading relative to the baseline [rad]) in the state.
///
/// cbindgen:ignore
pub const IDX_OMEGA: usize = 2;
/// Index of v (speed [m/s]) in the state.
///
/// cbindgen:ignore
pub const IDX_V: usize = 3;
/// Index of a (acceleration [m/s^2]) in the state.
///
/// cbindgen:ignore
pub const IDX_A: usize = 4;
/// Index of beta (steering angle [rad]) in the state.
///
/// cbindgen:ignore
pub const IDX_BETA: usize = 5;
/// Index of the jerk [m/s^3] in the control.
///
/// cbindgen:ignore
pub const IDX_JERK: usize = 0;
/// Index of the steer rate [rad/s] in the control.
///
/// cbindgen:ignore
pub const IDX_STEER_RATE: usize = 1;

/// Lower guard of the Frenet factor 1 - kappa n (DESIGN.md: keep
/// 1 - kappa n >= 0.1).
///
/// cbindgen:ignore
pub const MIN_FRENET_FACTOR: Real = 0.1;

/// A state [s, n, omega, v, a, beta] or its time derivative.
pub type State = [Real; L2C_MPC_STATES];
/// A control [jerk, steer rate].
pub type Control = [Real; L2C_MPC_CONTROLS];
/// An `nx x nx` matrix, row-major (e.g. df/dx, A).
pub type MatXX = [[Real; L2C_MPC_STATES]; L2C_MPC_STATES];
/// An `nx x nu` matrix, row-major (e.g. df/du, B).
pub type MatXU = [[Real; L2C_MPC_CONTROLS]; L2C_MPC_STATES];

/// The `nx x nx` identity.
const IDENTITY: MatXX = {
    let mut m = [[0.0; L2C_MPC_STATES]; L2C_MPC_STATES];
    let mut i = 0;
    while i < L2C_MPC_STATES {
        m[i][i] = 1.0;
        i += 1;
    }
    m
};

/// df/du of the model: constant, jerk drives a and steer rate drives beta.
const FU: MatXU = {
    let mut m = [[0.0; L2C_MPC_CONTROLS]; L2C_MPC_STATES];
    m[IDX_A][IDX_JERK] = 1.0;
    m[IDX_BETA][IDX_STEER_RATE] = 1.0;
    m
};

/// The Frenet kinematic bicycle of Sec. IV with its wheelbase.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrenetBicycle {
    /// Wheelbase L [m] (`VehicleParams::wheelbase`, validated in [0.1, 10]).
    pub wheelbase: Real,
}

/// x + c y, element-wise.
fn axpy(x: &State, c: Real, y: &State) -> State {
    let mut out = *x;
    for i in 0..L2C_MPC_STATES {
        out[i] += c * y[i];
    }
    out
}

/// I + c M.
fn identity_plus(c: Real, m: &MatXX) -> MatXX {
    let mut out = IDENTITY;
    for i in 0..L2C_MPC_STATES {
        for j in 0..L2C_MPC_STATES {
            out[i][j] += c * m[i][j];
        }
    }
    out
}

/// P Q for `nx x nx` matrices.
fn mul_xx(p: &MatXX, q: &MatXX) -> MatXX {
    let mut out = [[0.0; L2C_MPC_STATES]; L2C_MPC_STATES];
    for i in 0..L2C_MPC_STATES {
        for k in 0..L2C_MPC_STATES {
            let pik = p[i][k];
            for j in 0..L2C_MPC_STATES {
                out[i][j] += pik * q[k][j];
            }
        }
    }
    out
}

/// c P Q + R with P `nx x nx`, Q and R `nx x nu`.
fn mul_xu_add(c: Real, p: &MatXX, q: &MatXU, r: &MatXU) -> MatXU {
    let mut out = *r;
    for i in 0..L2C_MPC_STATES {
        for k in 0..L2C_MPC_STATES {
            let pik = c * p[i][k];
            for j in 0..L2C_MPC_CONTROLS {
                out[i][j] += pik * q[k][j];
            }
        }
    }
    out
}

impl FrenetBicycle {
    /// The model of the vehicle `vehicle` (its wheelbase).
    pub fn new(vehicle: &VehicleParams) -> FrenetBicycle {
        FrenetBicycle {
            wheelbase: vehicle.wheelbase,
        }
    }

    /// The continuous dynamics dx/dt = f(x, u) (module doc), with kappa(s)
    /// from `table`.
    pub fn f(&self, x: &State, u: &Control, table: &CurvatureTable) -> State {
        self.eval(x, u, table, false).0
    }

    /// The continuous Jacobians (df/dx `nx x nx`, df/du `nx x nu`) at (x, u),
    /// analytic; dkappa/ds is the table's exact derivative. Where the
    /// Frenet factor is clamped (1 - kappa n < 0.1) it contributes no
    /// derivative.
    pub fn jacobians(&self, x: &State, u: &Control, table: &CurvatureTable) -> (MatXX, MatXU) {
        let (_, fx) = self.eval(x, u, table, true);
        (fx, FU)
    }

    /// f and df/dx together; df/dx is all zero when `with_jacobian` is false.
    fn eval(
        &self,
        x: &State,
        u: &Control,
        table: &CurvatureTable,
        with_jacobian: bool,
    ) -> (State, MatXX) {
        let [s, n, omega, v, a, beta] = *x;
        let [jerk, steer_rate] = *u;
        let (kappa, dkappa) = table.eval(s);
        let (sin_o, cos_o) = (libm::sin(omega), libm::cos(omega));
        let tan_b = libm::tan(beta);
        let l = self.wheelbase;
        let raw = 1.0 - kappa * n;
        // NaN (from NaN n or kappa) takes the guard value: the NaN still
        // reaches the next state through n itself.
        let (factor, active) = if raw > MIN_FRENET_FACTOR {
            (raw, true)
        } else {
            (MIN_FRENET_FACTOR, false)
        };
        let s_dot = v * cos_o / factor;
        let dx = [
            s_dot,
            v * sin_o,
            v * tan_b / l - kappa * s_dot,
            a,
            jerk,
            steer_rate,
        ];
        let mut m = [[0.0; L2C_MPC_STATES]; L2C_MPC_STATES];
        if !with_jacobian {
            return (dx, m);
        }
        // ds/dt = v cos(omega) / factor, factor = 1 - kappa(s) n when active:
        // d factor/ds = -kappa' n, d factor/dn = -kappa.
        let (dfac_ds, dfac_dn) = if active {
            (-dkappa * n, -kappa)
        } else {
            (0.0, 0.0)
        };
        let sd_s = -s_dot / factor * dfac_ds;
        let sd_n = -s_dot / factor * dfac_dn;
        let sd_omega = -v * sin_o / factor;
        let sd_v = cos_o / factor;
        m[IDX_S][IDX_S] = sd_s;
        m[IDX_S][IDX_N] = sd_n;
        m[IDX_S][IDX_OMEGA] = sd_omega;
        m[IDX_S][IDX_V] = sd_v;
        // dn/dt = v sin(omega).
        m[IDX_N][IDX_OMEGA] = v * cos_o;
        m[IDX_N][IDX_V] = sin_o;
        // domega/dt = v tan(beta) / L - kappa(s) ds/dt.
        m[IDX_OMEGA][IDX_S] = -dkappa * s_dot - kappa * sd_s;
        m[IDX_OMEGA][IDX_N] = -kappa * sd_n;
        m[IDX_OMEGA][IDX_OMEGA] = -kappa * sd_omega;
        m[IDX_OMEGA][IDX_V] = tan_b / l - kappa * sd_v;
        m[IDX_OMEGA][IDX_BETA] = v * (1.0 + tan_b * tan_b) / l;
        // dv/dt = a.
        m[IDX_V][IDX_A] = 1.0;
        (dx, m)
    }

    /// One RK4 step of length dt [s] with u held constant (zero-order hold).
    pub fn step(&self, x: &State, u: &Control, dt: Real, table: &CurvatureTable) -> State {
        let k1 = self.f(x, u, table);
        let k2 = self.f(&axpy(x, 0.5 * dt, &k1), u, table);
        let k3 = self.f(&axpy(x, 0.5 * dt, &k2), u, table);
        let k4 = self.f(&axpy(x, dt, &k3), u, table);
        combine(x, dt, &k1, &k2, &k3, &k4)
    }

    /// One RK4 step (as [`FrenetBicycle::step`]) with the exact derivatives
    /// of the step map: returns (x_next, A = dx_next/dx `nx x nx`,
    /// B = dx_next/du `nx x nu`).
    ///
    /// With X_1 = x, X_2 = x + dt/2 K_1, X_3 = x + dt/2 K_2, X_4 = x + dt K_3,
    /// K_i = f(X_i, u) and F_i = df/dx(X_i): dK_1/dx = F_1,
    /// dK_i/dx = F_i (I + c_i dt dK_{i-1}/dx), dK_i/du = F_i c_i dt
    /// dK_{i-1}/du + df/du (c = 1/2, 1/2, 1), and
    /// A = I + dt/6 (dK_1 + 2 dK_2 + 2 dK_3 + dK_4)/dx, B likewise.
    pub fn step_with_jacobians(
        &self,
        x: &State,
        u: &Control,
        dt: Real,
        table: &CurvatureTable,
    ) -> (State, MatXX, MatXU) {
        let (k1, f1) = self.eval(x, u, table, true);
        let a1 = f1;
        let b1 = FU;

        let (k2, f2) = self.eval(&axpy(x, 0.5 * dt, &k1), u, table, true);
        let a2 = mul_xx(&f2, &identity_plus(0.5 * dt, &a1));
        let b2 = mul_xu_add(0.5 * dt, &f2, &b1, &FU);

        let (k3, f3) = self.eval(&axpy(x, 0.5 * dt, &k2), u, table, true);
        let a3 = mul_xx(&f3, &identity_plus(0.5 * dt, &a2));
        let b3 = mul_xu_add(0.5 * dt, &f3, &b2, &FU);

        let (k4, f4) = self.eval(&axpy(x, dt, &k3), u, table, true);
        let a4 = mul_xx(&f4, &identity_plus(dt, &a3));
        let b4 = mul_xu_add(dt, &f4, &b3, &FU);

        let x_next = combine(x, dt, &k1, &k2, &k3, &k4);
        let w = dt / 6.0;
        let mut a = IDENTITY;
        let mut b = [[0.0; L2C_MPC_CONTROLS]; L2C_MPC_STATES];
        for i in 0..L2C_MPC_STATES {
            for j in 0..L2C_MPC_STATES {
                a[i][j] += w * (a1[i][j] + 2.0 * (a2[i][j] + a3[i][j]) + a4[i][j]);
            }
            for j in 0..L2C_MPC_CONTROLS {
                b[i][j] = w * (b1[i][j] + 2.0 * (b2[i][j] + b3[i][j]) + b4[i][j]);
            }
        }
        (x_next, a, b)
    }
}

impl FrenetBicycle {
    /// `substeps` RK4 steps of dt / `substeps` each (u held over all of
    /// them); `substeps` is clamped to 1..=`MAX_RK4_SUBSTEPS`.
    ///
    /// Why: kappa(s) of the quartic baseline is only C1 (kappa'' jumps at
    /// the knots, every `dist_max` metres), so one RK4 step that covers a
    /// knot interval loses RK4's order; at 10 m/s and dt = 0.2 s, a single
    /// step per interval drifts up to about 2e-2 m from the exact solution
    /// over 8 s on curvy baselines, 4 substeps stay below 1e-3 m
    /// (`tests/mpc_model.rs`).
    pub fn step_substeps(
        &self,
        x: &State,
        u: &Control,
        dt: Real,
        substeps: u32,
        table: &CurvatureTable,
    ) -> State {
        let m = clamp_substeps(substeps);
        let h = dt / m as Real;
        let mut out = *x;
        for _ in 0..m {
            out = self.step(&out, u, h, table);
        }
        out
    }

    /// [`FrenetBicycle::step_substeps`] with the exact derivatives of the
    /// composed map: A = A_m ... A_1, B = A_m (... (A_2 B_1 + B_2) ...) + B_m.
    pub fn step_substeps_with_jacobians(
        &self,
        x: &State,
        u: &Control,
        dt: Real,
        substeps: u32,
        table: &CurvatureTable,
    ) -> (State, MatXX, MatXU) {
        let m = clamp_substeps(substeps);
        let h = dt / m as Real;
        let mut out = *x;
        let mut a = IDENTITY;
        let mut b = [[0.0; L2C_MPC_CONTROLS]; L2C_MPC_STATES];
        for _ in 0..m {
            let (next, ak, bk) = self.step_with_jacobians(&out, u, h, table);
            out = next;
            a = mul_xx(&ak, &a);
            b = mul_xu_add(1.0, &ak, &b, &bk);
        }
        (out, a, b)
    }
}

/// Largest number of RK4 substeps of one step.
///
/// cbindgen:ignore
pub const MAX_RK4_SUBSTEPS: u32 = 16;

/// `substeps` clamped to 1..=`MAX_RK4_SUBSTEPS`.
fn clamp_substeps(substeps: u32) -> u32 {
    substeps.clamp(1, MAX_RK4_SUBSTEPS)
}

/// x + dt/6 (k1 + 2 k2 + 2 k3 + k4).
fn combine(x: &State, dt: Real, k1: &State, k2: &State, k3: &State, k4: &State) -> State {
    let w = dt / 6.0;
    let mut out = *x;
    for i in 0..L2C_MPC_STATES {
        out[i] += w * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    out
}

/// The map-frame pose (X [m], Y [m], yaw [rad]) of the rear axle for the
/// Frenet state x: the baseline point at s plus n times the left unit
/// normal, and yaw = tangent heading + omega, wrapped to [-pi, pi].
///
/// Returns `None` when s is not finite or lies outside [0, length] (the
/// baseline does not exist there), or when n or omega is not finite.
pub fn cartesian_pose(baseline: &Baseline, x: &State) -> Option<(Real, Real, Real)> {
    let [s, n, omega, ..] = *x;
    if !n.is_finite() || !omega.is_finite() {
        return None;
    }
    let pt = baseline.point_at_s(s)?;
    let px = pt.x - n * pt.tangent_y;
    let py = pt.y + n * pt.tangent_x;
    let yaw = libm::remainder(pt.heading + omega, 2.0 * core::f64::consts::PI);
    Some((px, py, yaw))
}
