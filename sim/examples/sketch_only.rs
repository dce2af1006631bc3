//! Each planner without the wrapper on a generated suite, per family
//! (developer aid: do the scenarios challenge the planners?):
//! `cargo run --release -p lab2car-sim --example sketch_only -- [PER_FAMILY] [SEED]`.
use lab2car_sim::closed_loop::{run, RunOptions};
use lab2car_sim::eval::planner_seed;
use lab2car_sim::planners::{make, PlannerKind};
use lab2car_sim::results::Mode;
use lab2car_sim::scenarios::{suite, GOAL_FAMILIES, STRUCTURED_FAMILIES};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let per: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    for kind in [
        PlannerKind::Idm,
        PlannerKind::StandIn,
        PlannerKind::ConstantVelocity,
        PlannerKind::AStar,
    ] {
        let families: &[_] = if kind == PlannerKind::AStar {
            &GOAL_FAMILIES
        } else {
            &STRUCTURED_FAMILIES
        };
        for &f in families {
            let (mut coll, mut road, mut accel, mut dist) = (0, 0, 0, 0.0);
            let scenarios = suite(&[f], per, seed);
            for s in &scenarios {
                let mut p = make(kind, planner_seed(&s.name, kind));
                let m = run(
                    s,
                    kind,
                    p.as_mut(),
                    Mode::SketchOnly,
                    &RunOptions::default(),
                )
                .result
                .metrics;
                coll += m.collisions;
                road += m.off_road;
                accel += m.accel;
                dist += m.distance;
            }
            println!(
                "{:18} {:15} n {:2}  coll {coll:2} road {road:2} accel {accel:2} dist {:.0}",
                kind.name(),
                f.name(),
                scenarios.len(),
                dist / scenarios.len().max(1) as f64
            );
        }
    }
}
