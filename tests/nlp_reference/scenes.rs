//! Reference scenes of the MPC optimality check (issue: "on at least 20
//! reference problems, with and without active constraints, the SQP's cost
//! is within 1e-3 relative of a reference NLP solution obtained another
//! way"), shared by `examples/dump_ocp.rs` (writes `problems.json`) and
//! `tests/mpc_optimality.rs` (checks the library against `solutions.json`)
//! through `#[path]` includes. Also: the JSON writer of one OCP, a minimal
//! JSON reader (the crate has no JSON dev-dependency), and the rebuild of
//! the OCP (maneuver, curvature table, parameters, x0) from its JSON.
//!
//! Everything is deterministic: fixed sketches, obstacles and maps, default
//! parameters except where a scene says otherwise.
#![allow(dead_code)]
#![allow(clippy::needless_range_loop)]

use lab2car::config::{Configuration, L2C_HORIZON, L2C_MAX_TUBE_KNOTS, L2C_TIME_POINTS};
use lab2car::maneuver::{EgoState, Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::mpc::curvature::{CurvatureTable, L2C_MAX_CURVATURE_SAMPLES};
use lab2car::mpc::model::State;
use lab2car::mpc::ocp::{OcpContext, Row, ROWS};
use lab2car::mpc::output::Output;
use lab2car::mpc::solve::MpcScratch;
use lab2car::mpc::sqp;
use lab2car::obstacles::{HullStep, Obstacle, ObstacleClass, ObstacleSet};
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::{Baseline, Params, Sketch, Status, Waypoint};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// One reference scene: the pipeline's whole input.
pub struct Scene {
    /// Unique name (the key in both JSON files).
    pub name: String,
    /// The sketch.
    pub sketch: Sketch,
    /// Obstacle predictions.
    pub obstacles: Box<ObstacleSet>,
    /// Raster cells (row-major) when `map` is set.
    pub cells: Vec<u8>,
    /// (width, height, resolution, origin x, origin y).
    pub map: Option<(usize, usize, f64, f64, f64)>,
    /// Ego state.
    pub ego: EgoState,
    /// Speed limit [m/s].
    pub speed_limit: f64,
    /// Parameters of the plan (the OCP's definition).
    pub params: Params,
}

/// The pipeline's buffers for one scene, boxed, with the result.
pub struct Run {
    pub status: Status,
    pub output: Box<Output>,
    pub baseline: Box<Baseline>,
    pub maneuver: Box<Maneuver>,
    pub mpc: Box<MpcScratch>,
}

impl Run {
    /// The initial state the MPC used (as `solve_maneuver` builds it).
    pub fn x0(&self, scene: &Scene) -> State {
        [
            self.maneuver.ego.s,
            self.maneuver.ego.n,
            self.maneuver.ego_heading_error,
            scene.ego.v,
            scene.ego.a,
            scene.ego.steer,
        ]
    }
}

/// Runs the whole plan (fresh buffers, time 0) on `scene` with `params`.
pub fn run(scene: &Scene, params: &Params) -> Run {
    let mut baseline = Box::new(Baseline::zeroed());
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut maneuver = Box::new(Maneuver::ZEROED);
    let mut mpc = Box::new(MpcScratch::new());
    let mut output = Box::new(Output::ZEROED);
    let map = scene
        .map
        .map(|(w, h, res, x0, y0)| RasterView::new(&scene.cells, w, h, res, x0, y0).unwrap());
    let input = ManeuverInput {
        ego: scene.ego,
        speed_limit: scene.speed_limit,
        obstacles: scene.obstacles.valid(),
        map,
    };
    let mut b = PlanBuffers {
        params,
        baseline: &mut baseline,
        maneuver_scratch: &mut scratch,
        maneuver: &mut maneuver,
        mpc: &mut mpc,
    };
    let status = plan(&mut b, &scene.sketch, &input, 0.0, &mut output);
    Run {
        status,
        output,
        baseline,
        maneuver,
        mpc,
    }
}

// ---------------------------------------------------------------------------
// Scene construction

/// A sketch along (x(t), y(t)) at 2 Hz over 8 s (17 waypoints).
fn timed(f: impl Fn(f64) -> (f64, f64)) -> Sketch {
    let pts: Vec<Waypoint> = (0..=16)
        .map(|k| {
            let t = 0.5 * k as f64;
            let (x, y) = f(t);
            Waypoint { x, y, t }
        })
        .collect();
    Sketch::from_points(&pts, true).unwrap()
}

/// A path (no timestamps) through (x(q), y(q)) for q = 0..=count-1.
fn path(count: usize, f: impl Fn(f64) -> (f64, f64)) -> Sketch {
    let pts: Vec<Waypoint> = (0..count)
        .map(|k| {
            let (x, y) = f(k as f64);
            Waypoint { x, y, t: 0.0 }
        })
        .collect();
    Sketch::from_points(&pts, false).unwrap()
}

/// An arc of radius r (> 0 left, < 0 right) from the origin along +x at speed v.
fn arc(r: f64, v: f64) -> impl Fn(f64) -> (f64, f64) {
    move |t: f64| {
        let a = v * t / r;
        (r * a.sin(), r * (1.0 - a.cos()))
    }
}

fn scene(name: &str, sketch: Sketch, v0: f64) -> Scene {
    let p0 = sketch.points[0];
    let p1 = sketch.points[1];
    Scene {
        name: name.to_string(),
        sketch,
        obstacles: Box::new(ObstacleSet::EMPTY),
        cells: Vec::new(),
        map: None,
        ego: EgoState {
            x: p0.x,
            y: p0.y,
            heading: (p1.y - p0.y).atan2(p1.x - p0.x),
            v: v0,
            ..Default::default()
        },
        speed_limit: 15.0,
        params: Params::default(),
    }
}

/// Rectangle hull (centre, heading, length, width), counter-clockwise.
fn rect(cx: f64, cy: f64, h: f64, l: f64, w: f64) -> HullStep {
    let (c, s) = (h.cos(), h.sin());
    let mut step = HullStep::EMPTY;
    step.count = 4;
    for (i, (a, b)) in [(0.5, -0.5), (0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5)]
        .iter()
        .enumerate()
    {
        let (dx, dy) = (a * l, b * w);
        step.points[i] = [cx + c * dx - s * dy, cy + s * dx + c * dy];
    }
    step
}

/// Adds an obstacle whose hull at step k (t = 0.2 k) is `steps(t)`.
fn add_obstacle(sc: &mut Scene, class: ObstacleClass, steps: impl Fn(f64) -> HullStep) {
    let i = sc.obstacles.count as usize;
    let mut ob = Obstacle::EMPTY;
    ob.id = 1000 + i as u32;
    ob.class = class as u32;
    for k in 0..L2C_TIME_POINTS {
        ob.steps[k] = steps(0.2 * k as f64);
    }
    sc.obstacles.obstacles[i] = ob;
    sc.obstacles.count += 1;
}

/// A 0.25 m raster over [x0, x0 + w res] x [y0, y0 + h res], drivable where `f` says so.
fn set_map(sc: &mut Scene, x0: f64, y0: f64, w: usize, h: usize, f: impl Fn(f64, f64) -> bool) {
    let res = 0.25;
    sc.cells = vec![0; w * h];
    for j in 0..h {
        for i in 0..w {
            let (x, y) = (x0 + (i as f64 + 0.5) * res, y0 + (j as f64 + 0.5) * res);
            sc.cells[j * w + i] = u8::from(f(x, y));
        }
    }
    sc.map = Some((w, h, res, x0, y0));
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The reference scenes (deterministic; names unique).
pub fn scenes() -> Vec<Scene> {
    let mut out = Vec::new();

    // Free driving: tracking on straight and curved sketches, no obstacles.
    for &(v, v0) in &[
        (3.0, 1.5),
        (6.0, 4.0),
        (9.0, 11.0),
        (12.0, 9.0),
        (15.0, 13.0),
    ] {
        out.push(scene(
            &format!("straight_v{v}_from_{v0}"),
            timed(move |t| (v * t, 0.0)),
            v0,
        ));
    }
    {
        let mut sc = scene("straight_offset_v8", timed(|t| (8.0 * t, 0.0)), 8.0);
        sc.ego.y = 0.8;
        sc.ego.heading = 0.05;
        sc.ego.steer = -0.02;
        out.push(sc);
    }
    out.push(scene("arc_r40_v8", timed(arc(40.0, 8.0)), 7.0));
    out.push(scene("arc_r60_v12", timed(arc(60.0, 12.0)), 12.5));
    out.push(scene("arc_right_r30_v6", timed(arc(-30.0, 6.0)), 5.0));
    out.push(scene(
        "lane_change_v10",
        timed(|t| (10.0 * t, 3.5 * smoothstep((t - 1.5) / 4.0))),
        10.0,
    ));
    {
        let mut sc = scene("arc_heading_error_v7", timed(arc(35.0, 7.0)), 7.0);
        sc.ego.heading += 0.12;
        sc.ego.a = 0.5;
        out.push(sc);
    }
    out.push(scene(
        "decelerate_v10",
        timed(|t| {
            let tt = t.min(6.0);
            (10.0 * tt - 10.0 / 12.0 * tt * tt + 2.0 * (t - tt), 0.0)
        }),
        10.0,
    ));

    // Lateral acceleration limit (v^2 / R above 4 m/s^2).
    out.push(scene("latacc_r25_v11", timed(arc(25.0, 11.0)), 11.0));
    out.push(scene("latacc_right_r20_v10", timed(arc(-20.0, 10.0)), 9.0));

    // Speed limit below the sketch's speed (soft row).
    {
        let mut sc = scene("speed_limit_v14_lim10", timed(|t| (14.0 * t, 0.0)), 12.0);
        sc.speed_limit = 10.0;
        out.push(sc);
    }

    // Paths: cruise to the speed limit, domain end.
    {
        let mut sc = scene("path_cruise_lim12", path(26, |q| (5.0 * q, 0.0)), 8.0);
        sc.speed_limit = 12.0;
        out.push(sc);
    }
    {
        let mut sc = scene("path_domain_end", path(9, |q| (5.0 * q, 0.0)), 8.0);
        sc.speed_limit = 12.0;
        out.push(sc);
    }
    {
        let mut sc = scene(
            "path_curve_lim9",
            path(25, |q| {
                let a = 4.0 * q / 30.0;
                (30.0 * a.sin(), 30.0 * (1.0 - a.cos()))
            }),
            6.0,
        );
        sc.speed_limit = 9.0;
        out.push(sc);
    }

    // Lead cars (front bumper bound).
    {
        let mut sc = scene("lead_stopped_v10", timed(|t| (10.0 * t, 0.0)), 10.0);
        add_obstacle(&mut sc, ObstacleClass::Vehicle, |_| {
            rect(48.0, 0.0, 0.0, 4.5, 1.9)
        });
        out.push(sc);
    }
    {
        let mut sc = scene("lead_slow_v10", timed(|t| (10.0 * t, 0.0)), 10.0);
        add_obstacle(&mut sc, ObstacleClass::Vehicle, |t| {
            rect(22.0 + 5.0 * t, 0.0, 0.0, 4.5, 1.9)
        });
        out.push(sc);
    }
    {
        let mut sc = scene("lead_braking_v12", timed(|t| (12.0 * t, 0.0)), 12.0);
        add_obstacle(&mut sc, ObstacleClass::Vehicle, |t| {
            let tb = t.min(2.0);
            rect(32.5 + 12.0 * tb - 3.0 * tb * tb, 0.0, 0.0, 4.5, 1.9)
        });
        sc.params.maneuver.configuration = Configuration::StayBehind as u32;
        out.push(sc);
    }
    {
        let mut sc = scene("lead_on_arc_v8", timed(arc(50.0, 8.0)), 8.0);
        add_obstacle(&mut sc, ObstacleClass::Vehicle, |t| {
            let a = (18.0 + 4.0 * t) / 50.0;
            rect(50.0 * a.sin(), 50.0 * (1.0 - a.cos()), a, 4.5, 1.9)
        });
        out.push(sc);
    }

    // Lateral obstacles (tubes).
    {
        let mut sc = scene("parked_right_v9", timed(|t| (9.0 * t, 0.0)), 9.0);
        add_obstacle(&mut sc, ObstacleClass::Vehicle, |_| {
            rect(35.0, -2.3, 0.0, 4.5, 1.9)
        });
        out.push(sc);
    }
    {
        let mut sc = scene("parked_left_arc_v7", timed(arc(-45.0, 7.0)), 7.0);
        add_obstacle(&mut sc, ObstacleClass::StaticObject, |_| {
            let a: f64 = 30.0 / 45.0;
            let (cx, cy) = (45.0 * a.sin(), -45.0 * (1.0 - a.cos()));
            // 2.1 m to the left of the arc (normal of a right turn at angle -a).
            rect(cx - 2.1 * a.sin(), cy + 2.1 * a.cos(), -a, 2.0, 1.0)
        });
        out.push(sc);
    }
    {
        let mut sc = scene("pedestrian_crossing_v8", timed(|t| (8.0 * t, 0.0)), 8.0);
        add_obstacle(&mut sc, ObstacleClass::Pedestrian, |t| {
            rect(42.0, -7.0 + 1.4 * t, 0.0, 0.6, 0.6)
        });
        out.push(sc);
    }
    {
        let mut sc = scene("pedestrian_roadside_v6", timed(|t| (6.0 * t, 0.0)), 6.0);
        add_obstacle(&mut sc, ObstacleClass::Pedestrian, |t| {
            rect(20.0 + 1.0 * t, 1.9, 0.0, 0.6, 0.6)
        });
        out.push(sc);
    }

    // Drivable maps (tubes from the raster).
    {
        let mut sc = scene("map_offset_corridor_v8", timed(|t| (8.0 * t, 0.0)), 8.0);
        sc.params.maneuver.configuration = Configuration::Map as u32;
        set_map(&mut sc, -20.0, -8.0, 560, 64, |_, y| {
            (-1.5..3.0).contains(&y)
        });
        out.push(sc);
    }
    {
        let mut sc = scene("map_narrowing_v10", timed(|t| (10.0 * t, 0.0)), 10.0);
        sc.params.maneuver.configuration = Configuration::Map as u32;
        set_map(&mut sc, -20.0, -8.0, 560, 64, |x, y| {
            if (30.0..50.0).contains(&x) {
                (-1.3..1.5).contains(&y)
            } else {
                (-3.0..3.0).contains(&y)
            }
        });
        out.push(sc);
    }
    {
        let mut sc = scene("map_arc_lane_v9", timed(arc(60.0, 9.0)), 9.0);
        set_map(&mut sc, -20.0, -10.0, 480, 240, |x, y| {
            let d = (x * x + (y - 60.0) * (y - 60.0)).sqrt();
            // Left edge 1.6 m, right edge 2.6 m from the arc (n = 60 - d).
            (60.0 - 1.6..60.0 + 2.6).contains(&d)
        });
        out.push(sc);
    }
    out
}

// ---------------------------------------------------------------------------
// JSON writing

/// f64 in full precision (shortest round trip), JSON-extended infinities.
pub fn num(v: f64) -> String {
    if v.is_nan() {
        "NaN".to_string()
    } else if v == f64::INFINITY {
        "Infinity".to_string()
    } else if v == f64::NEG_INFINITY {
        "-Infinity".to_string()
    } else {
        format!("{v:?}")
    }
}

fn arr(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(","))
}

fn arr2<const M: usize>(v: &[[f64; M]]) -> String {
    let parts: Vec<String> = v.iter().map(|r| arr(r)).collect();
    format!("[{}]", parts.join(","))
}

fn arr_u32(v: &[u32]) -> String {
    let parts: Vec<String> = v.iter().map(|x| x.to_string()).collect();
    format!("[{}]", parts.join(","))
}

/// Everything the OCP reads from the parameters.
pub fn params_json(p: &Params) -> String {
    let v = &p.vehicle;
    let m = &p.mpc;
    let w = &m.weights;
    format!(
        concat!(
            "{{\"vehicle\":{{\"front_length\":{},\"rear_length\":{},\"width\":{},\"wheelbase\":{}}},",
            "\"weights\":{{\"progress\":{},\"speed_ref\":{},\"accel_ref\":{},\"cruise\":{},",
            "\"speed_limit\":{},\"lateral\":{},\"heading\":{},\"accel\":{},\"jerk\":{},",
            "\"steer\":{},\"steer_rate\":{},\"lateral_accel\":{},\"terminal\":{},",
            "\"hard_slack\":{},\"soft_tube\":{}}},",
            "\"jerk_min\":{},\"jerk_max\":{},\"steer_rate_max\":{},\"steer_max\":{},",
            "\"accel_min\":{},\"accel_max\":{},\"lateral_accel_max\":{},\"fallback_accel\":{},",
            "\"rk4_substeps\":{},\"soft_clearance\":{},",
            "\"sqp_max_iterations\":{},\"admm_max_iterations\":{},\"admm_tolerance\":{},",
            "\"sqp_tolerance\":{}}}"
        ),
        num(v.front_length),
        num(v.rear_length),
        num(v.width),
        num(v.wheelbase),
        num(w.progress),
        num(w.speed_ref),
        num(w.accel_ref),
        num(w.cruise),
        num(w.speed_limit),
        num(w.lateral),
        num(w.heading),
        num(w.accel),
        num(w.jerk),
        num(w.steer),
        num(w.steer_rate),
        num(w.lateral_accel),
        num(w.terminal),
        num(w.hard_slack),
        num(w.soft_tube),
        num(m.jerk_min),
        num(m.jerk_max),
        num(m.steer_rate_max),
        num(m.steer_max),
        num(m.accel_min),
        num(m.accel_max),
        num(m.lateral_accel_max),
        num(m.fallback_accel),
        m.rk4_substeps,
        num(p.maneuver.soft_clearance),
        m.sqp_max_iterations,
        m.admm_max_iterations,
        num(m.admm_tolerance),
        num(m.sqp_tolerance),
    )
}

/// Classes of OCP rows, for the "active constraints" report.
pub const ROW_CLASSES: [&str; 9] = [
    "jerk",
    "steer_rate",
    "accel",
    "steer",
    "speed",
    "lateral_accel",
    "frenet",
    "front",
    "rear",
];

/// Name of row i's class (tube rows split into hard and soft activity by the caller).
pub fn row_class(i: usize) -> &'static str {
    ROW_CLASSES.get(i).copied().unwrap_or("tube")
}

