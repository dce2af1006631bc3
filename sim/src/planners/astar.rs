//! A* search over (x, y, heading) on the scenario's occupancy grid to its
//! goal pose (paper Sec. V-A, supplement "A* search"): a hybrid-A* style
//! search whose nodes carry continuous poses while its closed set is a
//! discrete lattice (0.5 m x 0.5 m x 16 headings).
//!
//! * Edges are forward arcs of 1.5 m with five curvatures between
//!   -1/5 and 1/5 1/m (minimum turning radius 5 m); their cost is the arc
//!   length, slightly inflated for steering and for changing the steering.
//! * A pose is feasible when the ego rectangle grown by a 0.2 m margin lies
//!   on drivable cells and clear of every stationary actor (speed below
//!   0.1 m/s at the observation time: cones, parked cars); moving actors
//!   are ignored, lab2car keeps behind them. Against the map the rectangle
//!   is sampled at no more than the grid resolution, unless discs covering
//!   it are clear on the map's distance transform (a conservative quick
//!   accept); against the actors' boxes the test is exact (separating
//!   axes). Arcs are checked every 0.5 m.
//! * The heuristic is the larger of the Euclidean distance and the
//!   16-connected grid distance to the goal through the cells the rear axle
//!   can occupy (scaled down by that metric's worst-case excess over the
//!   Euclidean one), both less the goal tolerance (the grid one also less
//!   two cells): a lower bound of the remaining arc length up to the grid's
//!   discretisation. The grid distance also rejects goals that cannot be
//!   reached at all before any search.
//! * The goal is reached within 1.5 m and 30 degrees of the goal pose.
//! * The search stops after 60 000 expansions; when it finds no path the
//!   planner returns `None` (no partial paths: lab2car then keeps the
//!   previous sketch, or stops).
//!
//! The output is a path (no timestamps) from the ego's rear axle resampled
//! at 1 m, at most [`lab2car::config::L2C_MAX_WAYPOINTS`] points. The
//! planner replans at 2 Hz; called in between, it returns its last path
//! trimmed to the ego's current position.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::{Observation, Planner, PlannerSketch};
use crate::geometry::{convex_overlap, wrap_angle, OrientedBox, Pose};
use crate::world::{EgoShape, Grid};

/// Tunables of the search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AStarParams {
    /// Arc length of one motion primitive [m].
    pub step: f64,
    /// Minimum turning radius [m].
    pub min_radius: f64,
    /// Number of steering values, spread evenly over [-1/r, 1/r] (odd, >= 1).
    pub steer_count: usize,
    /// Closed-set lattice cell edge [m].
    pub lattice_resolution: f64,
    /// Closed-set heading bins.
    pub heading_bins: usize,
    /// Clearance added around the ego rectangle [m].
    pub margin: f64,
    /// Goal position tolerance [m].
    pub goal_tolerance: f64,
    /// Goal heading tolerance [rad].
    pub goal_heading_tolerance: f64,
    /// Expansion cap.
    pub max_expansions: usize,
    /// Arc spacing between footprint checks [m].
    pub check_spacing: f64,
    /// Output point spacing [m].
    pub output_spacing: f64,
}

impl Default for AStarParams {
    fn default() -> Self {
        AStarParams {
            step: 1.5,
            min_radius: 5.0,
            steer_count: 5,
            lattice_resolution: 0.5,
            heading_bins: 16,
            margin: 0.2,
            goal_tolerance: 1.5,
            goal_heading_tolerance: 30f64.to_radians(),
            max_expansions: 60_000,
            check_spacing: 0.5,
            output_spacing: 1.0,
        }
    }
}

/// Extra cost per metre at full steering (fraction of the arc length).
const STEER_COST: f64 = 0.05;
/// Extra cost of a change of steering across the whole range [m].
const STEER_CHANGE_COST: f64 = 0.2;
/// Worst-case ratio of the 16-connected grid distance to the Euclidean one
/// (1 / cos of half the widest angle between move directions, atan(1/2) / 2).
const GRID_EXCESS: f64 = 1.027_486_296_746_016;
/// Spacing of the dense poses along each arc of a found path [m].
const DENSE_SPACING: f64 = 0.1;
/// Actors slower than this at the observation time are stationary [m/s].
pub const STATIONARY_SPEED: f64 = 0.1;

