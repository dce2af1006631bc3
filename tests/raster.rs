#![allow(clippy::needless_range_loop)]
//! Static obstacles (Sec. III-C): the exact grid traversal of
//! `RasterView::cast_ray` against a brute-force fine-step reference, hand
//! cases for the tie rules, baseline rays on a straight and a curved road,
//! and bad inputs.

mod common;
use common::*;
use lab2car::config::L2C_MAX_RAY_SAMPLES;
use lab2car::raster::{cast_baseline_rays, RasterView, RaySamples, L2C_MAX_RAY_STEPS};
use lab2car::{Baseline, Status};
use proptest::prelude::*;

/// An owned raster for tests.
struct Grid {
    cells: Vec<u8>,
    w: usize,
    h: usize,
    res: f64,
    ox: f64,
    oy: f64,
}

impl Grid {
    fn view(&self) -> RasterView<'_> {
        RasterView::new(&self.cells, self.w, self.h, self.res, self.ox, self.oy).unwrap()
    }
    /// Drivable test by the half-open cell rule, written independently.
    fn drivable_at(&self, x: f64, y: f64) -> bool {
        let i = ((x - self.ox) / self.res).floor();
        let j = ((y - self.oy) / self.res).floor();
        if !(i >= 0.0 && j >= 0.0 && i < self.w as f64 && j < self.h as f64) {
            return false;
        }
        self.cells[j as usize * self.w + i as usize] != 0
    }
    fn set(&mut self, i: usize, j: usize, v: u8) {
        self.cells[j * self.w + i] = v;
    }
    fn open(w: usize, h: usize, res: f64, ox: f64, oy: f64) -> Grid {
        Grid {
            cells: vec![1; w * h],
            w,
            h,
            res,
            ox,
            oy,
        }
    }
}

/// Brute force: march at resolution / 2000 from t = 0 and return the first
/// sampled t whose point lies in a non-drivable cell (or outside), `None` if
/// no sample up to `range` does. Also returns the step.
fn reference(g: &Grid, x0: f64, y0: f64, dx: f64, dy: f64, range: f64) -> (Option<f64>, f64) {
    let n = dx.hypot(dy);
    let (ux, uy) = (dx / n, dy / n);
    let step = g.res / 2000.0;
    let mut k = 0u64;
    loop {
        let t = k as f64 * step;
        if t > range {
            return (None, step);
        }
        if !g.drivable_at(x0 + t * ux, y0 + t * uy) {
            return (Some(t), step);
        }
        k += 1;
    }
}

fn random_grid(rng: &mut Lcg) -> Grid {
    let w = 1 + (rng.uniform() * 40.0) as usize;
    let h = 1 + (rng.uniform() * 40.0) as usize;
    let res = if rng.uniform() < 0.3 {
        [0.125, 0.25, 0.5, 1.0][(rng.uniform() * 4.0) as usize]
    } else {
        rng.range(0.05, 2.0)
    };
    let ox = rng.range(-100.0, 100.0);
    let oy = rng.range(-100.0, 100.0);
    let blocked = rng.range(0.2, 0.5);
    let cells = (0..w * h)
        .map(|_| u8::from(rng.uniform() >= blocked) * (1 + (rng.uniform() * 254.0) as u8))
        .collect();
    Grid {
        cells,
        w,
        h,
        res,
        ox,
        oy,
    }
}

/// A random direction: axis-aligned, exact diagonal (not normalised) or
/// random angle, each with a random positive scale.
fn random_direction(rng: &mut Lcg) -> (f64, f64) {
    let scale = [1.0, 2.5, 1e-3, 7e5][(rng.uniform() * 4.0) as usize];
    let kind = (rng.uniform() * 3.0) as usize;
    let (dx, dy) = match kind {
        0 => [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)][(rng.uniform() * 4.0) as usize],
        1 => [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)][(rng.uniform() * 4.0) as usize],
        _ => {
            let a = rng.range(-3.2, 3.2);
            (a.cos(), a.sin())
        }
    };
    (scale * dx, scale * dy)
}

