//! Reference scenario shared, as this ONE source file, by the Cortex-M7
//! firmware (`src/main.rs`, `mod scenario;`) and the x86_64 host program
//! (`host/src/main.rs`, `#[path = "../../src/scenario.rs"] mod scenario;`).
//!
//! It fits four sketches with the default parameters and an ego heading,
//! projects 20 pseudo-random query points per sketch, and emits every result
//! as a labelled IEEE-754 bit pattern. Both programs print each emission as
//! `BITS <label> <16 hex digits>`; `.ci/firmware-run.sh` diffs the two lists,
//! so any difference in f64 arithmetic (FPU, libm, codegen) between the MCU and
//! the host shows up with the label of the first value that differs.
//!
//! Rules for this file: `core` only (no `std`, no `alloc`, no `core::fmt`, no
//! panicking helpers), and nothing target dependent. Inputs are computed with
//! exact arithmetic where possible and otherwise with the same `libm` crate
//! the library uses (both lock files must resolve the same `libm` version; the
//! CI script checks that).

use lab2car::{fit_baseline, Baseline, Params, Sketch, Status, Waypoint};

/// Query points projected per sketch.
pub const QUERIES_PER_CASE: usize = 20;
/// Extra margin around a sketch's bounding box for the query points [m]
/// (so that some queries lie before the start / after the end).
const QUERY_MARGIN: f64 = 8.0;

/// One fitting scenario.
pub struct Case {
    /// Label prefix (ASCII, no spaces).
    pub name: &'static str,
    /// The sketch.
    pub sketch: Sketch,
    /// Ego heading passed to the fit [rad].
    pub ego_heading: Option<f64>,
}

/// Waypoints of a case, written into a fixed buffer (no allocation).
struct Points {
    buf: [Waypoint; lab2car::config::L2C_MAX_WAYPOINTS],
    len: usize,
}

impl Points {
    fn new() -> Self {
        Points {
            buf: [Waypoint::default(); lab2car::config::L2C_MAX_WAYPOINTS],
            len: 0,
        }
    }

    fn push(&mut self, x: f64, y: f64, t: f64) {
        if let Some(w) = self.buf.get_mut(self.len) {
            *w = Waypoint { x, y, t };
            self.len += 1;
        }
    }

    fn sketch(&self, timed: bool) -> Sketch {
        let pts = self.buf.get(..self.len).unwrap_or(&[]);
        Sketch::from_points(pts, timed).unwrap_or_default()
    }
}

/// The `index`-th scenario (0..CASE_COUNT), `None` past the end.
pub fn case(index: usize) -> Option<Case> {
    let mut pts = Points::new();
    match index {
        // A straight path at heading atan2(0.6, 0.8), 2.5 m spacing (exact
        // coordinates), ego heading slightly off the path direction.
        0 => {
            for k in 0..12 {
                let k = k as f64;
                pts.push(3.0 + 2.0 * k, -1.5 + 1.5 * k, 0.0);
            }
            Some(Case {
                name: "straight",
                sketch: pts.sketch(false),
                ego_heading: Some(libm::atan2(0.6, 0.8) + 0.02),
            })
        }
        // A left-turning 30 m radius arc over 1.2 rad (36 m), a trajectory
        // with timestamps every 0.25 s.
        1 => {
            let r = 30.0;
            for k in 0..25 {
                let th = 1.2 * k as f64 / 24.0;
                pts.push(r * libm::sin(th), r - r * libm::cos(th), 0.25 * k as f64);
            }
            Some(Case {
                name: "arc30",
                sketch: pts.sketch(true),
                ego_heading: Some(0.05),
            })
        }
        // An S-curve: one full sine period of amplitude 4 m over 60 m.
        2 => {
            let w = 2.0 * core::f64::consts::PI / 60.0;
            for k in 0..31 {
                let x = 2.0 * k as f64;
                pts.push(x - 10.0, 5.0 + 4.0 * libm::sin(w * x), 0.0);
            }
            Some(Case {
                name: "scurve",
                sketch: pts.sketch(false),
                ego_heading: Some(libm::atan(4.0 * w)),
            })
        }
        // A U-turn: 10 m straight along +x, a left half circle of radius 6 m,
        // 10 m straight back; one waypoint is repeated (exercises merging).
        3 => {
            for k in 0..=5 {
                pts.push(2.0 * k as f64, 0.0, 0.0);
            }
            pts.push(10.0, 0.0, 0.0); // duplicate of the last straight point
            let r = 6.0;
            for k in 1..=12 {
                let th = core::f64::consts::PI * k as f64 / 12.0;
                pts.push(10.0 + r * libm::sin(th), r - r * libm::cos(th), 0.0);
            }
            for k in 1..=5 {
                pts.push(10.0 - 2.0 * k as f64, 2.0 * r, 0.0);
            }
            Some(Case {
                name: "uturn",
                sketch: pts.sketch(false),
                ego_heading: Some(-0.03),
            })
        }
        _ => None,
    }
}

