//! Runs the maneuver extraction of the reference problem `reps` times, for
//! profilers (`valgrind --tool=callgrind target/release/examples/profile_maneuver 10`).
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
    let r = reference_scene::reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut baseline = Box::new(Baseline::zeroed());
    fit_baseline(&mut baseline, &r.params, &r.sketch, Some(r.ego.heading));
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut out = Box::new(Maneuver::ZEROED);
    let input = ManeuverInput {
        ego: r.ego,
        speed_limit: 15.0,
        obstacles: r.obstacles.valid(),
        map: Some(map),
    };
    for _ in 0..reps {
        extract_maneuver(
            black_box(&baseline),
            &r.params,
            &input,
            &mut scratch,
            &mut out,
        );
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
    println!("{:?}\ndigest {h:016x}", out.stats);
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
