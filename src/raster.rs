//! Static obstacles from a raster of the drivable map (Sec. III-C).
//!
//! The map arrives as a grid of cells, drivable or not. The wrapper turns it
//! into lateral limits in the baseline's spline space: from baseline points,
//! spaced evenly in arc length s, it casts rays along both normals, and the
//! distance to the first non-drivable cell is the limit on n on that side.
//! A left hit at distance d is the spline-space sample (s, n = +d), a right
//! hit (s, n = -d).
//!
//! [`RasterView::cast_ray`] walks the grid exactly, cell by cell (Amanatides
//! and Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing", 1987). It does
//! not sample at a fixed step, so a thin wall is never jumped over, and a hit
//! is reported at the boundary where the ray enters the cell.
//! [`cast_baseline_rays`] gives the same results, bit for bit, but skips the
//! walk of a ray that provably enters only cells it has already checked
//! drivable (neighbouring stations' rays cross nearly the same cells).
//!
//! # Geometry and tie rules
//!
//! In cell units u = (x - origin_x) / resolution, v = (y - origin_y) /
//! resolution, cell (i, j) is the half-open square [i, i + 1) x [j, j + 1).
//! Everything outside [0, width) x [0, height) is non-drivable.
//!
//! * **Start.** The start cell is the cell that holds the start point under
//!   the half-open rule. A point on a boundary belongs to the cell on its
//!   right / above. If that cell is non-drivable, or the point lies outside
//!   the raster (its right and top edges included), the result is `Some(0.0)`.
//! * **Hit distance.** When the ray crosses a cell boundary at distance t it
//!   enters the next cell at t. The result is the t at which it first enters
//!   a non-drivable cell. Leaving the raster counts as entering a
//!   non-drivable cell at the raster edge. A ray that starts on a boundary and
//!   moves towards the lower index enters that cell at t = 0.
//! * **Corners (conservative).** If the crossing distances of an x boundary
//!   and a y boundary are exactly equal (the ray passes through a grid
//!   corner), the ray counts as entering both edge neighbours and the
//!   diagonal cell at that t. So a ray cannot slip between two diagonally
//!   touching blocked cells. Equality is decided on the computed distances,
//!   which is deterministic.
//! * **Grid lines.** A zero direction component never crosses a boundary on
//!   its axis. A ray that runs exactly along a grid line stays in the row or
//!   column that holds its start under the half-open rule. A component so
//!   small that the distance between its boundary crossings overflows counts
//!   as zero.
//! * **Range.** A hit at exactly `range` counts (`Some(range)`). Beyond it
//!   the result is `None`.

use crate::config::{coordinate_in_range, L2C_MAX_RAY_SAMPLES, L2C_MIN_RASTER_RESOLUTION};
use crate::spline::Baseline;
use crate::status::Status;
use crate::Real;

/// Absolute cap on the number of cell steps of one ray cast on the raster.
///
/// A ray also never takes more steps than there are cells between its start
/// cell and the raster edges it moves towards, plus one (at most
/// `width + height - 1`), nor more than the number of boundaries it can cross
/// within its range (range * |d| / resolution + 2 per axis). If this cap is
/// reached first (only for rasters wider plus taller than about a million
/// cells, cast with a long range), the ray is reported blocked at the distance
/// it has reached. That is conservative.
pub const L2C_MAX_RAY_STEPS: usize = 1 << 20;

/// A borrowed, row-major raster of the drivable map (Sec. III-C).
///
/// Cell (column i, row j) covers x in [origin_x + i res, origin_x + (i+1) res)
/// and y in [origin_y + j res, origin_y + (j+1) res). It is stored at index
/// `j * width + i` of `cells`. A value != 0 means drivable and 0 means
/// non-drivable. Everything outside the raster is non-drivable.
///
/// The cells are never copied. The view only borrows the caller's buffer, which
/// may be longer than `width * height`; the extra bytes are ignored. Build it
/// with [`RasterView::new`], which checks the invariants that every query
/// relies on.
#[derive(Clone, Copy, Debug)]
pub struct RasterView<'a> {
    cells: &'a [u8],
    width: usize,
    height: usize,
    resolution: Real,
    origin_x: Real,
    origin_y: Real,
}