#[test]
fn cast_ray_matches_fine_step_reference() {
    let mut rng = Lcg(0x5eed_0001);
    let (mut rays, mut hits, mut misses, mut outside_starts) = (0usize, 0usize, 0usize, 0usize);
    let mut worst_steps: f64 = 0.0; // worst |t - t_ref| in reference steps
    let mut worst_abs: f64 = 0.0;
    let mut worst_late: f64 = f64::NEG_INFINITY; // max of t - t_ref (<= 0 up to rounding)
    for case in 0..1000 {
        let g = random_grid(&mut rng);
        let view = g.view();
        let (wx, wy) = (g.w as f64 * g.res, g.h as f64 * g.res);
        for _ in 0..25 {
            let (x0, y0) = match (rng.uniform() * 4.0) as usize {
                // Outside (or near the edge): a box 30 % larger than the raster.
                0 => (
                    g.ox + rng.range(-0.3, 1.3) * wx,
                    g.oy + rng.range(-0.3, 1.3) * wy,
                ),
                // On a grid line or a cell centre in one coordinate.
                1 => {
                    let i = (rng.uniform() * g.w as f64).floor();
                    let fx = [0.0, 0.5][(rng.uniform() * 2.0) as usize];
                    (g.ox + (i + fx) * g.res, g.oy + rng.uniform() * wy)
                }
                _ => (g.ox + rng.uniform() * wx, g.oy + rng.uniform() * wy),
            };
            let (dx, dy) = random_direction(&mut rng);
            let range = match (rng.uniform() * 3.0) as usize {
                0 => f64::INFINITY,
                1 => rng.range(0.0, 3.0 * g.res),
                _ => rng.range(0.0, 1.5 * (wx + wy)),
            };
            let got = view.cast_ray(x0, y0, dx, dy, range);
            let (want, step) = reference(&g, x0, y0, dx, dy, range);
            let eps = 1e-9;
            let ctx = format!(
                "case {case}: grid {}x{} res {} origin ({}, {}); start ({x0}, {y0}) dir ({dx}, {dy}) range {range}: got {got:?}, reference {want:?}",
                g.w, g.h, g.res, g.ox, g.oy
            );
            match (got, want) {
                (Some(t), Some(tr)) => {
                    // The true entry lies in (tr - step, tr].
                    assert!(t >= tr - step - eps && t <= tr + eps, "{ctx}");
                    let err = (t - tr).abs();
                    worst_abs = worst_abs.max(err);
                    worst_steps = worst_steps.max(err / step);
                    worst_late = worst_late.max(t - tr);
                    if tr == 0.0 && !g.drivable_at(x0, y0) {
                        outside_starts += 1;
                    }
                    hits += 1;
                }
                (None, None) => misses += 1,
                // The reference's last sample may fall short of a hit just
                // before the end of the range.
                (Some(t), None) => {
                    assert!(t <= range && t > range - step - eps, "{ctx}");
                    hits += 1;
                }
                (None, Some(_)) => panic!("{ctx}"),
            }
            // Consistency: a hit within a finite range is the unlimited hit.
            if let Some(t) = got {
                assert_eq!(
                    view.cast_ray(x0, y0, dx, dy, f64::INFINITY),
                    Some(t),
                    "{ctx}"
                );
            }
            rays += 1;
        }
    }
    println!(
        "cast_ray vs reference: {rays} rays on 1000 rasters ({hits} hits, {misses} none within range, \
         {outside_starts} blocked/outside starts); worst |t - t_ref| = {worst_abs:.3e} m = {worst_steps:.6} reference steps, \
         max(t - t_ref) = {worst_late:.3e} m"
    );
    assert!(worst_steps <= 1.0 + 1e-6);
}

/// Exact diagonals from cell centres pass through grid corners. There the
/// conservative corner rule also counts both edge neighbours. Checked
/// against a cell-walk model of that rule, and the hit is never later than
/// the point-sampling reference.
#[test]
fn diagonal_corner_rule() {
    let mut rng = Lcg(77);
    let (mut rays, mut conservative) = (0usize, 0usize);
    for _ in 0..300 {
        let mut g = random_grid(&mut rng);
        g.res = 0.25;
        g.ox = (rng.range(-50.0, 50.0) * 4.0).round() / 4.0;
        g.oy = (rng.range(-50.0, 50.0) * 4.0).round() / 4.0;
        let view = g.view();
        for _ in 0..10 {
            let i0 = (rng.uniform() * g.w as f64) as i64;
            let j0 = (rng.uniform() * g.h as f64) as i64;
            let sx: i64 = if rng.uniform() < 0.5 { -1 } else { 1 };
            let sy: i64 = if rng.uniform() < 0.5 { -1 } else { 1 };
            let x0 = g.ox + (i0 as f64 + 0.5) * g.res;
            let y0 = g.oy + (j0 as f64 + 0.5) * g.res;
            let blocked = |i: i64, j: i64| {
                i < 0
                    || j < 0
                    || i >= g.w as i64
                    || j >= g.h as i64
                    || g.cells[j as usize * g.w + i as usize] == 0
            };
            let model = if blocked(i0, j0) {
                0.0
            } else {
                let (mut i, mut j, mut k) = (i0, j0, 0);
                loop {
                    if blocked(i + sx, j) || blocked(i, j + sy) || blocked(i + sx, j + sy) {
                        break (k as f64 + 0.5) * g.res * std::f64::consts::SQRT_2;
                    }
                    i += sx;
                    j += sy;
                    k += 1;
                }
            };
            let got = view
                .cast_ray(x0, y0, sx as f64, sy as f64, f64::INFINITY)
                .unwrap();
            assert!((got - model).abs() <= 1e-12, "got {got}, model {model}");
            let (want, step) = reference(&g, x0, y0, sx as f64, sy as f64, f64::INFINITY);
            let want = want.unwrap();
            assert!(got <= want + 1e-9);
            if got < want - step - 1e-9 {
                conservative += 1;
            }
            rays += 1;
        }
    }
    println!(
        "corner rule: {rays} diagonal rays from cell centres; {conservative} stopped at a corner that point sampling passes"
    );
    assert!(
        conservative > 0,
        "the random cases should exercise the rule"
    );
}

