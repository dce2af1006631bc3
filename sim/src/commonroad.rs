//! CommonRoad scenario files (XML, 2020a format) read into [`Scenario`]s.
//!
//! What is read, and how it maps onto the simulated world:
//!
//! * **Lanelets** (`leftBound` / `rightBound` point lists) become the
//!   drivable raster: a [`Grid`] at [`RESOLUTION`] covering the region the
//!   run needs, not the whole network: the route from [`REGION_BEHIND`]
//!   behind the ego's start to what the ego covers at `max(initial speed,
//!   speed limit)` over the run ([`ReadOptions::duration`]) and the
//!   prediction horizon, the start and the goal, each with [`REGION_MARGIN`]
//!   around, clipped to the lanelets' extent plus [`MAP_MARGIN`]; at most
//!   [`MAX_CELLS`] cells (16 MB, a bound on memory). A cell is drivable
//!   when its centre lies inside a lanelet's polygon (left bound, then the
//!   right bound reversed), tested per quadrilateral between consecutive
//!   bound points over the quadrilateral's bounding box only. Points on a
//!   quadrilateral's edge count as inside, so adjacent lanes leave no seam.
//!   Bounds with different point counts are first resampled to a common
//!   count by arc-length fraction.
//! * **Route**: the lanelet containing the planning problem's initial
//!   position (ties: the one heading most like the ego; none: the nearest
//!   centreline within [`MAX_START_OFFSET`], those heading within 90 degrees
//!   of the ego first), followed through successors. If the goal names
//!   lanelets or a position on lanelets, the shortest successor chain
//!   reaching one of them is taken (breadth first), then the chain goes on
//!   from there; otherwise, and past the goal, the first listed successor
//!   is followed. Chains stop at [`MAX_CHAIN`] lanelets or
//!   on a lanelet already in the chain. The centreline is the midpoint of
//!   the left and right bound points, densified to <= [`ROUTE_SPACING`]
//!   (original vertices are kept). When the route ahead of the ego is
//!   shorter than what the ego covers at `max(initial speed, speed limit)`
//!   over the scenario and prediction horizon, it is extended straight
//!   along its last segment by [`ROUTE_EXTENSION`], and the extension is
//!   drivable, as wide as the last lanelet's end (the road goes on past the
//!   end of the recorded map: without it, every run that reaches the map's
//!   end would count an off-road event, and the Map configuration would see
//!   a wall there).
//! * **dynamicObstacle**: type `pedestrian` -> [`ActorClass::Pedestrian`],
//!   `bicycle` / `motorcycle` -> [`ActorClass::Cyclist`], anything else ->
//!   [`ActorClass::Vehicle`]. Shape: a rectangle's length / width, a circle
//!   as the square of its diameter, a polygon as its axis-aligned bounding
//!   box (a shape's `center` / `originXShift` offset moves the actor's
//!   centre). `initialState` and the `trajectory` states (time `exact`, or
//!   `intervalStart`; position `point`, or a shape's centre; orientation and
//!   velocity `exact` or the interval's midpoint, headings wrapped to
//!   (-pi, pi], velocity 0 if absent) are resampled from the file's time
//!   step to [`SIM_DT`] by linear interpolation (heading along
//!   the shorter arc). The track starts at the
//!   obstacle's first time step (relative to the planning problem's initial
//!   time step), covers what the file has, and is cut at
//!   [`SCENARIO_DURATION`] + [`PREDICTION_HORIZON`]. Obstacles that appear
//!   only after that are dropped.
//! * **staticObstacle**: a constant track from t = 0 covering
//!   [`SCENARIO_DURATION`] + [`PREDICTION_HORIZON`], speed 0, class
//!   [`ActorClass::Static`] unless its type is `parkedVehicle`
//!   ([`ActorClass::Vehicle`]).
//! * **planningProblem** (the first one): CommonRoad states the vehicle's
//!   centre; the ego ([`EgoShape::lab2car_default`]) is referenced at its
//!   rear axle, `centre = rear axle + (front - rear) / 2` along the heading.
//!   The file has only the initial state, so the warm-up log is made up:
//!   the ego starts at the initial state at t = 0 and moves at its initial
//!   speed along the route for [`WARMUP`] (`WARMUP / SIM_DT + 1` samples),
//!   keeping its initial lateral offset from, and heading relative to, the
//!   route; steering follows the route's curvature, acceleration is 0.
//! * **goalState** (the first with a position): a rectangle's or circle's
//!   centre, a polygon's vertex mean, or a lanelet's centre (the centreline
//!   point at half its length); heading the orientation interval's midpoint,
//!   else the route's (the lanelet's) heading there; converted to the rear
//!   axle. No goal position: `goal = None`.
//! * **Speed limit**: the first speed-limit sign (`trafficSignID` `274`,
//!   `MAX_SPEED`, `R2-1` or `r301`, value in m/s) referenced by a lanelet of
//!   the route, in route order; else a lanelet's `speedLimit` (2018 files);
//!   else [`DEFAULT_SPEED_LIMIT`].
//!
//! * **The time step**: `timeStepSize`, unless the recorded motion
//!   contradicts it: [`implied_time_step`] measures the step the positions
//!   and velocities of the moving obstacles imply, and [`choose_time_step`]
//!   replaces the declared one when they differ by more than
//!   [`STEP_TOLERANCE`] ([`FileInfo`] records both; the run prints a warning).
//! * **The 2018 format** (`<obstacle>` elements with a `<role>`): `dynamic`
//!   ones are read as `dynamicObstacle`s, `static` ones as
//!   `staticObstacle`s; the rest of the file is read alike.
//!
//! Not read: set-based predictions (`occupancySet`: such an obstacle is
//! present at its initial state only), a shape's own `orientation`, shape
//! groups, traffic lights, intersections, and every planning problem but
//! the first.
//!
//! Malformed input gives `Err` with a message naming what is missing or
//! wrong; every loop is bounded by the input's size or a cap. [`read_dir`]
//! skips (and lists, with the message) the files it cannot use.
//!
//! The test fixtures (sim/tests/data/commonroad/) are written by
//! sim/tools/make_commonroad_fixtures.py with `commonroad-io`; see that
//! script's docstring for how to regenerate them.

use std::collections::{HashMap, HashSet, VecDeque};
use std::path::Path;

use roxmltree::{Document, Node};

use crate::geometry::{wrap_angle, Pose};
use crate::world::{
    Actor, ActorClass, ActorState, EgoShape, EgoState, Family, Grid, Scenario, PREDICTION_HORIZON,
    SCENARIO_DURATION, SIM_DT, WARMUP,
};