/// Feasibility of ego poses on a grid with stationary obstacles.
struct Footprint<'a> {
    /// The drivable raster.
    grid: &'a Grid,
    /// Stationary obstacle footprints.
    obstacles: &'a [OrientedBox],
    /// Per obstacle: centre and circumradius, for a quick distance reject.
    obstacle_discs: Vec<([f64; 2], f64)>,
    /// Per cell: distance [m] from its centre to the nearest non-drivable
    /// cell centre or the raster's border.
    map_clearance: Vec<f64>,
    /// Per cell: as `map_clearance`, obstacles included (cells whose centre
    /// is within an obstacle grown by half a cell diagonal count as blocked).
    clearance: Vec<f64>,
    /// The rectangle grown by the margin: ahead / behind the rear axle, half width.
    front: f64,
    /// See `front`.
    rear: f64,
    /// See `front`.
    half_width: f64,
    /// Distance from the rear axle to the grown rectangle's nearest side [m].
    inner: f64,
    /// Discs (body offset ahead of the rear axle, radius) covering the rectangle.
    discs: Vec<(f64, f64)>,
    /// Body-frame (ahead, left) samples of the rectangle at <= resolution spacing.
    samples: Vec<(f64, f64)>,
}

impl<'a> Footprint<'a> {
    /// The checker for `shape` grown by `margin` on `grid` among `obstacles`.
    fn new(
        grid: &'a Grid,
        obstacles: &'a [OrientedBox],
        shape: &EgoShape,
        margin: f64,
    ) -> Footprint<'a> {
        let front = shape.front.max(0.0) + margin;
        let rear = shape.rear.max(0.0) + margin;
        let half_width = 0.5 * shape.width.max(0.0) + margin;
        let res = grid.resolution;
        let not_drivable: Vec<bool> = grid.cells.iter().map(|&c| c == 0).collect();
        let map_clearance = distance_transform(grid, &not_drivable);
        let clearance = if obstacles.is_empty() {
            map_clearance.clone()
        } else {
            distance_transform(grid, &blocked_cells(grid, obstacles))
        };
        let length = front + rear;
        let n_discs = ((length / half_width.max(0.1)).ceil() as usize).clamp(1, 64);
        let pitch = length / n_discs as f64;
        let radius = half_width.hypot(0.5 * pitch);
        let discs = (0..n_discs)
            .map(|i| (-rear + (i as f64 + 0.5) * pitch, radius))
            .collect();
        let nd = ((length / res).ceil() as usize).clamp(1, 1024) + 1;
        let nl = ((2.0 * half_width / res).ceil() as usize).clamp(1, 1024) + 1;
        // The outline first: a blocked cell is usually met there first.
        let mut samples = Vec::with_capacity(nd * nl);
        for pass in [true, false] {
            for i in 0..nd {
                let d = -rear + length * i as f64 / (nd - 1) as f64;
                for j in 0..nl {
                    let outline = i == 0 || j == 0 || i == nd - 1 || j == nl - 1;
                    if outline == pass {
                        let l = -half_width + 2.0 * half_width * j as f64 / (nl - 1) as f64;
                        samples.push((d, l));
                    }
                }
            }
        }
        let obstacle_discs = obstacles
            .iter()
            .map(|b| {
                let c = b.body_point(0.5 * (b.front - b.rear), 0.0);
                (c, 0.5 * (b.front + b.rear).hypot(b.width))
            })
            .collect();
        Footprint {
            grid,
            obstacles,
            obstacle_discs,
            map_clearance,
            clearance,
            front,
            rear,
            half_width,
            inner: front.min(rear).min(half_width),
            discs,
            samples,
        }
    }

    /// The grown ego rectangle at `pose`.
    fn rectangle(&self, pose: Pose) -> OrientedBox {
        OrientedBox {
            pose,
            front: self.front,
            rear: self.rear,
            width: 2.0 * self.half_width,
        }
    }

    /// The map clearance [m] recorded for the cell containing (x, y) (0 outside).
    fn map_clearance_at(&self, x: f64, y: f64) -> f64 {
        match cell_index(self.grid, x, y) {
            Some(k) => self.map_clearance[k],
            None => 0.0,
        }
    }

    /// Whether the grown rectangle at `pose` is on drivable cells and clear
    /// of every obstacle.
    fn is_free(&self, pose: Pose) -> bool {
        if !(pose.x.is_finite() && pose.y.is_finite() && pose.yaw.is_finite()) {
            return false;
        }
        self.clear_of_obstacles(pose) && self.on_drivable(pose)
    }

    /// Whether the grown rectangle at `pose` overlaps no obstacle (exact).
    fn clear_of_obstacles(&self, pose: Pose) -> bool {
        if self.obstacles.is_empty() {
            return true;
        }
        let rect = self.rectangle(pose);
        let centre = rect.body_point(0.5 * (self.front - self.rear), 0.0);
        let own = 0.5 * (self.front + self.rear).hypot(2.0 * self.half_width);
        let mut corners: Option<[[f64; 2]; 4]> = None;
        for (b, &(oc, or)) in self.obstacles.iter().zip(&self.obstacle_discs) {
            let (dx, dy) = (oc[0] - centre[0], oc[1] - centre[1]);
            if dx * dx + dy * dy > (or + own) * (or + own) {
                continue;
            }
            let mine = *corners.get_or_insert_with(|| rect.corners());
            if convex_overlap(&mine, &b.corners()) {
                return false;
            }
        }
        true
    }

    /// Whether the grown rectangle at `pose` lies on drivable cells: accepted
    /// at once when discs covering it are clear on the map's distance
    /// transform, else sampled at no more than the grid resolution.
    fn on_drivable(&self, pose: Pose) -> bool {
        let (s, c) = pose.yaw.sin_cos();
        let slack = std::f64::consts::SQRT_2 * self.grid.resolution;
        let quick = self
            .discs
            .iter()
            .all(|&(d, r)| self.map_clearance_at(pose.x + d * c, pose.y + d * s) > r + slack);
        quick
            || self.samples.iter().all(|&(d, l)| {
                cell_index(self.grid, pose.x + d * c - l * s, pose.y + d * s + l * c)
                    .is_some_and(|k| self.grid.cells[k] != 0)
            })
    }
}

