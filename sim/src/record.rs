//! Record and replay of one planning cycle, for bug reports from the field:
//! a cycle's complete input (parameters, sketch, ego state, speed limit,
//! obstacle predictions, the drivable map, the time, and the MPC's warm
//! start, the only state lab2car carries between cycles, `l2c_warm_start`)
//! is written to a text file; replaying it through `l2c_plan` on a fresh
//! workspace reproduces the output bit for bit, which the file's output
//! digest confirms.
//!
//! Format (UTF-8 lines, `key value...`): every f64 as the 16 hex digits of
//! its IEEE-754 bits (exact, including -0.0), integers in decimal; the map's
//! cells run-length encoded. The first line is `lab2car-cycle 1`.

use std::fmt::Write as _;

use lab2car::config::{
    L2C_HORIZON, L2C_MAX_HULL_POINTS, L2C_MAX_OBSTACLES, L2C_MPC_ROWS, L2C_TIME_POINTS,
};
use lab2car::ffi::{PlanInput, WarmStartState};
use lab2car::mpc::output::Output;
use lab2car::obstacles::ObstacleSet;
use lab2car::{Params, Sketch, Status, Waypoint};

use crate::capi::{map_input, CWorkspace};
use crate::closed_loop::CycleInput;
use crate::world::Grid;

/// The f64 fields of `Params`, in the file's order.
fn param_reals(p: &mut Params) -> Vec<&mut f64> {
    let (v, b, m, c) = (&mut p.vehicle, &mut p.baseline, &mut p.maneuver, &mut p.mpc);
    let w = &mut c.weights;
    vec![
        &mut v.front_length,
        &mut v.rear_length,
        &mut v.width,
        &mut v.wheelbase,
        &mut b.dist_max,
        &mut b.c_reg,
        &mut b.extension_behind,
        &mut b.merge_distance,
        &mut m.dt,
        &mut m.lateral_threshold,
        &mut m.longitudinal_threshold,
        &mut m.min_tube_width,
        &mut m.longitudinal_margin,
        &mut m.tube_knot_spacing,
        &mut m.tube_smoothing,
        &mut m.soft_clearance,
        &mut m.ray_spacing,
        &mut m.hull_spacing,
        &mut w.progress,
        &mut w.speed_ref,
        &mut w.accel_ref,
        &mut w.cruise,
        &mut w.speed_limit,
        &mut w.lateral,
        &mut w.heading,
        &mut w.accel,
        &mut w.jerk,
        &mut w.steer,
        &mut w.steer_rate,
        &mut w.lateral_accel,
        &mut w.terminal,
        &mut w.hard_slack,
        &mut w.soft_tube,
        &mut c.jerk_min,
        &mut c.jerk_max,
        &mut c.steer_rate_max,
        &mut c.steer_max,
        &mut c.accel_min,
        &mut c.accel_max,
        &mut c.lateral_accel_max,
        &mut c.fallback_accel,
        &mut c.admm_tolerance,
        &mut c.sqp_tolerance,
        &mut c.violation_tolerance,
    ]
}

/// The u32 fields of `Params`, in the file's order.
fn param_words(p: &mut Params) -> Vec<&mut u32> {
    vec![
        &mut p.baseline.projection_samples_per_unit,
        &mut p.baseline.projection_iterations,
        &mut p.maneuver.configuration,
        &mut p.maneuver.tube_qp_max_iterations,
        &mut p.mpc.sqp_max_iterations,
        &mut p.mpc.admm_max_iterations,
        &mut p.mpc.rk4_substeps,
        &mut p.mpc.fixed_iterations,
    ]
}

