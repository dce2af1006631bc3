//! Runs the maneuver extraction of the reference problem `reps` times, for
//! profilers (`valgrind --tool=callgrind target/release/examples/profile_maneuver 10`).
//! `PROFILE_SCENE=full` runs the full-capacity input instead
//! (`reference_scene::full_capacity`).
#[path = "../benches/reference_scene.rs"]
mod reference_scene;

use lab2car::maneuver::{extract_maneuver, Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::raster::RasterView;
use lab2car::{fit_baseline, Baseline};
use std::hint::black_box;

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(10);
    let full = std::env::var("PROFILE_SCENE").is_ok_and(|v| v == "full");
    let (params, sketch, obstacles, cells, geometry, ego) = if full {
        let f = reference_scene::full_capacity();
        (f.params, f.sketch, f.obstacles, f.cells, f.map, f.ego)
    } else {
        let r = reference_scene::reference();
        let geometry = (800, 160, 0.25, -50.0, -20.0);
        (r.params, r.sketch, r.obstacles, r.cells, geometry, r.ego)
    };
    let (w, h, res, x0, y0) = geometry;
    let map = RasterView::new(&cells, w, h, res, x0, y0).unwrap();
    let mut baseline = Box::new(Baseline::zeroed());
    fit_baseline(&mut baseline, &params, &sketch, Some(ego.heading));
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut out = Box::new(Maneuver::ZEROED);
    let input = ManeuverInput {
        ego,
        speed_limit: 15.0,
        obstacles: obstacles.valid(),
        map: Some(map),
    };
    for _ in 0..reps {
        let st = extract_maneuver(
            black_box(&baseline),
            &params,
            &input,
            &mut scratch,
            &mut out,
        );
        assert_eq!(st, lab2car::Status::Ok);
    }
    // A digest of the result (bounds and tubes, bit for bit), to check that
    // a speed-up changes nothing.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut word = |w: u64| {
        h ^= w;
        h = h.wrapping_mul(0x100_0000_01b3);
    };
    for k in 0..out.s_lower.len() {
        word(out.s_lower[k].to_bits());
        word(out.s_upper[k].to_bits());
        for side in 0..2 {
            for j in 0..out.knot_count as usize {
                word(out.tubes[k][side][j].to_bits());
                word(out.tube_bound[k][side][j].to_bits());
                word(u64::from(out.tube_source[k][side][j]));
            }
        }
    }
    println!(
        "N = {} control points, {} knots, {} ray stations\n{:?}\ndigest {h:016x}",
        baseline.n_ctrl,
        out.knot_count,
        scratch.rays.len(),
        out.stats
    );
    if let Ok(path) = std::env::var("DUMP") {
        let mut text = String::new();
        for k in 0..out.s_lower.len() {
            text += &format!("{:e} {:e}\n", out.s_lower[k], out.s_upper[k]);
            for side in 0..2 {
                for j in 0..out.knot_count as usize {
                    text += &format!(
                        "{:e} {:e}\n",
                        out.tubes[k][side][j], out.tube_bound[k][side][j]
                    );
                }
            }
        }
        std::fs::write(path, text).unwrap();
    }
}
