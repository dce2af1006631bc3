//! No-panic proof for the lab2car C ABI on Cortex-M7 (see Cargo.toml).
//!
//! `main` calls every exported `l2c_*` function. Every input reaches the
//! library through `read_volatile` or `black_box`, and every pointer passed
//! is laundered through `black_box`, so the optimiser must assume arbitrary
//! contents (as from a C caller) and cannot constant-fold any check away.
//! The panic handler references `l2c_panic_is_reachable`, which is defined
//! nowhere: the binary links only if no panic path survives fat LTO.
//!
//! Deliberately no formatting (`hprintln!`, `core::fmt`): that machinery may
//! contain panic paths of its own. The only output is the semihosting exit
//! status: 0 when every call returned the expected status, 1 otherwise.
#![no_std]
#![no_main]
#![cfg_attr(feature = "harness-only", allow(unused))]

use core::hint::black_box;
use core::panic::PanicInfo;
use core::ptr::{addr_of, addr_of_mut, null, read_volatile};

use cortex_m_rt::entry;
use cortex_m_semihosting::debug::{self, EXIT_FAILURE, EXIT_SUCCESS};
use lab2car::ffi::WorkspaceStorage as Workspace;
use lab2car::ffi::{
    l2c_extract_maneuver, l2c_fit_baseline, l2c_get_warm_start, l2c_init, l2c_params_default,
    l2c_params_validate, l2c_plan, l2c_set_warm_start, l2c_solve_mpc, l2c_spline_eval,
    l2c_spline_project, l2c_spline_to_cartesian, l2c_status_str, l2c_version, MapInput, PlanInput,
    WarmStartState,
};
use lab2car::maneuver::{EgoState, Maneuver};
use lab2car::mpc::output::Output;
use lab2car::obstacles::{HullStep, Obstacle, ObstacleSet};
use lab2car::{Baseline, FrenetPoint, Params, Sketch, SplinePoint, Status, Waypoint};

#[cfg(not(feature = "diagnose"))]
extern "C" {
    /// Defined nowhere, on purpose.
    fn l2c_panic_is_reachable() -> !;
}

#[cfg(not(feature = "diagnose"))]
#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    // SAFETY: never executed in a binary that links.
    unsafe { l2c_panic_is_reachable() }
}