/// An exact digest of everything in an output: FNV-1a over its `Debug`
/// text (Rust prints every f64 with the shortest digits that read back to
/// the same bits, and prints -0.0 as such, so equal text means equal bits).
pub fn output_digest(status: Status, out: &Output) -> u64 {
    let text = format!("{status:?} {out:?}");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Hex bits of an f64.
fn hx(v: f64) -> String {
    format!("{:016x}", v.to_bits())
}

/// Writes a cycle record.
pub fn write_record(c: &CycleInput) -> String {
    let mut s = String::from("lab2car-cycle 1\n");
    let mut p = c.params;
    let reals: Vec<String> = param_reals(&mut p).into_iter().map(|v| hx(*v)).collect();
    let words: Vec<String> = param_words(&mut p)
        .into_iter()
        .map(|v| v.to_string())
        .collect();
    let _ = writeln!(s, "params_real {}", reals.join(" "));
    let _ = writeln!(s, "params_word {}", words.join(" "));
    let e = &c.ego;
    let _ = writeln!(
        s,
        "ego {} {} {} {} {} {}",
        hx(e.x),
        hx(e.y),
        hx(e.heading),
        hx(e.v),
        hx(e.a),
        hx(e.steer)
    );
    let _ = writeln!(s, "speed_limit {}", hx(c.speed_limit));
    let _ = writeln!(s, "time {}", hx(c.time));
    let _ = writeln!(s, "sketch {} {}", u8::from(c.timed), c.sketch.len());
    for w in &c.sketch {
        let _ = writeln!(s, "wp {} {} {}", hx(w[0]), hx(w[1]), hx(w[2]));
    }
    let set = &c.obstacles;
    let count = (set.count as usize).min(L2C_MAX_OBSTACLES);
    let _ = writeln!(s, "obstacles {count}");
    for o in &set.obstacles[..count] {
        let _ = writeln!(s, "obstacle {} {}", o.id, o.class);
        for st in &o.steps {
            let n = (st.count as usize).min(L2C_MAX_HULL_POINTS);
            let pts: Vec<String> = st.points[..n]
                .iter()
                .map(|q| format!("{} {}", hx(q[0]), hx(q[1])))
                .collect();
            let _ = writeln!(s, "hull {n} {}", pts.join(" "));
        }
    }
    match &c.map {
        Some(g) => {
            let _ = writeln!(
                s,
                "map {} {} {} {} {}",
                g.width,
                g.height,
                hx(g.resolution),
                hx(g.origin_x),
                hx(g.origin_y)
            );
            // Run-length encoding: (value, run) pairs.
            let mut runs = Vec::new();
            let mut i = 0;
            while i < g.cells.len() {
                let v = g.cells[i];
                let mut j = i;
                while j < g.cells.len() && g.cells[j] == v {
                    j += 1;
                }
                runs.push(format!("{v}:{}", j - i));
                i = j;
            }
            let _ = writeln!(s, "cells {}", runs.join(" "));
        }
        None => {
            let _ = writeln!(s, "map none");
        }
    }
    let w = &c.warm;
    let _ = writeln!(
        s,
        "warm {} {} {} {}",
        w.valid,
        hx(w.time),
        hx(w.dt),
        hx(w.rho)
    );
    let controls: Vec<String> = w
        .controls
        .iter()
        .map(|u| format!("{} {}", hx(u[0]), hx(u[1])))
        .collect();
    let _ = writeln!(s, "warm_u {}", controls.join(" "));
    let multipliers: Vec<String> = w.multipliers.iter().flatten().map(|&y| hx(y)).collect();
    let _ = writeln!(s, "warm_y {}", multipliers.join(" "));
    let _ = writeln!(
        s,
        "expect {} {:016x}",
        c.status as u32,
        output_digest(c.status, &c.output)
    );
    s
}

/// A parsed record: the input, and the expected status and output digest.
pub struct Record {
    /// The cycle's input (its `output` field is left zeroed, `status` Ok).
    pub input: CycleInput,
    /// The status code recorded.
    pub expected_status: u32,
    /// The output digest recorded.
    pub expected_digest: u64,
}

/// Token reader over one record line.
struct Line<'a> {
    key: &'a str,
    rest: std::str::SplitWhitespace<'a>,
}

impl<'a> Line<'a> {
    fn real(&mut self) -> Result<f64, String> {
        let t = self
            .rest
            .next()
            .ok_or(format!("{}: missing value", self.key))?;
        u64::from_str_radix(t, 16)
            .map(f64::from_bits)
            .map_err(|_| format!("{}: bad hex float {t:?}", self.key))
    }
    fn int<T: std::str::FromStr>(&mut self) -> Result<T, String> {
        let t = self
            .rest
            .next()
            .ok_or(format!("{}: missing value", self.key))?;
        t.parse()
            .map_err(|_| format!("{}: bad integer {t:?}", self.key))
    }
}

