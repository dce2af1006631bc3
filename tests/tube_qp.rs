//! Tube QP (src/tube_qp.rs): accuracy against clarabel on random
//! tube-shaped instances, hand-derived cases, warm starts, the iteration
//! limit, determinism, and robustness to arbitrary inputs.
// Index loops mirror the per-knot formulas (as in the library).
#![allow(clippy::needless_range_loop)]

mod tube_support;

use lab2car::config::{L2C_MAX_ABS_COORDINATE, L2C_MAX_TUBE_KNOTS};
use lab2car::tube_qp::{
    default_max_iterations, solve_tube, BoundSide, TubeProblem, TubeSolution, TubeStatus,
    L2C_TUBE_MAX_WEIGHT, L2C_TUBE_MIN_WEIGHT,
};
use proptest::prelude::*;
use tube_support::*;

const CAP: usize = L2C_MAX_TUBE_KNOTS;

fn solve(p: &TubeProblem, side: BoundSide, warm: Option<&[u8; CAP]>, cap: u32) -> TubeSolution {
    let mut out = TubeSolution::zeroed();
    let st = solve_tube(p, side, warm, cap, &mut out);
    assert_eq!(st, out.status);
    out
}

fn bounded_count(p: &TubeProblem) -> usize {
    (0..p.n as usize)
        .filter(|&j| p.bound[j].is_finite())
        .count()
}

/// Independent KKT check of a returned solution, as a length (gradient
/// residuals divided by the Hessian diagonal), like `kkt_residual`.
fn kkt_length(p: &TubeProblem, side: BoundSide, sol: &TubeSolution) -> f64 {
    let n = p.n as usize;
    let x = &sol.gamma[..n];
    let grad = gradient(p, x);
    let s = match side {
        BoundSide::Upper => 1.0,
        BoundSide::Lower => -1.0,
    };
    let mut r = violation(p, side, x).max(0.0);
    for j in 0..n {
        let h = p.weight[j] + p.smoothing * ((j > 0) as usize + (j + 1 < n) as usize) as f64;
        if sol.active[j] != 0 {
            assert_eq!(x[j], p.bound[j], "active knot {j} not at its bound");
            // mu = -(grad of the upper problem in s*gamma) = -s * grad.
            let mu = -s * grad[j];
            assert!((mu - sol.multiplier[j]).abs() <= 1e-9 * (1.0 + mu.abs()));
            r = r.max(-mu / h);
        } else {
            assert_eq!(sol.multiplier[j], 0.0);
            r = r.max(grad[j].abs() / h);
        }
    }
    r
}