impl<'a> RasterView<'a> {
    /// Validates a raster and borrows it.
    ///
    /// * `cells`: row-major cell values. At least `width * height` bytes.
    /// * `width`, `height`: number of columns (x) and rows (y), each >= 1.
    /// * `resolution`: cell edge length [m], finite, in
    ///   [L2C_MIN_RASTER_RESOLUTION = 1e-3, ...).
    /// * `origin_x`, `origin_y`: map-frame position of the lower-left corner
    ///   of cell (0, 0) [m].
    ///
    /// The checks run in this order, and the first failure is returned:
    /// 1. `ErrNonFinite`: the resolution or an origin is NaN or infinite.
    /// 2. `ErrInvalidArgument`: width or height is 0, `width * height`
    ///    overflows, `cells` is shorter than `width * height`, or the
    ///    resolution is <= 0.
    /// 3. `ErrOutOfRange`: the resolution is below
    ///    `L2C_MIN_RASTER_RESOLUTION` (no ray station spacing of half a cell
    ///    could be cast), or an origin, or the far corner
    ///    origin + size * resolution, exceeds `L2C_MAX_ABS_COORDINATE` in
    ///    magnitude. This also bounds the resolution, which keeps every ray
    ///    distance finite.
    pub fn new(
        cells: &'a [u8],
        width: usize,
        height: usize,
        resolution: Real,
        origin_x: Real,
        origin_y: Real,
    ) -> Result<Self, Status> {
        if !(resolution.is_finite() && origin_x.is_finite() && origin_y.is_finite()) {
            return Err(Status::ErrNonFinite);
        }
        let needed = match width.checked_mul(height) {
            Some(n) => n,
            None => return Err(Status::ErrInvalidArgument),
        };
        if width == 0 || height == 0 || needed > cells.len() || !(resolution > 0.0) {
            return Err(Status::ErrInvalidArgument);
        }
        if resolution < L2C_MIN_RASTER_RESOLUTION {
            return Err(Status::ErrOutOfRange);
        }
        let far_x = origin_x + width as Real * resolution;
        let far_y = origin_y + height as Real * resolution;
        let in_range = coordinate_in_range(origin_x)
            && coordinate_in_range(origin_y)
            && coordinate_in_range(far_x)
            && coordinate_in_range(far_y);
        if !in_range {
            return Err(Status::ErrOutOfRange);
        }
        Ok(RasterView {
            cells,
            width,
            height,
            resolution,
            origin_x,
            origin_y,
        })
    }