#[test]
fn hand_cases() {
    // 10 x 3 cells of 0.5 m with the origin at (1, 2); cell (6, 1) blocked.
    let mut g = Grid::open(10, 3, 0.5, 1.0, 2.0);
    g.set(6, 1, 0);
    let v = g.view();
    let y_mid = 2.0 + 1.5 * 0.5;
    // Along +x in row 1: the hit is exactly the left boundary of column 6, x = 4.
    let t = v.cast_ray(1.6, y_mid, 1.0, 0.0, 10.0).unwrap();
    assert!((1.6 + t - 4.0).abs() <= 1e-12, "t = {t}");
    // The same with a non-unit direction.
    assert_eq!(v.cast_ray(1.6, y_mid, 3.0, 0.0, 10.0), Some(t));
    // Range inclusive at the hit, None just short of it.
    assert_eq!(v.cast_ray(1.6, y_mid, 1.0, 0.0, t), Some(t));
    assert_eq!(v.cast_ray(1.6, y_mid, 1.0, 0.0, t * (1.0 - 1e-12)), None);
    // Starting in the blocked cell.
    assert_eq!(v.cast_ray(4.2, y_mid, -1.0, 0.0, 10.0), Some(0.0));
    // Starting exactly on its left boundary: the point belongs to the blocked cell.
    assert_eq!(v.cast_ray(4.0, y_mid, -1.0, 0.0, 10.0), Some(0.0));
    // On its right boundary moving right: that cell is drivable; the ray
    // runs to the raster edge x = 6.
    let t = v.cast_ray(4.5, y_mid, 1.0, 0.0, 10.0).unwrap();
    assert!((t - 1.5).abs() <= 1e-12);
    // On its right boundary moving left: it enters the blocked cell at t = 0.
    assert_eq!(v.cast_ray(4.5, y_mid, -1.0, 0.0, 10.0), Some(0.0));
    // Leaving the raster: the raster edge. Up from row 0 at x = 2.3: y = 3.5.
    let t = v.cast_ray(2.3, 2.1, 0.0, 1.0, 10.0).unwrap();
    assert!((2.1 + t - 3.5).abs() <= 1e-12);
    // Down and to the left, leaving through the left edge x = 1.
    let t = v.cast_ray(1.5, 2.9, -1.0, -0.1, 10.0).unwrap();
    let x_end = 1.5 - t / (1.0f64 + 0.01).sqrt();
    assert!((x_end - 1.0).abs() <= 1e-12);
    // Outside the raster (including its right / top edges): blocked.
    assert_eq!(v.cast_ray(0.9, 2.5, 1.0, 0.0, 10.0), Some(0.0));
    assert_eq!(v.cast_ray(6.0, 2.5, -1.0, 0.0, 10.0), Some(0.0));
    assert_eq!(v.cast_ray(3.0, 3.5, 0.0, -1.0, 10.0), Some(0.0));
    // The lower-left corner of the raster is inside; leaving left costs nothing.
    assert_eq!(v.cast_ray(1.0, 2.0, -1.0, 0.0, 10.0), Some(0.0));
    let t = v.cast_ray(1.0, 2.0, 0.0, 1.0, 10.0).unwrap();
    assert!((t - 1.5).abs() <= 1e-12);
    // Along a grid line x = 4 (the boundary of columns 5 and 6): the ray
    // stays in column 6 (half-open), which is blocked at row 1.
    let t = v.cast_ray(4.0, 2.1, 0.0, 1.0, 10.0).unwrap();
    assert!((2.1 + t - 2.5).abs() <= 1e-12);
    // ... and along x = 4 - tiny it stays in column 5, free up to the top.
    let t = v.cast_ray(3.999, 2.1, 0.0, 1.0, 10.0).unwrap();
    assert!((2.1 + t - 3.5).abs() <= 1e-12);
    // Invalid input: blocked.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(v.cast_ray(bad, y_mid, 1.0, 0.0, 10.0), Some(0.0));
        assert_eq!(v.cast_ray(1.6, bad, 1.0, 0.0, 10.0), Some(0.0));
        assert_eq!(v.cast_ray(1.6, y_mid, bad, 0.0, 10.0), Some(0.0));
        assert_eq!(v.cast_ray(1.6, y_mid, 1.0, bad, 10.0), Some(0.0));
    }
    assert_eq!(v.cast_ray(1.6, y_mid, 0.0, 0.0, 10.0), Some(0.0));
    assert_eq!(v.cast_ray(1.6, y_mid, 1.0, 0.0, f64::NAN), Some(0.0));
    assert_eq!(v.cast_ray(1.6, y_mid, 1.0, 0.0, -1.0), Some(0.0));
    // Zero range from a drivable interior point: nothing within range.
    assert_eq!(v.cast_ray(1.6, y_mid, 1.0, 0.0, 0.0), None);
    // Extreme but finite directions are normalised without overflow.
    let t = v.cast_ray(1.6, y_mid, f64::MAX, 0.0, 10.0).unwrap();
    assert!((1.6 + t - 4.0).abs() <= 1e-12);
    let t = v.cast_ray(1.6, y_mid, 5e-324, 0.0, 10.0).unwrap();
    assert!((1.6 + t - 4.0).abs() <= 1e-12);
    // Down-right at 45 degrees from y = 2.75 to the bottom edge y = 2.
    let t = v.cast_ray(1.6, y_mid, f64::MAX, -f64::MAX, 10.0).unwrap();
    assert!(
        (t - 0.75 * std::f64::consts::SQRT_2).abs() <= 1e-12,
        "t = {t}"
    );

    // Corner rule: two diagonally touching blocked cells form a wall.
    let mut g = Grid::open(4, 4, 1.0, 0.0, 0.0);
    g.set(2, 1, 0);
    g.set(1, 2, 0);
    let v = g.view();
    let t = v.cast_ray(1.5, 1.5, 1.0, 1.0, 10.0).unwrap();
    assert!(
        (t - 0.5 * std::f64::consts::SQRT_2).abs() <= 1e-15,
        "t = {t}"
    );
    // The point-sampling view of the same ray passes through the corner.
    assert!(g.drivable_at(2.0, 2.0) && g.drivable_at(1.999, 1.999));
    // From (1.5, 0.5) the same direction reaches the corner (2, 1), where
    // the diagonal cell (2, 1) itself is blocked.
    let t = v.cast_ray(1.5, 0.5, 1.0, 1.0, 10.0).unwrap();
    assert!((t - 0.5 * std::f64::consts::SQRT_2).abs() <= 1e-15);
    // A free diagonal runs to the far corner of the raster.
    let g = Grid::open(4, 4, 1.0, 0.0, 0.0);
    let t = g.view().cast_ray(0.5, 0.5, 1.0, 1.0, 100.0).unwrap();
    assert!((t - 3.5 * std::f64::consts::SQRT_2).abs() <= 1e-14);
    // Starting on a corner moving down-left: t = 0 into the neighbours.
    let mut g = Grid::open(4, 4, 1.0, 0.0, 0.0);
    g.set(1, 2, 0);
    assert_eq!(g.view().cast_ray(2.0, 2.0, -1.0, -1.0, 10.0), Some(0.0));

    // A large raster with a huge range: capped by the raster, not the range.
    let g = Grid::open(2000, 3, 0.01, -10.0, 0.0);
    let t = g.view().cast_ray(-10.0, 0.015, 1.0, 0.0, 1e300).unwrap();
    assert!((t - 20.0).abs() <= 1e-9);
}

