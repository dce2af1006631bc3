//! The fuzz harness of the C ABI, shared by the cargo-fuzz targets
//! (`fuzz/fuzz_targets/*.rs`, through the `lab2car_fuzz` library) and by the
//! main crate's `tests/fuzz_regressions.rs` (which includes this file with
//! `#[path]`), so that a crash input replays through exactly the mapping
//! the fuzzer used.
//!
//! The bytes are decoded in a structured way (`Bytes`): most reals are
//! bounded values in a plausible range (a road-like sketch starting at the
//! ego, boxes moving near it, a raster around it), and a few are special
//! (NaN, +-inf, range ends and just beyond them, huge, subnormal, raw f64
//! bits); counts are mostly within capacity and sometimes just beyond it or
//! arbitrary. Reading past the end of the data gives zeros, so every byte
//! string is an input.
//!
//! `run_plan` and `run_fit_baseline` call the library only through its
//! `extern "C"` functions and panic on any breach of the documented
//! contract (a panic inside the library is a finding as well).

use std::alloc::{alloc_zeroed, handle_alloc_error, Layout};
use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};

use lab2car::config::{L2C_MAX_HULL_POINTS, L2C_MAX_OBSTACLES, L2C_MAX_WAYPOINTS, L2C_TIME_POINTS};
use lab2car::ffi::WorkspaceStorage as Workspace;
use lab2car::ffi::{
    l2c_fit_baseline, l2c_init, l2c_params_default, l2c_plan, l2c_spline_eval, l2c_spline_project,
    MapInput, PlanInput,
};
use lab2car::mpc::output::Output;
use lab2car::obstacles::ObstacleSet;
use lab2car::{Baseline, FrenetPoint, Params, Sketch, SplinePoint, Status, Waypoint};
use lab2car_check as chk;
use lab2car_check::lab2car::{sketch_points, Checked};

/// Tolerance of the actuator-limit checks.
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// Largest raster the harness builds (cells).
const MAX_CELLS: usize = 1 << 20;

// ---------------------------------------------------------------------------
// Byte decoding
// ---------------------------------------------------------------------------

/// A cursor over the fuzzer's bytes; past the end every read gives zeros.
pub struct Bytes<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Bytes<'a> {
    /// A cursor at the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Bytes { data, pos: 0 }
    }

    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos = self.pos.saturating_add(1);
        b
    }

    /// Little-endian u16.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }

    /// Little-endian u32.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    /// Little-endian u64.
    pub fn u64(&mut self) -> u64 {
        (self.u32() as u64) | ((self.u32() as u64) << 32)
    }

    /// The bytes not read yet.
    pub fn rest(&self) -> &'a [u8] {
        self.data.get(self.pos..).unwrap_or(&[])
    }

    /// A real: uniform on [lo, hi] for 255/256 of the u16 values, else a
    /// special value (NaN, infinities, the range ends and just beyond them,
    /// huge, tiny, or raw f64 bits).
    pub fn real(&mut self, lo: f64, hi: f64) -> f64 {
        let v = self.u16();
        if v < 0xFF00 {
            lo + (hi - lo) * (f64::from(v) / f64::from(0xFEFFu16))
        } else {
            self.special(lo, hi, (v & 0xFF) as u8)
        }
    }

    fn special(&mut self, lo: f64, hi: f64, k: u8) -> f64 {
        match k % 24 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => -0.0,
            5 => lo,
            6 => hi,
            7 => lo - 1e-9 * (1.0 + lo.abs()),
            8 => hi + 1e-9 * (1.0 + hi.abs()),
            9 => 1e8,
            10 => -1e8,
            11 => 1e8 + 1.0,
            12 => 1e6,
            13 => -1e6 - 1.0,
            14 => 1e300,
            15 => -1e300,
            16 => f64::MIN_POSITIVE / 4.0,
            17 => f64::EPSILON,
            18 => 1e-300,
            19 => f64::MAX,
            20 => -f64::NAN,
            _ => f64::from_bits(self.u64()),
        }
    }

    /// A count: mostly `b % (typical + 1)`, sometimes `cap`, `cap + 1`,
    /// `u32::MAX` or an arbitrary u32.
    pub fn count(&mut self, typical: u32, cap: u32) -> u32 {
        let b = self.u8();
        match b {
            0..=247 => u32::from(b) % (typical + 1),
            248 => cap,
            249 => cap.wrapping_add(1),
            250 => u32::MAX,
            251 => 0,
            _ => self.u32(),
        }
    }

    /// A flag: 0 or 1 mostly, sometimes an arbitrary u32.
    pub fn flag(&mut self) -> u32 {
        let b = self.u8();
        if b < 250 {
            u32::from(b & 1)
        } else {
            self.u32()
        }
    }
}

// ---------------------------------------------------------------------------
// Memory
// ---------------------------------------------------------------------------

/// A heap allocation of zero bytes (the structs are too big for the stack).
///
/// # Safety
/// All-zero bytes must be a valid `T`.
unsafe fn boxed_zeroed<T>() -> Box<T> {
    let layout = Layout::new::<T>();
    // SAFETY: `T` is not zero-sized (the callers' types are large structs).
    let ptr = unsafe { alloc_zeroed(layout) }.cast::<T>();
    if ptr.is_null() {
        handle_alloc_error(layout);
    }
    // SAFETY: allocated with the global allocator and `T`'s layout, and
    // zero is a valid `T` (caller contract).
    unsafe { Box::from_raw(ptr) }
}

/// The bytes of a padding-free plain-data struct (the C ABI's structs keep
/// `reserved` fields so that they have no padding).
fn bytes_of<T>(value: &T) -> &[u8] {
    // SAFETY: `value` is a live reference; the types passed are
    // `#[repr(C)]` structs of u32/f64 fields without padding, so every byte
    // is initialised.
    unsafe {
        core::slice::from_raw_parts((value as *const T).cast::<u8>(), core::mem::size_of::<T>())
    }
}

/// Fills a plain-data struct with `byte` (any bit pattern of u32/f64 fields is valid).
fn fill<T>(value: &mut T, byte: u8) {
    // SAFETY: `value` is a live exclusive reference; callers pass structs
    // of u32, u64 and f64 fields only, for which every bit pattern is valid.
    unsafe { core::ptr::write_bytes(value as *mut T, byte, 1) }
}

fn default_params() -> Params {
    let mut p = Params::default();
    // SAFETY: valid pointer to a local.
    let st = unsafe { l2c_params_default(&mut p) };
    assert_eq!(st, Status::Ok);
    p
}

// ---------------------------------------------------------------------------
// Statistics (printed every 2^k runs when L2C_FUZZ_STATS is set)
// ---------------------------------------------------------------------------