/// Raster cell edge \[m\].
pub const RESOLUTION: f64 = 0.2;
/// Margin of the raster around the lanelets \[m\].
pub const MAP_MARGIN: f64 = 5.0;
/// Largest raster accepted \[cells\].
pub const MAX_CELLS: usize = 16_000_000;
/// Largest spacing of the route's points \[m\].
pub const ROUTE_SPACING: f64 = 0.5;
/// Straight extension past the route's end when it is short \[m\].
pub const ROUTE_EXTENSION: f64 = 50.0;
/// Most lanelets in the route's successor chain.
pub const MAX_CHAIN: usize = 64;
/// Farthest the initial position may be from a centreline when it lies on no lanelet \[m\].
pub const MAX_START_OFFSET: f64 = 10.0;
/// Speed limit when the file gives none \[m/s\] (50 km/h).
pub const DEFAULT_SPEED_LIMIT: f64 = 13.89;
/// Margin of the raster around the route the run needs, the ego's start and the goal \[m\].
pub const REGION_MARGIN: f64 = 30.0;
/// Route behind the ego's start kept in the raster \[m\].
pub const REGION_BEHIND: f64 = 30.0;
/// Slowest mean speed of a state pair used to measure the time step \[m/s\].
pub const MIN_MOVING_SPEED: f64 = 2.0;
/// Fewest state pairs the time step is measured on.
pub const MIN_STEP_PAIRS: usize = 20;
/// Largest step difference of a state pair used to measure the time step.
pub const MAX_STEP_GAP: i64 = 10;
/// Relative disagreement of the implied with the declared step above which the implied one is used.
pub const STEP_TOLERANCE: f64 = 0.2;

/// Most lanelets the breadth-first goal search visits.
const MAX_SEARCH: usize = 100_000;
/// Most point-in-quadrilateral tests of one raster.
const MAX_RASTER_TESTS: u64 = 200_000_000;
/// Most route points.
const MAX_ROUTE_POINTS: usize = 400_000;
/// Most files `read_dir` reads.
const MAX_FILES: usize = 100_000;
/// Half the base over which the warm-up's steering reads the route's curvature \[m\].
const CURVATURE_BASE: f64 = 5.0;
/// Tolerance of point-on-edge tests \[m\].
const EDGE_EPS: f64 = 1e-6;

/// How files are read: the run's length decides how much of the map is rasterised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReadOptions {
    /// Scenario length [s] of the runs the file is read for (the raster
    /// covers the route the ego can cover in it plus the prediction horizon).
    pub duration: f64,
}

impl Default for ReadOptions {
    fn default() -> ReadOptions {
        ReadOptions {
            duration: SCENARIO_DURATION,
        }
    }
}

/// What reading a file found out besides the scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct FileInfo {
    /// `commonRoadVersion` of the root element ("" when absent).
    pub version: String,
    /// Whether the obstacles were read from 2018-format `<obstacle>` elements.
    pub format_2018: bool,
    /// The file's `timeStepSize` [s].
    pub declared_dt: f64,
    /// The step the recorded motion implies ([`implied_time_step`]), if enough
    /// moving obstacles were recorded to tell.
    pub implied_dt: Option<f64>,
    /// State pairs the implied step was measured on.
    pub step_pairs: usize,
    /// The step used [s] ([`choose_time_step`]).
    pub used_dt: f64,
    /// Extent of the lanelet network [m] (x, y).
    pub network_span: [f64; 2],
    /// Extent of the raster [m] (x, y).
    pub raster_span: [f64; 2],
}

impl FileInfo {
    /// Whether the declared step was replaced.
    pub fn corrected(&self) -> bool {
        self.used_dt != self.declared_dt
    }
}

/// A file read: its scenario and what was found out about it.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scenario (named after the file stem).
    pub scenario: Scenario,
    /// Facts about the file.
    pub info: FileInfo,
}

/// A file of a directory that could not be used.
#[derive(Clone, Debug, PartialEq)]
pub struct Skipped {
    /// File name.
    pub file: String,
    /// Why it was skipped (the reader's error).
    pub reason: String,
}

/// The result of reading a directory: the files read, and those skipped.
#[derive(Clone, Debug)]
pub struct DirRead {
    /// Files read, sorted by file name.
    pub loaded: Vec<(String, Loaded)>,
    /// Files skipped, sorted by file name.
    pub skipped: Vec<Skipped>,
}

/// Reads one CommonRoad XML file; the scenario is named after the file stem.
pub fn read_scenario(path: &Path) -> Result<Scenario, String> {
    read_file(path, &ReadOptions::default()).map(|l| l.scenario)
}

/// Reads one CommonRoad XML file with `options`; the scenario is named after the file stem.
pub fn read_file(path: &Path, options: &ReadOptions) -> Result<Loaded, String> {
    let xml = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    parse_file(&xml, &name, options).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads every `*.xml` file of a directory, sorted by file name. A file that
/// cannot be read or used is skipped and listed with the reason; only an
/// unreadable directory is an error.
pub fn read_dir(dir: &Path, options: &ReadOptions) -> Result<DirRead, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut paths = Vec::new();
    for entry in entries.take(MAX_FILES) {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        let is_xml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("xml"));
        if is_xml && path.is_file() {
            paths.push(path);
        }
    }
    paths.sort_by(|a, b| a.file_name().cmp(&b.file_name()));
    let mut out = DirRead {
        loaded: Vec::new(),
        skipped: Vec::new(),
    };
    for p in &paths {
        let file = p
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default();
        match std::fs::read_to_string(p) {
            Err(e) => out.skipped.push(Skipped {
                file,
                reason: e.to_string(),
            }),
            Ok(xml) => {
                let name = p
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                match parse_file(&xml, &name, options) {
                    Ok(l) => out.loaded.push((file, l)),
                    Err(reason) => out.skipped.push(Skipped { file, reason }),
                }
            }
        }
    }
    Ok(out)
}

/// Parses the text of a CommonRoad XML file into a scenario named `name`
/// (default options).
pub fn parse_scenario(xml: &str, name: &str) -> Result<Scenario, String> {
    parse_file(xml, name, &ReadOptions::default()).map(|l| l.scenario)
}