    /// The borrowed cell buffer, as passed to [`RasterView::new`].
    pub fn cells(&self) -> &'a [u8] {
        self.cells
    }

    /// Number of columns (along x).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows (along y).
    pub fn height(&self) -> usize {
        self.height
    }

    /// Cell edge length [m].
    pub fn resolution(&self) -> Real {
        self.resolution
    }

    /// Map-frame x of the lower-left corner of cell (0, 0) [m].
    pub fn origin_x(&self) -> Real {
        self.origin_x
    }

    /// Map-frame y of the lower-left corner of cell (0, 0) [m].
    pub fn origin_y(&self) -> Real {
        self.origin_y
    }

    /// True when cell (column i, row j) exists and is drivable.
    pub fn is_drivable_cell(&self, i: usize, j: usize) -> bool {
        if i >= self.width || j >= self.height {
            return false;
        }
        // i < width and j < height, and width * height fits (checked in new).
        let idx = j.wrapping_mul(self.width).wrapping_add(i);
        matches!(self.cells.get(idx), Some(&c) if c != 0)
    }

    /// The cell (column, row) that holds the map point (x, y) under the
    /// half-open rule, or `None` outside the raster or for non-finite input.
    pub fn cell_of(&self, x: Real, y: Real) -> Option<(usize, usize)> {
        let u = (x - self.origin_x) / self.resolution;
        let v = (y - self.origin_y) / self.resolution;
        self.cell_of_units(u, v)
    }

    /// True when the map point (x, y) lies in a drivable cell.
    pub fn is_drivable_at(&self, x: Real, y: Real) -> bool {
        match self.cell_of(x, y) {
            Some((i, j)) => self.is_drivable_cell(i, j),
            None => false,
        }
    }

    /// Cell of the point (u, v) in cell units. NaN fails the comparisons.
    fn cell_of_units(&self, u: Real, v: Real) -> Option<(usize, usize)> {
        if !(u >= 0.0 && u < self.width as Real && v >= 0.0 && v < self.height as Real) {
            return None;
        }
        // u >= 0, so the cast is floor. The min guards the rounding of
        // `width as Real` for widths beyond 2^53.
        let i = (u as usize).min(self.width.saturating_sub(1));
        let j = (v as usize).min(self.height.saturating_sub(1));
        Some((i, j))
    }

    /// Distance [m] along the direction (dir_x, dir_y) from (x0, y0) to the
    /// entry point of the first non-drivable cell (Amanatides-Woo traversal).
    ///
    /// The direction need not be unit length; it is normalised. Returns:
    /// * `Some(0.0)` if the start cell is non-drivable or the start lies
    ///   outside the raster.
    /// * `Some(t)` with 0 <= t <= `range` for the first entry into a
    ///   non-drivable cell or out of the raster (the raster edge).
    /// * `None` if there is no such entry within `range`. `range = +inf`
    ///   means unlimited; the ray then always ends at the raster edge at the
    ///   latest.
    ///
    /// Invalid input is treated as blocked (`Some(0.0)`), which is the
    /// conservative answer. That covers a NaN or infinite start or direction,
    /// a zero direction, and a NaN or negative `range`. The tie rules at
    /// boundaries and corners are in the module documentation. Every step
    /// costs O(1), and the number of steps is capped (see
    /// [`L2C_MAX_RAY_STEPS`]).
    pub fn cast_ray(
        &self,
        x0: Real,
        y0: Real,
        dir_x: Real,
        dir_y: Real,
        range: Real,
    ) -> Option<Real> {
        self.cast_ray_cached(x0, y0, dir_x, dir_y, range, None)
    }

    /// [`RasterView::cast_ray`], with the same result bit for bit; with a
    /// cache of drivable cells (`free`), a ray that provably enters only
    /// known drivable cells within `range` returns `None` without the walk
    /// (see `FreeCells`).
    fn cast_ray_cached(
        &self,
        x0: Real,
        y0: Real,
        dir_x: Real,
        dir_y: Real,
        range: Real,
        free: Option<&mut FreeCells>,
    ) -> Option<Real> {
        match self.ray_start(x0, y0, dir_x, dir_y, range) {
            Ok(start) => self.walk(&start, start.dx, start.dy, range, free),
            Err(result) => result,
        }
    }

    /// The two rays of one baseline station, along (dir_x, dir_y) and its
    /// opposite: the results of two [`RasterView::cast_ray_cached`] calls,
    /// bit for bit, from one start (the checks, the unit direction and the
    /// start cell do not depend on the direction's sign; negation is exact).
    fn cast_ray_pair(
        &self,
        x0: Real,
        y0: Real,
        dir: (Real, Real),
        range: Real,
        free: (&mut FreeCells, &mut FreeCells),
    ) -> (Option<Real>, Option<Real>) {
        match self.ray_start(x0, y0, dir.0, dir.1, range) {
            Ok(start) => (
                self.walk(&start, start.dx, start.dy, range, Some(free.0)),
                self.walk(&start, -start.dx, -start.dy, range, Some(free.1)),
            ),
            Err(result) => (result, result),
        }
    }

    /// The part of a cast before the walk: the input checks, the unit
    /// direction and the start cell; `Err` with the result when the ray
    /// ends there (blocked).
    fn ray_start(
        &self,
        x0: Real,
        y0: Real,
        dir_x: Real,
        dir_y: Real,
        range: Real,
    ) -> Result<RayStart, Option<Real>> {
        const BLOCKED: Result<RayStart, Option<Real>> = Err(Some(0.0));
        let finite = x0.is_finite() && y0.is_finite() && dir_x.is_finite() && dir_y.is_finite();
        if !finite || !(range >= 0.0) {
            return BLOCKED;
        }
        // Normalise without overflow or underflow: scale by the larger
        // magnitude first, so the norm lies in [1, sqrt 2].
        let big = if dir_x.abs() > dir_y.abs() {
            dir_x.abs()
        } else {
            dir_y.abs()
        };
        if !(big > 0.0) {
            return BLOCKED;
        }
        let (ax, ay) = (dir_x / big, dir_y / big);
        let norm = libm::sqrt(ax * ax + ay * ay);
        let (dx, dy) = (ax / norm, ay / norm);

        let res = self.resolution;
        let u = (x0 - self.origin_x) / res;
        let v = (y0 - self.origin_y) / res;
        let (ix, iy) = match self.cell_of_units(u, v) {
            Some(c) => c,
            None => return BLOCKED,
        };
        if !self.is_drivable_cell(ix, iy) {
            return BLOCKED;
        }
        Ok(RayStart {
            u,
            v,
            ix,
            iy,
            dx,
            dy,
        })
    }

    /// The grid walk of a cast from `start` along the unit direction
    /// (dx, dy) (the start's, or its negation).
    fn walk(
        &self,
        start: &RayStart,
        dx: Real,
        dy: Real,
        range: Real,
        free: Option<&mut FreeCells>,
    ) -> Option<Real> {
        let RayStart { u, v, ix, iy, .. } = *start;
        let res = self.resolution;
        let (w, h) = (self.width, self.height);
        let mut x_axis = Axis::new(u, ix, w, dx, res, 1);
        let mut y_axis = Axis::new(v, iy, h, dy, res, w);
        // Linear index of the current cell; iy < h and ix < w, so it fits.
        let mut idx = iy.wrapping_mul(w).wrapping_add(ix);

        // Step caps. Every step but the last (which leaves the raster)
        // uses up one of the cells left on an axis, and within `range` the
        // ray crosses at most range / (metres per cell) + 2 boundaries per axis.
        let cap = x_axis
            .left
            .saturating_add(y_axis.left)
            .saturating_add(1)
            .min(
                x_axis
                    .crossings_within(range)
                    .saturating_add(y_axis.crossings_within(range)),
            )
            .min(L2C_MAX_RAY_STEPS);

        if let Some(cache) = free {
            if self.known_free(u, v, (dx, dy), range, cap, cache) {
                return None;
            }
        }

        let mut reached = 0.0;
        for _ in 0..cap {
            let (tx, ty) = (x_axis.t_next, y_axis.t_next);
            // The boundary crossed next is the nearer one. A strictly nearer
            // one is finite (it is below the other), so only a tie (a corner,
            // or both axes inactive) needs the infinity check.
            if ty < tx {
                if !(ty <= range) {
                    return None;
                }
                reached = ty;
                if y_axis.left == 0 {
                    return Some(ty); // the raster edge
                }
                idx = idx.wrapping_add(y_axis.stride);
                if !self.drivable_at_index(idx) {
                    return Some(ty);
                }
                y_axis.advance();
            } else if tx < ty {
                if !(tx <= range) {
                    return None;
                }
                reached = tx;
                if x_axis.left == 0 {
                    return Some(tx);
                }
                idx = idx.wrapping_add(x_axis.stride);
                if !self.drivable_at_index(idx) {
                    return Some(tx);
                }
                x_axis.advance();
            } else {
                let t = ty;
                if !(t <= range) {
                    return None;
                }
                if !(t < Real::INFINITY) {
                    // No boundary ahead on either axis. A validated raster
                    // cannot get here; answer conservatively.
                    return Some(reached);
                }
                reached = t;
                // Exact corner: both edge neighbours and the diagonal cell.
                if x_axis.left == 0 || y_axis.left == 0 {
                    return Some(t);
                }
                let beside_x = idx.wrapping_add(x_axis.stride);
                let beside_y = idx.wrapping_add(y_axis.stride);
                let diagonal = beside_x.wrapping_add(y_axis.stride);
                if !(self.drivable_at_index(beside_x)
                    && self.drivable_at_index(beside_y)
                    && self.drivable_at_index(diagonal))
                {
                    return Some(t);
                }
                idx = diagonal;
                x_axis.advance();
                y_axis.advance();
            }
        }
        // Step cap reached before the ray was resolved: conservative.
        Some(reached)
    }

    /// True when the walk of [`RasterView::cast_ray`] from (u, v) (cell
    /// units) along the unit direction d, with step cap `cap`, would return
    /// `None`, proven without the walk: every boundary it crosses at t <=
    /// `range` lies within [lo - eps, hi + eps] of the segment's extent on
    /// its axis (eps = 1e-9 (1 + |u| + |range d| / res), far above the
    /// rounding of the walk's t = (boundary - start) * scale), so every cell
    /// it enters (corner neighbours included) lies in the box of cells that
    /// this interval covers; when that box lies inside the raster and within
    /// a box of `cache` known drivable, no step hits, none leaves the raster,
    /// and each step crosses a boundary inside the box, so at most
    /// (columns - 1) + (rows - 1) + 1 steps (the last finds t > range) run;
    /// when that fits the cap, the walk ends with `None`. Otherwise false (the caller
    /// walks): a finite range is needed. On a miss, an enlarged box around
    /// the ray is checked and kept in `cache` when drivable.
    fn known_free(
        &self,
        u: Real,
        v: Real,
        d: (Real, Real),
        range: Real,
        cap: usize,
        cache: &mut FreeCells,
    ) -> bool {
        if !(range < Real::INFINITY) {
            return false;
        }
        let res = self.resolution;
        let extent = |c: Real, dc: Real, n: usize| -> Option<(usize, usize)> {
            let delta = range * dc / res;
            let end = c + delta;
            let eps = 1e-9 * (1.0 + c.abs() + delta.abs());
            let (lo, hi) = if end < c { (end, c) } else { (c, end) };
            let (lo, hi) = (lo - eps, hi + eps);
            if !(lo >= 0.0 && hi < n as Real) {
                return None;
            }
            // lo >= 0: the casts are floor.
            Some((lo as usize, hi as usize))
        };
        let (b, steps) = match (extent(u, d.0, self.width), extent(v, d.1, self.height)) {
            (Some((i0, i1)), Some((j0, j1))) => (
                CellBox { i0, i1, j0, j1 },
                (i1.saturating_sub(i0))
                    .saturating_add(j1.saturating_sub(j0))
                    .saturating_add(1),
            ),
            _ => return false,
        };
        if steps > cap {
            return false;
        }
        if cache.known.is_some_and(|k| k.contains(&b)) {
            return true;
        }
        if cache.cooldown > 0 {
            cache.cooldown -= 1;
            return false;
        }
        // Grown far across the ray (where the next stations' rays lie) and
        // little along it (where the nearest blocked cells usually are).
        let (mi, mj) = if b.i1.saturating_sub(b.i0) <= b.j1.saturating_sub(b.j0) {
            (FREE_BOX_ACROSS, FREE_BOX_ALONG)
        } else {
            (FREE_BOX_ALONG, FREE_BOX_ACROSS)
        };
        let grown = CellBox {
            i0: b.i0.saturating_sub(mi),
            i1: b.i1.saturating_add(mi).min(self.width.saturating_sub(1)),
            j0: b.j0.saturating_sub(mj),
            j1: b.j1.saturating_add(mj).min(self.height.saturating_sub(1)),
        };
        if self.all_drivable(&grown) {
            cache.known = Some(grown);
            true
        } else {
            cache.cooldown = FREE_BOX_COOLDOWN;
            false
        }
    }

    /// True when every cell of the box exists and is drivable.
    fn all_drivable(&self, b: &CellBox) -> bool {
        if b.i1 >= self.width || b.j1 >= self.height || b.i0 > b.i1 {
            return false;
        }
        for j in b.j0..=b.j1 {
            // j < height and i1 < width, and width * height fits (checked in new).
            let row = j.wrapping_mul(self.width);
            match self
                .cells
                .get(row.wrapping_add(b.i0)..=row.wrapping_add(b.i1))
            {
                // (The minimum, not a search for 0: no early exit, vectorised.)
                Some(cells) if cells.iter().copied().min().is_some_and(|c| c != 0) => {}
                _ => return false,
            }
        }
        true
    }

    /// True when the cell at linear index `idx` is drivable (false past the
    /// end of the buffer, which the walk never reaches).
    fn drivable_at_index(&self, idx: usize) -> bool {
        matches!(self.cells.get(idx), Some(&c) if c != 0)
    }
}