/// Number of status slots: the outcomes 0..=3, then the errors 100.. from 4 on.
const STATUS_SLOTS: usize = 24;
static PLAN_STATUS: [AtomicU64; STATUS_SLOTS] = [const { AtomicU64::new(0) }; STATUS_SLOTS];
static FIT_STATUS: [AtomicU64; STATUS_SLOTS] = [const { AtomicU64::new(0) }; STATUS_SLOTS];
/// Plans whose only kinematic failure is the standstill dither (counted).
static DITHER: AtomicU64 = AtomicU64::new(0);
static RUNS: AtomicU64 = AtomicU64::new(0);
/// Plans the independent checker ran on (every success code).
static CHECKED: AtomicU64 = AtomicU64::new(0);
/// Failures per check, indexed as `lab2car_check::Report::checks`.
static CHECK_FAILED: [AtomicU64; chk::CHECK_COUNT] =
    [const { AtomicU64::new(0) }; chk::CHECK_COUNT];

fn status_index(st: Status) -> usize {
    let v = st as u32;
    if v < 100 {
        v as usize
    } else {
        (v - 100 + 4).min(STATUS_SLOTS as u32 - 1) as usize
    }
}

fn record(table: &[AtomicU64; STATUS_SLOTS], st: Status) {
    table[status_index(st)].fetch_add(1, Ordering::Relaxed);
}

fn maybe_print_stats() {
    let n = RUNS.fetch_add(1, Ordering::Relaxed) + 1;
    if n.is_power_of_two() && n >= 1024 && std::env::var_os("L2C_FUZZ_STATS").is_some() {
        let names = [
            "OK",
            "STATIONARY",
            "VIOLATED",
            "FALLBACK",
            "NULL",
            "PARAMS",
            "NONFINITE",
            "EMPTY",
            "TOO_MANY",
            "UNSORTED",
            "INV_BASELINE",
            "DOMAIN",
            "NUMERICAL",
            "INV_ARG",
            "OUT_OF_RANGE",
            "NOT_INIT",
            "NOT_CONNECTED",
            "ABI",
            "EGO_ACCEL",
            "EGO_STEER",
            "EGO_LATERAL",
            "OTHER",
            "OTHER",
            "OTHER",
        ];
        let fmt = |t: &[AtomicU64; STATUS_SLOTS]| {
            let mut s = String::new();
            for (name, c) in names.iter().zip(t.iter()) {
                let c = c.load(Ordering::Relaxed);
                if c > 0 {
                    s.push_str(&format!(" {name}={c}"));
                }
            }
            s
        };
        eprintln!(
            "l2c-stats runs={n} plan:{} fit:{}",
            fmt(&PLAN_STATUS),
            fmt(&FIT_STATUS)
        );
        let mut checks = String::new();
        let names = chk::Report::check_names();
        for (name, c) in names.iter().zip(CHECK_FAILED.iter()) {
            let c = c.load(Ordering::Relaxed);
            if c > 0 {
                checks.push_str(&format!(" {name}={c}"));
            }
        }
        eprintln!(
            "l2c-check checked={} failed:{checks} standstill_dither={}",
            CHECKED.load(Ordering::Relaxed),
            DITHER.load(Ordering::Relaxed)
        );
    }
}

// ---------------------------------------------------------------------------
// Mapping: parameters, ego, sketch, obstacles, map
// ---------------------------------------------------------------------------

/// Applies `n` parameter tweaks from the bytes, mostly within the
/// documented ranges (the specials of `Bytes::real` go beyond them). The
/// iteration caps stay small enough for the fuzzer's speed.
fn tweak_params(b: &mut Bytes, p: &mut Params, n: u8, baseline_only: bool) {
    for _ in 0..n {
        let field = b.u8();
        let field = if baseline_only && field < 192 {
            field % 6
        } else {
            field % 40
        };
        let bp = &mut p.baseline;
        let m = &mut p.maneuver;
        let v = &mut p.vehicle;
        let c = &mut p.mpc;
        match field {
            0 => bp.dist_max = b.real(0.1, 50.0),
            1 => bp.c_reg = 10f64.powf(b.real(-3.0, 3.0)),
            2 => bp.extension_behind = b.real(0.0, 100.0),
            3 => bp.merge_distance = 10f64.powf(b.real(-9.0, 0.0)),
            4 => bp.projection_samples_per_unit = b.count(8, 8),
            5 => bp.projection_iterations = b.count(8, 8),
            6 => m.dt = b.real(0.01, 1.0),
            7 => m.lateral_threshold = b.real(0.5, 50.0),
            8 => m.longitudinal_threshold = b.real(0.0, m.lateral_threshold),
            9 => m.min_tube_width = b.real(0.0, 20.0),
            10 => m.longitudinal_margin = b.real(0.0, 20.0),
            11 => m.tube_knot_spacing = b.real(0.1, 10.0),
            12 => m.tube_smoothing = b.real(0.0, 1e4),
            13 => m.soft_clearance = b.real(0.0, 5.0),
            14 => m.ray_spacing = b.real(0.05, 10.0),
            15 => m.hull_spacing = b.real(0.01, 2.0),
            16 => m.tube_qp_max_iterations = b.count(199, 1000).wrapping_add(1),
            17 => v.front_length = b.real(v.wheelbase, 20.0),
            18 => v.rear_length = b.real(0.0, 10.0),
            19 => v.width = b.real(0.1, 5.0),
            20 => {
                v.wheelbase = b.real(0.1, 10.0);
                v.front_length = v.front_length.max(v.wheelbase);
            }
            21 => c.jerk_min = -b.real(0.01, 50.0),
            22 => c.jerk_max = b.real(0.01, 50.0),
            23 => c.steer_rate_max = b.real(0.01, 5.0),
            24 => c.steer_max = b.real(0.01, 1.2),
            25 => {
                c.accel_min = -b.real(0.1, 15.0);
                c.fallback_accel = c.fallback_accel.max(c.accel_min);
            }
            26 => c.accel_max = b.real(0.1, 10.0),
            27 => c.lateral_accel_max = b.real(0.1, 15.0),
            28 => c.fallback_accel = b.real(c.accel_min, -0.01),
            29 => c.fixed_iterations = b.flag(),
            30 => c.sqp_max_iterations = b.count(11, 50).wrapping_add(1),
            31 => c.admm_max_iterations = 1 + b.u16() as u32 % 800,
            32 => c.rk4_substeps = b.count(15, 16).wrapping_add(1),
            33 => c.admm_tolerance = 10f64.powf(b.real(-9.0, -1.0)),
            34 => c.sqp_tolerance = 10f64.powf(b.real(-9.0, 0.0)),
            35 => c.violation_tolerance = 10f64.powf(b.real(-6.0, 0.0)),
            36 => {
                // One MPC weight, log-uniform in [1e-6, 1e6] (or 0).
                let w = &mut c.weights;
                let k = b.u8() % 15;
                let x = if b.u8() < 16 {
                    0.0
                } else {
                    10f64.powf(b.real(-6.0, 6.0))
                };
                let slot = match k {
                    0 => &mut w.progress,
                    1 => &mut w.speed_ref,
                    2 => &mut w.accel_ref,
                    3 => &mut w.cruise,
                    4 => &mut w.speed_limit,
                    5 => &mut w.lateral,
                    6 => &mut w.heading,
                    7 => &mut w.accel,
                    8 => &mut w.jerk,
                    9 => &mut w.steer,
                    10 => &mut w.steer_rate,
                    11 => &mut w.lateral_accel,
                    12 => &mut w.terminal,
                    13 => &mut w.hard_slack,
                    _ => &mut w.soft_tube,
                };
                *slot = x;
            }
            _ => {
                let cfg = b.u8();
                m.configuration = if cfg < 250 {
                    u32::from(cfg) % 6
                } else {
                    b.u32()
                };
            }
        }
    }
}