/// The index of the cell of `grid` containing (x, y), if inside; the same
/// cells as [`Grid::cell_of`], truncating non-negative coordinates instead
/// of calling `floor` (this is the search's innermost operation).
fn cell_index(grid: &Grid, x: f64, y: f64) -> Option<usize> {
    let fi = (x - grid.origin_x) / grid.resolution;
    let fj = (y - grid.origin_y) / grid.resolution;
    if fi >= 0.0 && fj >= 0.0 && fi < grid.width as f64 && fj < grid.height as f64 {
        Some(fj as usize * grid.width + fi as usize)
    } else {
        None
    }
}

/// Per cell: not drivable, or touching an obstacle (its centre within the
/// obstacle grown by half a cell diagonal).
fn blocked_cells(grid: &Grid, obstacles: &[OrientedBox]) -> Vec<bool> {
    let mut blocked: Vec<bool> = grid.cells.iter().map(|&c| c == 0).collect();
    let res = grid.resolution;
    let grow = 0.5 * std::f64::consts::SQRT_2 * res;
    for b in obstacles {
        let reach = (b.front.max(b.rear)).hypot(0.5 * b.width) + grow;
        let (x0, y0) = (b.pose.x - reach, b.pose.y - reach);
        let i0 = ((x0 - grid.origin_x) / res).floor().max(0.0) as usize;
        let j0 = ((y0 - grid.origin_y) / res).floor().max(0.0) as usize;
        let i1 =
            (((b.pose.x + reach - grid.origin_x) / res).ceil().max(0.0) as usize).min(grid.width);
        let j1 =
            (((b.pose.y + reach - grid.origin_y) / res).ceil().max(0.0) as usize).min(grid.height);
        for j in j0..j1 {
            let y = grid.origin_y + (j as f64 + 0.5) * res;
            for i in i0..i1 {
                let x = grid.origin_x + (i as f64 + 0.5) * res;
                let (d, l) = b.to_body([x, y]);
                if d <= b.front + grow && d >= -b.rear - grow && l.abs() <= 0.5 * b.width + grow {
                    blocked[j * grid.width + i] = true;
                }
            }
        }
    }
    blocked
}

