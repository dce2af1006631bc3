//! Foundation benchmarks: baseline fit of 64 waypoints and projection of a
//! point onto a 64-control-point baseline (issue targets: <= 10 us and
//! <= 250 ns median on the development machine). Also prints struct sizes.
//!
//! Run: `cargo bench --bench foundation`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use lab2car::{fit_baseline, Baseline, Params, Sketch, Waypoint};
use std::hint::black_box;

/// A 64-waypoint S-curve trajectory, ~115 m long: with dist_max = 2 m and
/// the default 2 m extension this gives exactly 64 control points.
fn reference_sketch() -> Sketch {
    let pts: Vec<Waypoint> = (0..64)
        .map(|k| {
            let u = k as f64 / 63.0;
            let x = 114.0 * u;
            let y = 6.0 * (2.0 * std::f64::consts::PI * u).sin();
            Waypoint {
                x,
                y,
                t: 0.125 * k as f64,
            }
        })
        .collect();
    Sketch::from_points(&pts, true).unwrap()
}

fn benches(c: &mut Criterion) {
    let params = Params::default();
    let sketch = reference_sketch();
    let mut baseline = Box::new(Baseline::zeroed());
    fit_baseline(&mut baseline, &params, &sketch, Some(0.0));
    assert_eq!(
        baseline.n_ctrl, 64,
        "the reference baseline must have 64 control points"
    );
    println!(
        "reference baseline: N = {} control points, length {:.2} m, {} projection samples",
        baseline.n_ctrl, baseline.length, baseline.n_samples
    );
    println!(
        "sizes: l2c_baseline {} B, l2c_sketch {} B, l2c_params {} B",
        std::mem::size_of::<Baseline>(),
        std::mem::size_of::<Sketch>(),
        std::mem::size_of::<Params>()
    );

    c.bench_function("fit_baseline_64_waypoints", |b| {
        b.iter(|| {
            fit_baseline(
                black_box(&mut baseline),
                black_box(&params),
                black_box(&sketch),
                Some(0.0),
            )
        })
    });

    // 1024 query points within 10 m of the baseline, projected one at a time.
    let mut seed = 1u64;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let queries: Vec<(f64, f64)> = (0..1024)
        .map(|_| {
            let p = baseline.p_min + rnd() * (baseline.p_max - baseline.p_min);
            let (x, y) = baseline.position(p);
            (x + 20.0 * rnd() - 10.0, y + 20.0 * rnd() - 10.0)
        })
        .collect();
    let mut i = 0usize;
    c.bench_function("project_point_64_ctrl", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            let (x, y) = queries[i];
            baseline.project(black_box(x), black_box(y), 3)
        })
    });
    c.bench_function("project_point_with_arc_length_64_ctrl_batch_1024", |b| {
        b.iter_batched(
            || (),
            |_| {
                let mut acc = 0.0;
                for &(x, y) in &queries {
                    acc += baseline.project(x, y, 3).s;
                }
                acc
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group! {
    name = foundation;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(foundation);
