//! Runs the foundation benchmark workload in a loop, for profilers
//! (`valgrind --tool=callgrind`, `perf record`): fit of a 64-waypoint sketch
//! and 1000 projections.
use lab2car::{fit_baseline, Baseline, Params, Sketch, Waypoint};
use std::hint::black_box;

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let pts: Vec<Waypoint> = (0..64)
        .map(|k| {
            let u = k as f64 / 63.0;
            Waypoint {
                x: 114.0 * u,
                y: 6.0 * (2.0 * std::f64::consts::PI * u).sin(),
                t: 0.125 * k as f64,
            }
        })
        .collect();
    let sketch = Sketch::from_points(&pts, true).unwrap();
    let params = Params::default();
    let mut b = Box::new(Baseline::zeroed());
    let mut acc = 0.0;
    for r in 0..reps {
        fit_baseline(black_box(&mut b), &params, black_box(&sketch), Some(0.0));
        for k in 0..(if std::env::var_os("FIT_ONLY").is_some() {
            0
        } else {
            1000
        }) {
            let q = b.project(
                black_box(k as f64 * 0.118),
                black_box(((k * 7 + r) % 20) as f64 - 10.0),
                3,
            );
            acc += q.s;
        }
    }
    println!("{acc}");
}