#[test]
fn matches_clarabel_on_random_tube_instances() {
    let mut rng = Lcg(0x7ab3_c0de);
    let instances = 2000;
    let (mut with_active, mut active_knots, mut knots) = (0usize, 0usize, 0usize);
    let (mut worst_obj, mut worst_obj_signed, mut worst_viol, mut worst_dx) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut worst_kkt, mut worst_ref_viol) = (0.0f64, 0.0f64);
    let (mut iters_sum, mut iters_max, mut clarabel_iters) = (0u64, 0u32, 0u64);
    for k in 0..instances {
        let side = if k % 4 == 3 {
            BoundSide::Lower
        } else {
            BoundSide::Upper
        };
        let shape = random_shape(&mut rng, side);
        let p = tube_instance(&mut rng, shape);
        let n = shape.n;
        let sol = solve(&p, side, None, 0);
        assert_eq!(sol.status, TubeStatus::Solved, "instance {k}: {shape:?}");
        let nb = bounded_count(&p) as u32;
        assert!(
            sol.iterations <= 2 * nb + 1,
            "instance {k}: {} iterations, {nb} bounded knots",
            sol.iterations
        );
        iters_sum += sol.iterations as u64;
        iters_max = iters_max.max(sol.iterations);
        let kkt = kkt_length(&p, side, &sol);
        assert!(kkt <= 1e-12 * 8.0, "instance {k}: KKT {kkt}");
        assert!(
            sol.kkt_residual <= 1e-11,
            "instance {k}: {}",
            sol.kkt_residual
        );
        worst_kkt = worst_kkt.max(sol.kkt_residual).max(kkt);

        let reference = clarabel_solve(&p, side);
        assert_eq!(
            reference.status,
            clarabel::solver::SolverStatus::Solved,
            "instance {k}"
        );
        clarabel_iters += reference.iterations as u64;
        let f = objective(&p, &sol.gamma[..n]);
        assert!((f - sol.objective).abs() <= 1e-12 * f.abs().max(1.0));
        let f_ref = objective(&p, &reference.x);
        let rel = (f - f_ref).abs() / f_ref.abs().max(1.0);
        worst_obj = worst_obj.max(rel);
        worst_obj_signed = worst_obj_signed.max((f - f_ref) / f_ref.abs().max(1.0));
        assert!(rel <= 1e-6, "instance {k}: f = {f}, clarabel {f_ref}");
        let viol = violation(&p, side, &sol.gamma[..n]);
        worst_viol = worst_viol.max(viol);
        assert!(viol <= 1e-7, "instance {k}: violation {viol}");
        worst_ref_viol = worst_ref_viol.max(violation(&p, side, &reference.x));
        let dx = (0..n)
            .map(|j| (sol.gamma[j] - reference.x[j]).abs())
            .fold(0.0, f64::max);
        worst_dx = worst_dx.max(dx);
        if dx > 1e-5 {
            let g = gradient(&p, &reference.x);
            let sref = clarabel_solve(&p, side);
            println!("instance {k}: {shape:?}\n ours {:?}\n ref {:?}\n ref grad {:?}\n active {:?} ref iters {}", &sol.gamma[..n], &reference.x, g, &sol.active[..n], sref.iterations);
        }
        assert!(dx <= 1e-5, "instance {k}: |gamma - x_ref| = {dx}");

        with_active += (sol.active_count > 0) as usize;
        active_knots += sol.active_count as usize;
        knots += n;
    }
    let frac = with_active as f64 / instances as f64;
    println!(
        "tube QP vs clarabel: {instances} instances, {:.1}% with active bounds ({:.1}% of knots active)",
        100.0 * frac,
        100.0 * active_knots as f64 / knots as f64
    );
    println!(
        "worst: objective rel. error {worst_obj:.2e} (ours - clarabel, signed max {worst_obj_signed:.2e}), \
         violation {worst_viol:.2e} (clarabel's {worst_ref_viol:.2e}), |gamma - x_ref|_inf {worst_dx:.2e}, KKT {worst_kkt:.2e}"
    );
    println!(
        "iterations: ours mean {:.2} max {iters_max}; clarabel mean {:.1}",
        iters_sum as f64 / instances as f64,
        clarabel_iters as f64 / instances as f64
    );
    assert!(
        frac >= 0.3,
        "only {:.1}% of instances have active bounds",
        100.0 * frac
    );
}

#[test]
fn unconstrained_closed_forms() {
    // lambda = 0: gamma = g exactly, whatever the weights.
    let mut rng = Lcg(3);
    let mut p = TubeProblem::new(57, BoundSide::Upper);
    for j in 0..57 {
        p.weight[j] = rng.range(0.1, 10.0);
        p.target[j] = rng.range(-3.0, 4.0);
        p.bound[j] = if j % 3 == 0 { f64::INFINITY } else { 4.5 };
    }
    let sol = solve(&p, BoundSide::Upper, None, 0);
    assert_eq!(sol.status, TubeStatus::Solved);
    assert_eq!(sol.iterations, 1);
    assert_eq!(sol.active_count, 0);
    assert_eq!(&sol.gamma[..57], &p.target[..57]);
    assert_eq!(sol.objective, 0.0);
    assert_eq!(sol.kkt_residual, 0.0);
    // lambda > 0, equal weights, constant target: gamma = g exactly.
    for lam in [0.5, 10.0, 1e6, 1e12] {
        let mut p = TubeProblem::new(128, BoundSide::Upper);
        p.smoothing = lam;
        p.weight = [2.5; CAP];
        p.target = [3.7; CAP];
        p.bound[40] = 3.7; // a bound exactly at the target: not active
        p.bound[41] = 5.0;
        let sol = solve(&p, BoundSide::Upper, None, 0);
        assert_eq!(sol.status, TubeStatus::Solved);
        assert!(sol.gamma[..128].iter().all(|&x| x == 3.7), "lambda {lam}");
        assert_eq!(sol.objective, 0.0);
    }
}