/// Fills `sketch` (count, flag, points) near `(x0, y0)` heading `h0`;
/// entries past the count are NaN (the library must ignore them).
fn decode_sketch(b: &mut Bytes, sketch: &mut Sketch, x0: f64, y0: f64, h0: f64, off: (f64, f64)) {
    sketch.count = b.count(L2C_MAX_WAYPOINTS as u32, L2C_MAX_WAYPOINTS as u32);
    sketch.has_timestamps = b.flag();
    for w in sketch.points.iter_mut() {
        *w = Waypoint {
            x: f64::NAN,
            y: f64::NAN,
            t: f64::NAN,
        };
    }
    let n = (sketch.count as usize).min(L2C_MAX_WAYPOINTS);
    let mode = b.u8() % 8;
    let mut x = x0 + b.real(-3.0, 3.0);
    let mut y = y0 + b.real(-3.0, 3.0);
    let mut h = h0 + b.real(-0.6, 0.6);
    let mut t = b.real(-0.5, 1.0);
    let step_max = [6.0, 3.0, 1.0, 12.0][(b.u8() % 4) as usize];
    for w in sketch.points.iter_mut().take(n) {
        match mode {
            // Raw points anywhere near the ego, arbitrary times.
            0 => {
                *w = Waypoint {
                    x: off.0 + b.real(-200.0, 200.0),
                    y: off.1 + b.real(-200.0, 200.0),
                    t: b.real(-20.0, 20.0),
                };
            }
            // (Nearly) stationary: jitter around the first point.
            1 => {
                *w = Waypoint {
                    x: x + b.real(-1e-3, 1e-3),
                    y: y + b.real(-1e-3, 1e-3),
                    t,
                };
                t += b.real(0.0, 1.0);
            }
            // A road: steps of bounded length and turn.
            _ => {
                *w = Waypoint { x, y, t };
                let step = b.real(0.0, step_max);
                h += b.real(-0.6, 0.6);
                x += step * h.cos();
                y += step * h.sin();
                t += b.real(0.0, 1.5);
            }
        }
    }
}

/// Fills the obstacle set; unused obstacles and hull points hold garbage
/// (which the library must ignore).
fn decode_obstacles(b: &mut Bytes, set: &mut ObstacleSet, ego: (f64, f64, f64), off: (f64, f64)) {
    let c = b.u8();
    set.count = match c {
        0..=199 => u32::from(c) % 5,
        200..=239 => u32::from(c) % (L2C_MAX_OBSTACLES as u32 + 1),
        240..=247 => L2C_MAX_OBSTACLES as u32,
        248 => L2C_MAX_OBSTACLES as u32 + 1,
        249 => u32::MAX,
        _ => b.u32(),
    };
    let n = (set.count as usize).min(L2C_MAX_OBSTACLES);
    let (ex, ey, eh) = ego;
    for (i, ob) in set.obstacles.iter_mut().enumerate() {
        if i >= n {
            // Garbage past the count.
            ob.id = 0xDEAD_BEEF;
            ob.class = u32::MAX;
            for st in ob.steps.iter_mut() {
                st.count = u32::MAX;
                st.points = [[f64::NAN; 2]; L2C_MAX_HULL_POINTS];
            }
            continue;
        }
        ob.id = u32::from(b.u8());
        let cls = b.u8();
        ob.class = if cls < 250 {
            u32::from(cls) % 4
        } else {
            b.u32()
        };
        for st in ob.steps.iter_mut() {
            st.count = 0;
            st.points = [[f64::NAN; 2]; L2C_MAX_HULL_POINTS];
        }
        let mode = b.u8() % 4;
        if mode == 3 {
            // Raw hulls at a few steps.
            let k = b.u8() % 6;
            for _ in 0..k {
                let step = (b.u8() as usize) % L2C_TIME_POINTS;
                let count = b.count(L2C_MAX_HULL_POINTS as u32, L2C_MAX_HULL_POINTS as u32);
                let st = &mut ob.steps[step];
                st.count = count;
                for pt in st
                    .points
                    .iter_mut()
                    .take((count as usize).min(L2C_MAX_HULL_POINTS))
                {
                    *pt = [off.0 + b.real(-100.0, 100.0), off.1 + b.real(-100.0, 100.0)];
                }
            }
            continue;
        }
        // A moving box or polygon near the ego.
        let lon = b.real(-20.0, 80.0);
        let lat = b.real(-10.0, 10.0);
        let mut cx = ex + lon * eh.cos() - lat * eh.sin();
        let mut cy = ey + lon * eh.sin() + lat * eh.cos();
        let mut yaw = eh + b.real(-3.2, 3.2);
        let speed = b.real(-5.0, 20.0);
        let yaw_rate = b.real(-0.5, 0.5);
        let len = b.real(0.0, 6.0);
        let wid = b.real(0.0, 3.0);
        let pc = b.count(8, L2C_MAX_HULL_POINTS as u32);
        let first = (b.u8() as usize) % 48;
        let last = first.saturating_add(b.u8() as usize);
        let dt = 0.2;
        for (k, st) in ob.steps.iter_mut().enumerate() {
            if k >= first && k <= last {
                st.count = pc;
                let m = (pc as usize).min(L2C_MAX_HULL_POINTS);
                let (s, c) = (yaw.sin(), yaw.cos());
                for (j, pt) in st.points.iter_mut().take(m).enumerate() {
                    let (u, v) = if m == 4 {
                        let corners = [(0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)];
                        (corners[j].0 * len, corners[j].1 * wid)
                    } else {
                        let a = core::f64::consts::TAU * j as f64 / m as f64;
                        (0.5 * len * a.cos(), 0.5 * wid * a.sin())
                    };
                    *pt = [cx + u * c - v * s, cy + u * s + v * c];
                }
            }
            cx += speed * dt * yaw.cos();
            cy += speed * dt * yaw.sin();
            yaw += yaw_rate * dt;
        }
    }
}

/// The raster's cells (owned by the harness, borrowed by `MapInput`).
#[derive(Default)]
pub struct Cells(Vec<u8>);