/// A ray that would need more than `L2C_MAX_RAY_STEPS` steps stops at the
/// distance it reached and reports it as a hit there (conservative); a finite
/// range caps the walk earlier and still gives the exact answer.
#[test]
fn step_cap_is_conservative() {
    let w = L2C_MAX_RAY_STEPS + 10;
    let g = Grid::open(w, 1, 0.01, 0.0, 0.0);
    let v = g.view();
    let t = v.cast_ray(0.005, 0.005, 1.0, 0.0, f64::INFINITY).unwrap();
    let expected = (L2C_MAX_RAY_STEPS as f64 - 0.5) * 0.01;
    assert!((t - expected).abs() <= 1e-6, "t = {t}");
    assert!(t < (w as f64 - 0.5) * 0.01);
    assert_eq!(v.cast_ray(0.005, 0.005, 1.0, 0.0, 100.0), None);
    // Within the cap the raster edge is found exactly.
    let t = v.cast_ray((w as f64 - 1000.5) * 0.01, 0.005, 1.0, 0.0, f64::INFINITY);
    assert!((t.unwrap() - 10.005).abs() <= 1e-6, "{t:?}");
}

#[test]
fn raster_view_validation() {
    let cells = [1u8; 12];
    let ok = |w, h, r, ox, oy| RasterView::new(&cells, w, h, r, ox, oy).map(|_| ());
    assert_eq!(ok(4, 3, 0.25, 0.0, 0.0), Ok(()));
    assert_eq!(ok(2, 3, 0.25, 0.0, 0.0), Ok(())); // longer buffer is fine
    assert_eq!(ok(0, 3, 0.25, 0.0, 0.0), Err(Status::ErrInvalidArgument));
    assert_eq!(ok(4, 0, 0.25, 0.0, 0.0), Err(Status::ErrInvalidArgument));
    assert_eq!(ok(5, 3, 0.25, 0.0, 0.0), Err(Status::ErrInvalidArgument));
    assert_eq!(
        ok(usize::MAX, 2, 0.25, 0.0, 0.0),
        Err(Status::ErrInvalidArgument)
    );
    assert_eq!(ok(4, 3, 0.0, 0.0, 0.0), Err(Status::ErrInvalidArgument));
    assert_eq!(ok(4, 3, -0.25, 0.0, 0.0), Err(Status::ErrInvalidArgument));
    assert_eq!(ok(4, 3, -0.0, 0.0, 0.0), Err(Status::ErrInvalidArgument));
    assert_eq!(ok(4, 3, f64::NAN, 0.0, 0.0), Err(Status::ErrNonFinite));
    assert_eq!(ok(4, 3, f64::INFINITY, 0.0, 0.0), Err(Status::ErrNonFinite));
    assert_eq!(ok(4, 3, 0.25, f64::NAN, 0.0), Err(Status::ErrNonFinite));
    assert_eq!(
        ok(4, 3, 0.25, 0.0, f64::NEG_INFINITY),
        Err(Status::ErrNonFinite)
    );
    assert_eq!(ok(4, 3, 0.25, 2e8, 0.0), Err(Status::ErrOutOfRange));
    assert_eq!(ok(4, 3, 0.25, 0.0, -2e8), Err(Status::ErrOutOfRange));
    assert_eq!(ok(4, 3, 0.25, 1e8, 0.0), Err(Status::ErrOutOfRange)); // far corner
    assert_eq!(ok(4, 3, 0.25, -1e8, -1e8), Ok(()));
    assert_eq!(ok(4, 3, 1e300, 0.0, 0.0), Err(Status::ErrOutOfRange));
    assert_eq!(
        RasterView::new(&[], 1, 1, 1.0, 0.0, 0.0).map(|_| ()),
        Err(Status::ErrInvalidArgument)
    );
    let v = RasterView::new(&cells, 4, 3, 0.25, 1.0, 2.0).unwrap();
    assert_eq!((v.width(), v.height(), v.resolution()), (4, 3, 0.25));
    assert_eq!(
        (v.origin_x(), v.origin_y(), v.cells().len()),
        (1.0, 2.0, 12)
    );
    assert_eq!(v.cell_of(1.0, 2.0), Some((0, 0)));
    assert_eq!(v.cell_of(1.999, 2.749), Some((3, 2)));
    assert_eq!(v.cell_of(2.0, 2.0), None);
    assert_eq!(v.cell_of(f64::NAN, 2.0), None);
    assert!(v.is_drivable_at(1.5, 2.5) && !v.is_drivable_at(0.0, 0.0));
    assert!(!v.is_drivable_cell(4, 0) && !v.is_drivable_cell(usize::MAX, usize::MAX));
}