/// Parses the text of a CommonRoad XML file into a scenario named `name`.
pub fn parse_file(xml: &str, name: &str, options: &ReadOptions) -> Result<Loaded, String> {
    let doc = Document::parse(xml).map_err(|e| format!("not XML: {e}"))?;
    let root = doc.root_element();
    if root.tag_name().name() != "commonRoad" {
        return Err(format!(
            "root element is <{}>, not <commonRoad>",
            root.tag_name().name()
        ));
    }
    let declared_dt = root
        .attribute("timeStepSize")
        .ok_or("<commonRoad>: missing attribute timeStepSize")?;
    let declared_dt = parse_real(declared_dt, "<commonRoad> timeStepSize")?;
    if !(1e-4..=100.0).contains(&declared_dt) {
        return Err(format!(
            "<commonRoad> timeStepSize {declared_dt} is outside [1e-4, 100] s"
        ));
    }
    let version = root
        .attribute("commonRoadVersion")
        .unwrap_or("")
        .to_string();
    let format_2018 = child(root, "obstacle").is_some();
    if !(options.duration > 0.0 && options.duration <= 1e4) {
        return Err(format!(
            "duration {} s is outside (0, 10000] s",
            options.duration
        ));
    }

    let mut lanelets = Vec::new();
    for n in elements(root, "lanelet") {
        lanelets.push(parse_lanelet(n)?);
    }
    if lanelets.is_empty() {
        return Err("no <lanelet>".into());
    }
    let mut index = HashMap::new();
    for (k, l) in lanelets.iter().enumerate() {
        if index.insert(l.id, k).is_some() {
            return Err(format!("lanelet id {} appears twice", l.id));
        }
    }
    let mut signs = HashMap::new();
    for n in elements(root, "trafficSign") {
        let (id, limit) = parse_sign(n)?;
        signs.insert(id, limit);
    }

    let problem = child(root, "planningProblem").ok_or("no <planningProblem>")?;
    let init = req(problem, "initialState", "<planningProblem>")?;
    let ego0 = parse_state(init, "<planningProblem>/<initialState>")?;
    let ego_step = ego0.step;
    let goal = parse_goal(problem, &lanelets, &index)?;

    let start = start_lanelet(&lanelets, ego0.pos, ego0.yaw).ok_or_else(|| {
        format!(
            "the initial position ({}, {}) lies on no lanelet",
            ego0.pos[0], ego0.pos[1]
        )
    })?;
    let chain = successor_chain(&lanelets, &index, start, &goal.targets);

    let speed_limit = chain
        .iter()
        .find_map(|&k| {
            lanelets[k]
                .signs
                .iter()
                .find_map(|s| signs.get(s).copied().flatten())
        })
        .or_else(|| chain.iter().find_map(|&k| lanelets[k].speed_limit))
        .unwrap_or(DEFAULT_SPEED_LIMIT);

    let shape = EgoShape::lab2car_default();
    let to_axle = 0.5 * (shape.front - shape.rear);
    let rear = axle_of(ego0.pos, ego0.yaw, to_axle);

    let mut route = Polyline::new(centreline(&lanelets, &chain));
    if route.pts.len() < 2 {
        return Err("the route's centreline has fewer than two distinct points".into());
    }
    let (s0, d0, tan0) = route.project(rear);
    let horizon = options.duration + PREDICTION_HORIZON;
    let reach = ego0.v.abs().max(speed_limit) * horizon;
    // The road goes on past the end of the recorded map: a short route is
    // continued straight, as wide as its last lanelet's end, drivable.
    let extension = if route.length() - s0 < reach {
        let from = route.length();
        route.extend(ROUTE_EXTENSION);
        let last = &lanelets[chain[chain.len() - 1]];
        let half_width = match (last.left.last(), last.right.last()) {
            (Some(l), Some(r)) => 0.5 * (l[0] - r[0]).hypot(l[1] - r[1]),
            _ => 0.0,
        };
        let (a, yaw) = route.at(from);
        Some((a, yaw, half_width))
    } else {
        None
    };
    let ego_log = warmup_log(&route, &shape, rear, ego0.yaw, ego0.v, s0, d0, tan0);

    let goal = goal.centre.map(|(c, yaw)| {
        let yaw = yaw.unwrap_or_else(|| route.project(c).2);
        let p = axle_of(c, yaw, to_axle);
        Pose {
            x: p[0],
            y: p[1],
            yaw,
        }
    });

    // The raster: the lanelets within the region the run needs.
    let network = network_box(&lanelets);
    let mut mapped = network;
    if let Some((a, yaw, hw)) = extension {
        let (sn, cs) = yaw.sin_cos();
        for (along, side) in [
            (0.0, hw),
            (0.0, -hw),
            (ROUTE_EXTENSION, hw),
            (ROUTE_EXTENSION, -hw),
        ] {
            let p = [a[0] + along * cs - side * sn, a[1] + along * sn + side * cs];
            for k in 0..2 {
                mapped[0][k] = mapped[0][k].min(p[k]);
                mapped[1][k] = mapped[1][k].max(p[k]);
            }
        }
    }
    let region = run_region(&route, s0, reach, rear, goal.as_ref());
    let bounds = [
        [
            region[0][0].max(mapped[0][0] - MAP_MARGIN),
            region[0][1].max(mapped[0][1] - MAP_MARGIN),
        ],
        [
            region[1][0].min(mapped[1][0] + MAP_MARGIN),
            region[1][1].min(mapped[1][1] + MAP_MARGIN),
        ],
    ];
    let mut map = rasterise(&lanelets, bounds)?;
    if let Some((a, yaw, hw)) = extension {
        let (sn, cs) = yaw.sin_cos();
        map.fill_where(1, |x, y| {
            let (dx, dy) = (x - a[0], y - a[1]);
            let along = dx * cs + dy * sn;
            let side = -dx * sn + dy * cs;
            (0.0..=ROUTE_EXTENSION).contains(&along) && side.abs() <= hw
        });
    }

    // The time step: the declared one, unless the recorded motion says otherwise.
    let obstacle_tag = if format_2018 {
        "obstacle"
    } else {
        "dynamicObstacle"
    };
    let mut samples = Vec::new();
    for n in elements(root, obstacle_tag) {
        if format_2018 && role(n) != "dynamic" {
            continue;
        }
        samples.push(step_samples(n));
    }
    let implied = implied_time_step(&samples);
    let used_dt = choose_time_step(declared_dt, implied.map(|i| i.0));

    let mut actors = Vec::new();
    let mut ids = HashSet::new();
    for n in root.children().filter(Node::is_element) {
        let actor = match (n.tag_name().name(), format_2018) {
            ("dynamicObstacle", false) => parse_dynamic(n, used_dt, ego_step)?,
            ("staticObstacle", false) => Some(parse_static(n)?),
            ("obstacle", true) => match role(n) {
                "dynamic" => parse_dynamic(n, used_dt, ego_step)?,
                "static" => Some(parse_static(n)?),
                r => {
                    return Err(format!(
                        "<obstacle> {} (2018 format): role {r:?} is neither static nor dynamic",
                        n.attribute("id").unwrap_or("?")
                    ))
                }
            },
            _ => continue,
        };
        if let Some(a) = actor {
            if !ids.insert(a.id) {
                return Err(format!("obstacle id {} appears twice", a.id));
            }
            actors.push(a);
        }
    }

    let info = FileInfo {
        version,
        format_2018,
        declared_dt,
        implied_dt: implied.map(|i| i.0),
        step_pairs: implied.map_or(0, |i| i.1),
        used_dt,
        network_span: [network[1][0] - network[0][0], network[1][1] - network[0][1]],
        raster_span: [
            map.width as f64 * map.resolution,
            map.height as f64 * map.resolution,
        ],
    };
    Ok(Loaded {
        scenario: Scenario {
            name: name.to_string(),
            family: Family::CommonRoad,
            map,
            route: route.pts,
            speed_limit,
            ego_log,
            ego_shape: shape,
            goal,
            actors,
            duration: SCENARIO_DURATION,
        },
        info,
    })
}