/// Decodes the map header; the cells come from the bytes left at the end
/// (`fill_cells`). Returns the run-length scale and the default cell value.
fn decode_map(
    b: &mut Bytes,
    map: &mut MapInput,
    cells: &mut Cells,
    ego: (f64, f64),
) -> (usize, u8) {
    *map = MapInput {
        cells: core::ptr::null(),
        cells_len: 0,
        width: 0,
        height: 0,
        resolution: 0.0,
        origin_x: 0.0,
        origin_y: 0.0,
    };
    cells.0.clear();
    let mode = b.u8();
    match mode % 8 {
        // No map.
        0 | 1 => (1, 1),
        // NULL cells with a nonzero size, or cells with a zero size.
        2 if mode >= 128 => {
            map.width = b.u32();
            map.height = b.u32();
            if map.width == 0 && map.height == 0 {
                map.width = 1;
            }
            (1, 1)
        }
        2 => {
            cells.0.resize(16, 1);
            map.cells = cells.0.as_ptr();
            map.cells_len = cells.0.len();
            map.width = u32::from(b.u8() % 2) * 16;
            map.height = if map.width == 0 {
                u32::from(b.u8()) % 2
            } else {
                0
            };
            map.resolution = 0.5;
            (1, 1)
        }
        // A raster around the ego.
        _ => {
            let mut w = 1 + (b.u16() as usize % 1024);
            let mut h = 1 + (b.u16() as usize % 1024);
            if b.u8() < 32 {
                // Degenerate strips.
                if b.u8() & 1 == 0 {
                    w = 1;
                } else {
                    h = 1;
                }
            }
            if w * h > MAX_CELLS {
                h = MAX_CELLS / w;
            }
            let res = b.real(0.05, 2.0);
            map.width = w as u32;
            map.height = h as u32;
            map.resolution = res;
            map.origin_x = ego.0 - 0.5 * w as f64 * res + b.real(-20.0, 20.0);
            map.origin_y = ego.1 - 0.5 * h as f64 * res + b.real(-20.0, 20.0);
            let scale = 1 + (b.u8() as usize % 64);
            let default = if b.u8() < 200 { 1 } else { 0 };
            cells.0.resize(w * h, default);
            map.cells = cells.0.as_ptr();
            map.cells_len = cells.0.len();
            (scale, default)
        }
    }
}

/// Run-length cells from the remaining bytes: bit 7 = non-drivable, bits
/// 0..6 + 1 = run length (times `scale`); the rest keeps the default.
fn fill_cells(rest: &[u8], cells: &mut Cells, scale: usize) {
    let mut i = 0usize;
    for &byte in rest {
        if i >= cells.0.len() {
            break;
        }
        let run = ((byte & 0x7F) as usize + 1) * scale;
        let value = if byte & 0x80 != 0 {
            0
        } else {
            1 + (byte & 0x7F)
        };
        let end = (i + run).min(cells.0.len());
        for c in &mut cells.0[i..end] {
            *c = value;
        }
        i = end;
    }
}

/// How many planning cycles one input runs, and whether the determinism
/// replay runs.
struct PlanShape {
    cycles: usize,
    replay: bool,
    out_fill: u8,
}

/// Decodes a whole `l2c_input` (and the parameters) from the bytes.
fn decode_plan_input(
    data: &[u8],
    params: &mut Params,
    input: &mut PlanInput,
    obstacles: &mut ObstacleSet,
    cells: &mut Cells,
) -> PlanShape {
    let mut b = Bytes::new(data);
    let header = b.u8();
    let shape = PlanShape {
        cycles: 1 + usize::from((header >> 1) & 1) + usize::from((header >> 2) & 1),
        replay: header & 0x38 == 0x38,
        out_fill: if header & 0x40 != 0 { 0xA5 } else { 0 },
    };
    *params = default_params();
    if header & 0x80 != 0 {
        // Fast mode (half of the inputs): small iteration caps, which also
        // exercise the iteration-cap and fallback paths.
        params.mpc.sqp_max_iterations = 3;
        params.mpc.admm_max_iterations = 60;
    }
    let n = b.u8() % 8;
    tweak_params(&mut b, params, n.saturating_sub(3), false);

    let off = if b.u8() >= 224 {
        (b.real(-1.1e8, 1.1e8), b.real(-1.1e8, 1.1e8))
    } else {
        (0.0, 0.0)
    };
    let ego = &mut input.ego;
    ego.x = off.0 + b.real(-50.0, 50.0);
    ego.y = off.1 + b.real(-50.0, 50.0);
    ego.heading = b.real(-3.5, 3.5);
    ego.v = b.real(0.0, 35.0);
    ego.a = b.real(-6.0, 4.0);
    // Mostly within the ego's bands (L2C_EGO_LIMIT_RELATIVE): the decoded
    // angle in [-0.7, 0.7] is scaled so that 0.7 is 1.15 times the largest
    // angle the steering and the lateral-acceleration limits allow at the
    // ego's speed (about 4 % of the egos are beyond a band and refused).
    let allowed = (params.mpc.lateral_accel_max * params.vehicle.wheelbase
        / (ego.v * ego.v).max(1e-9))
    .atan()
    .min(params.mpc.steer_max);
    ego.steer = b.real(-0.7, 0.7) * (1.15 * allowed / 0.7);
    let ego = input.ego;
    input.speed_limit = b.real(0.0, 40.0);
    input.time = b.real(-100.0, 100.0);
    decode_sketch(&mut b, &mut input.sketch, ego.x, ego.y, ego.heading, off);
    decode_obstacles(&mut b, obstacles, (ego.x, ego.y, ego.heading), off);
    // The predictions stay in the harness's memory; the count may exceed
    // the capacity (the library must refuse it without reading).
    input.obstacles = obstacles.obstacles.as_ptr();
    input.obstacle_count = obstacles.count;
    input.reserved = 0;
    let (scale, _default) = decode_map(&mut b, &mut input.map, cells, (ego.x, ego.y));
    if input.map.width > 0 && input.map.height > 0 && !input.map.cells.is_null() {
        fill_cells(b.rest(), cells, scale);
        input.map.cells = cells.0.as_ptr();
        input.map.cells_len = cells.0.len();
    }
    shape
}

// ---------------------------------------------------------------------------
// l2c_plan
// ---------------------------------------------------------------------------

struct PlanState {
    ws: Box<Workspace>,
    ws2: Box<Workspace>,
    input: Box<PlanInput>,
    obstacles: Box<ObstacleSet>,
    out: Box<Output>,
    out2: Box<Output>,
    before: Box<Output>,
    cells: Cells,
}

thread_local! {
    static PLAN: RefCell<Option<PlanState>> = const { RefCell::new(None) };
}

/// Checks one `l2c_plan` result against the contract.
fn check_plan_output(st: Status, params: &Params, before: &Output, out: &Output) {
    assert!(
        Status::from_u32(st as u32).is_some(),
        "unknown status {}",
        st as u32
    );
    if !st.is_success() {
        assert!(
            bytes_of(before) == bytes_of(out),
            "l2c_plan returned {st:?} but wrote its output"
        );
        return;
    }
    assert_eq!(out.valid, 1, "status {st:?} with out.valid = {}", out.valid);
    assert_eq!(out.count as usize, L2C_TIME_POINTS, "status {st:?}: count");
    let mp = &params.mpc;
    for (k, p) in out.points.iter().enumerate() {
        let fields = [
            ("t", p.t),
            ("x", p.x),
            ("y", p.y),
            ("yaw", p.yaw),
            ("v", p.v),
            ("a", p.a),
            ("steer", p.steer),
            ("jerk", p.jerk),
            ("steer_rate", p.steer_rate),
        ];
        for (name, v) in fields {
            assert!(v.is_finite(), "status {st:?}: point {k} {name} = {v}");
        }
        assert!(
            p.jerk >= mp.jerk_min - LIMIT_TOLERANCE && p.jerk <= mp.jerk_max + LIMIT_TOLERANCE,
            "status {st:?}: point {k} jerk {} outside [{}, {}]",
            p.jerk,
            mp.jerk_min,
            mp.jerk_max
        );
        assert!(
            p.steer_rate.abs() <= mp.steer_rate_max + LIMIT_TOLERANCE,
            "status {st:?}: point {k} steer_rate {} beyond {}",
            p.steer_rate,
            mp.steer_rate_max
        );
    }
}

