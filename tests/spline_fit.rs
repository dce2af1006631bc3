#![allow(clippy::needless_range_loop)]
//! Baseline fitting (Sec. III-A) against independent references.

mod common;
use common::*;
use lab2car::{fit_baseline, Params, Sketch, Status, Waypoint};

/// Eq. 1-3 solved another way: dense B from the closed-form basis, the
/// supplement's second-order R, stacked [B; c_reg R] and solved by
/// Householder QR. The fit points follow the documented construction
/// (extension points behind the first waypoint, then the distinct waypoints).
fn reference_control_points(fit_xy: &[(f64, f64)], dist: f64, c_reg: f64) -> (Vec<f64>, Vec<f64>) {
    let mut p = vec![1.5];
    let mut cum = 0.0;
    for k in 1..fit_xy.len() {
        cum += (fit_xy[k].0 - fit_xy[k - 1].0).hypot(fit_xy[k].1 - fit_xy[k - 1].1);
        p.push(1.5 + cum / dist);
    }
    let n = (cum / dist).ceil() as usize + 4;
    let mut a = Vec::new();
    for &pk in &p {
        a.push(
            (0..n)
                .map(|i| cardinal(pk - i as f64, 0))
                .collect::<Vec<_>>(),
        );
    }
    for r in 0..n - 2 {
        let mut row = vec![0.0; n];
        row[r] = -c_reg;
        row[r + 1] = 2.0 * c_reg;
        row[r + 2] = -c_reg;
        a.push(row);
    }
    let mut bx: Vec<f64> = fit_xy.iter().map(|q| q.0).collect();
    let mut by: Vec<f64> = fit_xy.iter().map(|q| q.1).collect();
    bx.resize(a.len(), 0.0);
    by.resize(a.len(), 0.0);
    (least_squares(a.clone(), bx), least_squares(a, by))
}

fn fit(params: &Params, sketch: &Sketch, heading: Option<f64>) -> (Box<lab2car::Baseline>, Status) {
    let mut b = new_baseline();
    let st = fit_baseline(&mut b, params, sketch, heading);
    (b, st)
}

#[test]
fn control_points_match_dense_least_squares_without_extension() {
    let mut rng = Lcg(7);
    let mut params = Params::default();
    params.baseline.extension_behind = 0.0;
    let mut worst: f64 = 0.0;
    for case in 0..40 {
        let k = 2 + (case * 7) % 63;
        let sk = random_sketch(&mut rng, k, (0.3, 6.0), 0.4);
        params.baseline.c_reg = [0.05, 0.5, 3.0][case % 3];
        params.baseline.dist_max = [1.0, 2.0, 3.5][(case / 3) % 3];
        let (b, st) = fit(&params, &sk, None);
        assert_eq!(st, Status::Ok);
        let xy: Vec<(f64, f64)> = sk.valid_points().iter().map(|w| (w.x, w.y)).collect();
        let (rx, ry) =
            reference_control_points(&xy, params.baseline.dist_max, params.baseline.c_reg);
        assert_eq!(b.n_ctrl as usize, rx.len(), "case {case}");
        for i in 0..rx.len() {
            // Coordinates are up to ~300 m: 1e-8 m absolute.
            let err = (b.ctrl_x[i] - rx[i]).abs().max((b.ctrl_y[i] - ry[i]).abs());
            worst = worst.max(err);
            // Sketches span up to ~300 m; 1e-9 m leaves room for the
            // rounding of two different orthogonal factorisations.
            assert!(err < 1e-9, "case {case} ctrl {i}: {err:e}");
        }
    }
    println!("worst control point difference vs dense QR: {worst:e} m");
}