#[test]
fn single_active_bound_without_smoothing() {
    // lambda = 0 decouples the knots: gamma = min(g, u), mu = w (g - u).
    let mut p = TubeProblem::new(9, BoundSide::Upper);
    p.target = [4.0; CAP];
    p.weight[4] = 3.0;
    p.bound[4] = 1.25;
    let sol = solve(&p, BoundSide::Upper, None, 0);
    assert_eq!(sol.status, TubeStatus::Solved);
    let mut expect = [4.0; 9];
    expect[4] = 1.25;
    assert_eq!(&sol.gamma[..9], &expect);
    assert_eq!(sol.active_count, 1);
    assert_eq!(sol.active[4], 1);
    assert_eq!(sol.multiplier[4], 3.0 * 2.75);
    assert_eq!(sol.objective, 0.5 * 3.0 * 2.75 * 2.75);
    assert_eq!(sol.iterations, 2);
}

#[test]
fn three_knots_by_hand() {
    // w = 1, lambda = 1, g = 4, u = (inf, 1, inf). Knot 1 at 1; knots 0, 2:
    // (w + lambda) gamma_0 - lambda * 1 = w * 4 -> gamma_0 = 5/2.
    // mu_1 = (4 - 1) + (5/2 - 1) + (5/2 - 1) = 6 >= 0.
    // f = 1/2 (1.5^2 + 3^2 + 1.5^2) + 1/2 (1.5^2 + 1.5^2) = 6.75 + 2.25 = 9.
    let mut p = TubeProblem::new(3, BoundSide::Upper);
    p.smoothing = 1.0;
    p.target = [4.0; CAP];
    p.bound[1] = 1.0;
    let sol = solve(&p, BoundSide::Upper, None, 0);
    assert_eq!(sol.status, TubeStatus::Solved);
    assert_eq!(&sol.gamma[..3], &[2.5, 1.0, 2.5]);
    assert_eq!(sol.multiplier[1], 6.0);
    assert_eq!(sol.objective, 9.0);
    assert_eq!(sol.iterations, 2);

    // Unequal weights, two bounds, one of them not active: w = (1, 2, 1),
    // lambda = 2, g = (4, 4, 0), u = (1, inf, 3). Fix knot 0 at 1; the free
    // rows (w_1 + 2 lambda) x_1 - lambda x_2 = w_1 g_1 + lambda * 1 and
    // -lambda x_1 + (w_2 + lambda) x_2 = w_2 g_2 read 6 x_1 - 2 x_2 = 10,
    // -2 x_1 + 3 x_2 = 0: x_1 = 15/7, x_2 = 10/7 <= 3.
    // mu_0 = 1 (4 - 1) + 2 (15/7 - 1) = 37/7 >= 0.
    let mut p = TubeProblem::new(3, BoundSide::Upper);
    p.smoothing = 2.0;
    p.weight[1] = 2.0;
    p.target[0] = 4.0;
    p.target[1] = 4.0;
    p.bound[0] = 1.0;
    p.bound[2] = 3.0;
    let sol = solve(&p, BoundSide::Upper, None, 0);
    assert_eq!(sol.status, TubeStatus::Solved);
    let expect = [1.0, 15.0 / 7.0, 10.0 / 7.0];
    for j in 0..3 {
        assert!(
            (sol.gamma[j] - expect[j]).abs() <= 4e-16 * 4.0,
            "{j}: {}",
            sol.gamma[j]
        );
    }
    assert_eq!(&sol.active[..3], &[1, 0, 0]);
    assert!((sol.multiplier[0] - 37.0 / 7.0).abs() < 1e-14);
}

#[test]
fn fixing_violators_alone_is_not_optimal() {
    // n = 2, w = 1, lambda = 2, g = (10, 10), u = (5, 0): the unconstrained
    // minimiser (10, 10) violates both bounds; holding both gives
    // mu_0 = (10 - 5) + 2 (0 - 5) = -5 < 0, so knot 0 is released:
    // 3 gamma_0 = 10 + 2 * 0, gamma = (10/3, 0), mu_1 = 10 + 2 * 10/3 = 50/3.
    let mut p = TubeProblem::new(2, BoundSide::Upper);
    p.smoothing = 2.0;
    p.target = [10.0; CAP];
    p.bound[0] = 5.0;
    p.bound[1] = 0.0;
    let sol = solve(&p, BoundSide::Upper, None, 0);
    assert_eq!(sol.status, TubeStatus::Solved);
    assert_eq!(sol.iterations, 3);
    assert!((sol.gamma[0] - 10.0 / 3.0).abs() < 1e-15);
    assert_eq!(sol.gamma[1], 0.0);
    assert_eq!(&sol.active[..2], &[0, 1]);
    assert!((sol.multiplier[1] - 50.0 / 3.0).abs() < 1e-14);
    // With a cap of 2 the iterate (5, 0) is returned: feasible, not optimal.
    let lim = solve(&p, BoundSide::Upper, None, 2);
    assert_eq!(lim.status, TubeStatus::IterationLimit);
    assert_eq!(&lim.gamma[..2], &[5.0, 0.0]);
    assert!(lim.objective > sol.objective);
    assert!(lim.kkt_residual > 0.1);
}