/// The independent checker (`lab2car-check`, through its one lab2car
/// adapter) on one output: point 0 vs `ego`, the vehicle limits of
/// `params`, the loop bound of the sketch (`Tolerances::following`); no
/// obstacles, no map.
fn checker_report(
    params: &Params,
    ego: &lab2car::maneuver::EgoState,
    sketch: &Sketch,
    out: &Output,
) -> chk::Report {
    let xy = sketch_points(sketch);
    Checked::new(params, ego, &xy).check(out)
}

/// The standstill dither (a known defect, counted only): the ADMM's and
/// the IPM's plans dither a around 0 at a standstill, and a step's own
/// chain v_k + a_k tau + jerk_k tau^2 / 2 then dips below 0 between two
/// grid points that both keep v >= 0 (the OCP bounds v only at the grid
/// points). The checker's bicycle stops the car at the dip (its
/// standstill) and restarts it when a turns positive, the plan does not:
/// the speeds differ by up to the dip's depth (1-3 mm/s in the closed
/// loops, 14 mm/s in the fuzzer's `regressions/plan-standstill-dither-*`).
/// True when the worst `kinematic_speed` step is such a step: v_k >= 0,
/// a_k < 0 < jerk_k with the chain's minimum v_k - a_k^2 / (2 jerk_k) < 0
/// inside the step, and point k+1's speed equal to the chain's end (or 0
/// for an end below 0) within the check's tolerance.
fn standstill_dither(r: &chk::Report, out: &Output) -> bool {
    let c = &r.kinematic_speed;
    let Some(k) = c.at else { return false };
    let (Some(p), Some(q)) = (out.points.get(k), out.points.get(k + 1)) else {
        return false;
    };
    let dt = q.t - p.t;
    if !(dt > 0.0 && p.v >= 0.0 && p.a < 0.0 && p.jerk > 0.0) {
        return false;
    }
    let tau = -p.a / p.jerk;
    let v_min = p.v - p.a * p.a / (2.0 * p.jerk);
    let chain_end = p.v + p.a * dt + 0.5 * p.jerk * dt * dt;
    tau < dt && v_min < 0.0 && (q.v - chain_end.max(0.0)).abs() <= c.tolerance
}

/// Checks a successful plan with the independent checker and counts its
/// failures (printed with `L2C_FUZZ_STATS`). Panics (a finding) on every
/// check the library guarantees on every success code: a finite plan,
/// point 0 equal to the ego (position, heading, v, a, steer), the
/// acceleration, jerk, steering and steering-rate limits (an ego beyond a
/// limit may return at the rate limits), the lateral acceleration of the
/// model and of the path, the loop bound of the sketch, and each point
/// following from the one before under the kinematic bicycle; v >= 0 on
/// `L2C_OK`. The speed and the lateral acceleration of the model get
/// `violation_tolerance` of slack (the QP meets its rows to it).
///
/// Counted only: the standstill dither (`standstill_dither`, a known
/// defect) and v < 0 on other success codes than `L2C_OK`. With
/// `L2C_FUZZ_STRICT` set these panic too; with `L2C_FUZZ_CHECK_COUNT_ONLY`
/// set nothing of the checker panics (to measure).
fn check_plan_invariants(
    st: Status,
    params: &Params,
    ego: &lab2car::maneuver::EgoState,
    sketch: &Sketch,
    out: &Output,
) {
    let r = checker_report(params, ego, sketch, out);
    CHECKED.fetch_add(1, Ordering::Relaxed);
    for ((_, c), count) in r.checks().iter().zip(CHECK_FAILED.iter()) {
        if !c.pass {
            count.fetch_add(1, Ordering::Relaxed);
        }
    }
    let dither = !r.kinematic_speed.pass && standstill_dither(&r, out);
    if dither {
        DITHER.fetch_add(1, Ordering::Relaxed);
    }
    if std::env::var_os("L2C_FUZZ_CHECK_COUNT_ONLY").is_some() {
        return;
    }
    let strict = std::env::var_os("L2C_FUZZ_STRICT").is_some();
    let slack = params.mpc.violation_tolerance;
    // `excess` is never NaN (the checker reports a NaN as +infinity).
    let beyond = |c: &chk::Check, tol: f64| c.excess > c.tolerance.max(tol);
    let mut promised = vec![
        ("finite", &r.finite, 0.0),
        ("start_position", &r.start_position, 0.0),
        ("start_heading", &r.start_heading, 0.0),
        ("start_speed", &r.start_speed, 0.0),
        ("start_accel", &r.start_accel, 0.0),
        ("start_steer", &r.start_steer, 0.0),
        ("accel", &r.accel, 0.0),
        ("jerk", &r.jerk, 0.0),
        ("steer", &r.steer, 0.0),
        ("steer_rate", &r.steer_rate, 0.0),
        ("lateral_accel_path", &r.lateral_accel_path, 0.0),
        ("heading_range", &r.heading_range, 0.0),
        ("kinematic_position", &r.kinematic_position, 0.0),
        ("kinematic_heading", &r.kinematic_heading, 0.0),
        ("kinematic_actuator", &r.kinematic_actuator, 0.0),
    ];
    promised.push(("lateral_accel", &r.lateral_accel, slack));
    if st == Status::Ok || strict {
        promised.push(("speed_min", &r.speed_min, slack));
    }
    if !dither || strict {
        promised.push(("kinematic_speed", &r.kinematic_speed, 0.0));
    }
    for (name, c, tol) in &promised {
        if beyond(c, *tol) {
            let k = c.at.unwrap_or(0);
            let around: Vec<String> = out
                .points
                .iter()
                .enumerate()
                .skip(k.saturating_sub(2))
                .take(5)
                .map(|(i, p)| {
                    format!(
                        "  {i}: t {:.3} x {:.4} y {:.4} yaw {:.5} v {:.6} a {:.6} steer {:.5} jerk {:.6} steer_rate {:.5}",
                        p.t, p.x, p.y, p.yaw, p.v, p.a, p.steer, p.jerk, p.steer_rate
                    )
                })
                .collect();
            panic!(
                "status {st:?} (outcome {}, fallback {}): checker `{name}` fails (excess {:e} at point {:?}):\n{r}\nplan around it:\n{}",
                out.outcome,
                out.fallback_reason,
                c.excess,
                c.at,
                around.join("\n")
            );
        }
    }
}