/// A straight baseline: `k` waypoints 2 m apart from (x0, y0) at heading `h`.
fn straight_baseline(x0: f64, y0: f64, h: f64, k: usize) -> Box<Baseline> {
    let xy: Vec<(f64, f64)> = (0..k)
        .map(|i| {
            let d = 2.0 * i as f64;
            (x0 + d * h.cos(), y0 + d * h.sin())
        })
        .collect();
    fitted_path(&xy, h)
}

/// A raster of 0.25 m cells over the box [x0, x1] x [y0, y1] whose cells
/// are drivable where `drivable(centre_x, centre_y)` holds.
fn raster_from(x0: f64, y0: f64, x1: f64, y1: f64, drivable: impl Fn(f64, f64) -> bool) -> Grid {
    let res = 0.25;
    let w = ((x1 - x0) / res).ceil() as usize;
    let h = ((y1 - y0) / res).ceil() as usize;
    let mut cells = vec![0u8; w * h];
    for j in 0..h {
        for i in 0..w {
            let (cx, cy) = (x0 + (i as f64 + 0.5) * res, y0 + (j as f64 + 0.5) * res);
            cells[j * w + i] = u8::from(drivable(cx, cy));
        }
    }
    Grid {
        cells,
        w,
        h,
        res,
        ox: x0,
        oy: y0,
    }
}