/// A ray after its input checks: start in cell units (u, v), in the
/// drivable cell (ix, iy), unit direction (dx, dy).
#[derive(Clone, Copy, Debug)]
struct RayStart {
    u: Real,
    v: Real,
    ix: usize,
    iy: usize,
    dx: Real,
    dy: Real,
}

/// Cells (columns i0..=i1, rows j0..=j1) of the raster.
#[derive(Clone, Copy, Debug)]
struct CellBox {
    i0: usize,
    i1: usize,
    j0: usize,
    j1: usize,
}

impl CellBox {
    fn contains(&self, b: &CellBox) -> bool {
        b.i0 >= self.i0 && b.i1 <= self.i1 && b.j0 >= self.j0 && b.j1 <= self.j1
    }
}

/// Cells by which a box of known drivable cells reaches beyond the ray it
/// was checked for, across the ray's main axis (neighbouring stations'
/// rays lie there and reuse the box) and along it.
const FREE_BOX_ACROSS: usize = 16;
/// See [`FREE_BOX_ACROSS`].
const FREE_BOX_ALONG: usize = 1;
/// Rays that skip the box check after a box was found not drivable (a
/// blocked cell nearby: they walk, and the next box is checked after them).
const FREE_BOX_COOLDOWN: u32 = 4;