/// Row classes active at (x, u): within `tol` of (or beyond) a hard bound,
/// or inside a soft penalty zone by more than `tol`.
pub fn active_rows(
    ctx: &OcpContext,
    x: &[State; L2C_HORIZON + 1],
    u: &[[f64; 2]; L2C_HORIZON],
    tol: f64,
) -> Vec<String> {
    let mut set = std::collections::BTreeSet::new();
    let mut rows = [Row::FREE; ROWS];
    for k in 0..=L2C_HORIZON {
        let uk = u.get(k).copied().unwrap_or([0.0; 2]);
        ctx.stage_rows(k, &x[k], &uk, &mut rows);
        for (i, r) in rows.iter().enumerate() {
            if !r.is_active() {
                continue;
            }
            let g = r.value;
            let hard = g <= r.lo + tol || g >= r.hi - tol;
            let soft = g < r.soft_lo - tol || g > r.soft_hi + tol;
            let c = row_class(i);
            if hard {
                set.insert(if c == "tube" {
                    "tube_hard".into()
                } else {
                    c.to_string()
                });
            }
            if soft {
                set.insert(if c == "tube" {
                    "tube_soft".into()
                } else {
                    format!("{c}_soft")
                });
            }
        }
    }
    set.into_iter().collect()
}

/// The JSON object of one scene's OCP and the library's solution.
pub fn problem_json(scene: &Scene, params: &Params, r: &Run) -> String {
    let m = &r.maneuver;
    let table = &r.mpc.curvature;
    let x0 = r.x0(scene);
    let ctx = OcpContext::new(m, table, params, x0);
    let sq = &r.mpc.sqp;
    let (cost, penalty, worst, total) = sqp::merit(&ctx, &sq.x, &sq.u);
    let kc = (m.knot_count as usize).min(L2C_MAX_TUBE_KNOTS);
    let tubes = |side: usize| -> String {
        let rows: Vec<String> = (0..L2C_TIME_POINTS)
            .map(|k| arr(&m.tubes[k][side][..kc]))
            .collect();
        format!("[{}]", rows.join(","))
    };
    let cc = (table.count as usize).min(L2C_MAX_CURVATURE_SAMPLES);
    let active: Vec<String> = active_rows(&ctx, &sq.x, &sq.u, 1e-4)
        .iter()
        .map(|s| format!("\"{s}\""))
        .collect();
    let mut o = String::new();
    write!(o, "{{\"name\":\"{}\",", scene.name).unwrap();
    write!(o, "\"status\":\"{:?}\",", r.status).unwrap();
    write!(o, "\"params\":{},", params_json(params)).unwrap();
    write!(o, "\"horizon\":{},", L2C_HORIZON).unwrap();
    write!(o, "\"dt\":{},", num(m.dt)).unwrap();
    write!(o, "\"x0\":{},", arr(&x0)).unwrap();
    write!(o, "\"tracks\":{},", u8::from(ctx.tracks())).unwrap();
    write!(o, "\"tracking\":{},", m.tracking).unwrap();
    write!(o, "\"has_references\":{},", m.has_references).unwrap();
    write!(o, "\"s_ref\":{},", arr(&m.s_ref)).unwrap();
    write!(o, "\"v_ref\":{},", arr(&m.v_ref)).unwrap();
    write!(o, "\"a_ref\":{},", arr(&m.a_ref)).unwrap();
    write!(o, "\"speed_limit\":{},", num(m.speed_limit)).unwrap();
    write!(o, "\"s_lower\":{},", arr(&m.s_lower)).unwrap();
    write!(o, "\"s_upper\":{},", arr(&m.s_upper)).unwrap();
    write!(o, "\"lower_source\":{},", arr_u32(&m.lower_source)).unwrap();
    write!(o, "\"upper_source\":{},", arr_u32(&m.upper_source)).unwrap();
    write!(o, "\"knot_spacing\":{},", num(m.knot_spacing)).unwrap();
    write!(o, "\"knot_count\":{},", m.knot_count).unwrap();
    write!(o, "\"tube_left\":{},", tubes(0)).unwrap();
    write!(o, "\"tube_right\":{},", tubes(1)).unwrap();
    write!(o, "\"body_points\":{},", ctx.body_points).unwrap();
    write!(
        o,
        "\"curvature\":{{\"count\":{},\"spacing\":{},\"length\":{},\"kappa\":{},\"dkappa_ds\":{}}},",
        table.count,
        num(table.spacing),
        num(table.length),
        arr(&table.kappa[..cc]),
        arr(&table.dkappa_ds[..cc])
    )
    .unwrap();
    write!(
        o,
        concat!(
            "\"library\":{{\"outcome\":{},\"sqp_iterations\":{},\"admm_iterations\":{},",
            "\"cost\":{},\"penalty\":{},\"merit\":{},\"max_violation\":{},\"slack\":{},",
            "\"active\":[{}],\"u\":{},\"x\":{}}}}}"
        ),
        r.output.outcome,
        r.output.stats.sqp_iterations,
        r.output.stats.admm_iterations,
        num(cost),
        num(penalty),
        num(cost + penalty),
        num(worst),
        num(total),
        active.join(","),
        arr2(&sq.u),
        arr2(&sq.x),
    )
    .unwrap();
    o
}