/// Describes the first field in which two outputs differ bitwise.
fn first_difference(a: &Output, b: &Output) -> String {
    let head = |o: &Output| (o.valid, o.outcome, o.count, o.dt.to_bits());
    if head(a) != head(b) {
        return format!("header {:?} vs {:?}", head(a), head(b));
    }
    for (k, (p, q)) in a.points.iter().zip(b.points.iter()).enumerate() {
        if bytes_of(p) != bytes_of(q) {
            return format!("point {k}: {p:?} vs {q:?}");
        }
    }
    for (k, (p, q)) in a.deviation.iter().zip(b.deviation.iter()).enumerate() {
        if bytes_of(p) != bytes_of(q) {
            return format!("deviation {k}: {p:?} vs {q:?}");
        }
    }
    format!("stats: {:?} vs {:?}", a.stats, b.stats)
}

/// Runs `cycles` planning cycles on `ws` (initialised here), the ego of
/// each later cycle taken from the previous plan's point 1. Returns the
/// statuses; `out` holds the last output.
fn plan_cycles(
    ws: &mut Workspace,
    params: &Params,
    input: &mut PlanInput,
    shape: &PlanShape,
    out: &mut Output,
    before: &mut Output,
    check: bool,
) -> [Option<Status>; 3] {
    let mut statuses = [None; 3];
    fill(out, shape.out_fill);
    // SAFETY: `ws` is a valid, exclusive, aligned workspace; `params` a local.
    let st = unsafe { l2c_init(ws, params) };
    if st != Status::Ok {
        assert!(
            matches!(st, Status::ErrInvalidParams | Status::ErrNonFinite),
            "l2c_init returned {st:?}"
        );
        assert_eq!(params.validate(), st);
        return statuses;
    }
    let ego0 = input.ego;
    let time0 = input.time;
    for cycle in 0..shape.cycles.min(statuses.len()) {
        if cycle > 0 {
            let prev_ok = matches!(statuses[cycle - 1], Some(s) if s.is_success());
            if prev_ok {
                let p = out.points[1];
                input.ego.x = p.x;
                input.ego.y = p.y;
                input.ego.heading = p.yaw;
                input.ego.v = p.v.max(0.0);
                input.ego.a = p.a;
                input.ego.steer = p.steer;
                input.time = p.t;
            } else {
                input.time += params.maneuver.dt;
            }
        }
        *before = *out;
        // SAFETY: all pointers are valid, aligned, exclusive boxes; the
        // map cells (if any) are a live buffer of width * height bytes.
        let st = unsafe { l2c_plan(ws, &*input, out) };
        if check {
            record(&PLAN_STATUS, st);
            check_plan_output(st, params, before, out);
            if st.is_success() {
                check_plan_invariants(st, params, &input.ego, &input.sketch, out);
            }
        }
        statuses[cycle] = Some(st);
    }
    input.ego = ego0;
    input.time = time0;
    statuses
}

/// One fuzz iteration of `l2c_plan`: decode, plan 1 to 3 cycles, check the
/// contract, and for some inputs replay on a second workspace and compare
/// bit for bit.
pub fn run_plan(data: &[u8]) {
    PLAN.with(|cell| {
        let mut guard = cell.borrow_mut();
        let state = guard.get_or_insert_with(|| PlanState {
            // SAFETY: all-zero bytes are valid for these plain-data structs
            // (numbers, a NULL pointer, and enums whose zero is a variant).
            ws: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            ws2: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            input: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            obstacles: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            out: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            out2: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            before: unsafe { boxed_zeroed() },
            cells: Cells::default(),
        });
        let mut params = default_params();
        let shape = decode_plan_input(
            data,
            &mut params,
            &mut state.input,
            &mut state.obstacles,
            &mut state.cells,
        );
        let s1 = plan_cycles(
            &mut state.ws,
            &params,
            &mut state.input,
            &shape,
            &mut state.out,
            &mut state.before,
            true,
        );
        if shape.replay {
            let s2 = plan_cycles(
                &mut state.ws2,
                &params,
                &mut state.input,
                &shape,
                &mut state.out2,
                &mut state.before,
                false,
            );
            assert_eq!(s1, s2, "determinism: statuses differ");
            if bytes_of(&*state.out) != bytes_of(&*state.out2) {
                panic!(
                    "determinism: outputs differ (statuses {s1:?}): {}",
                    first_difference(&state.out, &state.out2)
                );
            }
        }
        maybe_print_stats();
    });
}

// ---------------------------------------------------------------------------
// l2c_fit_baseline
// ---------------------------------------------------------------------------

struct FitState {
    baseline: Box<Baseline>,
    baseline2: Box<Baseline>,
    before: Box<Baseline>,
    reference: Box<Baseline>,
    sketch: Box<Sketch>,
}

thread_local! {
    static FIT: RefCell<Option<FitState>> = const { RefCell::new(None) };
}

/// A valid fit of a fixed sketch, used as a realistic previous content.
fn reference_fit(out: &mut Baseline) {
    let pts: Vec<Waypoint> = (0..12)
        .map(|k| Waypoint {
            x: 2.0 * k as f64,
            y: 0.1 * (k * k) as f64,
            t: 0.5 * k as f64,
        })
        .collect();
    let sketch = Sketch::from_points(&pts, true).expect("12 points fit");
    let params = default_params();
    let heading = 0.0f64;
    // SAFETY: valid pointers to live objects.
    let st = unsafe { l2c_fit_baseline(out, &params, &sketch, &heading) };
    assert_eq!(st, Status::Ok);
}

/// The observable result of a fit: length, report, control points and
/// evaluations at `probe` arc lengths (bit patterns).
fn fit_fingerprint(b: &Baseline, probes: &[f64]) -> Vec<u64> {
    let mut v = vec![
        u64::from(b.valid),
        u64::from(b.n_ctrl),
        b.length.to_bits(),
        b.p_min.to_bits(),
        b.p_max.to_bits(),
    ];
    v.extend(bytes_of(&b.report).chunks(8).map(|c| {
        let mut a = [0u8; 8];
        a[..c.len()].copy_from_slice(c);
        u64::from_le_bytes(a)
    }));
    let n = (b.n_ctrl as usize).min(b.ctrl_x.len());
    v.extend(b.ctrl_x[..n].iter().map(|x| x.to_bits()));
    v.extend(b.ctrl_y[..n].iter().map(|x| x.to_bits()));
    for &s in probes {
        let mut pt = SplinePoint::default();
        // SAFETY: valid pointers.
        let st = unsafe { l2c_spline_eval(b, s, &mut pt) };
        v.push(st as u64);
        v.extend(bytes_of(&pt).chunks(8).map(|c| {
            let mut a = [0u8; 8];
            a.copy_from_slice(c);
            u64::from_le_bytes(a)
        }));
    }
    v
}