/// Parses a record written by `write_record`.
pub fn parse_record(text: &str) -> Result<Record, String> {
    let mut lines = text.lines();
    if lines.next() != Some("lab2car-cycle 1") {
        return Err("not a lab2car-cycle 1 record".into());
    }
    let mut next = |want: &str| -> Result<Line<'_>, String> {
        let l = lines.next().ok_or(format!("missing line {want:?}"))?;
        let mut it = l.split_whitespace();
        let key = it.next().unwrap_or("");
        if key != want {
            return Err(format!("expected {want:?}, found {key:?}"));
        }
        Ok(Line { key, rest: it })
    };
    let mut params = Params::default();
    let mut l = next("params_real")?;
    for f in param_reals(&mut params) {
        *f = l.real()?;
    }
    let mut l = next("params_word")?;
    for f in param_words(&mut params) {
        *f = l.int()?;
    }
    let mut l = next("ego")?;
    let ego = lab2car::maneuver::EgoState {
        x: l.real()?,
        y: l.real()?,
        heading: l.real()?,
        v: l.real()?,
        a: l.real()?,
        steer: l.real()?,
    };
    let speed_limit = next("speed_limit")?.real()?;
    let time = next("time")?.real()?;
    let mut l = next("sketch")?;
    let timed = l.int::<u8>()? == 1;
    let n: usize = l.int()?;
    if n > 10_000 {
        return Err("sketch: too many waypoints".into());
    }
    let mut sketch = Vec::with_capacity(n);
    for _ in 0..n {
        let mut l = next("wp")?;
        sketch.push([l.real()?, l.real()?, l.real()?]);
    }
    let mut obstacles = Box::new(ObstacleSet::EMPTY);
    let count: usize = next("obstacles")?.int()?;
    if count > L2C_MAX_OBSTACLES {
        return Err("obstacles: more than L2C_MAX_OBSTACLES".into());
    }
    obstacles.count = count as u32;
    for o in obstacles.obstacles.iter_mut().take(count) {
        let mut l = next("obstacle")?;
        o.id = l.int()?;
        o.class = l.int()?;
        for st in o.steps.iter_mut().take(L2C_TIME_POINTS) {
            let mut l = next("hull")?;
            let n: usize = l.int()?;
            if n > L2C_MAX_HULL_POINTS {
                return Err("hull: more than L2C_MAX_HULL_POINTS".into());
            }
            st.count = n as u32;
            for q in st.points.iter_mut().take(n) {
                *q = [l.real()?, l.real()?];
            }
        }
    }
    let mut l = next("map")?;
    let map = match l.rest.clone().next() {
        Some("none") => None,
        _ => {
            let width: usize = l.int()?;
            let height: usize = l.int()?;
            let (resolution, origin_x, origin_y) = (l.real()?, l.real()?, l.real()?);
            let total = width
                .checked_mul(height)
                .filter(|&t| t <= 1 << 28)
                .ok_or("map: too many cells")?;
            let mut cells = Vec::with_capacity(total);
            let l = next("cells")?;
            for run in l.rest {
                let (v, n) = run.split_once(':').ok_or("cells: bad run")?;
                let v: u8 = v.parse().map_err(|_| "cells: bad value")?;
                let n: usize = n.parse().map_err(|_| "cells: bad length")?;
                if cells.len() + n > total {
                    return Err("cells: more than width x height".into());
                }
                cells.resize(cells.len() + n, v);
            }
            if cells.len() != total {
                return Err("cells: fewer than width x height".into());
            }
            Some(Grid {
                width,
                height,
                resolution,
                origin_x,
                origin_y,
                cells,
            })
        }
    };
    let mut l = next("warm")?;
    let mut warm = WarmStartState {
        valid: l.int()?,
        reserved: 0,
        time: l.real()?,
        dt: l.real()?,
        rho: l.real()?,
        controls: [[0.0; 2]; L2C_HORIZON],
        multipliers: [[0.0; L2C_MPC_ROWS]; L2C_TIME_POINTS],
    };
    let mut l = next("warm_u")?;
    for u in warm.controls.iter_mut() {
        *u = [l.real()?, l.real()?];
    }
    let mut l = next("warm_y")?;
    for y in warm.multipliers.iter_mut().flatten() {
        *y = l.real()?;
    }
    let mut l = next("expect")?;
    let expected_status: u32 = l.int()?;
    let digest = l.rest.next().ok_or("expect: missing digest")?;
    let expected_digest = u64::from_str_radix(digest, 16).map_err(|_| "expect: bad digest")?;
    Ok(Record {
        input: CycleInput {
            params,
            sketch,
            timed,
            ego,
            speed_limit,
            obstacles,
            map,
            time,
            warm,
            status: Status::Ok,
            output: Box::new(Output::ZEROED),
        },
        expected_status,
        expected_digest,
    })
}

/// Replays a record through the C ABI, as a C stack would: a fresh
/// workspace from `l2c_init` with the recorded parameters, the recorded warm
/// start by `l2c_set_warm_start`, then `l2c_plan` on the recorded input.
/// Returns the status, the output, and whether both match the recording bit
/// for bit.
pub fn replay(record: &Record) -> Result<(Status, Box<Output>, bool), String> {
    let c = &record.input;
    let mut ws = CWorkspace::new(&c.params)
        .map_err(|e| format!("l2c_init rejected the recorded parameters: {e:?}"))?;
    let st = ws.set_warm_start(&c.warm);
    if st != Status::Ok {
        return Err(format!(
            "l2c_set_warm_start rejected the recorded warm start: {st:?}"
        ));
    }
    let wps: Vec<Waypoint> = c
        .sketch
        .iter()
        .map(|w| Waypoint {
            x: w[0],
            y: w[1],
            t: w[2],
        })
        .collect();
    let sketch = Sketch::from_points(&wps, c.timed).ok_or("sketch beyond capacity")?;
    // `cells` of the map input borrow `c.map`, and `obstacles` borrows
    // `c.obstacles`, both alive until the end of this function.
    let obstacles = c.obstacles.valid();
    let input = Box::new(PlanInput {
        ego: c.ego,
        speed_limit: c.speed_limit,
        sketch,
        obstacles: obstacles.as_ptr(),
        obstacle_count: obstacles.len() as u32,
        reserved: 0,
        map: map_input(c.map.as_ref()),
        time: c.time,
    });
    let mut out = Box::new(Output::ZEROED);
    let status = ws.plan(&input, &mut out);
    let same = status as u32 == record.expected_status
        && output_digest(status, &out) == record.expected_digest;
    Ok((status, out, same))
}