#[test]
fn extension_follows_ego_heading_and_matches_reference() {
    let mut rng = Lcg(99);
    let params = Params::default();
    for _ in 0..10 {
        let sk = random_sketch(&mut rng, 20, (1.0, 3.0), 0.2);
        let heading = rng.range(-3.0, 3.0);
        let (b, st) = fit(&params, &sk, Some(heading));
        assert_eq!(st, Status::Ok);
        let ext = params.baseline.extension_behind;
        let m = (ext / params.baseline.dist_max).ceil() as usize;
        assert_eq!(b.report.extension_points as usize, m);
        let w0 = sk.points[0];
        let mut xy: Vec<(f64, f64)> = (0..m)
            .map(|j| {
                let back = ext * (m - j) as f64 / m as f64;
                (w0.x - back * heading.cos(), w0.y - back * heading.sin())
            })
            .collect();
        xy.extend(sk.valid_points().iter().map(|w| (w.x, w.y)));
        let (rx, ry) =
            reference_control_points(&xy, params.baseline.dist_max, params.baseline.c_reg);
        assert_eq!(b.n_ctrl as usize, rx.len());
        for i in 0..rx.len() {
            assert!((b.ctrl_x[i] - rx[i]).abs() < 1e-8 && (b.ctrl_y[i] - ry[i]).abs() < 1e-8);
        }
        // The first waypoint sits ext / dist_max progress units into the domain.
        let expect_p = 1.5 + ext / params.baseline.dist_max;
        assert!((b.report.first_waypoint_p - expect_p).abs() < 1e-12);
    }
}

#[test]
fn straight_sketch_reproduces_the_line_exactly() {
    let xy: Vec<(f64, f64)> = (0..15).map(|k| (3.0 * k as f64, 0.5 * k as f64)).collect();
    let (b, st) = fit(&Params::default(), &sketch_from_xy(&xy, false), None);
    assert_eq!(st, Status::Ok);
    // B-splines reproduce linear functions and R annihilates them.
    assert!(b.report.max_residual < 1e-9, "{}", b.report.max_residual);
    let len =
        (42.0f64.powi(2) + 7.0f64.powi(2)).sqrt() + Params::default().baseline.extension_behind;
    assert!(b.length >= len - 1e-9, "{} vs {len}", b.length);
    let mid = b.point_at_s(b.length * 0.5).unwrap();
    assert!(mid.curvature.abs() < 1e-9);
    assert!((mid.heading - (0.5f64 / 3.0).atan()).abs() < 1e-9);
}

#[test]
fn circle_curvature_is_one_over_radius() {
    for &radius in &[8.0f64, 20.0, 60.0, 250.0] {
        for &dir in &[1.0, -1.0] {
            let k = 60;
            // Three quarters of the circle, at most 63 m of it.
            let arc = (1.5 * std::f64::consts::PI).min(63.0 / radius);
            let xy: Vec<(f64, f64)> = (0..k)
                .map(|i| {
                    let a = arc * i as f64 / (k - 1) as f64;
                    (radius * a.sin(), dir * radius * (1.0 - a.cos()))
                })
                .collect();
            // Control points every 2 m approximate a radius-8 circle to ~1 %:
            // use 1 m there (the spline, not the fit, limits the accuracy).
            let mut params = Params::default();
            params.baseline.dist_max = if radius < 10.0 { 1.0 } else { 2.0 };
            let mut worst: f64 = 0.0;
            let (b, st) = fit(&params, &sketch_from_xy(&xy, false), Some(0.0));
            assert_eq!(st, Status::Ok);
            // Middle 60 % of the sketch, away from the regularised ends.
            let s0 = b.report.first_waypoint_s;
            let s_len = arc * radius;
            for j in 0..=20 {
                let s = s0 + s_len * (0.2 + 0.6 * j as f64 / 20.0);
                let pt = b.point_at_s(s).unwrap();
                let rel = (pt.curvature * radius * dir - 1.0).abs();
                worst = worst.max(rel);
                let tol = if radius < 10.0 { 5e-3 } else { 2e-3 };
                assert!(
                    rel < tol,
                    "R={radius} dir={dir}: kappa {} rel {rel}",
                    pt.curvature
                );
                // Curvature varies by < 0.5 % over one control point spacing.
                assert!(pt.curvature_rate.abs() * params.baseline.dist_max < 5e-3 / radius);
            }
            println!("R={radius} dir={dir}: worst relative curvature error {worst:e}");
        }
    }
}