fn spline_point_finite(pt: &SplinePoint) -> bool {
    [
        pt.p,
        pt.s,
        pt.x,
        pt.y,
        pt.tangent_x,
        pt.tangent_y,
        pt.heading,
        pt.curvature,
        pt.curvature_rate,
    ]
    .iter()
    .all(|v| v.is_finite())
}

/// Checks a fit's result: the error contract, and on success a usable
/// baseline (finite evaluations in the domain, out-of-domain rejected,
/// finite projections of the sketch's points).
fn check_fit(st: Status, before: &Baseline, b: &Baseline, sketch: &Sketch, probes: &[f64]) {
    assert!(
        Status::from_u32(st as u32).is_some(),
        "unknown status {}",
        st as u32
    );
    if !st.is_success() {
        if st == Status::ErrNumerical {
            assert_eq!(b.valid, 0, "ErrNumerical with baseline.valid = {}", b.valid);
        } else {
            assert!(
                bytes_of(before) == bytes_of(b),
                "l2c_fit_baseline returned {st:?} but wrote the baseline"
            );
        }
        return;
    }
    assert!(
        matches!(st, Status::Ok | Status::StationarySketch),
        "fit returned {st:?}"
    );
    assert_eq!(b.valid, 1, "{st:?} with valid = {}", b.valid);
    assert!(
        b.length.is_finite() && b.length >= 0.0,
        "{st:?}: length {}",
        b.length
    );
    for &s in probes {
        let mut pt = SplinePoint::default();
        let sentinel = SplinePoint {
            p: 7.0,
            ..SplinePoint::default()
        };
        pt.p = sentinel.p;
        // SAFETY: valid pointers.
        let e = unsafe { l2c_spline_eval(b, s, &mut pt) };
        if s >= 0.0 && s <= b.length {
            assert_eq!(e, Status::Ok, "eval at s = {s} (length {})", b.length);
            assert!(
                spline_point_finite(&pt),
                "eval at s = {s} (length {}): {pt:?}",
                b.length
            );
        } else {
            assert!(
                matches!(e, Status::ErrOutOfDomain | Status::ErrNonFinite),
                "eval at s = {s} outside [0, {}] returned {e:?}",
                b.length
            );
            assert!(pt == sentinel, "eval error {e:?} wrote its output");
        }
    }
    for w in sketch.valid_points().iter().take(4) {
        let mut fp = FrenetPoint::default();
        // SAFETY: valid pointers.
        let e = unsafe { l2c_spline_project(b, w.x, w.y, &mut fp) };
        assert_eq!(e, Status::Ok, "project ({}, {})", w.x, w.y);
        assert!(
            fp.p.is_finite() && fp.s.is_finite() && fp.n.is_finite() && fp.domain <= 2,
            "project ({}, {}): {fp:?}",
            w.x,
            w.y
        );
        assert!(
            fp.s >= -1e-9 && fp.s <= b.length + 1e-9 * (1.0 + b.length),
            "project ({}, {}): s = {} outside [0, {}]",
            w.x,
            w.y,
            fp.s,
            b.length
        );
    }
}

/// One fuzz iteration of `l2c_fit_baseline`: parameter tweaks, a sketch,
/// an optional (possibly misaligned) heading pointer, and a previous
/// baseline content (garbage or a valid fit); checks the contract, and for
/// some inputs refits into a second baseline and compares the results.
pub fn run_fit_baseline(data: &[u8]) {
    FIT.with(|cell| {
        let mut guard = cell.borrow_mut();
        let state = guard.get_or_insert_with(|| {
            // SAFETY: all-zero bytes are valid for these plain-data structs.
            let mut reference: Box<Baseline> = unsafe { boxed_zeroed() };
            reference_fit(&mut reference);
            FitState {
                // SAFETY: as above.
                baseline: unsafe { boxed_zeroed() },
                // SAFETY: as above.
                baseline2: unsafe { boxed_zeroed() },
                // SAFETY: as above.
                before: unsafe { boxed_zeroed() },
                reference,
                // SAFETY: as above.
                sketch: unsafe { boxed_zeroed() },
            }
        });
        let mut b = Bytes::new(data);
        let header = b.u8();
        let mut params = default_params();
        let n = b.u8() % 8;
        tweak_params(&mut b, &mut params, n.saturating_sub(2), true);
        let off = if b.u8() >= 224 {
            (b.real(-1.1e8, 1.1e8), b.real(-1.1e8, 1.1e8))
        } else {
            (0.0, 0.0)
        };
        let x0 = off.0 + b.real(-50.0, 50.0);
        let y0 = off.1 + b.real(-50.0, 50.0);
        let heading_value = [b.real(-3.5, 3.5), 0.0];
        decode_sketch(&mut b, &mut state.sketch, x0, y0, heading_value[0], off);
        let probe_frac = f64::from(b.u8()) / 255.0;
        let probe_raw = b.real(-1.0, 400.0);

        // Previous contents of the baseline.
        match header & 3 {
            0 => fill(&mut *state.baseline, 0),
            1 => fill(&mut *state.baseline, 0xA5),
            _ => *state.baseline = *state.reference,
        }
        *state.before = *state.baseline;
        // The heading pointer: NULL, valid, or misaligned (must be rejected).
        let heading_ptr: *const f64 = match (header >> 2) & 3 {
            0 => core::ptr::null(),
            3 => heading_value
                .as_ptr()
                .cast::<u8>()
                .wrapping_add(1)
                .cast::<f64>(),
            _ => &heading_value[0],
        };
        // SAFETY: valid, aligned pointers to live objects; the heading
        // pointer is NULL, valid, or misaligned into a live array (the
        // library checks alignment before reading).
        let st =
            unsafe { l2c_fit_baseline(&mut *state.baseline, &params, &*state.sketch, heading_ptr) };
        record(&FIT_STATUS, st);
        if (header >> 2) & 3 == 3 {
            assert_eq!(st, Status::ErrNullPointer, "misaligned heading pointer");
        }
        let len = state.baseline.length;
        let probes = [0.0, len, len * probe_frac, probe_raw, len + 1e-6];
        check_fit(st, &state.before, &state.baseline, &state.sketch, &probes);

        if header & 0x30 == 0x30 && st.is_success() {
            // Determinism, and independence of the previous contents.
            fill(&mut *state.baseline2, header);
            // SAFETY: as above.
            let st2 = unsafe {
                l2c_fit_baseline(&mut *state.baseline2, &params, &*state.sketch, heading_ptr)
            };
            assert_eq!(st, st2, "determinism: statuses differ");
            assert_eq!(
                fit_fingerprint(&state.baseline, &probes),
                fit_fingerprint(&state.baseline2, &probes),
                "determinism: fits differ"
            );
        }
        maybe_print_stats();
    });
}

// ---------------------------------------------------------------------------
// l2c_plan: the sketch's placement relative to the ego
// ---------------------------------------------------------------------------

/// Where `run_placement` puts the sketch relative to the ego, in the ego's
/// frame (x ahead, y to the left); `PLACEMENTS` of them.
const PLACEMENTS: u8 = 8;

struct PlacementState {
    ws: Box<Workspace>,
    input: Box<PlanInput>,
    out: Box<Output>,
    before: Box<Output>,
}

