//! Runs whole plans (fit, extraction, MPC) of the reference problem `reps`
//! times from a cold workspace each, for profilers and the worst-case
//! instruction count: `PLAN_FIXED=1` sets `fixed_iterations` (every SQP,
//! ADMM and line-search cap runs in full, the constant-time mode), so
//! `valgrind --tool=callgrind` counts the worst case
//! (`benches/instructions.sh`). `PLAN_QP_ITERS=n` then solves the plan's
//! last QP once more, cold, with exactly n ADMM iterations (tolerance 0,
//! no polish, as the default mode iterates): the difference of two such
//! counts is the cost per ADMM iteration on the reference QP;
//! `PLAN_IPM_ITERS=n` likewise with exactly n interior-point iterations.
//! `PLAN_QP_SOLVER=admm` (`ipm`) selects the ADMM (the interior-point
//! method) for the plans (default: the library's default). `PLAN_SQP_CAP`,
//! `PLAN_ADMM_CAP`, `PLAN_IPM_CAP` and `PLAN_RK4` set the caps and the RK4
//! substeps (the worst-case model of `benches/instructions.sh`).
#[path = "../benches/closed_loop.rs"]
mod closed_loop;
#[path = "../benches/reference_scene.rs"]
mod reference_scene;

use lab2car::maneuver::{Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::mpc::output::Output;
use lab2car::mpc::solve::MpcScratch;
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::Baseline;
use std::hint::black_box;

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1);
    let r = reference_scene::reference();
    let mut params = r.params;
    if std::env::var_os("PLAN_FIXED").is_some() {
        params.mpc.fixed_iterations = 1;
    }
    // Caps, tolerance, QP solver and RK4 substeps from the environment, as
    // the closed loops read them (the worst-case model of
    // `benches/instructions.sh`).
    let params = closed_loop::loop_params(params, None);
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut baseline = Box::new(Baseline::zeroed());
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut maneuver = Box::new(Maneuver::ZEROED);
    let mut mpc = Box::new(MpcScratch::new());
    let mut out = Box::new(Output::ZEROED);
    let input = ManeuverInput {
        ego: r.ego,
        speed_limit: 15.0,
        obstacles: r.obstacles.valid(),
        map: Some(map),
    };
    let mut st = lab2car::Status::Ok;
    for _ in 0..reps {
        *mpc = MpcScratch::new();
        let mut b = PlanBuffers {
            params: &params,
            baseline: &mut baseline,
            maneuver_scratch: &mut scratch,
            maneuver: &mut maneuver,
            mpc: &mut mpc,
        };
        st = plan(&mut b, black_box(&r.sketch), &input, 0.0, &mut out);
    }
    println!("{st:?} outcome {} {:?}", out.outcome, out.stats);
    if let Some(n) = std::env::var("PLAN_QP_ITERS")
        .ok()
        .and_then(|v| v.parse::<u32>().ok())
    {
        // Exactly n plain ADMM iterations as the default mode runs them
        // (tolerance 0: no early exit, no early polish; no final polish).
        let mut s = lab2car::lqp::LqpSettings::defaults();
        s.eps_abs = 0.0;
        s.eps_rel = 0.0;
        s.max_iterations = n;
        s.polish = false;
        let sqp = &mut mpc.sqp;
        let info = lab2car::lqp::solve(black_box(&sqp.problem), &s, &mut sqp.lqp, false);
        println!("QP {:?} {} iterations", info.status, info.iterations);
    }
    if let Some(n) = std::env::var("PLAN_IPM_ITERS")
        .ok()
        .and_then(|v| v.parse::<u32>().ok())
    {
        // Exactly n interior-point iterations (fixed_iterations: constant
        // work per iteration).
        let s = lab2car::lqp::IpmSettings {
            max_iterations: n,
            fixed_iterations: true,
            ..lab2car::lqp::IpmSettings::defaults()
        };
        let sqp = &mut mpc.sqp;
        let info = lab2car::lqp::solve_ipm(black_box(&sqp.problem), &s, &mut sqp.lqp, false);
        println!("IPM QP {:?} {} iterations", info.status, info.iterations);
    }
}
