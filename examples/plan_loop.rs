//! The plan benchmark's closed loops (`benches/plan.rs`: the reference
//! problem and the braking lead car, 10 Hz) through the whole `plan`, for a
//! deterministic instruction count of a closed loop: run under callgrind
//! (`benches/instructions.sh`), the difference of two cycle counts is the
//! cost of those cycles. Usage: `plan_loop CYCLES [lead]`; prints the summed
//! SQP / ADMM iterations and the outcomes. `PLAN_FIXED=1` sets
//! `fixed_iterations`; `PLAN_SQP_CAP`, `PLAN_ADMM_CAP` override the caps;
//! `PLAN_TRACE=1` prints every cycle's outcome, statistics and causes.
#[path = "../benches/closed_loop.rs"]
mod closed_loop;
#[path = "../benches/reference_scene.rs"]
mod reference_scene;

use closed_loop::{advance, lead_car_at, sketch_from};
use lab2car::maneuver::{Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::mpc::output::Output;
use lab2car::mpc::solve::MpcScratch;
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::Baseline;

fn main() {
    let mut args = std::env::args().skip(1);
    let cycles: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(30);
    let lead = args.next().as_deref() == Some("lead");
    let r = reference_scene::reference();
    let mut params = r.params;
    if std::env::var_os("PLAN_FIXED").is_some() {
        params.mpc.fixed_iterations = 1;
    }
    if lead {
        // As in the plan benchmark: the lead-car loop in StayBehind.
        params.maneuver.configuration = lab2car::config::Configuration::StayBehind as u32;
    }
    if let Some(v) = std::env::var("PLAN_ADMM_CAP")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.mpc.admm_max_iterations = v;
    }
    if let Some(v) = std::env::var("PLAN_SQP_CAP")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        params.mpc.sqp_max_iterations = v;
    }
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut baseline = Box::new(Baseline::zeroed());
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut maneuver = Box::new(Maneuver::ZEROED);
    let mut mpc = Box::new(MpcScratch::new());
    let mut out = Box::new(Output::ZEROED);
    let mut ego = r.ego;
    let (mut sqp, mut admm, mut outcomes) = (0u64, 0u64, [0u32; 5]);
    for cycle in 0..cycles {
        let t = 0.1 * cycle as f64;
        let obstacles = if lead {
            lead_car_at(t)
        } else {
            reference_scene::reference_obstacles_at(t)
        };
        let input = ManeuverInput {
            ego,
            speed_limit: 15.0,
            obstacles: &obstacles,
            map: Some(map),
        };
        let mut b = PlanBuffers {
            params: &params,
            baseline: &mut baseline,
            maneuver_scratch: &mut scratch,
            maneuver: &mut maneuver,
            mpc: &mut mpc,
        };
        let st = plan(&mut b, &sketch_from(ego.x), &input, t, &mut out);
        assert!(st.is_success(), "cycle {cycle}: {st:?}");
        if std::env::var_os("PLAN_TRACE").is_some() {
            let causes: Vec<String> = (0..out.deviation.len())
                .filter(|&k| out.deviation[k].cause != 0)
                .map(|k| format!("{k}:{}", out.deviation[k].cause))
                .collect();
            // The largest overrun of the front bumper (rear axle + front
            // length, along the baseline) past s_upper, and its step.
            let fl = params.vehicle.front_length;
            let (mut over, mut at) = (f64::NEG_INFINITY, 0);
            for k in 0..out.points.len() {
                let d = out.points[k].s + fl - maneuver.s_upper[k];
                if d > over {
                    (over, at) = (d, k);
                }
            }
            println!("  front overrun {over:.3} m at step {at}");
            println!(
                "cycle {cycle} x {:.2} v {:.2} outcome {} {:?} causes {}",
                ego.x,
                ego.v,
                out.outcome,
                out.stats,
                causes.join(",")
            );
        }
        sqp += out.stats.sqp_iterations as u64;
        admm += out.stats.admm_iterations as u64;
        outcomes[(out.outcome as usize).min(4)] += 1;
        ego = advance(&out, 0.1);
    }
    println!(
        "{cycles} cycles ({}): SQP {sqp} ADMM {admm} outcomes {outcomes:?}",
        if lead { "lead car" } else { "reference" }
    );
}