/// Exact Euclidean distance [m] from each cell centre to the nearest blocked
/// cell centre, capped by the distance to the raster's border (outside is
/// blocked). Felzenszwalb-Huttenlocher: an exact 1-D pass per column, then
/// the lower envelope of parabolas per row.
fn distance_transform(grid: &Grid, blocked: &[bool]) -> Vec<f64> {
    let (w, h) = (grid.width, grid.height);
    let inf = f64::INFINITY;
    // Squared distance in cells to the nearest blocked cell in the same column.
    let mut col = vec![inf; w * h];
    for i in 0..w {
        let mut last: Option<usize> = None;
        for j in 0..h {
            if blocked[j * w + i] {
                last = Some(j);
            }
            if let Some(b) = last {
                col[j * w + i] = ((j - b) * (j - b)) as f64;
            }
        }
        let mut next: Option<usize> = None;
        for j in (0..h).rev() {
            if blocked[j * w + i] {
                next = Some(j);
            }
            if let Some(b) = next {
                let d = ((b - j) * (b - j)) as f64;
                if d < col[j * w + i] {
                    col[j * w + i] = d;
                }
            }
        }
    }
    let mut out = vec![inf; w * h];
    let mut v = vec![0usize; w];
    let mut z = vec![0f64; w + 1];
    for j in 0..h {
        let f = &col[j * w..(j + 1) * w];
        // Lower envelope of the parabolas of the finite entries.
        let mut k: Option<usize> = None;
        for q in 0..w {
            if !f[q].is_finite() {
                continue;
            }
            match k {
                None => {
                    k = Some(0);
                    v[0] = q;
                    z[0] = -inf;
                    z[1] = inf;
                }
                Some(mut kk) => {
                    let inter = |p: usize| {
                        ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64))
                            / (2.0 * (q as f64 - p as f64))
                    };
                    let mut s = inter(v[kk]);
                    while s <= z[kk] && kk > 0 {
                        kk -= 1;
                        s = inter(v[kk]);
                    }
                    if s <= z[kk] {
                        // Only possible at kk = 0, where z = -inf; kept for safety.
                        v[0] = q;
                        z[1] = inf;
                        k = Some(0);
                        continue;
                    }
                    kk += 1;
                    v[kk] = q;
                    z[kk] = s;
                    z[kk + 1] = inf;
                    k = Some(kk);
                }
            }
        }
        let res = grid.resolution;
        let mut kk = 0usize;
        for q in 0..w {
            let border = [q + 1, w - q, j + 1, h - j].into_iter().min().unwrap_or(1) as f64 - 0.5;
            let mut d2 = inf;
            if k.is_some() {
                while z[kk + 1] < q as f64 {
                    kk += 1;
                }
                let p = v[kk];
                let dq = q as f64 - p as f64;
                d2 = dq * dq + f[p];
            }
            out[j * w + q] = (d2.sqrt().min(border)) * res;
        }
    }
    out
}