/// 64-bit LCG (Knuth's MMIX constants), deterministic on every target.
pub struct Lcg(u64);

impl Lcg {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Lcg(seed)
    }

    /// Uniform in [0, 1): the top 53 bits, converted exactly.
    pub fn next_unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

/// The query points of a case: uniform in the sketch's bounding box grown by
/// `QUERY_MARGIN`, from an LCG seeded by the case index.
pub fn queries(index: usize, case: &Case) -> [(f64, f64); QUERIES_PER_CASE] {
    let pts = case.sketch.valid_points();
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, -f64::INFINITY, f64::INFINITY, -f64::INFINITY);
    for w in pts {
        x0 = x0.min(w.x);
        x1 = x1.max(w.x);
        y0 = y0.min(w.y);
        y1 = y1.max(w.y);
    }
    x0 -= QUERY_MARGIN;
    x1 += QUERY_MARGIN;
    y0 -= QUERY_MARGIN;
    y1 += QUERY_MARGIN;
    let mut rng = Lcg::new(0x1ab2_ca70_0000_0000 ^ index as u64);
    let mut out = [(0.0, 0.0); QUERIES_PER_CASE];
    for q in out.iter_mut() {
        let u = rng.next_unit();
        let v = rng.next_unit();
        *q = (x0 + u * (x1 - x0), y0 + v * (y1 - y0));
    }
    out
}

/// FNV-1a, 64 bit.
#[derive(Clone, Copy)]
pub struct Fnv1a(u64);

impl Fnv1a {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    /// Empty hash.
    pub fn new() -> Self {
        Fnv1a(Self::OFFSET)
    }

    /// Hashes bytes.
    pub fn bytes(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(Self::PRIME);
        }
    }

    /// Hashes a u64 as 8 little-endian bytes.
    pub fn word(&mut self, w: u64) {
        self.bytes(&w.to_le_bytes());
    }

    /// The digest.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

/// A short ASCII label built in a fixed buffer (no allocation, no fmt).
struct Label {
    buf: [u8; 48],
    len: usize,
}

impl Label {
    fn new(prefix: &str) -> Self {
        let mut l = Label {
            buf: [0; 48],
            len: 0,
        };
        l.push(prefix);
        l
    }

    fn push(&mut self, s: &str) {
        for &b in s.as_bytes() {
            if let Some(slot) = self.buf.get_mut(self.len) {
                *slot = b;
                self.len += 1;
            }
        }
    }

    /// Appends `n` as two decimal digits (n < 100).
    fn push_2digits(&mut self, n: usize) {
        let d = [b'0' + (n / 10 % 10) as u8, b'0' + (n % 10) as u8];
        for b in d {
            if let Some(slot) = self.buf.get_mut(self.len) {
                *slot = b;
                self.len += 1;
            }
        }
    }

    fn as_str(&self) -> &str {
        core::str::from_utf8(self.buf.get(..self.len).unwrap_or(&[])).unwrap_or("?")
    }
}