// ---------------------------------------------------------------------------
// JSON reading (minimal: objects, arrays, numbers incl. +-Infinity/NaN,
// strings without escapes beyond \" and \\, true/false/null).

#[derive(Clone, Debug, PartialEq)]
pub enum Json {
    Null,
    Bool(bool),
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(BTreeMap<String, Json>),
}

impl Json {
    pub fn parse(text: &str) -> Result<Json, String> {
        let b = text.as_bytes();
        let mut i = 0;
        let v = parse_value(b, &mut i)?;
        skip_ws(b, &mut i);
        if i != b.len() {
            return Err(format!("trailing data at byte {i}"));
        }
        Ok(v)
    }
    pub fn get(&self, key: &str) -> &Json {
        match self {
            Json::Obj(m) => m
                .get(key)
                .unwrap_or_else(|| panic!("JSON: missing key {key}")),
            _ => panic!("JSON: not an object looking up {key}"),
        }
    }
    pub fn opt(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Obj(m) => m.get(key),
            _ => None,
        }
    }
    pub fn f(&self) -> f64 {
        match self {
            Json::Num(v) => *v,
            Json::Null => f64::NAN,
            _ => panic!("JSON: not a number: {self:?}"),
        }
    }
    pub fn s(&self) -> &str {
        match self {
            Json::Str(s) => s,
            _ => panic!("JSON: not a string"),
        }
    }
    pub fn arr(&self) -> &[Json] {
        match self {
            Json::Arr(v) => v,
            _ => panic!("JSON: not an array"),
        }
    }
    pub fn fs(&self) -> Vec<f64> {
        self.arr().iter().map(Json::f).collect()
    }
}