/// The text of an obstacle's `<role>` (2018 format), "" when absent.
fn role<'a>(n: Node<'a, '_>) -> &'a str {
    child(n, "role").and_then(|r| r.text()).unwrap_or("").trim()
}

// ---------------------------------------------------------------------------
// The time step.

/// One recorded state of a moving obstacle, for [`implied_time_step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepSample {
    /// Time step (file steps).
    pub step: i64,
    /// Position [m].
    pub pos: [f64; 2],
    /// Speed [m/s] (its sign is ignored).
    pub v: f64,
}

/// The recorded states of an obstacle (initial state and trajectory), by
/// step; states that do not parse are left out (reading the obstacle itself
/// reports them).
fn step_samples(n: Node) -> Vec<StepSample> {
    let mut out = Vec::new();
    let states = child(n, "initialState").into_iter().chain(
        child(n, "trajectory")
            .into_iter()
            .flat_map(|t| elements(t, "state")),
    );
    for s in states {
        if let Ok(f) = parse_state(s, "") {
            out.push(StepSample {
                step: f.step,
                pos: f.pos,
                v: f.v,
            });
        }
    }
    out.sort_by_key(|s| s.step);
    out.dedup_by_key(|s| s.step);
    out
}

/// The time step [s] the recorded motion implies, and the number of state
/// pairs it rests on: over every pair of consecutive states of an obstacle
/// (at most [`MAX_STEP_GAP`] file steps apart) whose mean speed is at least
/// [`MIN_MOVING_SPEED`], the ratio |displacement| / (mean |v| x step
/// difference), a step's length if the velocities are right; the median of
/// the ratios. `None` with fewer than [`MIN_STEP_PAIRS`] pairs. (The mean of
/// the two speeds makes the ratio exact for constant acceleration along a
/// straight line; curvature shortens the chord, a second-order effect.)
pub fn implied_time_step(tracks: &[Vec<StepSample>]) -> Option<(f64, usize)> {
    let mut ratios = Vec::new();
    for t in tracks {
        for w in t.windows(2) {
            let (a, b) = (w[0], w[1]);
            let k = b.step - a.step;
            if !(1..=MAX_STEP_GAP).contains(&k) {
                continue;
            }
            let v = 0.5 * (a.v.abs() + b.v.abs());
            let d = (b.pos[0] - a.pos[0]).hypot(b.pos[1] - a.pos[1]);
            if v >= MIN_MOVING_SPEED && d.is_finite() {
                ratios.push(d / (v * k as f64));
            }
        }
    }
    if ratios.len() < MIN_STEP_PAIRS {
        return None;
    }
    ratios.sort_by(f64::total_cmp);
    let m = ratios.len() / 2;
    let median = if ratios.len() % 2 == 1 {
        ratios[m]
    } else {
        0.5 * (ratios[m - 1] + ratios[m])
    };
    Some((median, ratios.len()))
}

/// The time step to use: the declared one, unless the implied one differs
/// from it by more than [`STEP_TOLERANCE`] (relative); then the implied one
/// rounded to two significant digits (0.198 -> 0.2, 0.496 -> 0.5,
/// 0.0402 -> 0.04).
pub fn choose_time_step(declared: f64, implied: Option<f64>) -> f64 {
    match implied {
        Some(i) if i > 0.0 && i.is_finite() && (i - declared).abs() > STEP_TOLERANCE * declared => {
            let scale = 10f64.powf(i.log10().floor() - 1.0);
            (i / scale).round() * scale
        }
        _ => declared,
    }
}

// ---------------------------------------------------------------------------
// XML helpers.

/// The element children of `n` named `name`.
fn elements<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children()
        .filter(move |c| c.is_element() && c.tag_name().name() == name)
}

/// The first element child of `n` named `name`.
fn child<'a, 'i>(n: Node<'a, 'i>, name: &'static str) -> Option<Node<'a, 'i>> {
    elements(n, name).next()
}

/// The first element child named `name`, or an error naming it and `what`.
fn req<'a, 'i>(n: Node<'a, 'i>, name: &'static str, what: &str) -> Result<Node<'a, 'i>, String> {
    child(n, name).ok_or_else(|| format!("{what}: missing <{name}>"))
}

/// A finite real from text.
fn parse_real(text: &str, what: &str) -> Result<f64, String> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{what}: {t:?} is not a finite number")),
    }
}

/// The finite real in the text of element `n`.
fn real(n: Node, what: &str) -> Result<f64, String> {
    parse_real(n.text().unwrap_or(""), what)
}

/// The real of child `name` of `n`.
fn real_child(n: Node, name: &'static str, what: &str) -> Result<f64, String> {
    real(req(n, name, what)?, &format!("{what}/<{name}>"))
}

/// An `exact` value, or the midpoint of an `intervalStart` / `intervalEnd` pair.
fn exact_or_mid(n: Node, what: &str) -> Result<f64, String> {
    if let Some(e) = child(n, "exact") {
        return real(e, &format!("{what}/<exact>"));
    }
    let a = real_child(n, "intervalStart", what)?;
    match child(n, "intervalEnd") {
        Some(e) => Ok(0.5 * (a + real(e, &format!("{what}/<intervalEnd>"))?)),
        None => Ok(a),
    }
}

/// A time step: `exact`, else `intervalStart`.
fn time_step(n: Node, what: &str) -> Result<i64, String> {
    let e = child(n, "exact")
        .or_else(|| child(n, "intervalStart"))
        .ok_or_else(|| format!("{what}: missing <exact> or <intervalStart>"))?;
    let t = e.text().unwrap_or("").trim();
    let step: i64 = t
        .parse()
        .map_err(|_| format!("{what}: {t:?} is not an integer time step"))?;
    if !(0..=1_000_000_000).contains(&step) {
        return Err(format!("{what}: time step {step} out of range"));
    }
    Ok(step)
}

/// A `<x>` / `<y>` point.
fn point(n: Node, what: &str) -> Result<[f64; 2], String> {
    Ok([real_child(n, "x", what)?, real_child(n, "y", what)?])
}

/// The points of a bound (>= 2).
fn bound(n: Node, what: &str) -> Result<Vec<[f64; 2]>, String> {
    let mut pts = Vec::new();
    for p in elements(n, "point") {
        pts.push(point(p, what)?);
    }
    if pts.len() < 2 {
        return Err(format!("{what}: fewer than 2 <point>s"));
    }
    Ok(pts)
}

/// The `ref` attribute of `n` as an id.
fn reference(n: Node, what: &str) -> Result<i64, String> {
    let r = n
        .attribute("ref")
        .ok_or_else(|| format!("{what}: missing attribute ref"))?;
    r.trim()
        .parse()
        .map_err(|_| format!("{what}: ref {r:?} is not an integer"))
}

/// The `id` attribute of `n` as an integer.
fn id_of(n: Node, what: &str) -> Result<i64, String> {
    let r = n
        .attribute("id")
        .ok_or_else(|| format!("<{what}>: missing attribute id"))?;
    r.trim()
        .parse()
        .map_err(|_| format!("<{what}>: id {r:?} is not an integer"))
}