thread_local! {
    static PLACEMENT: RefCell<Option<PlacementState>> = const { RefCell::new(None) };
}

/// Decodes an `l2c_input` whose sketch is a road-like polyline placed
/// relative to the ego: its first waypoint ahead of the ego, behind it,
/// beside it, the sketch reversed against the ego's heading, rotated by
/// any angle, far away (1 km to 30,000 km), starting behind and running
/// through the ego, or starting within the lateral threshold; with
/// timestamps (consistent with a speed, or arbitrary increasing steps) or
/// without. No obstacles, no map; the parameters are the defaults with up
/// to 2 tweaks, the ego's state mostly within the limits' bands.
fn decode_placement(data: &[u8], params: &mut Params, input: &mut PlanInput) {
    let mut b = Bytes::new(data);
    let header = b.u8();
    *params = default_params();
    if header & 0x80 != 0 {
        params.mpc.sqp_max_iterations = 3;
        params.mpc.admm_max_iterations = 60;
    }
    let n = b.u8() % 8;
    tweak_params(&mut b, params, n.saturating_sub(5), false);
    // SAFETY: all-zero bytes are a valid `l2c_input` (numbers and NULL pointers).
    *input = unsafe { core::mem::zeroed() };
    let ego = &mut input.ego;
    ego.x = b.real(-1e4, 1e4);
    ego.y = b.real(-1e4, 1e4);
    ego.heading = b.real(-7.0, 7.0);
    ego.v = b.real(0.0, 35.0);
    ego.a = b.real(-6.0, 3.5);
    // Steering within the lateral limit at the ego's speed, mostly.
    let lat = params.vehicle.wheelbase * params.mpc.lateral_accel_max / ego.v.max(1.0).powi(2);
    ego.steer = b.real(-1.0, 1.0) * lat.atan().min(params.mpc.steer_max);
    let ego = input.ego;
    input.speed_limit = b.real(0.0, 40.0);
    input.time = b.real(-100.0, 100.0);

    // The sketch's origin and direction in the ego's frame.
    let mode = b.u8() % PLACEMENTS;
    let (along, beside, turn) = match mode {
        0 => (b.real(0.0, 150.0), b.real(-2.0, 2.0), b.real(-0.3, 0.3)),
        1 => (b.real(-150.0, 0.0), b.real(-2.0, 2.0), b.real(-0.3, 0.3)),
        2 => (b.real(-20.0, 20.0), b.real(-60.0, 60.0), b.real(-0.3, 0.3)),
        3 => (
            b.real(-50.0, 50.0),
            b.real(-5.0, 5.0),
            core::f64::consts::PI + b.real(-0.5, 0.5),
        ),
        4 => (b.real(-30.0, 30.0), b.real(-30.0, 30.0), b.real(-3.5, 3.5)),
        5 => {
            let r = 10f64.powf(b.real(3.0, 7.5));
            let dir = b.real(-3.5, 3.5);
            (r * dir.cos(), r * dir.sin(), b.real(-3.5, 3.5))
        }
        6 => (b.real(-60.0, -1.0), b.real(-1.0, 1.0), b.real(-0.2, 0.2)),
        _ => (b.real(-10.0, 30.0), b.real(-5.0, 5.0), b.real(-0.6, 0.6)),
    };
    let (c, s) = (ego.heading.cos(), ego.heading.sin());
    let mut x = ego.x + along * c - beside * s;
    let mut y = ego.y + along * s + beside * c;
    let mut h = ego.heading + turn;

    let sketch = &mut input.sketch;
    sketch.count = match b.u8() {
        0..=7 => 1,
        8..=15 => L2C_MAX_WAYPOINTS as u32,
        k => 2 + u32::from(k) % 48,
    };
    sketch.has_timestamps = u32::from(header & 1);
    let timing = (header >> 1) & 3;
    let speed = b.real(0.5, 35.0);
    let mut t = b.real(-1.0, 2.0);
    let spacing = b.real(0.5, 12.0);
    let bend = b.real(-0.25, 0.25);
    for w in sketch.points.iter_mut() {
        *w = Waypoint {
            x: f64::NAN,
            y: f64::NAN,
            t: f64::NAN,
        };
    }
    for w in sketch.points.iter_mut().take(sketch.count as usize) {
        *w = Waypoint { x, y, t };
        let step = spacing * (1.0 + b.real(-0.5, 0.5));
        h += bend + b.real(-0.05, 0.05);
        x += step * h.cos();
        y += step * h.sin();
        t += if timing == 0 {
            b.real(0.05, 2.0)
        } else {
            step / speed
        };
    }
    input.obstacles = core::ptr::null();
    input.obstacle_count = 0;
}

/// One fuzz iteration of the placement target: decode, plan one cycle,
/// check. The status must be a success code, `L2C_ERR_SKETCH_NOT_CONNECTED`
/// or a documented input error the decoded input can have (a coordinate
/// out of range, a NaN or unsorted timestamps from the specials of
/// `Bytes::real`, an ego beyond a limit's band);
/// on an error the output is untouched; on every success code the
/// contract checks of `l2c_plan` and the independent checker
/// (`check_plan_invariants`: point 0 is the ego) hold.
pub fn run_placement(data: &[u8]) {
    PLACEMENT.with(|cell| {
        let mut guard = cell.borrow_mut();
        let state = guard.get_or_insert_with(|| PlacementState {
            // SAFETY: all-zero bytes are valid for these plain-data structs.
            ws: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            input: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            out: unsafe { boxed_zeroed() },
            // SAFETY: as above.
            before: unsafe { boxed_zeroed() },
        });
        let mut params = default_params();
        decode_placement(data, &mut params, &mut state.input);
        // SAFETY: `ws` is a valid, exclusive, aligned workspace; `params` a local.
        let st = unsafe { l2c_init(&mut *state.ws, &params) };
        if st != Status::Ok {
            assert!(
                matches!(st, Status::ErrInvalidParams | Status::ErrNonFinite),
                "l2c_init returned {st:?}"
            );
            return;
        }
        fill(&mut *state.out, data.first().copied().unwrap_or(0) & 0x40);
        *state.before = *state.out;
        // SAFETY: valid, aligned, exclusive boxes; no obstacles, no map.
        let st = unsafe { l2c_plan(&mut *state.ws, &*state.input, &mut *state.out) };
        record(&PLAN_STATUS, st);
        assert!(
            st.is_success()
                || matches!(
                    st,
                    Status::ErrSketchNotConnected
                        | Status::ErrOutOfRange
                        | Status::ErrNonFinite
                        | Status::ErrUnsortedTimestamps
                        | Status::ErrEgoAccel
                        | Status::ErrEgoSteer
                        | Status::ErrEgoLateralAccel
                ),
            "placement: unexpected status {st:?}"
        );
        check_plan_output(st, &params, &state.before, &state.out);
        if st.is_success() {
            check_plan_invariants(
                st,
                &params,
                &state.input.ego,
                &state.input.sketch,
                &state.out,
            );
        }
        maybe_print_stats();
    });
}