/// 16-connected grid distance (thousandths of a cell) from the goal's cell
/// over cells whose clearance admits the rear axle (`u32::MAX` where
/// unreachable); `None` when the goal is off the raster. A knight's move
/// needs the two cells it crosses open too.
fn goal_distances(grid: &Grid, fp: &Footprint, goal: Pose) -> Option<Vec<u32>> {
    // (di, dj, cost) of the moves, and the cells a knight's move crosses.
    const MOVES: [(isize, isize, u32); 16] = [
        (1, 0, 1000),
        (-1, 0, 1000),
        (0, 1, 1000),
        (0, -1, 1000),
        (1, 1, 1414),
        (1, -1, 1414),
        (-1, 1, 1414),
        (-1, -1, 1414),
        (2, 1, 2236),
        (2, -1, 2236),
        (-2, 1, 2236),
        (-2, -1, 2236),
        (1, 2, 2236),
        (1, -2, 2236),
        (-1, 2, 2236),
        (-1, -2, 2236),
    ];
    let (w, h) = (grid.width, grid.height);
    let (gi, gj) = grid.cell_of(goal.x, goal.y)?;
    // A feasible rear axle is at least `inner` from every non-drivable cell
    // centre and at least `inner` less half a diagonal from every cell an
    // obstacle marks; its own cell centre is within half a diagonal of it.
    let reach = std::f64::consts::SQRT_2 * grid.resolution;
    let open: Vec<bool> = fp
        .clearance
        .iter()
        .map(|&c| c + reach >= fp.inner)
        .collect();
    let is_open = |i: isize, j: isize| -> bool {
        i >= 0 && j >= 0 && i < w as isize && j < h as isize && open[j as usize * w + i as usize]
    };
    let mut dist = vec![u32::MAX; w * h];
    let mut heap = BinaryHeap::new();
    dist[gj * w + gi] = 0;
    heap.push(std::cmp::Reverse((0u32, gj * w + gi)));
    while let Some(std::cmp::Reverse((d, c))) = heap.pop() {
        if d > dist[c] {
            continue;
        }
        let (i, j) = ((c % w) as isize, (c / w) as isize);
        for (di, dj, cost) in MOVES {
            let (ni, nj) = (i + di, j + dj);
            if !is_open(ni, nj) {
                continue;
            }
            if di.abs() + dj.abs() == 3 {
                // The two cells the knight's move crosses.
                let (si, sj) = (di.signum(), dj.signum());
                let crossed = if di.abs() == 2 {
                    [(i + si, j), (i + si, j + sj)]
                } else {
                    [(i, j + sj), (i + si, j + sj)]
                };
                if !crossed.iter().all(|&(a, b)| is_open(a, b)) {
                    continue;
                }
            }
            let n = nj as usize * w + ni as usize;
            let nd = d.saturating_add(cost);
            if nd < dist[n] {
                dist[n] = nd;
                heap.push(std::cmp::Reverse((nd, n)));
            }
        }
    }
    Some(dist)
}

/// A search node.
#[derive(Clone, Copy, Debug)]
struct Node {
    /// Pose of the rear axle.
    pose: Pose,
    /// Cost from the start [m].
    g: f64,
    /// Curvature of the arc that led here [1/m].
    kappa: f64,
    /// Index of the parent node (the start is its own parent).
    parent: usize,
}

/// An open-list entry ordered by f, smallest first.
#[derive(Clone, Copy, Debug)]
struct Open {
    /// g + h.
    f: f64,
    /// Node index.
    node: usize,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.node.cmp(&self.node))
    }
}

/// The pose after driving `len` metres on an arc of curvature `kappa`.
fn arc_pose(p: Pose, kappa: f64, len: f64) -> Pose {
    let (s0, c0) = p.yaw.sin_cos();
    if kappa.abs() < 1e-9 {
        return Pose {
            x: p.x + len * c0,
            y: p.y + len * s0,
            yaw: p.yaw,
        };
    }
    let yaw = p.yaw + kappa * len;
    let (s1, c1) = yaw.sin_cos();
    Pose {
        x: p.x + (s1 - s0) / kappa,
        y: p.y - (c1 - c0) / kappa,
        yaw: wrap_angle(yaw),
    }
}

/// Whether `p` is within the goal tolerances of `goal`.
fn at_goal(p: Pose, goal: Pose, params: &AStarParams) -> bool {
    (p.x - goal.x).hypot(p.y - goal.y) <= params.goal_tolerance
        && wrap_angle(p.yaw - goal.yaw).abs() <= params.goal_heading_tolerance
}

/// Searches a path of rear-axle poses from `start` to within the tolerances
/// of `goal` on `grid` among the stationary `obstacles`. The poses are dense
/// (every 0.1 m along the arcs), start with `start` and carry the arcs'
/// headings. `None` when the goal is unreachable, the expansion cap is hit,
/// or an input is unusable. When the start is infeasible with the margin but
/// feasible without it, the search runs without the margin.
pub fn search(
    grid: &Grid,
    shape: &EgoShape,
    obstacles: &[OrientedBox],
    start: Pose,
    goal: Pose,
    params: &AStarParams,
) -> Option<Vec<Pose>> {
    search_counted(grid, shape, obstacles, start, goal, params).0
}

/// [`search`], with the number of expansions it made.
pub fn search_counted(
    grid: &Grid,
    shape: &EgoShape,
    obstacles: &[OrientedBox],
    start: Pose,
    goal: Pose,
    params: &AStarParams,
) -> (Option<Vec<Pose>>, usize) {
    let mut expansions = 0usize;
    let path = search_inner(grid, shape, obstacles, start, goal, params, &mut expansions);
    (path, expansions)
}