// ---------------------------------------------------------------------------
// Lanelets and traffic signs.

/// A lanelet, with bounds of equal point counts.
struct Lanelet {
    id: i64,
    left: Vec<[f64; 2]>,
    right: Vec<[f64; 2]>,
    successors: Vec<i64>,
    signs: Vec<i64>,
    speed_limit: Option<f64>,
}

impl Lanelet {
    /// The centreline: midpoints of the paired bound points.
    fn centre(&self) -> Vec<[f64; 2]> {
        self.left
            .iter()
            .zip(&self.right)
            .map(|(l, r)| [0.5 * (l[0] + r[0]), 0.5 * (l[1] + r[1])])
            .collect()
    }

    /// The quadrilaterals between consecutive bound points.
    fn quads(&self) -> impl Iterator<Item = [[f64; 2]; 4]> + '_ {
        (1..self.left.len().min(self.right.len())).map(move |i| {
            [
                self.left[i - 1],
                self.left[i],
                self.right[i],
                self.right[i - 1],
            ]
        })
    }

    /// Whether p lies inside (or on the edge of) the lanelet.
    fn contains(&self, p: [f64; 2]) -> bool {
        self.quads().any(|q| in_quad(&q, p))
    }
}

/// Parses a `<lanelet>`.
fn parse_lanelet(n: Node) -> Result<Lanelet, String> {
    let id = id_of(n, "lanelet")?;
    let what = format!("lanelet {id}");
    let left = bound(req(n, "leftBound", &what)?, &format!("{what}/<leftBound>"))?;
    let right = bound(
        req(n, "rightBound", &what)?,
        &format!("{what}/<rightBound>"),
    )?;
    let (left, right) = if left.len() == right.len() {
        (left, right)
    } else {
        let m = left.len().max(right.len());
        (resample_fraction(&left, m), resample_fraction(&right, m))
    };
    let mut successors = Vec::new();
    for s in elements(n, "successor") {
        successors.push(reference(s, &format!("{what}/<successor>"))?);
    }
    let mut signs = Vec::new();
    for s in elements(n, "trafficSignRef") {
        signs.push(reference(s, &format!("{what}/<trafficSignRef>"))?);
    }
    let speed_limit = match child(n, "speedLimit") {
        Some(s) => Some(real(s, &format!("{what}/<speedLimit>"))?).filter(|v| *v > 0.0),
        None => None,
    };
    Ok(Lanelet {
        id,
        left,
        right,
        successors,
        signs,
        speed_limit,
    })
}

/// A polyline resampled to `m` (>= 2) points evenly spaced in arc length.
fn resample_fraction(pts: &[[f64; 2]], m: usize) -> Vec<[f64; 2]> {
    let line = Polyline::new(pts.to_vec());
    if line.pts.len() < 2 {
        return vec![pts[0]; m];
    }
    let len = line.length();
    (0..m)
        .map(|k| line.at(len * k as f64 / (m - 1) as f64).0)
        .collect()
}

/// Parses a `<trafficSign>`: its id and the speed limit it sets, if any.
fn parse_sign(n: Node) -> Result<(i64, Option<f64>), String> {
    let id = id_of(n, "trafficSign")?;
    let limit = elements(n, "trafficSignElement").find_map(|e| {
        let sign = child(e, "trafficSignID")?.text()?.trim();
        if !matches!(sign, "274" | "MAX_SPEED" | "R2-1" | "r301") {
            return None;
        }
        let v: f64 = child(e, "additionalValue")?.text()?.trim().parse().ok()?;
        (v.is_finite() && v > 0.0).then_some(v)
    });
    Ok((id, limit))
}

// ---------------------------------------------------------------------------
// Raster.