#[test]
fn lower_side_mirrors_upper_side_bit_for_bit() {
    let mut rng = Lcg(77);
    for _ in 0..200 {
        let shape = random_shape(&mut rng, BoundSide::Upper);
        let p = tube_instance(&mut rng, shape);
        let mut m = p;
        for j in 0..CAP {
            m.target[j] = -p.target[j];
            m.bound[j] = -p.bound[j];
        }
        let up = solve(&p, BoundSide::Upper, None, 0);
        let lo = solve(&m, BoundSide::Lower, None, 0);
        assert_eq!(lo.status, TubeStatus::Solved);
        for j in 0..shape.n {
            assert_eq!((-up.gamma[j]).to_bits(), lo.gamma[j].to_bits());
            assert_eq!(up.multiplier[j].to_bits(), lo.multiplier[j].to_bits());
        }
        assert_eq!(up.active, lo.active);
        assert_eq!(up.iterations, lo.iterations);
        assert_eq!(up.objective.to_bits(), lo.objective.to_bits());
    }
}

#[test]
fn warm_starts_give_the_cold_solution() {
    let mut rng = Lcg(2024);
    let (mut same_bits, mut total) = (0usize, 0usize);
    let mut worst = 0.0f64;
    // Iteration totals: cold, correct set, all bounded knots, random, the
    // complement of the optimal set, the previous time step's set.
    let mut iters = [0u64; 6];
    let cases = 500;
    for k in 0..cases {
        let side = if k % 2 == 0 {
            BoundSide::Upper
        } else {
            BoundSide::Lower
        };
        let shape = random_shape(&mut rng, side);
        let p = tube_instance(&mut rng, shape);
        let n = shape.n;
        let cold = solve(&p, side, None, 0);
        assert_eq!(cold.status, TubeStatus::Solved);
        iters[0] += cold.iterations as u64;
        // Previous time step: the obstacles 0.2 m further out, solved first.
        let mut prev_p = p;
        for j in 0..n {
            prev_p.bound[j] = match side {
                BoundSide::Upper => p.bound[j] + 0.2,
                BoundSide::Lower => p.bound[j] - 0.2,
            };
        }
        let prev = solve(&prev_p, side, None, 0);
        let mut all = [0u8; CAP];
        let mut random = [0u8; CAP];
        let mut complement = [0u8; CAP];
        for j in 0..CAP {
            all[j] = 1;
            random[j] = (rng.uniform() < 0.5) as u8;
            complement[j] = (cold.active[j] == 0) as u8;
        }
        let warm_sets = [&cold.active, &all, &random, &complement, &prev.active];
        for (i, ws) in warm_sets.into_iter().enumerate() {
            let warm = solve(&p, side, Some(ws), 0);
            assert_eq!(warm.status, TubeStatus::Solved);
            iters[i + 1] += warm.iterations as u64;
            if i == 0 {
                assert_eq!(warm.iterations, 1, "a correct working set needs one solve");
            }
            total += 1;
            if (0..CAP).all(|j| warm.gamma[j].to_bits() == cold.gamma[j].to_bits()) {
                same_bits += 1;
            }
            for j in 0..n {
                let d = (warm.gamma[j] - cold.gamma[j]).abs();
                worst = worst.max(d);
                assert!(d <= 1e-12, "case {k}, warm set {i}, knot {j}: {d}");
            }
        }
    }
    let mean = |i: usize| iters[i] as f64 / cases as f64;
    println!(
        "warm starts: {same_bits}/{total} bit-identical to cold, worst difference {worst:.1e}; \
         mean iterations cold {:.2}, correct set {:.2}, all bounded {:.2}, random {:.2}, \
         complement {:.2}, previous step {:.2}",
        mean(0),
        mean(1),
        mean(2),
        mean(3),
        mean(4),
        mean(5)
    );
}