/// A cache of the rays of one side of [`cast_baseline_rays`]: a box of
/// cells checked drivable, which neighbouring stations' rays mostly stay
/// in. It changes only how fast a result is found, never the result.
#[derive(Clone, Copy, Debug, Default)]
struct FreeCells {
    known: Option<CellBox>,
    cooldown: u32,
}

/// Per-axis state of the grid walk. Coordinates are in cell units along the
/// walk direction: negated for a negative direction component, so the next
/// boundary always lies at `boundary` >= `start` and advances by +1.
struct Axis {
    /// Start coordinate of the ray (mirrored as described above).
    start: Real,
    /// Next boundary the ray crosses (mirrored).
    boundary: Real,
    /// Metres along the ray per cell of this axis, res / |d|.
    scale: Real,
    /// Distance [m] at which the ray crosses `boundary` (+inf when inactive).
    t_next: Real,
    /// Cells between the current one and the raster edge in the walk
    /// direction (crossing `boundary` with `left == 0` leaves the raster).
    left: usize,
    /// Change of the linear cell index per step (wrapping: -1 or -width
    /// for a negative direction).
    stride: usize,
}

impl Axis {
    /// Axis state for start coordinate `c` (cell units) in cell `i` of `n`,
    /// with unit direction component `d`, resolution `res`, and linear
    /// index stride `unit` (1 for x, width for y).
    fn new(c: Real, i: usize, n: usize, d: Real, res: Real, unit: usize) -> Axis {
        let scale = res / d.abs();
        if d == 0.0 || !scale.is_finite() {
            return Axis {
                start: 0.0,
                boundary: 0.0,
                scale: Real::INFINITY,
                t_next: Real::INFINITY,
                left: 0,
                stride: 0,
            };
        }
        let mut axis = if d > 0.0 {
            Axis {
                start: c,
                boundary: i as Real + 1.0,
                scale,
                t_next: 0.0,
                left: n.saturating_sub(1).saturating_sub(i),
                stride: unit,
            }
        } else {
            // Negation is exact, so the distances equal those of the
            // unmirrored formula (c - i) * scale, and a start on the
            // boundary gives +0.0.
            Axis {
                start: -c,
                boundary: -(i as Real),
                scale,
                t_next: 0.0,
                left: i,
                stride: unit.wrapping_neg(),
            }
        };
        axis.t_next = (axis.boundary - axis.start) * axis.scale;
        axis
    }