/// Whether p lies inside quadrilateral q (even-odd rule) or within `EDGE_EPS` of its edges.
fn in_quad(q: &[[f64; 2]; 4], p: [f64; 2]) -> bool {
    let mut inside = false;
    for i in 0..4 {
        let a = q[i];
        let b = q[(i + 1) % 4];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside || (0..4).any(|i| segment_distance(q[i], q[(i + 1) % 4], p) <= EDGE_EPS)
}

/// Distance from p to segment ab.
fn segment_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let f = if l2 > 0.0 {
        (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - f * d[0]).hypot(p[1] - a[1] - f * d[1])
}

/// The bounding box (lower, upper corner) of the lanelets' bound points.
fn network_box(lanelets: &[Lanelet]) -> [[f64; 2]; 2] {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in lanelets.iter().flat_map(|l| l.left.iter().chain(&l.right)) {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    [lo, hi]
}

/// The region the run needs (lower, upper corner): the route from
/// [`REGION_BEHIND`] behind the ego's start `s0` to `reach` ahead of it
/// (what the ego covers at `max(initial speed, speed limit)` over the run and
/// the prediction horizon), the start and the goal, each with
/// [`REGION_MARGIN`] around.
fn run_region(
    route: &Polyline,
    s0: f64,
    reach: f64,
    start: [f64; 2],
    goal: Option<&Pose>,
) -> [[f64; 2]; 2] {
    let (mut lo, mut hi) = (start, start);
    let mut add = |p: [f64; 2]| {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    };
    let (a, b) = (s0 - REGION_BEHIND, s0 + reach);
    add(route.at(a.max(0.0)).0);
    add(route.at(b.min(route.length())).0);
    for (p, &s) in route.pts.iter().zip(&route.s) {
        if s >= a && s <= b {
            add(*p);
        }
    }
    if let Some(g) = goal {
        add([g.x, g.y]);
    }
    [
        [lo[0] - REGION_MARGIN, lo[1] - REGION_MARGIN],
        [hi[0] + REGION_MARGIN, hi[1] + REGION_MARGIN],
    ]
}

/// The drivable raster of the lanelets over `bounds` (lower, upper corner).
fn rasterise(lanelets: &[Lanelet], bounds: [[f64; 2]; 2]) -> Result<Grid, String> {
    let [origin, hi] = bounds;
    let w = ((hi[0] - origin[0]) / RESOLUTION).ceil().max(1.0);
    let h = ((hi[1] - origin[1]) / RESOLUTION).ceil().max(1.0);
    if !(w * h <= MAX_CELLS as f64) {
        return Err(format!(
            "the region the run needs spans {:.0} m x {:.0} m, more than {MAX_CELLS} raster cells at {RESOLUTION} m",
            hi[0] - origin[0],
            hi[1] - origin[1]
        ));
    }
    let (w, h) = (w as usize, h as usize);
    let mut grid = Grid::new(w, h, RESOLUTION, origin[0], origin[1]);
    // Cells whose centre lies in [a, b] along one axis.
    let range = |a: f64, b: f64, o: f64, n: usize| -> (usize, usize) {
        let i0 = ((a - EDGE_EPS - o) / RESOLUTION - 0.5).ceil().max(0.0);
        let i1 = ((b + EDGE_EPS - o) / RESOLUTION - 0.5)
            .floor()
            .min(n as f64 - 1.0);
        if i1 < i0 {
            (1, 0)
        } else {
            (i0 as usize, i1 as usize)
        }
    };
    let mut tests = 0u64;
    for q in lanelets.iter().flat_map(Lanelet::quads) {
        let qx = q.iter().map(|p| p[0]);
        let qy = q.iter().map(|p| p[1]);
        let (x0, x1) = (
            qx.clone().fold(f64::INFINITY, f64::min),
            qx.fold(f64::NEG_INFINITY, f64::max),
        );
        let (y0, y1) = (
            qy.clone().fold(f64::INFINITY, f64::min),
            qy.fold(f64::NEG_INFINITY, f64::max),
        );
        let (i0, i1) = range(x0, x1, origin[0], w);
        let (j0, j1) = range(y0, y1, origin[1], h);
        if i1 < i0 || j1 < j0 {
            continue;
        }
        tests += ((i1 - i0 + 1) * (j1 - j0 + 1)) as u64;
        if tests > MAX_RASTER_TESTS {
            return Err("the lanelets are too many or too large to rasterise".into());
        }
        for j in j0..=j1 {
            let y = origin[1] + (j as f64 + 0.5) * RESOLUTION;
            for i in i0..=i1 {
                let cell = &mut grid.cells[j * w + i];
                if *cell == 0 && in_quad(&q, [origin[0] + (i as f64 + 0.5) * RESOLUTION, y]) {
                    *cell = 1;
                }
            }
        }
    }
    Ok(grid)
}

// ---------------------------------------------------------------------------
// Polylines and the route.

/// A polyline without repeated points, with cumulative arc length.
struct Polyline {
    pts: Vec<[f64; 2]>,
    s: Vec<f64>,
}

impl Polyline {
    /// The polyline through `pts`, dropping points that repeat their predecessor.
    fn new(pts: Vec<[f64; 2]>) -> Polyline {
        let mut line = Polyline {
            pts: Vec::with_capacity(pts.len()),
            s: Vec::with_capacity(pts.len()),
        };
        for p in pts {
            line.push(p);
        }
        line
    }

    /// Appends p unless it repeats the last point.
    fn push(&mut self, p: [f64; 2]) {
        match self.pts.last() {
            None => {
                self.pts.push(p);
                self.s.push(0.0);
            }
            Some(q) => {
                let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                if d > 1e-9 {
                    let s = self.s.last().copied().unwrap_or(0.0) + d;
                    self.pts.push(p);
                    self.s.push(s);
                }
            }
        }
    }

    /// Total arc length.
    fn length(&self) -> f64 {
        self.s.last().copied().unwrap_or(0.0)
    }

    /// Heading of segment i (from point i to i + 1).
    fn heading(&self, i: usize) -> f64 {
        match (self.pts.get(i), self.pts.get(i + 1)) {
            (Some(a), Some(b)) => (b[1] - a[1]).atan2(b[0] - a[0]),
            _ => 0.0,
        }
    }

    /// The point and heading at arc length s (extrapolated along the end segments).
    fn at(&self, s: f64) -> ([f64; 2], f64) {
        let n = self.pts.len();
        if n < 2 {
            return (self.pts.first().copied().unwrap_or([0.0; 2]), 0.0);
        }
        // The segment i with s[i] <= s < s[i + 1], clamped to the ends.
        let i = self.s.partition_point(|&si| si <= s).clamp(1, n - 1) - 1;
        let (a, b) = (self.pts[i], self.pts[i + 1]);
        let f = (s - self.s[i]) / (self.s[i + 1] - self.s[i]);
        (
            [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])],
            self.heading(i),
        )
    }

    /// The nearest point's arc length, the signed lateral offset of p from
    /// it (left positive), and the heading there.
    fn project(&self, p: [f64; 2]) -> (f64, f64, f64) {
        let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
        for i in 0..self.pts.len().saturating_sub(1) {
            let (a, b) = (self.pts[i], self.pts[i + 1]);
            let d = [b[0] - a[0], b[1] - a[1]];
            let len = self.s[i + 1] - self.s[i];
            let along = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len).clamp(0.0, len);
            let lat = ((p[1] - a[1]) * d[0] - (p[0] - a[0]) * d[1]) / len;
            let dist = (p[0] - a[0] - along / len * d[0]).hypot(p[1] - a[1] - along / len * d[1]);
            if dist < best.0 {
                best = (dist, self.s[i] + along, lat, self.heading(i));
            }
        }
        (best.1, best.2, best.3)
    }

    /// Appends a straight extension of length `len` along the last segment, at `ROUTE_SPACING`.
    fn extend(&mut self, len: f64) {
        let n = self.pts.len();
        if n < 2 {
            return;
        }
        let yaw = self.heading(n - 2);
        let end = self.pts[n - 1];
        let steps = (len / ROUTE_SPACING).ceil() as usize;
        for k in 1..=steps {
            let d = len * k as f64 / steps as f64;
            self.push([end[0] + d * yaw.cos(), end[1] + d * yaw.sin()]);
        }
    }
}

/// The lanelet the ego starts on: containing p (ties: heading nearest to
/// `yaw`), else the one with the nearest centreline within `MAX_START_OFFSET`.
fn start_lanelet(lanelets: &[Lanelet], p: [f64; 2], yaw: f64) -> Option<usize> {
    let mut best: Option<(bool, f64, usize)> = None;
    for (k, l) in lanelets.iter().enumerate() {
        let centre = Polyline::new(l.centre());
        if centre.pts.len() < 2 {
            continue;
        }
        let (s, _, heading) = centre.project(p);
        let dist = {
            let (q, _) = centre.at(s);
            (p[0] - q[0]).hypot(p[1] - q[1])
        };
        let inside = l.contains(p);
        if !inside && dist > MAX_START_OFFSET {
            continue;
        }
        // Containing lanelets first; among them the best aligned; else the nearest.
        let score = if inside {
            wrap_angle(heading - yaw).abs()
        } else {
            dist + if wrap_angle(heading - yaw).abs() > 0.5 * std::f64::consts::PI {
                MAX_START_OFFSET
            } else {
                0.0
            }
        };
        let better = match best {
            None => true,
            Some((b_in, b_score, _)) => (inside && !b_in) || (inside == b_in && score < b_score),
        };
        if better {
            best = Some((inside, score, k));
        }
    }
    best.map(|b| b.2)
}

