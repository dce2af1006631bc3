#![allow(clippy::needless_range_loop)]
//! Spline-space projection (supplement Alg. 1) against a brute-force
//! reference: dense sampling refined by golden-section search on the
//! closed-form curve, arc length by Simpson's rule.

mod common;
use common::*;
use lab2car::{fit_baseline, DomainFlag, Params, Status};
use proptest::prelude::*;

#[test]
fn projection_matches_golden_section_reference() {
    let params = Params::default();
    let iters = params.baseline.projection_iterations;
    let mut rng = Lcg(2024);
    let (mut compared, mut skipped) = (0usize, 0usize);
    let (mut worst_s, mut worst_n): (f64, f64) = (0.0, 0.0);
    for case in 0..30 {
        let k = 8 + case % 40;
        let turn = [0.05, 0.2, 0.45][case % 3];
        let sk = random_sketch(&mut rng, k, (0.5, 4.0), turn);
        let mut b = new_baseline();
        assert!(fit_baseline(&mut b, &params, &sk, None).is_success());
        let r = RefCurve::from_baseline(&b);
        for _ in 0..40 {
            // A point within 10 m of a random point of the baseline.
            let p0 = rng.range(r.p_min, r.p_max);
            let (x0, y0) = r.eval(p0, 0);
            let ang = rng.range(-3.2, 3.2);
            let rad = rng.range(0.0, 10.0);
            let (qx, qy) = (x0 + rad * ang.cos(), y0 + rad * ang.sin());
            let minima = r.local_minima(qx, qy);
            let best = minima[0];
            // Only where the closest point is unambiguous (second-best local
            // minimum at least 1 cm farther) and interior.
            let ambiguous = minima.len() > 1 && minima[1].1 - best.1 < 0.01;
            let at_end = best.0 <= r.p_min + 1e-9 || best.0 >= r.p_max - 1e-9;
            if ambiguous || at_end {
                skipped += 1;
                continue;
            }
            let got = b.project(qx, qy, iters);
            let s_ref = r.arc_length(best.0);
            let n_ref = r.lateral(best.0, qx, qy);
            let ds = (got.s - s_ref).abs();
            let dn = (got.n - n_ref).abs();
            worst_s = worst_s.max(ds);
            worst_n = worst_n.max(dn);
            assert!(
                ds <= 1e-6 && dn <= 1e-6,
                "case {case}: q=({qx},{qy}) got s={} n={} ref s={s_ref} n={n_ref}",
                got.s,
                got.n
            );
            assert_eq!(got.domain, DomainFlag::Inside as u32);
            compared += 1;
        }
    }
    println!(
        "compared {compared}, skipped {skipped}; worst |ds| {worst_s:e} m, |dn| {worst_n:e} m"
    );
    assert!(compared > 900);
}

#[test]
fn points_beyond_the_ends_are_clamped_and_flagged() {
    let xy: Vec<(f64, f64)> = (0..10).map(|k| (2.0 * k as f64, 0.0)).collect();
    let mut b = new_baseline();
    assert_eq!(
        fit_baseline(
            &mut b,
            &Params::default(),
            &sketch_from_xy(&xy, false),
            Some(0.0)
        ),
        Status::Ok
    );
    let ext = Params::default().baseline.extension_behind;
    // The domain starts `ext` behind the first waypoint and ends at or after
    // the last one (x = 18).
    let before = b.project(-ext - 5.0, 1.0, 3);
    assert_eq!(before.domain, DomainFlag::BeforeStart as u32);
    assert_eq!(before.p, b.p_min);
    assert!(before.s.abs() < 1e-12);
    let end_x = b.point_at_p(b.p_max).x;
    let after = b.project(end_x + 7.0, -2.0, 3);
    assert_eq!(after.domain, DomainFlag::AfterEnd as u32);
    assert_eq!(after.p, b.p_max);
    assert!((after.s - b.length).abs() < 1e-12);
    assert!((after.n + 2.0).abs() < 1e-9);
    let inside = b.project(5.0, 3.0, 3);
    assert_eq!(inside.domain, DomainFlag::Inside as u32);
    assert!((inside.s - (5.0 + ext)).abs() < 1e-9 && (inside.n - 3.0).abs() < 1e-9);
}