/// What `run` found.
pub struct Outcome {
    /// FNV-1a 64 over every emission (label bytes, a 0xff separator, the 8
    /// little-endian bytes of the value), in emission order; also emitted
    /// last, as label `digest`.
    pub digest: u64,
    /// Number of emissions, including the final `digest`.
    pub emitted: u32,
    /// Number of failed checks (a fit that did not return `Ok`, a non-finite
    /// result, an evaluation that returned `None`). 0 on success.
    pub failures: u32,
}

/// Hashes and forwards emissions.
struct Sink<'a> {
    hash: Fnv1a,
    emitted: u32,
    failures: u32,
    emit: &'a mut dyn FnMut(&str, u64),
}

impl Sink<'_> {
    fn put(&mut self, label: &Label, bits: u64) {
        let label = label.as_str();
        self.hash.bytes(label.as_bytes());
        self.hash.bytes(&[0xff]);
        self.hash.word(bits);
        self.emitted += 1;
        (self.emit)(label, bits);
    }

    /// Emits `<case>/<item>` = `v` and counts a non-finite value as a failure.
    fn real(&mut self, case: &str, item: &str, v: f64) {
        let mut l = Label::new(case);
        l.push("/");
        l.push(item);
        self.put(&l, v.to_bits());
        self.failures += u32::from(!v.is_finite());
    }

    /// Emits `<case>/<item>` = `v` (an integer).
    fn int(&mut self, case: &str, item: &str, v: u64) {
        let mut l = Label::new(case);
        l.push("/");
        l.push(item);
        self.put(&l, v);
    }
}

/// Runs every case on `baseline` and calls `emit(label, bits)` for each
/// result, in a fixed order, ending with `emit("digest", digest)`.
pub fn run(baseline: &mut Baseline, emit: &mut dyn FnMut(&str, u64)) -> Outcome {
    let mut sink = Sink {
        hash: Fnv1a::new(),
        emitted: 0,
        failures: 0,
        emit,
    };
    let params = Params::default();
    let iterations = params.baseline.projection_iterations;

    let mut index = 0;
    while let Some(c) = case(index) {
        let name = c.name;
        // The inputs first (some are computed with libm).
        let mut ih = Fnv1a::new();
        for w in c.sketch.valid_points() {
            ih.word(w.x.to_bits());
            ih.word(w.y.to_bits());
            ih.word(w.t.to_bits());
        }
        sink.int(name, "sketch_fnv", ih.finish());
        sink.real(name, "ego_heading", c.ego_heading.unwrap_or(f64::NAN));

        let status = fit_baseline(baseline, &params, &c.sketch, c.ego_heading);
        sink.failures += u32::from(status != Status::Ok);
        sink.int(name, "status", status as u32 as u64);
        sink.int(name, "n_ctrl", baseline.n_ctrl as u64);

        // Digest of the control points (x0, y0, x1, y1, ...).
        let n = (baseline.n_ctrl as usize).min(baseline.ctrl_x.len());
        let mut ch = Fnv1a::new();
        for (x, y) in baseline.ctrl_x.iter().zip(baseline.ctrl_y.iter()).take(n) {
            ch.word(x.to_bits());
            ch.word(y.to_bits());
        }
        sink.int(name, "ctrl_fnv", ch.finish());
        sink.real(name, "length", baseline.length);
        sink.real(name, "first_wp_s", baseline.report.first_waypoint_s);
        sink.real(name, "max_residual", baseline.report.max_residual);

        // Geometry at mid length (p(s) inversion, derivatives, curvature).
        match baseline.point_at_s(0.5 * baseline.length) {
            Some(pt) => {
                sink.real(name, "mid/x", pt.x);
                sink.real(name, "mid/y", pt.y);
                sink.real(name, "mid/heading", pt.heading);
                sink.real(name, "mid/curvature", pt.curvature);
            }
            None => sink.failures += 1,
        }

        // Projections, and back to Cartesian from the projected (s, n).
        for (k, &(qx, qy)) in queries(index, &c).iter().enumerate() {
            let fp = baseline.project(qx, qy, iterations);
            let (cx, cy) = baseline.to_cartesian(fp.s, fp.n);
            let mut q = Label::new("q");
            q.push_2digits(k);
            let q = q.as_str();
            let items: [(&str, f64); 5] = [
                ("p", fp.p),
                ("s", fp.s),
                ("n", fp.n),
                ("cx", cx),
                ("cy", cy),
            ];
            for (item, v) in items {
                let mut l = Label::new(q);
                l.push("/");
                l.push(item);
                sink.real(name, l.as_str(), v);
            }
            let mut l = Label::new(q);
            l.push("/domain");
            sink.int(name, l.as_str(), fp.domain as u64);
        }
        index += 1;
    }
    let digest = sink.hash.finish();
    (sink.emit)("digest", digest);
    Outcome {
        digest,
        emitted: sink.emitted + 1,
        failures: sink.failures,
    }
}

