//! LQP benchmark: against clarabel on 50 random QPs (10 rows per stage);
//! the comparison against OSQP 0.6 lives in `compare/` (it needs cmake).
//! Then criterion times the batches. Run: `cargo bench --bench lqp`.
#![allow(dead_code)]

#[allow(unused)]
#[path = "../tests/lqp.rs"]
mod cases;

use cases::*;
use criterion::{criterion_group, criterion_main, Criterion};
use lab2car::lqp::{solve, LqpProblem, LqpSettings, LqpStatus, LqpWorkspace};
use std::hint::black_box;
use std::time::Instant;

const INSTANCES: usize = 50;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn per_call(reps: u32, mut f: impl FnMut()) -> f64 {
    f();
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    t.elapsed().as_secs_f64() / reps as f64
}

fn bench(c: &mut Criterion) {
    let mut rng = Lcg(0xbe_1c9);
    let problems: Vec<Box<LqpProblem>> = (0..INSTANCES)
        .map(|_| random_problem(&mut rng, 10))
        .collect();
    let data: Vec<ClarabelData> = problems.iter().map(|p| clarabel_data(p)).collect();
    let s = LqpSettings::defaults();
    let mut ws = Box::new(LqpWorkspace::new());
    let (mut ours, mut theirs, mut warm) = (vec![], vec![], vec![]);
    let (mut iters, mut warm_iters) = (vec![], vec![]);
    for (p, d) in problems.iter().zip(&data) {
        ours.push(per_call(5, || {
            black_box(solve(p, &s, &mut ws, false));
        }));
        let info = solve(p, &s, &mut ws, false);
        assert_eq!(info.status, LqpStatus::Solved);
        iters.push(info.iterations as f64);
        let solved = ws.clone();
        warm.push(per_call(5, || {
            ws.clone_from(&solved);
            black_box(solve(p, &s, &mut ws, true));
        }));
        ws.clone_from(&solved);
        warm_iters.push(solve(p, &s, &mut ws, true).iterations as f64);
        theirs.push(per_call(2, || {
            black_box(clarabel_solve_data(d));
        }));
    }
    let (o, t, w) = (median(ours), median(theirs), median(warm));
    println!(
        "lqp (N=40, nx=6, nu=2, 10 rows/stage, defaults eps 1e-3 + polish): ours {:.1} us \
         (median {} iterations), clarabel {:.1} us, ratio clarabel/ours {:.2}; \
         warm re-solve {:.1} us (median {} iterations, incl. a workspace copy)",
        o * 1e6,
        median(iters),
        t * 1e6,
        t / o,
        w * 1e6,
        median(warm_iters)
    );
    let mut g = c.benchmark_group("lqp");
    g.sample_size(10);
    g.bench_function("ours_cold_batch", |b| {
        b.iter(|| {
            for p in &problems {
                black_box(solve(p, &s, &mut ws, false));
            }
        })
    });
    g.bench_function("clarabel_batch", |b| {
        b.iter(|| {
            for d in &data {
                black_box(clarabel_solve_data(d));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