    /// Steps into the next cell: one fewer cell left, next boundary. The
    /// distance is taken from the start every time, so rounding does not
    /// build up along the ray.
    fn advance(&mut self) {
        self.left = self.left.saturating_sub(1);
        self.boundary += 1.0;
        self.t_next = (self.boundary - self.start) * self.scale;
    }

    /// Upper bound on the boundaries this axis crosses within `range`.
    fn crossings_within(&self, range: Real) -> usize {
        if !(self.t_next < Real::INFINITY) {
            return 0;
        }
        // Saturating float-to-int cast; +inf gives usize::MAX.
        ((range / self.scale) as usize).saturating_add(2)
    }
}

/// Lateral ray-cast results along a baseline (Sec. III-C), fixed capacity.
///
/// Station k is at arc length `s[k]`. `left[k]` >= 0 is the distance [m]
/// from the baseline point at `s[k]` to the first non-drivable cell along
/// the left normal (-tangent_y, tangent_x), which is the spline-space sample
/// (s[k], n = +left[k]). `right[k]` is the same along the right normal, the
/// sample (s[k], n = -right[k]). A distance is `INFINITY` if nothing is hit
/// within `range`, and 0 if the baseline point itself is not drivable.
/// Entries from `count` up are unspecified.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RaySamples {
    /// Number of valid stations, 0..=`L2C_MAX_RAY_SAMPLES`; 0 after an error.
    pub count: u32,
    /// 1 if the requested spacing would have needed more than
    /// `L2C_MAX_RAY_SAMPLES` stations and was stretched, else 0.
    pub stretched: u32,
    /// Effective station spacing [m]: length / (count - 1). This is at most
    /// the requested spacing (up to the relative tolerance of 1e-9 of
    /// [`cast_baseline_rays`]) unless `stretched` is 1, and 0 for a single
    /// station.
    pub spacing: Real,
    /// Ray range used [m] (may be +inf).
    pub range: Real,
    /// Station arc lengths [m], increasing from 0 to the baseline length.
    pub s: [Real; L2C_MAX_RAY_SAMPLES],
    /// Distance to the first non-drivable cell on the left [m], or `INFINITY`.
    pub left: [Real; L2C_MAX_RAY_SAMPLES],
    /// Distance to the first non-drivable cell on the right [m], or `INFINITY`.
    pub right: [Real; L2C_MAX_RAY_SAMPLES],
}