/// Memory of the maneuver scenario: large, so the caller places it (a static
/// on the MCU, a Box on the host).
pub struct ManeuverMemory {
    /// Baseline of the scene.
    pub baseline: Baseline,
    /// Extraction scratch.
    pub scratch: lab2car::maneuver::ManeuverScratch,
    /// The scene's obstacles.
    pub obstacles: lab2car::obstacles::ObstacleSet,
    /// The result.
    pub maneuver: lab2car::maneuver::Maneuver,
}

impl ManeuverMemory {
    /// All zero.
    pub const ZEROED: ManeuverMemory = ManeuverMemory {
        baseline: Baseline::zeroed(),
        scratch: lab2car::maneuver::ManeuverScratch::ZEROED,
        obstacles: lab2car::obstacles::ObstacleSet::EMPTY,
        maneuver: lab2car::maneuver::Maneuver::ZEROED,
    };
}

/// Raster of the maneuver scene: 96 x 40 cells of 1 m from (-8, -20); a
/// 12 m road |y| < 6 with an island at x in [40, 43), y in [-6, -3).
const SCENE_W: usize = 96;
const SCENE_H: usize = 40;
static SCENE_CELLS: [u8; SCENE_W * SCENE_H] = {
    let mut c = [0u8; SCENE_W * SCENE_H];
    let mut j = 0;
    while j < SCENE_H {
        let mut i = 0;
        while i < SCENE_W {
            let y = j as i64 - 20;
            let x = i as i64 - 8;
            let road = y >= -6 && y < 6;
            let island = x >= 40 && x < 43 && y >= -6 && y < -3;
            c[j * SCENE_W + i] = if road && !island { 1 } else { 0 };
            i += 1;
        }
        j += 1;
    }
    c
};

/// A rectangle hull (4 points) centred at (cx, cy) with half sizes (hx, hy).
fn scene_box(cx: f64, cy: f64, hx: f64, hy: f64) -> lab2car::obstacles::HullStep {
    let mut h = lab2car::obstacles::HullStep::EMPTY;
    h.count = 4;
    h.points[0] = [cx - hx, cy - hy];
    h.points[1] = [cx + hx, cy - hy];
    h.points[2] = [cx + hx, cy + hy];
    h.points[3] = [cx - hx, cy + hy];
    h
}