/// The search proper; counts its expansions in `expansions`.
fn search_inner(
    grid: &Grid,
    shape: &EgoShape,
    obstacles: &[OrientedBox],
    start: Pose,
    goal: Pose,
    params: &AStarParams,
    expansions: &mut usize,
) -> Option<Vec<Pose>> {
    let finite = |p: Pose| p.x.is_finite() && p.y.is_finite() && p.yaw.is_finite();
    if !finite(start)
        || !finite(goal)
        || grid.width == 0
        || grid.height == 0
        || grid.cells.len() != grid.width * grid.height
        || !(grid.resolution > 0.0)
        || !(params.step > 0.0 && params.min_radius > 0.0 && params.lattice_resolution > 0.0)
        || params.heading_bins == 0
    {
        return None;
    }
    let mut fp = Footprint::new(grid, obstacles, shape, params.margin.max(0.0));
    if !fp.is_free(start) {
        fp = Footprint::new(grid, obstacles, shape, 0.0);
        if !fp.is_free(start) {
            return None;
        }
    }
    if at_goal(start, goal, params) {
        return Some(vec![start]);
    }
    let to_goal = goal_distances(grid, &fp, goal)?;
    let slack = params.goal_tolerance + 2.0 * grid.resolution;
    let heuristic = |p: Pose| -> Option<f64> {
        let d = to_goal[cell_index(grid, p.x, p.y)?];
        if d == u32::MAX {
            return None;
        }
        let grid_bound = d as f64 * 1e-3 * grid.resolution / GRID_EXCESS - slack;
        let euclid = (p.x - goal.x).hypot(p.y - goal.y) - params.goal_tolerance;
        Some(grid_bound.max(euclid).max(0.0))
    };
    let h0 = heuristic(start)?;
    // Closed-set lattice over the raster.
    let lr = params.lattice_resolution;
    let span_x = grid.width as f64 * grid.resolution;
    let span_y = grid.height as f64 * grid.resolution;
    let lw = ((span_x / lr).ceil() as usize).max(1);
    let lh = ((span_y / lr).ceil() as usize).max(1);
    let bins = params.heading_bins;
    let cells = lw.checked_mul(lh)?.checked_mul(bins)?;
    if cells > 8_000_000 {
        return None;
    }
    let lattice = |p: Pose| -> Option<usize> {
        let fi = (p.x - grid.origin_x) / lr;
        let fj = (p.y - grid.origin_y) / lr;
        if !(fi >= 0.0 && fj >= 0.0 && fi < lw as f64 && fj < lh as f64) {
            return None;
        }
        let turn = std::f64::consts::TAU;
        let b = ((p.yaw.rem_euclid(turn) / turn * bins as f64).round() as usize) % bins;
        Some((fj as usize * lw + fi as usize) * bins + b)
    };
    let mut best_g = vec![f64::INFINITY; cells];
    let mut closed = vec![false; cells];
    let kmax = 1.0 / params.min_radius;
    let steer_count = params.steer_count.clamp(1, 15) | 1;
    let kappas: Vec<f64> = (0..steer_count)
        .map(|i| {
            if steer_count == 1 {
                0.0
            } else {
                kmax * (2.0 * i as f64 / (steer_count - 1) as f64 - 1.0)
            }
        })
        .collect();
    let checks = ((params.step / params.check_spacing.max(0.05)).ceil() as usize).clamp(1, 64);

    let mut nodes = vec![Node {
        pose: start,
        g: 0.0,
        kappa: 0.0,
        parent: 0,
    }];
    let mut open = BinaryHeap::new();
    open.push(Open { f: h0, node: 0 });
    if let Some(c) = lattice(start) {
        best_g[c] = 0.0;
    }
    let mut found: Option<usize> = None;
    'search: while let Some(Open { node, .. }) = open.pop() {
        let cur = nodes[node];
        if let Some(c) = lattice(cur.pose) {
            if closed[c] {
                continue;
            }
            closed[c] = true;
        }
        *expansions += 1;
        if *expansions > params.max_expansions {
            break;
        }
        for &kappa in &kappas {
            let next = arc_pose(cur.pose, kappa, params.step);
            let Some(cell) = lattice(next) else {
                continue;
            };
            if closed[cell] {
                continue;
            }
            let g = cur.g
                + params.step * (1.0 + STEER_COST * kappa.abs() / kmax)
                + STEER_CHANGE_COST * (kappa - cur.kappa).abs() / (2.0 * kmax);
            if !(g < best_g[cell]) {
                continue;
            }
            let Some(h) = heuristic(next) else {
                continue;
            };
            let clear = (1..=checks).all(|k| {
                fp.is_free(arc_pose(
                    cur.pose,
                    kappa,
                    params.step * k as f64 / checks as f64,
                ))
            });
            if !clear {
                continue;
            }
            best_g[cell] = g;
            nodes.push(Node {
                pose: next,
                g,
                kappa,
                parent: node,
            });
            let idx = nodes.len() - 1;
            if at_goal(next, goal, params) {
                found = Some(idx);
                break 'search;
            }
            open.push(Open {
                f: g + h,
                node: idx,
            });
        }
    }
    let mut idx = found?;
    // Walk back to the start, then densify each arc.
    let mut chain = Vec::new();
    for _ in 0..nodes.len() {
        chain.push(idx);
        if idx == 0 {
            break;
        }
        idx = nodes[idx].parent;
    }
    chain.reverse();
    let sub = ((params.step / DENSE_SPACING).round() as usize).max(1);
    let mut poses = vec![start];
    for w in chain.windows(2) {
        let (a, b) = (nodes[w[0]], nodes[w[1]]);
        for k in 1..=sub {
            poses.push(arc_pose(
                a.pose,
                b.kappa,
                params.step * k as f64 / sub as f64,
            ));
        }
    }
    Some(poses)
}

