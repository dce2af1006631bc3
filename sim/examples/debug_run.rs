//! Prints a run cycle by cycle (developer aid): `cargo run --release -p lab2car-sim --example debug_run -- FAMILY SEED MODE`.
use lab2car_sim::closed_loop::{run, RunOptions};
use lab2car_sim::planners::{Observation, Planner, PlannerKind, PlannerSketch};
use lab2car_sim::results::Mode;
use lab2car_sim::scenarios::generate;
use lab2car_sim::world::Family;

struct RouteAtSpeed(f64);
impl Planner for RouteAtSpeed {
    fn name(&self) -> &'static str {
        "route"
    }
    fn sketch(&mut self, obs: &Observation) -> Option<PlannerSketch> {
        let r = &obs.scenario.route;
        let best = (0..r.len())
            .min_by(|&a, &b| {
                let d = |i: usize| (r[i][0] - obs.ego.x).powi(2) + (r[i][1] - obs.ego.y).powi(2);
                d(a).total_cmp(&d(b))
            })
            .unwrap_or(0);
        let pts = (0..=16)
            .map(|k| {
                let i = (best + (self.0 * 0.5 * k as f64 / 0.5) as usize).min(r.len() - 1);
                [r[i][0], r[i][1], 0.5 * k as f64]
            })
            .collect();
        Some(PlannerSketch {
            points: pts,
            timed: true,
        })
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let family = match args.get(1).map(|s| s.as_str()) {
        Some("acc_brake") | None => Family::AccBrake,
        Some("cut_in") => Family::CutIn,
        Some("lane_follow") => Family::LaneFollow,
        Some(_) => Family::AccCruise,
    };
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let mode = match args.get(3).map(|s| s.as_str()) {
        Some("sketch") => Mode::SketchOnly,
        Some("ahead") => Mode::StayAhead,
        Some("map") => Mode::Map,
        _ => Mode::StayBehind,
    };
    let s = generate(family, seed);
    let v = s.ego_log[0].v;
    let opts = RunOptions {
        frame_times: (0..300).map(|k| 0.1 * k as f64).collect(),
        ..RunOptions::default()
    };
    let out = run(&s, PlannerKind::Idm, &mut RouteAtSpeed(v), mode, &opts);
    for f in &out.frames {
        let lead = f
            .actors
            .iter()
            .map(|a| format!("({:.1},{:.1})", a.footprint.pose.x, a.footprint.pose.y))
            .collect::<Vec<_>>()
            .join(" ");
        let m0 = f.maneuver.first();
        let tr = f.trajectory.first();
        println!(
            "t {:5.1} ego ({:6.1},{:6.1}) v {:5.2} | {} | {} s_up0 {:?} s_up40 {:?} | traj s {:?} n {:?} v_end {:?}",
            f.time, f.ego.x, f.ego.y, f.ego.v, lead, f.status,
            m0.map(|m| m.s_upper), f.maneuver.last().map(|m| m.s_upper),
            tr.map(|p| p.s), tr.map(|p| p.n), f.trajectory.last().map(|p| p.v)
        );
    }
    println!("{:?} {:?}", out.result.metrics, out.result.plans);
}
