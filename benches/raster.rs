//! Static-obstacle ray casting (Sec. III-C): `cast_baseline_rays` on an
//! 800 x 160 raster at 0.25 m (a 200 m x 40 m road with blocked islands)
//! along a 120 m baseline, with stations every 0.5 m and rays to both sides,
//! range 4 m and 10 m. Prints the median time per full call and per ray
//! (own timing loop, one call per sample), then runs the same workloads
//! through criterion.
//!
//! Run: `cargo bench --bench raster`.

use criterion::{criterion_group, criterion_main, Criterion};
use lab2car::raster::{cast_baseline_rays, RasterView, RaySamples};
use lab2car::{fit_baseline, Baseline, Params, Sketch, Status, Waypoint};
use std::hint::black_box;
use std::time::Instant;

const W: usize = 800;
const H: usize = 160;
const RES: f64 = 0.25;
const OX: f64 = -20.0;
const OY: f64 = -20.0;

/// The road: all drivable, except 80 pseudo-random circular islands of
/// radius 0.5 to 2 m, which keep clear of a 1.5 m corridor around the baseline.
fn road_cells(baseline_y: impl Fn(f64) -> f64) -> Vec<u8> {
    let mut seed = 7u64;
    let mut rnd = move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut islands = Vec::new();
    while islands.len() < 80 {
        let (x, y, r) = (
            OX + rnd() * W as f64 * RES,
            OY + rnd() * H as f64 * RES,
            0.5 + 1.5 * rnd(),
        );
        if (y - baseline_y(x)).abs() > r + 1.5 {
            islands.push((x, y, r));
        }
    }
    let mut cells = vec![1u8; W * H];
    for j in 0..H {
        for i in 0..W {
            let (cx, cy) = (OX + (i as f64 + 0.5) * RES, OY + (j as f64 + 0.5) * RES);
            if islands
                .iter()
                .any(|&(x, y, r)| (cx - x).powi(2) + (cy - y).powi(2) < r * r)
            {
                cells[j * W + i] = 0;
            }
        }
    }
    cells
}

/// Lateral offset of the reference path: a gentle S-curve, 3 m amplitude.
fn path_y(x: f64) -> f64 {
    3.0 * (2.0 * std::f64::consts::PI * (x - 10.0) / 118.0).sin()
}

/// A 120 m baseline (with the default 2 m extension behind the first waypoint).
fn baseline() -> Box<Baseline> {
    let pts: Vec<Waypoint> = (0..60)
        .map(|k| {
            // 59 steps of ~2 m: ~118 m of sketch plus the 2 m extension.
            let x = 12.0 + 116.0 / 59.0 * k as f64;
            Waypoint {
                x,
                y: path_y(x),
                t: 0.0,
            }
        })
        .collect();
    let sketch = Sketch::from_points(&pts, false).unwrap();
    let mut b = Box::new(Baseline::zeroed());
    assert_eq!(
        fit_baseline(&mut b, &Params::default(), &sketch, None),
        Status::Ok
    );
    b
}

fn median_ns(mut f: impl FnMut(), samples: usize) -> f64 {
    for _ in 0..samples / 10 {
        f();
    }
    let mut t: Vec<f64> = (0..samples)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_nanos() as f64
        })
        .collect();
    t.sort_by(|a, b| a.partial_cmp(b).unwrap());
    t[samples / 2]
}

fn benches(c: &mut Criterion) {
    let b = baseline();
    let cells = road_cells(path_y);
    let raster = RasterView::new(&cells, W, H, RES, OX, OY).unwrap();
    let blocked = cells.iter().filter(|&&v| v == 0).count();
    println!(
        "raster {W} x {H} at {RES} m ({} % blocked), baseline length {:.2} m",
        (100 * blocked) / cells.len(),
        b.length
    );
    let mut out = Box::new(RaySamples::zeroed());
    for range in [4.0, 10.0] {
        assert_eq!(
            cast_baseline_rays(&b, &raster, 0.5, range, &mut out),
            Status::Ok
        );
        let rays = 2 * out.len();
        let hits = out.left[..out.len()]
            .iter()
            .chain(&out.right[..out.len()])
            .filter(|d| d.is_finite())
            .count();
        let med = median_ns(
            || {
                black_box(cast_baseline_rays(
                    black_box(&b),
                    black_box(&raster),
                    0.5,
                    range,
                    &mut out,
                ));
            },
            1001,
        );
        // Rays alone, from the same stations (no baseline evaluation).
        let starts: Vec<(f64, f64, f64, f64)> = (0..out.len())
            .map(|k| {
                let p = b.point_at_s(out.s[k]).unwrap();
                (p.x, p.y, -p.tangent_y, p.tangent_x)
            })
            .collect();
        let med_rays = median_ns(
            || {
                for &(x, y, nx, ny) in &starts {
                    black_box(raster.cast_ray(x, y, nx, ny, range));
                    black_box(raster.cast_ray(x, y, -nx, -ny, range));
                }
            },
            1001,
        );
        println!(
            "range {range} m: {} stations (spacing {:.4} m), {rays} rays, {hits} hits; median cast_baseline_rays {:.1} us = {:.1} ns per ray; rays alone {:.1} ns per ray",
            out.len(),
            out.spacing,
            med / 1e3,
            med / rays as f64,
            med_rays / rays as f64
        );
        c.bench_function(&format!("cast_baseline_rays_range_{range}m"), |bch| {
            bch.iter(|| {
                cast_baseline_rays(
                    black_box(&b),
                    black_box(&raster),
                    0.5,
                    range,
                    black_box(&mut out),
                )
            })
        });
    }
}

criterion_group! {
    name = raster;
    config = Criterion::default().sample_size(50).warm_up_time(std::time::Duration::from_millis(500)).measurement_time(std::time::Duration::from_secs(2));
    targets = benches
}
criterion_main!(raster);