fn skip_ws(b: &[u8], i: &mut usize) {
    while *i < b.len() && b[*i].is_ascii_whitespace() {
        *i += 1;
    }
}

fn parse_value(b: &[u8], i: &mut usize) -> Result<Json, String> {
    skip_ws(b, i);
    let c = *b.get(*i).ok_or("unexpected end")?;
    match c {
        b'{' => {
            *i += 1;
            let mut m = BTreeMap::new();
            skip_ws(b, i);
            if b.get(*i) == Some(&b'}') {
                *i += 1;
                return Ok(Json::Obj(m));
            }
            loop {
                skip_ws(b, i);
                let k = match parse_value(b, i)? {
                    Json::Str(s) => s,
                    _ => return Err(format!("object key expected at {i}")),
                };
                skip_ws(b, i);
                if b.get(*i) != Some(&b':') {
                    return Err(format!("':' expected at {i}"));
                }
                *i += 1;
                let v = parse_value(b, i)?;
                m.insert(k, v);
                skip_ws(b, i);
                match b.get(*i) {
                    Some(b',') => *i += 1,
                    Some(b'}') => {
                        *i += 1;
                        return Ok(Json::Obj(m));
                    }
                    _ => return Err(format!("',' or '}}' expected at {i}")),
                }
            }
        }
        b'[' => {
            *i += 1;
            let mut v = Vec::new();
            skip_ws(b, i);
            if b.get(*i) == Some(&b']') {
                *i += 1;
                return Ok(Json::Arr(v));
            }
            loop {
                v.push(parse_value(b, i)?);
                skip_ws(b, i);
                match b.get(*i) {
                    Some(b',') => *i += 1,
                    Some(b']') => {
                        *i += 1;
                        return Ok(Json::Arr(v));
                    }
                    _ => return Err(format!("',' or ']' expected at {i}")),
                }
            }
        }
        b'"' => {
            *i += 1;
            let mut s = String::new();
            while let Some(&c) = b.get(*i) {
                *i += 1;
                match c {
                    b'"' => return Ok(Json::Str(s)),
                    b'\\' => {
                        let e = *b.get(*i).ok_or("bad escape")?;
                        *i += 1;
                        s.push(match e {
                            b'n' => '\n',
                            b't' => '\t',
                            other => other as char,
                        });
                    }
                    _ => s.push(c as char),
                }
            }
            Err("unterminated string".into())
        }
        _ => {
            let start = *i;
            while *i < b.len()
                && !matches!(b[*i], b',' | b']' | b'}' | b' ' | b'\n' | b'\r' | b'\t')
            {
                *i += 1;
            }
            let tok = std::str::from_utf8(&b[start..*i]).map_err(|e| e.to_string())?;
            match tok {
                "null" => Ok(Json::Null),
                "true" => Ok(Json::Bool(true)),
                "false" => Ok(Json::Bool(false)),
                "Infinity" => Ok(Json::Num(f64::INFINITY)),
                "-Infinity" => Ok(Json::Num(f64::NEG_INFINITY)),
                "NaN" => Ok(Json::Num(f64::NAN)),
                _ => tok
                    .parse::<f64>()
                    .map(Json::Num)
                    .map_err(|e| format!("bad number {tok:?} at {start}: {e}")),
            }
        }
    }
}