#[cfg(feature = "diagnose")]
#[panic_handler]
fn panic(_info: &PanicInfo) -> ! {
    debug::exit(EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}

/// Inputs, read with `read_volatile` only. A 24 m arc of radius 30 m
/// sampled every 2 m (x, y, t), a trajectory.
const N_POINTS: usize = 13;
static POINTS: [[f64; 3]; N_POINTS] = [
    [0.0, 0.0, 0.0],
    [1.99851884770179, 0.06664197896633084, 0.2],
    [3.988158678669422, 0.2662718389746175, 0.4],
    [5.960079923851836, 0.5980026647627525, 0.6],
    [7.905521734306052, 1.060360643083083, 0.8],
    [9.815840903884567, 1.6512916105578697, 1.0],
    [11.682550269259515, 2.3681701799134487, 1.2],
    [13.49735641667999, 3.2078114040471206, 1.4],
    [15.252196527939034, 4.166484926105692, 1.6],
    [16.93927420185106, 5.239931552709649, 1.8],
    [18.55109409209211, 6.4233821766915575, 2.0],
    [20.080495207513984, 7.711578965278676, 2.2],
    [21.520682726985683, 9.098798719585037, 2.4],
];
static COUNT: u32 = N_POINTS as u32;
static HAS_TIMESTAMPS: u32 = 1;
static EGO_HEADING: f64 = 0.01;
static QUERY_S: f64 = 7.5;
static QUERY_XY: [f64; 2] = [10.0, 3.0];
static QUERY_N: f64 = -1.25;
static STATUS_CODE: u32 = 105;
#[cfg(feature = "canary")]
static CANARY_INDEX: usize = 2;
/// A 16 x 8 raster at 1 m around the arc, drivable except one cell.
static MAP_CELLS: [u8; 128] = {
    let mut c = [1u8; 128];
    c[40] = 0;
    c
};
static MAP_GEOMETRY: [f64; 3] = [1.0, -2.0, -4.0];
/// One obstacle: a 1 m square hull moving along +x near the arc.
static OBSTACLE_CORNERS: [[f64; 2]; 4] = [[8.0, 0.5], [9.0, 0.5], [9.0, 1.5], [8.0, 1.5]];

fn vol<T: Copy>(r: &T) -> T {
    // SAFETY: `r` is a valid, aligned reference.
    unsafe { read_volatile(r) }
}

#[entry]
fn main() -> ! {
    let baseline: &'static mut Baseline = match cortex_m::singleton!(: Baseline = Baseline::zeroed())
    {
        Some(b) => b,
        None => fail(),
    };
    let bl: *mut Baseline = black_box(baseline as *mut Baseline);
    #[cfg(feature = "harness-only")]
    let _ = bl;

    let mut ok = true;
    #[cfg(not(feature = "harness-only"))]
    // SAFETY (all calls below): every pointer is a valid, aligned, live
    // object of the right type that nothing else aliases during the call.
    unsafe {
        // Parameters: default, then validate.
        let mut params = Params::default();
        let pp: *mut Params = black_box(addr_of_mut!(params));
        ok &= l2c_params_default(pp) == Status::Ok;
        ok &= l2c_params_validate(black_box(pp as *const Params)) == Status::Ok;

        // The sketch from volatile inputs.
        let mut sketch = Sketch {
            count: vol(&COUNT),
            has_timestamps: vol(&HAS_TIMESTAMPS),
            ..Sketch::default()
        };
        for (dst, src) in sketch.points.iter_mut().zip(POINTS.iter()) {
            let [x, y, t] = vol(src);
            *dst = Waypoint { x, y, t };
        }
        let sk: *const Sketch = black_box(addr_of!(sketch));
        let heading = vol(&EGO_HEADING);
        let hp: *const f64 = black_box(addr_of!(heading));

        // Fit without and with the ego heading (NULL and non-NULL paths).
        ok &= l2c_fit_baseline(bl, black_box(pp as *const Params), sk, black_box(null()))
            == Status::Ok;
        ok &= l2c_fit_baseline(bl, black_box(pp as *const Params), sk, hp) == Status::Ok;
        let bc: *const Baseline = black_box(bl as *const Baseline);

        let mut sp = SplinePoint::default();
        ok &= l2c_spline_eval(bc, vol(&QUERY_S), black_box(addr_of_mut!(sp))) == Status::Ok;
        ok &= sp.x.is_finite() && sp.heading.is_finite();

        let mut fp = FrenetPoint::default();
        let [qx, qy] = vol(&QUERY_XY);
        ok &= l2c_spline_project(bc, qx, qy, black_box(addr_of_mut!(fp))) == Status::Ok;
        ok &= fp.s.is_finite() && fp.n.is_finite();

        let (mut cx, mut cy) = (0.0f64, 0.0f64);
        ok &= l2c_spline_to_cartesian(
            bc,
            fp.s,
            vol(&QUERY_N),
            black_box(addr_of_mut!(cx)),
            black_box(addr_of_mut!(cy)),
        ) == Status::Ok;
        ok &= cx.is_finite() && cy.is_finite();

        // Static strings: read the first byte so the calls are kept.
        let st = l2c_status_str(vol(&STATUS_CODE));
        ok &= !st.is_null() && read_volatile(st.cast::<u8>()) != 0;
        let v = l2c_version();
        ok &= !v.is_null() && read_volatile(v.cast::<u8>()) != 0;

        // Workspace, whole input and maneuver: static storage (hundreds of KiB).
        let ws: &'static mut Workspace = match cortex_m::singleton!(: Workspace = WS_ZERO) {
            Some(w) => w,
            None => fail(),
        };
        let input: &'static mut PlanInput = match cortex_m::singleton!(: PlanInput = INPUT_ZERO) {
            Some(i) => i,
            None => fail(),
        };
        let obstacles: &'static mut ObstacleSet = match cortex_m::singleton!(: ObstacleSet = ObstacleSet::EMPTY)
        {
            Some(o) => o,
            None => fail(),
        };
        let man: &'static mut Maneuver = match cortex_m::singleton!(: Maneuver = Maneuver::ZEROED) {
            Some(m) => m,
            None => fail(),
        };
        let wp: *mut Workspace = black_box(ws as *mut Workspace);
        ok &= l2c_init(wp, black_box(pp as *const Params)) == Status::Ok;
        input.ego = EgoState {
            x: 0.0,
            y: 0.0,
            heading: heading,
            v: 5.0,
            a: 0.0,
            steer: 0.0,
        };
        input.speed_limit = 10.0;
        input.sketch = sketch;
        obstacles.count = 1;
        input.obstacles = black_box(obstacles.obstacles.as_ptr());
        input.obstacle_count = black_box(1);
        for (k, step) in obstacles.obstacles[0].steps.iter_mut().enumerate() {
            step.count = 4;
            for (dst, src) in step.points.iter_mut().zip(OBSTACLE_CORNERS.iter()) {
                let [x, y] = vol(src);
                *dst = [x + 0.5 * k as f64, y];
            }
        }
        let [res, ox, oy] = vol(&MAP_GEOMETRY);
        input.map = MapInput {
            cells: black_box(MAP_CELLS.as_ptr()),
            cells_len: black_box(MAP_CELLS.len()),
            width: 16,
            height: 8,
            resolution: res,
            origin_x: ox,
            origin_y: oy,
        };
        let st = l2c_extract_maneuver(
            wp,
            black_box(input as *const PlanInput),
            black_box(man as *mut Maneuver),
        );
        ok &= st == Status::Ok && man.valid == 1;

        let out: &'static mut Output = match cortex_m::singleton!(: Output = Output::ZEROED) {
            Some(o) => o,
            None => fail(),
        };
        let st = l2c_plan(
            wp,
            black_box(input as *const PlanInput),
            black_box(out as *mut Output),
        );
        ok &= st.is_success() && out.valid == 1;
        let warm: &'static mut WarmStartState = match cortex_m::singleton!(: WarmStartState =
        WarmStartState {
            valid: 0,
            reserved: 0,
            time: 0.0,
            dt: 0.0,
            rho: 0.0,
            controls: [[0.0; 2]; lab2car::config::L2C_HORIZON],
            multipliers: [[0.0; lab2car::config::L2C_MPC_ROWS]; lab2car::config::L2C_TIME_POINTS],
        }) {
            Some(w) => w,
            None => fail(),
        };
        let st = l2c_get_warm_start(wp, black_box(warm as *mut WarmStartState));
        ok &= st == Status::Ok;
        let st = l2c_set_warm_start(wp, black_box(warm as *const WarmStartState));
        ok &= st == Status::Ok;
        let st = l2c_solve_mpc(
            wp,
            black_box(man as *const Maneuver),
            black_box(&input.ego as *const EgoState),
            vol(&QUERY_S),
            black_box(out as *mut Output),
        );
        ok &= st.is_success() && out.valid == 1;
    }

    #[cfg(feature = "canary")]
    {
        // A panic that the optimiser cannot remove: bounds check on an opaque index.
        let table = black_box([1u8, 2, 3, 4]);
        ok &= table[vol(&CANARY_INDEX) * 3] != 0;
    }

    if ok {
        debug::exit(EXIT_SUCCESS);
    }
    fail()
}

const WS_ZERO: Workspace = Workspace::ZEROED;
const INPUT_ZERO: PlanInput = PlanInput {
    ego: EgoState {
        x: 0.0,
        y: 0.0,
        heading: 0.0,
        v: 0.0,
        a: 0.0,
        steer: 0.0,
    },
    speed_limit: 0.0,
    sketch: Sketch {
        count: 0,
        has_timestamps: 0,
        points: [Waypoint {
            x: 0.0,
            y: 0.0,
            t: 0.0,
        }; lab2car::config::L2C_MAX_WAYPOINTS],
    },
    obstacles: core::ptr::null(),
    obstacle_count: 0,
    reserved: 0,
    map: MapInput {
        cells: core::ptr::null(),
        cells_len: 0,
        width: 0,
        height: 0,
        resolution: 0.0,
        origin_x: 0.0,
        origin_y: 0.0,
    },
    time: 0.0,
};
#[allow(dead_code)]
const _UNUSED: (HullStep, Obstacle) = (HullStep::EMPTY, Obstacle::EMPTY);

fn fail() -> ! {
    debug::exit(EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}
