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
        obstacles: &r.obstacles,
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
    println!("{:?}", out.stats);
}