/// Checks every station against the expected (left, right) within one
/// cell, and that the spline-space samples (s, +left), (s, -right) map back
/// onto the rays' hit points.
fn check_stations(
    b: &Baseline,
    out: &RaySamples,
    res: f64,
    expect: impl Fn(f64, f64, f64, f64) -> (f64, f64),
) -> f64 {
    let mut worst: f64 = 0.0;
    for k in 0..out.len() {
        let (s, n_left, n_right) = out.bounds(k).unwrap();
        let pt = b.point_at_s(s).unwrap();
        let (el, er) = expect(pt.x, pt.y, -pt.tangent_y, pt.tangent_x);
        let (l, r) = (out.left[k], out.right[k]);
        assert!(
            (l - el).abs() <= res && (r - er).abs() <= res,
            "station {k} s={s}: left {l} (expected {el}), right {r} (expected {er})"
        );
        worst = worst.max((l - el).abs()).max((r - er).abs());
        // Spline space: the point (s, n) is the hit point of the ray, and
        // projecting it gives back (s, n).
        for n in [n_left, n_right] {
            let (x, y) = b.to_cartesian(s, n);
            let (hx, hy) = (pt.x - n * pt.tangent_y, pt.y + n * pt.tangent_x);
            assert!((x - hx).abs() <= 1e-9 && (y - hy).abs() <= 1e-9);
            let q = b.project(x, y, 3);
            if q.domain == 0 {
                assert!(
                    (q.s - s).abs() <= 1e-6 && (q.n - n).abs() <= 1e-6,
                    "{q:?} vs s={s} n={n}"
                );
            }
        }
    }
    worst
}

#[test]
fn straight_road_gives_half_width() {
    let res = 0.25;
    for &(heading, offset, width) in &[(0.0, 0.0, 7.0), (0.3, 0.4, 6.3), (-2.0, -0.9, 5.1)] {
        // Road centre line through (3, -4) along the heading; the baseline
        // runs `offset` to the left of it.
        let (cx, cy) = (3.0, -4.0);
        let (tx, ty) = (f64::cos(heading), f64::sin(heading));
        let (bx, by) = (cx - offset * ty, cy + offset * tx);
        let b = straight_baseline(bx, by, heading, 30);
        let margin = 12.0;
        let ends = [b.to_cartesian(0.0, 0.0), b.to_cartesian(b.length, 0.0)];
        let (x0, x1) = (
            ends[0].0.min(ends[1].0) - margin,
            ends[0].0.max(ends[1].0) + margin,
        );
        let (y0, y1) = (
            ends[0].1.min(ends[1].1) - margin,
            ends[0].1.max(ends[1].1) + margin,
        );
        let lateral = |x: f64, y: f64| -(x - cx) * ty + (y - cy) * tx;
        let g = raster_from(x0, y0, x1, y1, |x, y| lateral(x, y).abs() < width / 2.0);
        let mut out = RaySamples::zeroed();
        let st = cast_baseline_rays(&b, &g.view(), 0.5, 10.0, &mut out);
        assert_eq!(st, Status::Ok);
        // The documented station rule, including its 1e-9 relative tolerance
        // (these lengths are 60 m up to the fit, e.g. 60 + 1e-12).
        let m = (b.length / 0.5 * (1.0 - 1e-9)).ceil() as usize;
        assert_eq!(out.len(), m + 1, "length {:.17}", b.length);
        assert_eq!(out.stretched, 0);
        assert!(
            out.spacing <= 0.5 * (1.0 + 1e-9) && (out.spacing - b.length / m as f64).abs() < 1e-12
        );
        assert_eq!(out.s[0], 0.0);
        assert_eq!(out.s[m], b.length);
        let worst = check_stations(&b, &out, res, |x, y, _, _| {
            let n = lateral(x, y);
            (width / 2.0 - n, width / 2.0 + n)
        });
        println!(
            "straight road heading {heading}, width {width}, baseline offset {offset}: {} stations, worst error {worst:.3} m",
            out.len()
        );
    }
}

/// First t > 0 where p + t d meets the circle |x - c| = r, if any.
fn ray_circle(px: f64, py: f64, dx: f64, dy: f64, cx: f64, cy: f64, r: f64) -> Option<f64> {
    let (ex, ey) = (px - cx, py - cy);
    let b = ex * dx + ey * dy;
    let c = ex * ex + ey * ey - r * r;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    [-b - sq, -b + sq].into_iter().find(|&t| t > 0.0)
}

#[test]
fn curved_road_annulus() {
    let res = 0.25;
    // A left-turning arc of radius 25 m about (10, 20), 2 rad long.
    let (cx, cy, radius) = (10.0, 20.0, 25.0);
    let xy: Vec<(f64, f64)> = (0..26)
        .map(|i| {
            let a = -1.2 + 2.0 * i as f64 / 25.0;
            (cx + radius * a.sin(), cy - radius * a.cos())
        })
        .collect();
    let h0 = -1.2f64;
    let b = fitted_path(&xy, h0);
    for &(width, centre_radius) in &[(7.0, 25.0), (6.3, 25.6)] {
        let (r_in, r_out) = (centre_radius - width / 2.0, centre_radius + width / 2.0);
        let g = raster_from(cx - 40.0, cy - 40.0, cx + 40.0, cy + 40.0, |x, y| {
            let r = (x - cx).hypot(y - cy);
            r > r_in && r < r_out
        });
        let mut out = RaySamples::zeroed();
        assert_eq!(
            cast_baseline_rays(&b, &g.view(), 0.5, 10.0, &mut out),
            Status::Ok
        );
        // Left of a counter-clockwise arc is towards the centre.
        let worst = check_stations(&b, &out, res, |x, y, nx, ny| {
            let l = ray_circle(x, y, nx, ny, cx, cy, r_in).unwrap();
            let r = ray_circle(x, y, -nx, -ny, cx, cy, r_out).unwrap();
            (l, r)
        });
        println!(
            "annulus width {width}, centre radius {centre_radius}: {} stations, worst error {worst:.3} m",
            out.len()
        );
    }
}