#[test]
fn iteration_limit_returns_a_feasible_point_and_can_resume() {
    let mut rng = Lcg(99);
    let mut checked = 0;
    for _ in 0..300 {
        let side = if rng.chance(0.5) {
            BoundSide::Upper
        } else {
            BoundSide::Lower
        };
        let shape = random_shape(&mut rng, side);
        let p = tube_instance(&mut rng, shape);
        let n = shape.n;
        let full = solve(&p, side, None, 0);
        for cap in 1..full.iterations {
            let lim = solve(&p, side, None, cap);
            assert_eq!(lim.status, TubeStatus::IterationLimit);
            assert_eq!(lim.iterations, cap);
            assert!(violation(&p, side, &lim.gamma[..n]) <= 0.0);
            assert!(lim.objective >= full.objective - 1e-12 * full.objective.max(1.0));
            assert!((objective(&p, &lim.gamma[..n]) - lim.objective).abs() <= 1e-9);
            for j in 0..n {
                if lim.active[j] != 0 {
                    assert_eq!(lim.gamma[j], p.bound[j]);
                }
            }
            // Resuming from the returned working set finishes the job.
            let resumed = solve(&p, side, Some(&lim.active), 0);
            assert_eq!(resumed.status, TubeStatus::Solved);
            assert!(resumed.iterations <= full.iterations - cap + 1);
            for j in 0..n {
                assert!((resumed.gamma[j] - full.gamma[j]).abs() <= 1e-12);
            }
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} capped solves");
}

#[test]
fn deterministic_bits() {
    let mut rng = Lcg(5);
    for _ in 0..100 {
        let shape = random_shape(&mut rng, BoundSide::Upper);
        let p = tube_instance(&mut rng, shape);
        let mut warm = [0u8; CAP];
        for w in warm.iter_mut() {
            *w = (rng.uniform() < 0.3) as u8;
        }
        for ws in [None, Some(&warm)] {
            let a = solve(&p, BoundSide::Upper, ws, 0);
            let b = solve(&p, BoundSide::Upper, ws, 0);
            let bits = |s: &TubeSolution| {
                let mut v: Vec<u64> = s.gamma.iter().map(|x| x.to_bits()).collect();
                v.extend(s.multiplier.iter().map(|x| x.to_bits()));
                v.extend(s.active.iter().map(|&x| x as u64));
                v.extend([
                    s.objective.to_bits(),
                    s.kkt_residual.to_bits(),
                    s.iterations as u64,
                    s.active_count as u64,
                ]);
                v
            };
            assert_eq!(bits(&a), bits(&b));
        }
    }
}

#[test]
fn invalid_inputs_are_rejected_and_leave_gamma_untouched() {
    let mut base = TubeProblem::new(10, BoundSide::Upper);
    base.smoothing = 1.0;
    base.target = [4.0; CAP];
    base.bound[3] = 1.0;
    type Edit = fn(&mut TubeProblem);
    let edits: [(&str, Edit); 14] = [
        ("n = 0", |p| p.n = 0),
        ("n > capacity", |p| p.n = CAP as u32 + 1),
        ("w = 0", |p| p.weight[2] = 0.0),
        ("w < 0", |p| p.weight[2] = -1.0),
        ("w NaN", |p| p.weight[2] = f64::NAN),
        ("w inf", |p| p.weight[9] = f64::INFINITY),
        ("w too small", |p| p.weight[9] = 1e-200),
        ("g inf", |p| p.target[0] = f64::NEG_INFINITY),
        ("g NaN", |p| p.target[5] = f64::NAN),
        ("g out of range", |p| p.target[5] = 1e9),
        ("lambda < 0", |p| p.smoothing = -1e-300),
        ("lambda NaN", |p| p.smoothing = f64::NAN),
        ("u NaN", |p| p.bound[7] = f64::NAN),
        ("u = -inf", |p| p.bound[7] = f64::NEG_INFINITY),
    ];
    for (name, edit) in edits {
        let mut p = base;
        edit(&mut p);
        let mut out = TubeSolution::zeroed();
        out.gamma = [7.0; CAP];
        let st = solve_tube(&p, BoundSide::Upper, None, 0, &mut out);
        assert_eq!(st, TubeStatus::InvalidInput, "{name}");
        assert_eq!(out.status, TubeStatus::InvalidInput);
        assert_eq!(out.gamma, [7.0; CAP], "{name}");
        assert!(out.objective.is_nan());
    }
    // Lower side: l = +inf excludes everything; l = -inf is "no bound".
    let mut p = TubeProblem::new(4, BoundSide::Lower);
    p.bound[1] = f64::INFINITY;
    let mut out = TubeSolution::zeroed();
    assert_eq!(
        solve_tube(&p, BoundSide::Lower, None, 0, &mut out),
        TubeStatus::InvalidInput
    );
    // The ignored tail (index >= n) may hold anything.
    let mut p = base;
    p.n = 4;
    p.weight[4..].fill(f64::NAN);
    p.bound[4..].fill(f64::NAN);
    assert_eq!(
        solve_tube(&p, BoundSide::Upper, None, 0, &mut out),
        TubeStatus::Solved
    );
    // Huge finite bounds are "no bound" (never active).
    let mut p = base;
    p.bound = [f64::MAX; CAP];
    assert_eq!(
        solve_tube(&p, BoundSide::Upper, Some(&[1; CAP]), 0, &mut out),
        TubeStatus::Solved
    );
    assert_eq!(out.active_count, 0);
    assert!(out.gamma[..10].iter().all(|&x| x == 4.0));
}

fn my_valid(p: &TubeProblem, side: BoundSide) -> bool {
    let n = p.n as usize;
    let s = match side {
        BoundSide::Upper => 1.0,
        BoundSide::Lower => -1.0,
    };
    (1..=CAP).contains(&n)
        && (0.0..=L2C_TUBE_MAX_WEIGHT).contains(&p.smoothing)
        && (0..n).all(|j| {
            (L2C_TUBE_MIN_WEIGHT..=L2C_TUBE_MAX_WEIGHT).contains(&p.weight[j])
                && p.target[j].abs() <= L2C_MAX_ABS_COORDINATE
                && s * p.bound[j] >= -L2C_MAX_ABS_COORDINATE
        })
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<u64>().prop_map(f64::from_bits),
        2 => -5.0f64..5.0,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(1.0),
    ]
}