/// The successor chain from `start`: the shortest chain to one of `targets`
/// (if reachable), continued by first-listed successors, at most `MAX_CHAIN`
/// lanelets, never revisiting one.
fn successor_chain(
    lanelets: &[Lanelet],
    index: &HashMap<i64, usize>,
    start: usize,
    targets: &[usize],
) -> Vec<usize> {
    let mut chain = vec![start];
    if !targets.is_empty() && !targets.contains(&start) {
        let mut parent: HashMap<usize, usize> = HashMap::new();
        let mut queue = VecDeque::from([(start, 1usize)]);
        let mut visited = 0usize;
        let mut found = None;
        while let Some((k, depth)) = queue.pop_front() {
            visited += 1;
            if visited > MAX_SEARCH || depth >= MAX_CHAIN {
                break;
            }
            for id in &lanelets[k].successors {
                let Some(&next) = index.get(id) else { continue };
                if next == start || parent.contains_key(&next) {
                    continue;
                }
                parent.insert(next, k);
                if targets.contains(&next) {
                    found = Some(next);
                    break;
                }
                queue.push_back((next, depth + 1));
            }
            if found.is_some() {
                break;
            }
        }
        if let Some(mut k) = found {
            let mut back = vec![k];
            while let Some(&p) = parent.get(&k) {
                if p == start || back.len() > MAX_CHAIN {
                    break;
                }
                back.push(p);
                k = p;
            }
            chain.extend(back.into_iter().rev());
        }
    }
    while chain.len() < MAX_CHAIN {
        let last = chain[chain.len() - 1];
        let next = lanelets[last]
            .successors
            .iter()
            .filter_map(|id| index.get(id).copied())
            .find(|k| !chain.contains(k));
        match next {
            Some(k) => chain.push(k),
            None => break,
        }
    }
    chain
}

/// The chain's centreline, densified to at most `ROUTE_SPACING` between points.
fn centreline(lanelets: &[Lanelet], chain: &[usize]) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    for p in chain.iter().flat_map(|&k| lanelets[k].centre()) {
        if out.len() >= MAX_ROUTE_POINTS {
            break;
        }
        if let Some(&q) = out.last() {
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            let steps = (d / ROUTE_SPACING).ceil().min(MAX_ROUTE_POINTS as f64) as usize;
            for k in 1..steps {
                let f = k as f64 / steps as f64;
                out.push([q[0] + f * (p[0] - q[0]), q[1] + f * (p[1] - q[1])]);
            }
        }
        out.push(p);
    }
    out
}

/// The rear axle of a vehicle whose centre is `to_axle` ahead of it along `yaw`.
fn axle_of(centre: [f64; 2], yaw: f64, to_axle: f64) -> [f64; 2] {
    [
        centre[0] - to_axle * yaw.cos(),
        centre[1] - to_axle * yaw.sin(),
    ]
}

/// The warm-up log: from the initial state at t = 0, along the route at the initial speed.
#[allow(clippy::too_many_arguments)]
fn warmup_log(
    route: &Polyline,
    shape: &EgoShape,
    rear: [f64; 2],
    yaw0: f64,
    v: f64,
    s0: f64,
    d0: f64,
    tan0: f64,
) -> Vec<EgoState> {
    let v = v.max(0.0);
    let rel = wrap_angle(yaw0 - tan0);
    let n = (WARMUP / SIM_DT).round() as usize + 1;
    (0..n)
        .map(|k| {
            let s = s0 + v * k as f64 * SIM_DT;
            let curvature = menger_curvature(
                route.at(s - CURVATURE_BASE).0,
                route.at(s).0,
                route.at(s + CURVATURE_BASE).0,
            );
            let steer = (shape.wheelbase * curvature).atan();
            if k == 0 {
                return EgoState {
                    x: rear[0],
                    y: rear[1],
                    yaw: yaw0,
                    v,
                    a: 0.0,
                    steer,
                };
            }
            let (p, tan) = route.at(s);
            EgoState {
                x: p[0] - d0 * tan.sin(),
                y: p[1] + d0 * tan.cos(),
                yaw: wrap_angle(tan + rel),
                v,
                a: 0.0,
                steer,
            }
        })
        .collect()
}

/// The signed curvature of the circle through three points (0 when they are collinear or coincide).
fn menger_curvature(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    let cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    let ab = (b[0] - a[0]).hypot(b[1] - a[1]);
    let bc = (c[0] - b[0]).hypot(c[1] - b[1]);
    let ca = (a[0] - c[0]).hypot(a[1] - c[1]);
    let den = ab * bc * ca;
    if den > 1e-12 {
        2.0 * cross / den
    } else {
        0.0
    }
}

// ---------------------------------------------------------------------------
// States, the goal, obstacles.

/// One parsed state: time step, position (of the reference point), heading, speed.
#[derive(Clone, Copy)]
struct FileState {
    step: i64,
    pos: [f64; 2],
    yaw: f64,
    v: f64,
}

/// The centre of a position element: a point, or the first shape's centre.
fn position(n: Node, what: &str) -> Result<[f64; 2], String> {
    if let Some(p) = child(n, "point") {
        return point(p, &format!("{what}/<point>"));
    }
    if let Some(s) = child(n, "rectangle").or_else(|| child(n, "circle")) {
        return match child(s, "center") {
            Some(c) => point(c, &format!("{what}/<center>")),
            None => Ok([0.0, 0.0]),
        };
    }
    if let Some(s) = child(n, "polygon") {
        let pts = bound(s, &format!("{what}/<polygon>"))?;
        let k = pts.len() as f64;
        return Ok([
            pts.iter().map(|p| p[0]).sum::<f64>() / k,
            pts.iter().map(|p| p[1]).sum::<f64>() / k,
        ]);
    }
    Err(format!(
        "{what}: no <point>, <rectangle>, <circle> or <polygon>"
    ))
}

/// Parses a state (initial or trajectory).
fn parse_state(n: Node, what: &str) -> Result<FileState, String> {
    let step = time_step(req(n, "time", what)?, &format!("{what}/<time>"))?;
    let pos = position(req(n, "position", what)?, &format!("{what}/<position>"))?;
    let yaw = wrap_angle(exact_or_mid(
        req(n, "orientation", what)?,
        &format!("{what}/<orientation>"),
    )?);
    let v = match child(n, "velocity") {
        Some(v) => exact_or_mid(v, &format!("{what}/<velocity>"))?,
        None => 0.0,
    };
    Ok(FileState { step, pos, yaw, v })
}

/// The parsed goal: lanelets to route to, and the centre (with heading, if given).
struct Goal {
    targets: Vec<usize>,
    centre: Option<([f64; 2], Option<f64>)>,
}