/// `cast_baseline_rays` (which skips the walk of rays that stay in cells it
/// has checked drivable) gives, bit for bit, what `cast_ray` gives from each
/// station's point and normal: on roads with random blocked cells, curbs
/// near the rays' reach, and rasters that end beside the baseline.
#[test]
fn baseline_rays_equal_single_rays() {
    let mut rng = Lcg(77);
    let mut hits = 0usize;
    let mut rays = 0usize;
    for case in 0..60 {
        // A wavy sketch along x.
        let amp = rng.range(0.0, 3.0);
        let wave = rng.range(10.0, 60.0);
        let h0 = rng.range(-0.5, 0.5);
        let xy: Vec<(f64, f64)> = (0..20)
            .map(|i| {
                let x = 3.0 * i as f64;
                let (c, s) = (h0.cos(), h0.sin());
                let y = amp * (x / wave).sin();
                (c * x - s * y, s * x + c * y)
            })
            .collect();
        let b = fitted_path(&xy, h0);
        let half = rng.range(4.0, 12.0);
        let density = [0.0, 0.0005, 0.003, 0.02][case % 4];
        let (x_lo, y_hi) = (rng.range(-30.0, -2.0), rng.range(6.0, 40.0));
        // The road follows the sketch (in its rotated frame).
        let mut g = raster_from(x_lo, -40.0, 80.0, y_hi, |x, y| {
            let (c, s) = (h0.cos(), h0.sin());
            let (along, across) = (c * x + s * y, -s * x + c * y);
            (across - amp * (along / wave).sin()).abs() < half
        });
        for c in g.cells.iter_mut() {
            if rng.uniform() < density {
                *c = 0;
            }
        }
        let view = g.view();
        let range = [4.25, 2.0, 4.25, 10.0, f64::INFINITY][(case / 4) % 5];
        let spacing = [0.125, 0.5, 0.05][case % 3];
        let mut out = RaySamples::zeroed();
        assert_eq!(
            cast_baseline_rays(&b, &view, spacing, range, &mut out),
            Status::Ok
        );
        for k in 0..out.len() {
            let pt = b.point_at_s(out.s[k]).unwrap();
            let (nx, ny) = (-pt.tangent_y, pt.tangent_x);
            let l = view
                .cast_ray(pt.x, pt.y, nx, ny, range)
                .unwrap_or(f64::INFINITY);
            let r = view
                .cast_ray(pt.x, pt.y, -nx, -ny, range)
                .unwrap_or(f64::INFINITY);
            assert_eq!(
                out.left[k].to_bits(),
                l.to_bits(),
                "case {case} station {k}"
            );
            assert_eq!(
                out.right[k].to_bits(),
                r.to_bits(),
                "case {case} station {k}"
            );
            rays += 2;
            hits += usize::from(l.is_finite()) + usize::from(r.is_finite());
        }
    }
    println!("{rays} baseline rays equal single rays ({hits} hits)");
    assert!(hits > rays / 10 && hits < rays * 9 / 10);
}