#[test]
fn geometry_derivatives_match_finite_differences() {
    let mut rng = Lcg(3);
    for _ in 0..10 {
        let sk = random_sketch(&mut rng, 30, (1.0, 4.0), 0.3);
        let (b, _) = fit(&Params::default(), &sk, None);
        let h = 1e-4;
        for j in 1..40 {
            let s = b.length * j as f64 / 40.0;
            let pt = b.point_at_s(s).unwrap();
            let lo = b.point_at_s(s - h).unwrap();
            let hi = b.point_at_s(s + h).unwrap();
            // d(position)/ds is the unit tangent, d(heading)/ds is curvature,
            // d(curvature)/ds is the curvature rate.
            assert!(((hi.x - lo.x) / (2.0 * h) - pt.tangent_x).abs() < 1e-7);
            assert!(((hi.y - lo.y) / (2.0 * h) - pt.tangent_y).abs() < 1e-7);
            let mut dh = hi.heading - lo.heading;
            if dh > std::f64::consts::PI {
                dh -= 2.0 * std::f64::consts::PI;
            } else if dh < -std::f64::consts::PI {
                dh += 2.0 * std::f64::consts::PI;
            }
            assert!(
                (dh / (2.0 * h) - pt.curvature).abs() < 1e-6,
                "kappa at s={s}"
            );
            assert!(
                ((hi.curvature - lo.curvature) / (2.0 * h) - pt.curvature_rate).abs() < 1e-5,
                "kappa' at s={s}"
            );
        }
    }
}

#[test]
fn arc_length_matches_simpson_and_inverts() {
    let mut rng = Lcg(11);
    let uturn: Vec<(f64, f64)> = (0..30)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 29.0;
            (20.0 + 5.0 * a.sin(), 5.0 - 5.0 * a.cos())
        })
        .collect();
    let mut sketches = vec![sketch_from_xy(&uturn, false)];
    for _ in 0..8 {
        sketches.push(random_sketch(&mut rng, 40, (0.5, 5.0), 0.5));
    }
    let mut worst: f64 = 0.0;
    for sk in sketches {
        let (b, _) = fit(&Params::default(), &sk, None);
        let r = RefCurve::from_baseline(&b);
        for j in 0..=25 {
            let p = r.p_min + (r.p_max - r.p_min) * j as f64 / 25.0;
            let s_ref = r.arc_length(p);
            let s = b.s_of_p(p);
            worst = worst.max((s - s_ref).abs());
            assert!((s - s_ref).abs() < 1e-7, "s({p}) = {s} vs {s_ref}");
            assert!((b.p_of_s(s) - p).abs() < 1e-10);
        }
        assert!((b.length - r.arc_length(r.p_max)).abs() < 1e-7);
    }
    println!("worst arc length error vs Simpson: {worst:e} m");
}

#[test]
fn degenerate_sketches_have_defined_outcomes() {
    let params = Params::default();
    // One point: stationary, straight baseline along the ego heading.
    let (b, st) = fit(&params, &sketch_from_xy(&[(5.0, -2.0)], false), Some(1.0));
    assert_eq!(st, Status::StationarySketch);
    assert_eq!(b.valid, 1);
    let q = b.project(5.0, -2.0, 3);
    assert!(q.n.abs() < 1e-9);
    let pt = b.point_at_p(q.p);
    assert!((pt.heading - 1.0).abs() < 1e-9);
    // All points equal (a stopped trajectory): stationary, along +x without heading.
    let (b, st) = fit(&params, &sketch_from_xy(&[(1.0, 1.0); 16], true), None);
    assert_eq!(st, Status::StationarySketch);
    assert_eq!(b.report.merged_waypoints, 15);
    assert!(b.point_at_p(2.0).heading.abs() < 1e-12);
    // Repeated consecutive points are merged and the result equals the fit without them.
    let xy: Vec<(f64, f64)> = (0..10)
        .map(|k| (2.0 * k as f64, (k as f64 * 0.3).sin()))
        .collect();
    let mut dup = Vec::new();
    for &q in &xy {
        dup.push(q);
        dup.push(q);
    }
    let (b1, _) = fit(&params, &sketch_from_xy(&xy, false), None);
    let (b2, _) = fit(&params, &sketch_from_xy(&dup, false), None);
    assert_eq!(b2.report.merged_waypoints, 10);
    assert_eq!(b1.ctrl_x, b2.ctrl_x);
    assert_eq!(b1.ctrl_y, b2.ctrl_y);
    // A U-turn and a self-crossing loop fit without error.
    let uturn: Vec<(f64, f64)> = (0..30)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 29.0;
            (20.0 + 6.0 * a.sin(), 6.0 - 6.0 * a.cos())
        })
        .collect();
    let (b, st) = fit(&params, &sketch_from_xy(&uturn, false), None);
    assert_eq!(st, Status::Ok);
    assert!(b.report.max_residual < 0.5);
    let figure8: Vec<(f64, f64)> = (0..60)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / 59.0;
            (15.0 * a.sin(), 8.0 * (2.0 * a).sin())
        })
        .collect();
    assert_eq!(
        fit(&params, &sketch_from_xy(&figure8, false), None).1,
        Status::Ok
    );
}