// ---------------------------------------------------------------------------
// The OCP rebuilt from its JSON (independent of the pipeline upstream of the MPC).

/// Parameters: defaults overwritten with every OCP-relevant field of `p`.
pub fn params_from_json(p: &Json) -> Params {
    let mut out = Params::default();
    let v = p.get("vehicle");
    out.vehicle.front_length = v.get("front_length").f();
    out.vehicle.rear_length = v.get("rear_length").f();
    out.vehicle.width = v.get("width").f();
    out.vehicle.wheelbase = v.get("wheelbase").f();
    let w = p.get("weights");
    let ow = &mut out.mpc.weights;
    ow.progress = w.get("progress").f();
    ow.speed_ref = w.get("speed_ref").f();
    ow.accel_ref = w.get("accel_ref").f();
    ow.cruise = w.get("cruise").f();
    ow.speed_limit = w.get("speed_limit").f();
    ow.lateral = w.get("lateral").f();
    ow.heading = w.get("heading").f();
    ow.accel = w.get("accel").f();
    ow.jerk = w.get("jerk").f();
    ow.steer = w.get("steer").f();
    ow.steer_rate = w.get("steer_rate").f();
    ow.lateral_accel = w.get("lateral_accel").f();
    ow.terminal = w.get("terminal").f();
    ow.hard_slack = w.get("hard_slack").f();
    ow.soft_tube = w.get("soft_tube").f();
    let m = &mut out.mpc;
    m.jerk_min = p.get("jerk_min").f();
    m.jerk_max = p.get("jerk_max").f();
    m.steer_rate_max = p.get("steer_rate_max").f();
    m.steer_max = p.get("steer_max").f();
    m.accel_min = p.get("accel_min").f();
    m.accel_max = p.get("accel_max").f();
    m.lateral_accel_max = p.get("lateral_accel_max").f();
    m.fallback_accel = p.get("fallback_accel").f();
    m.rk4_substeps = p.get("rk4_substeps").f() as u32;
    m.sqp_max_iterations = p.get("sqp_max_iterations").f() as u32;
    m.admm_max_iterations = p.get("admm_max_iterations").f() as u32;
    m.admm_tolerance = p.get("admm_tolerance").f();
    m.sqp_tolerance = p.get("sqp_tolerance").f();
    out.maneuver.soft_clearance = p.get("soft_clearance").f();
    out
}