/// The maneuver scene: the third case's sketch family rebuilt as a straight
/// 10 m/s trajectory, a parked car ahead, a car passing in the left lane and
/// a pedestrian crossing at steps 12..=24. Runs `extract_maneuver` with the
/// default configuration (StayAhead) and emits the bounds, the references
/// and digests of the four tubes per step.
pub fn run_maneuver(mem: &mut ManeuverMemory, emit: &mut dyn FnMut(&str, u64)) -> Outcome {
    use lab2car::maneuver::{extract_maneuver, ManeuverInput};
    let mut sink = Sink {
        hash: Fnv1a::new(),
        emitted: 0,
        failures: 0,
        emit,
    };
    let params = Params::default();
    let (sketch, map, ego) = build_scene(&mut mem.obstacles);
    let status = fit_baseline(&mut mem.baseline, &params, &sketch, Some(0.0));
    sink.failures += u32::from(status != Status::Ok);
    sink.failures += u32::from(map.is_none());
    let input = ManeuverInput {
        ego,
        speed_limit: 15.0,
        obstacles: mem.obstacles.valid(),
        map,
    };
    let st = extract_maneuver(
        &mem.baseline,
        &params,
        &input,
        &mut mem.scratch,
        &mut mem.maneuver,
    );
    sink.failures += u32::from(st != Status::Ok);
    let m = &mem.maneuver;
    sink.int("maneuver", "status", st as u32 as u64);
    sink.int("maneuver", "knots", m.knot_count as u64);
    sink.int(
        "maneuver",
        "qp_iterations",
        m.stats.tube_qp_iterations as u64,
    );
    sink.int(
        "maneuver",
        "lateral_samples",
        m.stats.lateral_samples as u64,
    );
    for k in 0..lab2car::config::L2C_TIME_POINTS {
        let mut step = Label::new("k");
        step.push_2digits(k);
        let name = step.as_str();
        sink.real(name, "s_ref", m.s_ref[k]);
        sink.real(name, "v_ref", m.v_ref[k]);
        sink.real(name, "s_lower", m.s_lower[k]);
        sink.real(name, "s_upper", m.s_upper[k]);
        sink.int(
            name,
            "sources",
            ((m.lower_source[k] as u64) << 32) | m.upper_source[k] as u64,
        );
        let mut th = Fnv1a::new();
        // The two stored hard tubes and the two soft tubes derived from them.
        for tube in 0..4 {
            for j in 0..m.knot_count as usize {
                th.word(m.tube_knot(k, tube, j).unwrap_or(f64::NAN).to_bits());
            }
        }
        sink.int(name, "tubes_fnv", th.finish());
    }
    let digest = sink.hash.finish();
    (sink.emit)("maneuver_digest", digest);
    Outcome {
        digest,
        emitted: sink.emitted + 1,
        failures: sink.failures,
    }
}

/// The maneuver scene's sketch, obstacles (written into `obstacles`), map
/// and ego state (shared by [`run_maneuver`] and [`run_plan`]).
fn build_scene(
    obstacles: &mut lab2car::obstacles::ObstacleSet,
) -> (
    Sketch,
    Option<lab2car::raster::RasterView<'static>>,
    lab2car::maneuver::EgoState,
) {
    let mut pts = Points::new();
    for k in 0..36 {
        let x = 2.0 * k as f64;
        pts.push(x, 0.25 * libm::sin(x / 20.0), 0.2 * k as f64);
    }
    let sketch = pts.sketch(true);
    *obstacles = lab2car::obstacles::ObstacleSet::EMPTY;
    obstacles.count = 3;
    for k in 0..lab2car::config::L2C_TIME_POINTS {
        let t = 0.2 * k as f64;
        obstacles.obstacles[0].steps[k] = scene_box(55.0, 0.3, 2.3, 0.95);
        obstacles.obstacles[1].steps[k] = scene_box(5.0 + 12.0 * t, 3.6, 2.3, 0.95);
        if (12..=24).contains(&k) {
            obstacles.obstacles[2].steps[k] =
                scene_box(30.0, -5.0 + 0.8 * (k - 12) as f64, 0.3, 0.3);
        }
    }
    let map =
        lab2car::raster::RasterView::new(&SCENE_CELLS, SCENE_W, SCENE_H, 1.0, -8.0, -20.0).ok();
    let ego = lab2car::maneuver::EgoState {
        x: 0.0,
        y: 0.0,
        heading: 0.0,
        v: 10.0,
        a: 0.0,
        steer: 0.0,
    };
    (sketch, map, ego)
}