fn check_any(p: &TubeProblem, side: BoundSide, warm: &[u8; CAP], cap: u32) {
    let mut out = TubeSolution::zeroed();
    let st = solve_tube(p, side, Some(warm), cap, &mut out);
    assert_eq!(st, out.status);
    if !my_valid(p, side) {
        assert_eq!(st, TubeStatus::InvalidInput);
        return;
    }
    let n = p.n as usize;
    if cap == 0 || cap >= default_max_iterations(p.n) {
        assert_eq!(st, TubeStatus::Solved);
    } else {
        assert!(st == TubeStatus::Solved || st == TubeStatus::IterationLimit);
    }
    assert!(out.gamma[..n].iter().all(|x| x.is_finite()));
    assert!(out.objective.is_finite() && out.kkt_residual.is_finite());
    assert!(violation(p, side, &out.gamma[..n]) <= 0.0);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bit_patterns_never_panic(
        n in prop_oneof![4 => 0u32..=130, 1 => any::<u32>()],
        lam in any_f64(),
        w in proptest::collection::vec(prop_oneof![3 => Just(1.0), 1 => any_f64()], CAP),
        g in proptest::collection::vec(prop_oneof![3 => -4.0f64..4.0, 1 => any_f64()], CAP),
        u in proptest::collection::vec(prop_oneof![3 => Just(f64::INFINITY), 2 => -4.0f64..4.0, 1 => any_f64()], CAP),
        warm in proptest::collection::vec(any::<u8>(), CAP),
        cap in prop_oneof![0u32..4, any::<u32>()],
        lower in any::<bool>(),
    ) {
        let side = if lower { BoundSide::Lower } else { BoundSide::Upper };
        let mut p = TubeProblem::new(n, side);
        p.smoothing = lam;
        p.weight.copy_from_slice(&w);
        p.target.copy_from_slice(&g);
        p.bound.copy_from_slice(&u);
        let warm: [u8; CAP] = warm.try_into().unwrap();
        check_any(&p, side, &warm, cap);
    }

    /// Valid but extreme inputs: weights and smoothing over 200 decades,
    /// coordinates up to the range limit. Solved, feasible, and KKT-accurate
    /// relative to the data's magnitude.
    #[test]
    fn extreme_valid_inputs_are_solved(
        n in 1u32..=CAP as u32,
        lam_exp in -120.0f64..100.0,
        w_exp in proptest::collection::vec(-100.0f64..100.0, CAP),
        g in proptest::collection::vec(-1e8f64..1e8, CAP),
        u in proptest::collection::vec(prop_oneof![1 => Just(f64::INFINITY), 1 => -1e8f64..1e8, 1 => Just(f64::MAX)], CAP),
        warm in proptest::collection::vec(0u8..2, CAP),
    ) {
        let mut p = TubeProblem::new(n, BoundSide::Upper);
        p.smoothing = if lam_exp < -100.0 { 0.0 } else { 10f64.powf(lam_exp) };
        for j in 0..CAP {
            p.weight[j] = 10f64.powf(w_exp[j]);
            p.target[j] = g[j];
            p.bound[j] = u[j];
        }
        let warm: [u8; CAP] = warm.try_into().unwrap();
        check_any(&p, BoundSide::Upper, &warm, 0);
        let mut out = TubeSolution::zeroed();
        solve_tube(&p, BoundSide::Upper, Some(&warm), 0, &mut out);
        // KKT residual as a length, relative to the data's 1e8 scale.
        prop_assert!(out.kkt_residual <= 1e-6 * 1e8, "kkt {}", out.kkt_residual);
    }
}