#[test]
fn equidistant_points_resolve_to_the_lowest_progress_deterministically() {
    // The centre of a half circle is equidistant from every baseline point
    // on it; the answer must be the same on every call and be the first
    // best sample (ties resolve to the lowest progress).
    let r = 10.0;
    let xy: Vec<(f64, f64)> = (0..40)
        .map(|k| {
            let a = std::f64::consts::PI * k as f64 / 39.0;
            (r * a.sin(), r - r * a.cos())
        })
        .collect();
    let mut b = new_baseline();
    fit_baseline(
        &mut b,
        &Params::default(),
        &sketch_from_xy(&xy, false),
        Some(0.0),
    );
    let first = b.project(0.0, r, 3);
    for _ in 0..5 {
        assert_eq!(b.project(0.0, r, 3), first);
    }
    // Brute force over the samples: the library's chunked argmin equals it.
    let mut rng = Lcg(77);
    for _ in 0..2000 {
        let (qx, qy) = (rng.range(-15.0, 25.0), rng.range(-10.0, 30.0));
        let mut best = (f64::INFINITY, 0usize);
        for k in 0..b.n_samples as usize {
            let d = (qx - b.sample_x[k]).powi(2) + (qy - b.sample_y[k]).powi(2);
            if d < best.0 {
                best = (d, k);
            }
        }
        assert_eq!(b.nearest_sample(qx, qy), best.1);
    }
}

#[test]
fn to_cartesian_inverts_projection() {
    let mut rng = Lcg(8);
    let sk = random_sketch(&mut rng, 30, (1.0, 3.0), 0.3);
    let mut b = new_baseline();
    fit_baseline(&mut b, &Params::default(), &sk, None);
    for j in 1..50 {
        let s = b.length * j as f64 / 50.0;
        let n = rng.range(-2.0, 2.0);
        let (x, y) = b.to_cartesian(s, n);
        let f = b.project(x, y, 3);
        // Near a tight curve's centre the closest point may jump: only
        // check where |n| is well inside the radius of curvature.
        let kappa = b.point_at_s(s).unwrap().curvature;
        if kappa.abs() * n.abs() < 0.5 {
            assert!(
                (f.s - s).abs() < 1e-7 && (f.n - n).abs() < 1e-7,
                "s={s} n={n}: {f:?}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, .. ProptestConfig::default() })]
    /// project(eval(p)) returns p within 1e-9 everywhere on the valid domain.
    #[test]
    fn project_of_eval_returns_p(seed in 0u64..1_000_000, fracs in proptest::collection::vec(0.0f64..=1.0, 20)) {
        let mut rng = Lcg(seed);
        let k = 3 + (seed % 60) as usize;
        let sk = random_sketch(&mut rng, k, (0.3, 5.0), 0.35);
        let mut b = new_baseline();
        prop_assert!(fit_baseline(&mut b, &Params::default(), &sk, None).is_success());
        for f in fracs {
            let p = b.p_min + f * (b.p_max - b.p_min);
            let (x, y) = b.position(p);
            let q = b.project(x, y, 3);
            // A self-crossing sketch can pass through the same point twice.
            let other = b.position(q.p);
            prop_assert!((other.0 - x).hypot(other.1 - y) < 1e-9);
            if (q.p - p).abs() > 1e-9 {
                // Same point at another progress: a genuine self-intersection.
                prop_assert!((q.p - p).abs() > 0.5, "p={} got {}", p, q.p);
            }
            prop_assert!(q.n.abs() < 1e-9);
        }
    }
}

/// A warm start from a point beyond the end of the baseline (its result
/// clamped to the end) must not carry the next point inside: on a straight
/// baseline along x, a point still beyond the end projects onto the end,
/// by hand, and the warm-started projection agrees with the cold one.
#[test]
fn warm_start_from_beyond_the_end_stays_at_the_end() {
    let xy: Vec<(f64, f64)> = (0..6).map(|i| (2.0 * i as f64, 0.0)).collect();
    let b = fitted_path(&xy, 0.0);
    let end = b.point_at_p(b.p_max);
    let far = (end.x + 8.0, 0.9);
    let first = b.project(far.0, far.1, 3);
    assert_eq!(first.domain, DomainFlag::AfterEnd as u32);
    for dx in [0.5, 2.0, 4.5, 7.0] {
        let q = (far.0 - dx, 0.9);
        let warm = b.project_near(q.0, q.1, (far.0, far.1, first.p), 3);
        let cold = b.project(q.0, q.1, 3);
        assert_eq!(warm.domain, DomainFlag::AfterEnd as u32, "dx {dx}");
        assert!(
            (warm.s - end.s).abs() < 1e-9,
            "dx {dx}: s {} vs {}",
            warm.s,
            end.s
        );
        assert!((warm.s - cold.s).abs() < 1e-9 && (warm.n - cold.n).abs() < 1e-9);
    }
}
