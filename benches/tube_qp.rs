//! Tube QP benchmark: our active-set solver against clarabel on the same 200
//! representative instances (n = 120 knots, 2-4 obstacle intervals,
//! lambda = 10, target 4 m), in one run. Prints the median per-QP time of
//! both (clarabel including its setup, as every tube QP is a fresh problem)
//! and their ratio, and a warm-started re-solve: of the same QP from its own
//! working set, and of the next time step (every bound moved by 0.1 m) from
//! the previous step's working set. Then criterion times the three batches.
//!
//! Run: `cargo bench --bench tube_qp`.

#[path = "../tests/tube_support/mod.rs"]
mod tube_support;

use criterion::{criterion_group, criterion_main, Criterion};
use lab2car::tube_qp::{solve_tube, BoundSide, TubeProblem, TubeSolution, TubeStatus};
use std::hint::black_box;
use std::time::Instant;
use tube_support::*;

const INSTANCES: usize = 200;

struct Case {
    problem: TubeProblem,
    /// The next time step: the same problem with every bound 0.1 m lower.
    next: TubeProblem,
    clarabel: ClarabelData,
    cold: Box<TubeSolution>,
}

fn cases() -> Vec<Case> {
    let mut rng = Lcg(0xbe_7c4);
    (0..INSTANCES)
        .map(|_| {
            let shape = Shape {
                n: 120,
                smoothing: 10.0,
                obstacles: rng.int(2, 4),
                varying_weights: false,
                side: BoundSide::Upper,
            };
            let problem = tube_instance(&mut rng, shape);
            let mut next = problem;
            for b in next.bound.iter_mut() {
                *b -= 0.1;
            }
            let mut cold = Box::new(TubeSolution::zeroed());
            assert_eq!(
                solve_tube(&problem, BoundSide::Upper, None, 0, &mut cold),
                TubeStatus::Solved
            );
            Case {
                clarabel: clarabel_data(&problem, BoundSide::Upper),
                problem,
                next,
                cold,
            }
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Seconds per call of `f`, averaged over `reps` calls.
fn per_call(reps: u32, mut f: impl FnMut()) -> f64 {
    f();
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    t.elapsed().as_secs_f64() / reps as f64
}

fn benches(c: &mut Criterion) {
    let cases = cases();
    let mut out = Box::new(TubeSolution::zeroed());

    // Accuracy of the benchmark set itself (so the comparison is fair).
    let (mut worst_dx, mut active, mut iters, mut iters_max) = (0.0f64, 0usize, 0u64, 0u32);
    let mut clarabel_iters = 0u64;
    for case in &cases {
        let r = clarabel_solve_data(&case.clarabel);
        assert_eq!(r.status, clarabel::solver::SolverStatus::Solved);
        clarabel_iters += r.iterations as u64;
        for j in 0..120 {
            worst_dx = worst_dx.max((r.x[j] - case.cold.gamma[j]).abs());
        }
        active += case.cold.active_count as usize;
        iters += case.cold.iterations as u64;
        iters_max = iters_max.max(case.cold.iterations);
    }
    let warm_next_iters: u64 = cases
        .iter()
        .map(|case| {
            solve_tube(
                &case.next,
                BoundSide::Upper,
                Some(&case.cold.active),
                0,
                &mut out,
            );
            out.iterations as u64
        })
        .sum();
    println!(
        "{INSTANCES} instances, n = 120, lambda = 10: mean {:.1} active knots, ours {:.2} iterations \
         (max {iters_max}), warm next step {:.2}, clarabel {:.1}; max |ours - clarabel| {worst_dx:.1e}",
        active as f64 / INSTANCES as f64,
        iters as f64 / INSTANCES as f64,
        warm_next_iters as f64 / INSTANCES as f64,
        clarabel_iters as f64 / INSTANCES as f64,
    );

    // Per-QP medians over the instances.
    let ours: Vec<f64> = cases
        .iter()
        .map(|case| {
            per_call(200, || {
                solve_tube(
                    black_box(&case.problem),
                    BoundSide::Upper,
                    None,
                    0,
                    black_box(&mut out),
                );
            })
        })
        .collect();
    let warm_same: Vec<f64> = cases
        .iter()
        .map(|case| {
            per_call(200, || {
                solve_tube(
                    black_box(&case.problem),
                    BoundSide::Upper,
                    Some(&case.cold.active),
                    0,
                    black_box(&mut out),
                );
            })
        })
        .collect();
    let warm_next: Vec<f64> = cases
        .iter()
        .map(|case| {
            per_call(200, || {
                solve_tube(
                    black_box(&case.next),
                    BoundSide::Upper,
                    Some(&case.cold.active),
                    0,
                    black_box(&mut out),
                );
            })
        })
        .collect();
    let reference: Vec<f64> = cases
        .iter()
        .map(|case| {
            per_call(5, || {
                black_box(clarabel_solve_data(black_box(&case.clarabel)));
            })
        })
        .collect();
    let (m_ours, m_ref) = (median(ours), median(reference));
    println!(
        "median per QP: ours {:.2} us, clarabel {:.1} us (setup + solve), ratio {:.0}x",
        1e6 * m_ours,
        1e6 * m_ref,
        m_ref / m_ours
    );
    println!(
        "median warm re-solve: same QP from its working set {:.2} us, next time step from the previous working set {:.2} us",
        1e6 * median(warm_same),
        1e6 * median(warm_next)
    );

    let mut g = c.benchmark_group("tube_qp_200_instances");
    g.bench_function("ours_cold", |b| {
        b.iter(|| {
            for case in &cases {
                solve_tube(
                    black_box(&case.problem),
                    BoundSide::Upper,
                    None,
                    0,
                    &mut out,
                );
            }
        })
    });
    g.bench_function("ours_warm_next_step", |b| {
        b.iter(|| {
            for case in &cases {
                solve_tube(
                    black_box(&case.next),
                    BoundSide::Upper,
                    Some(&case.cold.active),
                    0,
                    &mut out,
                );
            }
        })
    });
    g.sample_size(10);
    g.bench_function("clarabel", |b| {
        b.iter(|| {
            for case in &cases {
                black_box(clarabel_solve_data(black_box(&case.clarabel)));
            }
        })
    });
    g.finish();
}

criterion_group! {
    name = tube_qp;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(3));
    targets = benches
}
criterion_main!(tube_qp);