impl RaySamples {
    /// An empty result (`count = 0`).
    pub const fn zeroed() -> RaySamples {
        RaySamples {
            count: 0,
            stretched: 0,
            spacing: 0.0,
            range: 0.0,
            s: [0.0; L2C_MAX_RAY_SAMPLES],
            left: [0.0; L2C_MAX_RAY_SAMPLES],
            right: [0.0; L2C_MAX_RAY_SAMPLES],
        }
    }

    /// Number of valid stations as a `usize` bounded by the capacity.
    pub fn len(&self) -> usize {
        (self.count as usize).min(L2C_MAX_RAY_SAMPLES)
    }

    /// True when there are no valid stations.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Station k in spline space: `(s, n_left, n_right)` with n_left =
    /// +left[k] and n_right = -right[k], the lateral limits [m] at s. `None`
    /// for k >= count.
    pub fn bounds(&self, k: usize) -> Option<(Real, Real, Real)> {
        if k >= self.len() {
            return None;
        }
        let s = *self.s.get(k)?;
        let l = *self.left.get(k)?;
        let r = *self.right.get(k)?;
        Some((s, l, -r))
    }
}

impl Default for RaySamples {
    fn default() -> Self {
        RaySamples::zeroed()
    }
}

/// Casts left and right normal rays from stations along the baseline into
/// the raster (Sec. III-C) and writes them to `out`.
///
/// The stations are spaced evenly in arc length over [0, baseline.length],
/// with both ends included. The interval count is m = ceil(length / spacing),
/// allowing for a relative tolerance of 1e-9 so that an exact multiple does
/// not gain an extra station. If m + 1 would exceed `L2C_MAX_RAY_SAMPLES`,
/// m is capped at `L2C_MAX_RAY_SAMPLES - 1` and `out.stretched = 1`.
/// `out.spacing` reports length / m. Each station casts
/// [`RasterView::cast_ray`] from the baseline point along (-tangent_y,
/// tangent_x) (left) and its opposite (right) with `range`. `range = +inf`
/// is allowed and means unlimited. (A ray that stays within a box of cells
/// checked drivable for an earlier station returns `None` without the walk:
/// the same result, see `RasterView::known_free`.)
///
/// Returns `Ok`, or on error sets `out.count = 0` and returns:
/// * `ErrInvalidBaseline`: the baseline is not valid or its length is not
///   finite.
/// * `ErrNonFinite`: `spacing` is NaN or infinite, or `range` is NaN.
/// * `ErrInvalidArgument`: `spacing` <= 0 or `range` < 0.
pub fn cast_baseline_rays(
    baseline: &Baseline,
    raster: &RasterView,
    spacing: Real,
    range: Real,
    out: &mut RaySamples,
) -> Status {
    out.count = 0;
    out.stretched = 0;
    let length = baseline.length;
    if !(baseline.is_valid() && length >= 0.0 && length.is_finite()) {
        return Status::ErrInvalidBaseline;
    }
    if !spacing.is_finite() || range.is_nan() {
        return Status::ErrNonFinite;
    }
    if !(spacing > 0.0) || !(range >= 0.0) {
        return Status::ErrInvalidArgument;
    }
    let max_intervals = L2C_MAX_RAY_SAMPLES - 1;
    let q = length / spacing;
    // Saturating cast; q >= 0. The tolerance absorbs rounding of an exact multiple.
    let wanted = libm::ceil(q * (1.0 - 1e-9)) as usize;
    let (intervals, stretched) = if wanted > max_intervals {
        (max_intervals, 1)
    } else {
        (wanted, 0)
    };
    let step = if intervals > 0 {
        length / intervals as Real
    } else {
        0.0
    };
    out.stretched = stretched;
    out.spacing = step;
    out.range = range;
    let stations = out
        .s
        .iter_mut()
        .zip(out.left.iter_mut().zip(out.right.iter_mut()))
        .take(intervals + 1);
    let mut count = 0u32;
    // Left and right rays each keep a box of drivable cells (same results).
    let (mut free_left, mut free_right) = (FreeCells::default(), FreeCells::default());
    for (k, (s_out, (l_out, r_out))) in stations.enumerate() {
        let s = if k >= intervals {
            length
        } else {
            k as Real * step
        };
        *s_out = s;
        // Only the point and its tangent (as `point_at_s` gives them).
        match baseline.position_tangent_at_s(s) {
            Some((x, y, tx, ty)) => {
                let (l, r) =
                    raster.cast_ray_pair(x, y, (-ty, tx), range, (&mut free_left, &mut free_right));
                *l_out = l.unwrap_or(Real::INFINITY);
                *r_out = r.unwrap_or(Real::INFINITY);
            }
            None => {
                // s lies in [0, length] by construction; stay conservative.
                *l_out = 0.0;
                *r_out = 0.0;
            }
        }
        count += 1;
    }
    out.count = count;
    Status::Ok
}