fn fill(dst: &mut [f64], src: &Json) {
    let v = src.fs();
    assert!(v.len() <= dst.len(), "JSON array too long");
    dst[..v.len()].copy_from_slice(&v);
}

/// The maneuver fields the OCP reads (everything else zero / invalid).
pub fn maneuver_from_json(p: &Json) -> Box<Maneuver> {
    let mut m = Box::new(Maneuver::ZEROED);
    m.valid = 1;
    m.dt = p.get("dt").f();
    m.tracking = p.get("tracking").f() as u32;
    m.has_references = p.get("has_references").f() as u32;
    fill(&mut m.s_ref, p.get("s_ref"));
    fill(&mut m.v_ref, p.get("v_ref"));
    fill(&mut m.a_ref, p.get("a_ref"));
    m.speed_limit = p.get("speed_limit").f();
    fill(&mut m.s_lower, p.get("s_lower"));
    fill(&mut m.s_upper, p.get("s_upper"));
    for (d, s) in m.upper_source.iter_mut().zip(p.get("upper_source").fs()) {
        *d = s as u32;
    }
    for (d, s) in m.lower_source.iter_mut().zip(p.get("lower_source").fs()) {
        *d = s as u32;
    }
    m.knot_spacing = p.get("knot_spacing").f();
    m.knot_count = p.get("knot_count").f() as u32;
    for (side, key) in [(0, "tube_left"), (1, "tube_right")] {
        for (k, row) in p.get(key).arr().iter().enumerate() {
            fill(&mut m.tubes[k][side], row);
        }
    }
    m
}

/// The curvature table of the problem.
pub fn curvature_from_json(p: &Json) -> Box<CurvatureTable> {
    let c = p.get("curvature");
    let mut t = Box::new(CurvatureTable::zeroed());
    t.count = c.get("count").f() as u32;
    t.spacing = c.get("spacing").f();
    t.length = c.get("length").f();
    fill(&mut t.kappa, c.get("kappa"));
    fill(&mut t.dkappa_ds, c.get("dkappa_ds"));
    t
}

/// x0 of the problem.
pub fn x0_from_json(p: &Json) -> State {
    let v = p.get("x0").fs();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}