/// Parses the planning problem's first goal state with a position.
fn parse_goal(
    problem: Node,
    lanelets: &[Lanelet],
    index: &HashMap<i64, usize>,
) -> Result<Goal, String> {
    let none = Goal {
        targets: Vec::new(),
        centre: None,
    };
    let Some(g) = elements(problem, "goalState").find(|g| child(*g, "position").is_some()) else {
        return Ok(none);
    };
    let what = "<goalState>";
    let pos = req(g, "position", what)?;
    let yaw = match child(g, "orientation") {
        Some(o) => Some(exact_or_mid(o, &format!("{what}/<orientation>"))?),
        None => None,
    };
    let refs: Vec<Node> = elements(pos, "lanelet").collect();
    if !refs.is_empty() {
        let mut targets = Vec::new();
        for r in refs {
            let id = reference(r, &format!("{what}/<position>/<lanelet>"))?;
            let k = *index
                .get(&id)
                .ok_or_else(|| format!("{what}: lanelet {id} does not exist"))?;
            targets.push(k);
        }
        let centre = Polyline::new(lanelets[targets[0]].centre());
        let (c, tangent) = centre.at(0.5 * centre.length());
        return Ok(Goal {
            targets,
            centre: Some((c, Some(yaw.unwrap_or(tangent)))),
        });
    }
    let c = position(pos, &format!("{what}/<position>"))?;
    let targets = (0..lanelets.len())
        .filter(|&k| lanelets[k].contains(c))
        .collect();
    Ok(Goal {
        targets,
        centre: Some((c, yaw)),
    })
}

/// Length, width and centre offset (body frame) of an obstacle's `<shape>`.
fn parse_shape(n: Node, what: &str) -> Result<(f64, f64, [f64; 2]), String> {
    let positive = |v: f64, name: &str| {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(format!("{what}: {name} {v} is not positive"))
        }
    };
    let offset = |s: Node| -> Result<[f64; 2], String> {
        let mut o = match child(s, "center") {
            Some(c) => point(c, &format!("{what}/<center>"))?,
            None => [0.0, 0.0],
        };
        if let Some(x) = child(s, "originXShift") {
            o[0] -= real(x, &format!("{what}/<originXShift>"))?;
        }
        Ok(o)
    };
    if let Some(r) = child(n, "rectangle") {
        let l = positive(real_child(r, "length", what)?, "length")?;
        let w = positive(real_child(r, "width", what)?, "width")?;
        return Ok((l, w, offset(r)?));
    }
    if let Some(c) = child(n, "circle") {
        let r = positive(real_child(c, "radius", what)?, "radius")?;
        return Ok((2.0 * r, 2.0 * r, offset(c)?));
    }
    if let Some(p) = child(n, "polygon") {
        let pts = bound(p, &format!("{what}/<polygon>"))?;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in &pts {
            for a in 0..2 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
        }
        let l = positive(hi[0] - lo[0], "polygon length")?;
        let w = positive(hi[1] - lo[1], "polygon width")?;
        return Ok((l, w, [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])]));
    }
    Err(format!("{what}: no <rectangle>, <circle> or <polygon>"))
}

/// An obstacle's id attribute as an actor id.
fn actor_id(n: Node, what: &str) -> Result<u32, String> {
    let id = id_of(n, what)?;
    u32::try_from(id).map_err(|_| format!("<{what}>: id {id} out of range"))
}

/// The centre of a body whose reference point is at `s`, shifted by `offset` (body frame).
fn shifted(s: &FileState, offset: [f64; 2]) -> ActorState {
    let (sn, cs) = s.yaw.sin_cos();
    ActorState {
        x: s.pos[0] + offset[0] * cs - offset[1] * sn,
        y: s.pos[1] + offset[0] * sn + offset[1] * cs,
        yaw: s.yaw,
        v: s.v,
    }
}

/// Parses a `<staticObstacle>`.
fn parse_static(n: Node) -> Result<Actor, String> {
    let id = actor_id(n, "staticObstacle")?;
    let what = format!("staticObstacle {id}");
    let kind = req(n, "type", &what)?.text().unwrap_or("").trim();
    let class = if kind == "parkedVehicle" {
        ActorClass::Vehicle
    } else {
        ActorClass::Static
    };
    let (length, width, offset) = parse_shape(req(n, "shape", &what)?, &format!("{what}/<shape>"))?;
    let s = parse_state(
        req(n, "initialState", &what)?,
        &format!("{what}/<initialState>"),
    )?;
    let state = ActorState {
        v: 0.0,
        ..shifted(&s, offset)
    };
    let n = ((SCENARIO_DURATION + PREDICTION_HORIZON) / SIM_DT).round() as usize + 1;
    Ok(Actor {
        id,
        class,
        length,
        width,
        t_start: 0.0,
        track: vec![state; n],
    })
}

/// Parses a `<dynamicObstacle>`; `None` when it appears only after the horizon.
fn parse_dynamic(n: Node, dt: f64, ego_step: i64) -> Result<Option<Actor>, String> {
    let id = actor_id(n, "dynamicObstacle")?;
    let what = format!("dynamicObstacle {id}");
    let kind = req(n, "type", &what)?.text().unwrap_or("").trim();
    let class = match kind {
        "pedestrian" => ActorClass::Pedestrian,
        "bicycle" | "motorcycle" => ActorClass::Cyclist,
        _ => ActorClass::Vehicle,
    };
    let (length, width, offset) = parse_shape(req(n, "shape", &what)?, &format!("{what}/<shape>"))?;
    let mut states = vec![parse_state(
        req(n, "initialState", &what)?,
        &format!("{what}/<initialState>"),
    )?];
    if let Some(t) = child(n, "trajectory") {
        for (k, s) in elements(t, "state").enumerate() {
            states.push(parse_state(s, &format!("{what}/<trajectory>/<state> {k}"))?);
        }
    }
    states.sort_by_key(|s| s.step);
    states.dedup_by_key(|s| s.step);
    let track_states: Vec<ActorState> = states.iter().map(|s| shifted(s, offset)).collect();
    let time = |s: &FileState| (s.step - ego_step) as f64 * dt;
    let (first, last) = match (states.first(), states.last()) {
        (Some(a), Some(b)) => (time(a), time(b)),
        _ => return Ok(None),
    };
    let end = SCENARIO_DURATION + PREDICTION_HORIZON;
    if last < 0.0 || first > end + 1e-9 {
        return Ok(None);
    }
    let t_start = first.max(0.0);
    let count = ((last.min(end) - t_start) / SIM_DT + 1e-9).floor() as usize + 1;
    let mut track = Vec::with_capacity(count);
    let mut j = 0usize;
    for k in 0..count {
        // The sample's time in file steps.
        // (snapped to a file step when within rounding of one).
        let mut u = (t_start + k as f64 * SIM_DT) / dt + ego_step as f64;
        if (u - u.round()).abs() < 1e-6 {
            u = u.round();
        }
        while j + 1 < states.len() && states[j + 1].step as f64 <= u {
            j += 1;
        }
        let a = track_states[j];
        let Some(b) = track_states.get(j + 1).copied() else {
            track.push(a);
            continue;
        };
        let (sa, sb) = (states[j].step as f64, states[j + 1].step as f64);
        let f = ((u - sa) / (sb - sa)).clamp(0.0, 1.0);
        track.push(ActorState {
            x: a.x + f * (b.x - a.x),
            y: a.y + f * (b.y - a.y),
            yaw: wrap_angle(a.yaw + f * wrap_angle(b.yaw - a.yaw)),
            v: a.v + f * (b.v - a.v),
        });
    }
    Ok(Some(Actor {
        id,
        class,
        length,
        width,
        t_start,
        track,
    }))
}