#[test]
fn baseline_rays_spacing_and_errors() {
    let b = straight_baseline(0.0, 0.0, 0.0, 61); // ~122 m
    let g = raster_from(-10.0, -5.0, 130.0, 5.0, |_, y| y.abs() < 2.0);
    let v = g.view();
    let mut out = RaySamples::zeroed();
    // Too fine: stretched to length / 255.
    assert_eq!(cast_baseline_rays(&b, &v, 0.01, 4.0, &mut out), Status::Ok);
    assert_eq!(out.len(), L2C_MAX_RAY_SAMPLES);
    assert_eq!(out.stretched, 1);
    assert!((out.spacing - b.length / (L2C_MAX_RAY_SAMPLES - 1) as f64).abs() < 1e-12);
    assert_eq!(out.s[L2C_MAX_RAY_SAMPLES - 1], b.length);
    assert!(out.s.windows(2).all(|w| w[1] > w[0]));
    // Tiny spacing, whose station count overflows: also stretched.
    assert_eq!(
        cast_baseline_rays(&b, &v, 5e-324, 4.0, &mut out),
        Status::Ok
    );
    assert_eq!((out.len(), out.stretched), (L2C_MAX_RAY_SAMPLES, 1));
    // Coarser than the length: the two ends only.
    assert_eq!(cast_baseline_rays(&b, &v, 1e6, 4.0, &mut out), Status::Ok);
    assert_eq!((out.len(), out.stretched), (2, 0));
    assert_eq!((out.s[0], out.s[1], out.spacing), (0.0, b.length, b.length));
    // Range: nothing within 1 m (the road edge is 2 m away) -> INFINITY.
    assert_eq!(cast_baseline_rays(&b, &v, 1.0, 1.0, &mut out), Status::Ok);
    assert!(out.left[..out.len()].iter().all(|&d| d == f64::INFINITY));
    assert!(out.right[..out.len()].iter().all(|&d| d == f64::INFINITY));
    assert_eq!(out.bounds(0), Some((0.0, f64::INFINITY, f64::NEG_INFINITY)));
    assert_eq!(out.bounds(out.len()), None);
    // Unlimited range.
    assert_eq!(
        cast_baseline_rays(&b, &v, 1.0, f64::INFINITY, &mut out),
        Status::Ok
    );
    assert!(out.left[..out.len()]
        .iter()
        .all(|&d| (d - 2.0).abs() <= 0.25));
    // Errors zero the count.
    let cases = [
        (0.0, 4.0, Status::ErrInvalidArgument),
        (-1.0, 4.0, Status::ErrInvalidArgument),
        (f64::NAN, 4.0, Status::ErrNonFinite),
        (f64::INFINITY, 4.0, Status::ErrNonFinite),
        (1.0, f64::NAN, Status::ErrNonFinite),
        (1.0, -0.5, Status::ErrInvalidArgument),
    ];
    for (spacing, range, want) in cases {
        assert_eq!(cast_baseline_rays(&b, &v, 1.0, 4.0, &mut out), Status::Ok);
        assert_eq!(cast_baseline_rays(&b, &v, spacing, range, &mut out), want);
        assert_eq!(out.len(), 0);
        assert!(out.is_empty());
    }
    let z = Baseline::zeroed();
    assert_eq!(
        cast_baseline_rays(&z, &v, 1.0, 4.0, &mut out),
        Status::ErrInvalidBaseline
    );
    // Deterministic.
    let mut a = RaySamples::zeroed();
    let mut c = RaySamples::default();
    cast_baseline_rays(&b, &v, 0.5, 4.0, &mut a);
    cast_baseline_rays(&b, &v, 0.5, 4.0, &mut c);
    assert_eq!(a, c);
}

/// An f64 from arbitrary bits, with the interesting values over-represented.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<u64>().prop_map(f64::from_bits),
        prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.25,
            1e-300,
            5e-324,
            1e8,
            -1e8,
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ]),
        -50.0..50.0f64,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bits_never_panic(
        w in 0usize..24,
        h in 0usize..24,
        cells in prop::collection::vec(any::<u8>(), 0..600),
        res in any_f64(),
        ox in any_f64(),
        oy in any_f64(),
        q in prop::collection::vec(any_f64(), 5),
    ) {
        match RasterView::new(&cells, w, h, res, ox, oy) {
            Err(st) => prop_assert!(matches!(
                st,
                Status::ErrInvalidArgument | Status::ErrNonFinite | Status::ErrOutOfRange
            )),
            Ok(v) => {
                prop_assert!(w * h <= cells.len() && res > 0.0);
                let got = v.cast_ray(q[0], q[1], q[2], q[3], q[4]);
                if let Some(t) = got {
                    prop_assert!(t >= 0.0 && t.is_finite());
                    prop_assert!(t == 0.0 || t <= q[4]);
                }
                // Queries near the raster, with arbitrary direction and range bits.
                let x = v.origin_x() + (q[0].abs() % 30.0) * v.resolution();
                let y = v.origin_y() + (q[1].abs() % 30.0) * v.resolution();
                if let Some(t) = v.cast_ray(x, y, q[2], q[3], q[4]) {
                    prop_assert!(t >= 0.0 && t.is_finite());
                }
            }
        }
    }

    #[test]
    fn baseline_rays_arbitrary_spacing_and_range(spacing in any_f64(), range in any_f64()) {
        thread_local! {
            static B: Box<Baseline> = straight_baseline(0.0, 0.0, 0.4, 12);
        }
        let g = raster_from(-10.0, -10.0, 30.0, 20.0, |x, y| (x + y) as i64 % 3 != 0);
        let mut out = RaySamples::zeroed();
        B.with(|b| {
            let st = cast_baseline_rays(b, &g.view(), spacing, range, &mut out);
            if st == Status::Ok {
                assert!(out.len() >= 2 && out.len() <= L2C_MAX_RAY_SAMPLES);
                for k in 0..out.len() {
                    assert!(out.left[k] >= 0.0 && out.right[k] >= 0.0);
                }
            } else {
                assert_eq!(out.len(), 0);
            }
        });
    }
}