/// The polyline `poses` resampled every `spacing` metres of arc length from
/// its first point, ending with its last point (dropped if it is closer than
/// a third of the spacing to the previous sample), at most `max_points`.
pub fn resample(poses: &[Pose], spacing: f64, max_points: usize) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let Some(first) = poses.first() else {
        return out;
    };
    if max_points == 0 {
        return out;
    }
    let spacing = if spacing > 0.0 { spacing } else { 1.0 };
    out.push([first.x, first.y]);
    let mut travelled = 0.0;
    let mut next = spacing;
    for w in poses.windows(2) {
        let (a, b) = (w[0], w[1]);
        let len = (b.x - a.x).hypot(b.y - a.y);
        if !(len > 0.0) {
            continue;
        }
        while next <= travelled + len && out.len() < max_points {
            let f = (next - travelled) / len;
            out.push([a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)]);
            next += spacing;
        }
        travelled += len;
        if out.len() >= max_points {
            return out;
        }
    }
    if let Some(last) = poses.last() {
        let prev = out[out.len() - 1];
        if (last.x - prev[0]).hypot(last.y - prev[1]) > spacing / 3.0 {
            out.push([last.x, last.y]);
        }
    }
    out
}

/// The last path found and when.
#[derive(Clone, Debug)]
struct Cached {
    /// Observation time of the search [s].
    time: f64,
    /// Goal it was searched for.
    goal: Pose,
    /// Dense poses.
    poses: Vec<Pose>,
}

/// The A* planner (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct AStar {
    /// Search tunables.
    pub params: AStarParams,
    /// The last path, reused between replans.
    cache: Option<Cached>,
}

impl AStar {
    /// An A* planner with the default tunables.
    pub fn new() -> AStar {
        AStar::default()
    }

    /// The footprints of the actors stationary at the observation time (speed below [`STATIONARY_SPEED`]).
    pub fn stationary_obstacles(obs: &Observation) -> Vec<OrientedBox> {
        obs.scenario
            .actors
            .iter()
            .filter_map(|a| {
                let s = a.state_at(obs.time)?;
                if s.v.abs() < STATIONARY_SPEED {
                    a.footprint_at(obs.time)
                } else {
                    None
                }
            })
            .collect()
    }