#[test]
fn long_sketch_stretches_spacing_and_reports_it() {
    let params = Params::default();
    // 63 segments of 10 m = 630 m: 315 units at dist_max 2 m, above capacity.
    let xy: Vec<(f64, f64)> = (0..64).map(|k| (10.0 * k as f64, 0.0)).collect();
    let (b, st) = fit(&params, &sketch_from_xy(&xy, false), Some(0.0));
    assert_eq!(st, Status::Ok);
    assert_eq!(b.report.stretched, 1);
    assert_eq!(b.n_ctrl as usize, lab2car::config::L2C_MAX_CONTROL_POINTS);
    let total = 630.0 + params.baseline.extension_behind;
    assert!((b.report.effective_dist_max - total / 124.0).abs() < 1e-12);
    // The last waypoint is still on the valid domain.
    let last = b.project(630.0, 0.0, 3);
    assert_eq!(last.domain, 0);
    assert!((last.s - total).abs() < 1e-6);
}

#[test]
fn invalid_input_is_rejected_and_leaves_the_baseline_untouched() {
    let params = Params::default();
    let good = sketch_from_xy(&[(0.0, 0.0), (5.0, 0.0), (10.0, 1.0)], true);
    let (fitted, _) = fit(&params, &good, None);
    let check = |sketch: &Sketch, heading: Option<f64>, p: &Params, expect: Status| {
        let mut b = fitted.clone();
        assert_eq!(fit_baseline(&mut b, p, sketch, heading), expect);
        assert!(*b == *fitted, "baseline modified on {expect:?}");
    };
    let mut s = good;
    s.count = 0;
    check(&s, None, &params, Status::ErrEmptySketch);
    s.count = 65;
    check(&s, None, &params, Status::ErrTooManyWaypoints);
    s.count = u32::MAX;
    check(&s, None, &params, Status::ErrTooManyWaypoints);
    let mut s = good;
    s.has_timestamps = 2;
    check(&s, None, &params, Status::ErrInvalidArgument);
    let mut s = good;
    s.points[1].x = f64::NAN;
    check(&s, None, &params, Status::ErrNonFinite);
    let mut s = good;
    s.points[2].y = f64::INFINITY;
    check(&s, None, &params, Status::ErrNonFinite);
    let mut s = good;
    s.points[1].t = s.points[0].t;
    check(&s, None, &params, Status::ErrUnsortedTimestamps);
    s.has_timestamps = 0; // timestamps of a path are ignored
    let mut b = fitted.clone();
    assert_eq!(fit_baseline(&mut b, &params, &s, None), Status::Ok);
    let mut s = good;
    s.points[2].t = f64::NAN;
    check(&s, None, &params, Status::ErrNonFinite);
    check(&good, Some(f64::NAN), &params, Status::ErrNonFinite);
    let mut p = params;
    p.baseline.dist_max = -1.0;
    check(&good, None, &p, Status::ErrInvalidParams);
    let mut p = params;
    p.baseline.c_reg = f64::NAN;
    check(&good, None, &p, Status::ErrNonFinite);
    let mut p = params;
    p.baseline.projection_iterations = 0;
    check(&good, None, &p, Status::ErrInvalidParams);
}

#[test]
fn fit_is_deterministic_bit_for_bit() {
    let mut rng = Lcg(5);
    let sk = random_sketch(&mut rng, 64, (0.5, 3.0), 0.3);
    let (a, _) = fit(&Params::default(), &sk, Some(0.3));
    let (b, _) = fit(&Params::default(), &sk, Some(0.3));
    assert!(*a == *b);
    let w = Waypoint {
        x: 1.0,
        y: 2.0,
        t: 0.0,
    };
    assert!(Sketch::from_points(&[w; 65], false).is_none());
}