#[test]
fn release_cascades_stay_within_the_proven_bound() {
    // A ridge-shaped bound under a higher target: fixing the violators of
    // the unconstrained minimiser holds every knot; with strong smoothing
    // the releases then spread from the crest one knot or so per solve.
    let mut worst = 0;
    for lam in [1.0, 50.0, 1e4] {
        for slope in [0.01, 0.05, 0.2] {
            let mut p = TubeProblem::new(128, BoundSide::Upper);
            p.smoothing = lam;
            p.target = [4.0; CAP];
            for j in 0..CAP {
                p.bound[j] = 3.9 - slope * (j as f64 - 63.5).abs();
            }
            let sol = solve(&p, BoundSide::Upper, None, 0);
            assert_eq!(sol.status, TubeStatus::Solved);
            assert!(sol.iterations <= 2 * 128 + 1);
            assert!(kkt_length(&p, BoundSide::Upper, &sol) <= 1e-12);
            // (lambda = 1, slope 0.2 is degenerate: the crest knots have
            // mu = 0.2 - lambda * slope = 0 exactly. Clarabel's interior
            // point converges there like the square root of its gap, to
            // ~2e-5; its objective agrees and is never below ours.)
            let reference = clarabel_solve(&p, BoundSide::Upper);
            let dx = (0..128)
                .map(|j| (sol.gamma[j] - reference.x[j]).abs())
                .fold(0.0, f64::max);
            assert!(dx <= 1e-4, "lambda {lam}, slope {slope}: {dx}");
            let f_ref = objective(&p, &reference.x);
            assert!((sol.objective - f_ref).abs() <= 1e-9 * f_ref.max(1.0));
            assert!(sol.objective <= f_ref + 1e-12 * f_ref.max(1.0));
            // The warm start from the answer needs one solve.
            let warm = solve(&p, BoundSide::Upper, Some(&sol.active), 0);
            assert_eq!(warm.iterations, 1);
            assert_eq!(warm.gamma, sol.gamma);
            worst = worst.max(sol.iterations);
        }
    }
    println!("ridge bounds: at most {worst} solves (bound 2 n_b + 1 = 257)");
}

#[test]
fn single_knot() {
    let mut p = TubeProblem::new(1, BoundSide::Lower);
    p.smoothing = 3.0;
    p.weight[0] = 2.0;
    p.target[0] = -4.0;
    p.bound[0] = -1.5;
    let sol = solve(&p, BoundSide::Lower, None, 0);
    assert_eq!(sol.status, TubeStatus::Solved);
    assert_eq!(sol.gamma[0], -1.5);
    assert_eq!(sol.multiplier[0], 2.0 * 2.5);
    assert_eq!(sol.objective, 0.5 * 2.0 * 2.5 * 2.5);
    p.bound[0] = -5.0;
    let sol = solve(&p, BoundSide::Lower, None, 0);
    assert_eq!((sol.gamma[0], sol.active_count), (-4.0, 0));
}