    /// The cached path trimmed to start at the ego, if fresh enough.
    fn trimmed(&self, obs: &Observation, goal: Pose) -> Option<Vec<Pose>> {
        let c = self.cache.as_ref()?;
        let age = obs.time - c.time;
        if !(age >= 0.0 && age < self.replan_period() - 1e-6) || c.goal != goal {
            return None;
        }
        let e = obs.ego;
        let (k, d) = c
            .poses
            .iter()
            .enumerate()
            .map(|(k, p)| (k, (p.x - e.x).hypot(p.y - e.y)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        if d > 1.0 {
            return None;
        }
        let mut poses = vec![Pose {
            x: e.x,
            y: e.y,
            yaw: e.yaw,
        }];
        poses.extend_from_slice(&c.poses[(k + 1).min(c.poses.len())..]);
        Some(poses)
    }
}

impl Planner for AStar {
    fn name(&self) -> &'static str {
        "A*"
    }

    fn replan_period(&self) -> f64 {
        0.5
    }

    fn sketch(&mut self, obs: &Observation) -> Option<PlannerSketch> {
        let goal = obs.scenario.goal?;
        let e = obs.ego;
        let start = Pose {
            x: e.x,
            y: e.y,
            yaw: e.yaw,
        };
        let poses = match self.trimmed(obs, goal) {
            Some(p) => p,
            None => {
                self.cache = None;
                let obstacles = AStar::stationary_obstacles(obs);
                let poses = search(
                    &obs.scenario.map,
                    &obs.scenario.ego_shape,
                    &obstacles,
                    start,
                    goal,
                    &self.params,
                )?;
                self.cache = Some(Cached {
                    time: obs.time,
                    goal,
                    poses: poses.clone(),
                });
                poses
            }
        };
        let points = resample(
            &poses,
            self.params.output_spacing,
            lab2car::config::L2C_MAX_WAYPOINTS,
        )
        .into_iter()
        .map(|p| [p[0], p[1], 0.0])
        .collect();
        Some(PlannerSketch {
            points,
            timed: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn distance_transform_matches_brute_force() {
        let mut g = Grid::new(23, 17, 0.5, -3.0, 2.0);
        let mut rng = Rng::new(42);
        for c in g.cells.iter_mut() {
            *c = u8::from(rng.uniform() > 0.08);
        }
        let blocked: Vec<bool> = g.cells.iter().map(|&c| c == 0).collect();
        let dt = distance_transform(&g, &blocked);
        for j in 0..g.height {
            for i in 0..g.width {
                let mut best = [i + 1, g.width - i, j + 1, g.height - j]
                    .into_iter()
                    .min()
                    .unwrap() as f64
                    - 0.5;
                for (k, &b) in blocked.iter().enumerate() {
                    if b {
                        let (bi, bj) = (k % g.width, k / g.width);
                        best = best.min((i as f64 - bi as f64).hypot(j as f64 - bj as f64));
                    }
                }
                let got = dt[j * g.width + i];
                assert!(
                    (got - best * 0.5).abs() < 1e-9,
                    "cell ({i}, {j}): {got} vs {}",
                    best * 0.5
                );
            }
        }
    }

    #[test]
    fn resampling_keeps_the_ends_and_the_spacing() {
        let poses: Vec<Pose> = (0..=35)
            .map(|k| Pose {
                x: 0.1 * k as f64,
                y: 0.0,
                yaw: 0.0,
            })
            .collect();
        let pts = resample(&poses, 1.0, 64);
        assert_eq!(pts.len(), 5);
        for (k, p) in pts.iter().take(4).enumerate() {
            assert!((p[0] - k as f64).abs() < 1e-9 && p[1] == 0.0);
        }
        assert!((pts[4][0] - 3.5).abs() < 1e-12);
        assert_eq!(resample(&poses, 1.0, 2).len(), 2);
        assert!(resample(&[], 1.0, 64).is_empty());
    }

    #[test]
    fn arcs_keep_their_curvature() {
        let p = Pose {
            x: 1.0,
            y: 2.0,
            yaw: 0.3,
        };
        let q = arc_pose(p, 0.2, std::f64::consts::PI * 5.0);
        // Half a circle of radius 5: 10 m to the left, heading reversed.
        assert!((q.x - (1.0 - 10.0 * 0.3f64.sin())).abs() < 1e-9);
        assert!((q.y - (2.0 + 10.0 * 0.3f64.cos())).abs() < 1e-9);
        assert!((wrap_angle(q.yaw - 0.3 - std::f64::consts::PI)).abs() < 1e-9);
    }
}