/// Memory of [`run_plan`] besides the maneuver scene's (static storage on the firmware).
pub struct PlanMemory {
    /// MPC memory.
    pub mpc: lab2car::mpc::solve::MpcScratch,
    /// The plan.
    pub output: lab2car::mpc::output::Output,
}

impl PlanMemory {
    /// Initial value.
    pub const ZEROED: PlanMemory = PlanMemory {
        mpc: lab2car::mpc::solve::MpcScratch::new(),
        output: lab2car::mpc::output::Output::ZEROED,
    };
}

/// A whole `plan` (fit, extraction, MPC) on the maneuver scene, two cycles
/// 0.1 s apart (the second warm-started from the first); emits every
/// trajectory value of the second and a digest.
pub fn run_plan(
    mem: &mut ManeuverMemory,
    pm: &mut PlanMemory,
    emit: &mut dyn FnMut(&str, u64),
) -> Outcome {
    use lab2car::maneuver::ManeuverInput;
    use lab2car::plan::{plan, PlanBuffers};
    let mut sink = Sink {
        hash: Fnv1a::new(),
        emitted: 0,
        failures: 0,
        emit,
    };
    let params = Params::default();
    let (sketch, map, mut ego) = build_scene(&mut mem.obstacles);
    let mut statuses = 0u64;
    for cycle in 0..2 {
        let input = ManeuverInput {
            ego,
            speed_limit: 15.0,
            obstacles: mem.obstacles.valid(),
            map,
        };
        let mut buffers = PlanBuffers {
            params: &params,
            baseline: &mut mem.baseline,
            maneuver_scratch: &mut mem.scratch,
            maneuver: &mut mem.maneuver,
            mpc: &mut pm.mpc,
        };
        let st = plan(
            &mut buffers,
            &sketch,
            &input,
            0.1 * cycle as f64,
            &mut pm.output,
        );
        sink.failures += u32::from(!st.is_success());
        statuses = (statuses << 16) | st as u32 as u64;
        // Next cycle: the plan's state 0.1 s in (halfway to point 1).
        let (a, b) = (pm.output.points[0], pm.output.points[1]);
        ego.x = 0.5 * (a.x + b.x);
        ego.y = 0.5 * (a.y + b.y);
        ego.heading = 0.5 * (a.yaw + b.yaw);
        ego.v = 0.5 * (a.v + b.v);
        ego.a = 0.5 * (a.a + b.a);
        ego.steer = 0.5 * (a.steer + b.steer);
    }
    let o = &pm.output;
    sink.int("plan", "statuses", statuses);
    sink.int("plan", "outcome", o.outcome as u64);
    sink.int(
        "plan",
        "iterations",
        ((o.stats.sqp_iterations as u64) << 32) | o.stats.admm_iterations as u64,
    );
    sink.real("plan", "cost", o.stats.cost);
    sink.real("plan", "max_violation", o.stats.max_violation);
    for k in 0..lab2car::config::L2C_TIME_POINTS {
        let mut step = Label::new("p");
        step.push_2digits(k);
        let name = step.as_str();
        let q = &o.points[k];
        let mut th = Fnv1a::new();
        for v in [
            q.t,
            q.x,
            q.y,
            q.yaw,
            q.v,
            q.a,
            q.steer,
            q.jerk,
            q.steer_rate,
            q.curvature,
            q.s,
            q.n,
        ] {
            th.word(v.to_bits());
        }
        sink.real(name, "x", q.x);
        sink.real(name, "y", q.y);
        sink.int(name, "point_fnv", th.finish());
        sink.int(
            name,
            "cause",
            ((o.deviation[k].cause as u64) << 32) | o.deviation[k].source as u64,
        );
    }
    let digest = sink.hash.finish();
    (sink.emit)("plan_digest", digest);
    Outcome {
        digest,
        emitted: sink.emitted + 1,
        failures: sink.failures,
    }
}
