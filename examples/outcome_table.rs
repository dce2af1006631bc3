//! The outcome table of the MPC issue (item 3): is a reported violation one
//! that the scene forces? The plan benchmark's two closed loops
//! (`benches/closed_loop.rs`) run with the real-time settings; at every
//! cycle the same cycle input (the same workspace contents, warm start
//! included) is planned a second time on a copy with generous caps (SQP 30
//! iterations, IPM 200 at tolerance 1e-8): the converged reference. The
//! reported worst hard-row slack (`stats.max_violation`) of the real-time
//! plan is compared with the reference's. The loop itself follows the
//! real-time plans.
//!
//! ```text
//! cargo run --release --example outcome_table [-- CYCLES]
//! ```
//!
//! Prints, per loop and QP solver: cycles, cycles within 1 mm of the
//! reference, cycles more than 1 cm above it (the issue's defect line), the
//! worst excess, and the outcome counts of both runs.
#[path = "../benches/closed_loop.rs"]
mod closed_loop;
#[path = "../benches/reference_scene.rs"]
mod reference_scene;

use closed_loop::{advance, lead_car_at, loop_params, Buffers};
use lab2car::config::{Configuration, Params, L2C_QP_SOLVER_ADMM, L2C_QP_SOLVER_IPM};
use lab2car::raster::RasterView;

/// A copy of every buffer of a plan (the cycle's whole state).
fn copy(b: &Buffers) -> Buffers {
    Buffers {
        baseline: b.baseline.clone(),
        scratch: b.scratch.clone(),
        maneuver: b.maneuver.clone(),
        mpc: b.mpc.clone(),
        out: b.out.clone(),
    }
}

/// The converged reference's settings: the same problem, generous caps.
fn reference_params(p: &Params) -> Params {
    let mut r = *p;
    r.mpc.sqp_max_iterations = 30;
    r.mpc.ipm_max_iterations = 200;
    r.mpc.ipm_tolerance = 1e-8;
    r.mpc.qp_solver = L2C_QP_SOLVER_IPM;
    r
}

fn main() {
    let cycles: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(300);
    let r = reference_scene::reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    println!(
        "| loop | QP solver | cycles | within 1 mm of the converged reference | > 1 cm above it | worst excess [m] | outcomes (conv/cap/viol/fallback/stop) | reference outcomes |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    // OUTCOME_ONLY=reference|lead and OUTCOME_SOLVER=ipm|admm pick one run;
    // PLAN_TRACE=all traces every cycle (else those above 1 mm).
    let only = std::env::var("OUTCOME_ONLY").unwrap_or_default();
    let only_solver = std::env::var("OUTCOME_SOLVER").unwrap_or_default();
    let all = std::env::var("PLAN_TRACE").as_deref() == Ok("all");
    for lead in [false, true] {
        if (only == "lead" && !lead) || (only == "reference" && lead) {
            continue;
        }
        for (name, solver) in [("IPM", L2C_QP_SOLVER_IPM), ("ADMM", L2C_QP_SOLVER_ADMM)] {
            if !only_solver.is_empty() && !name.eq_ignore_ascii_case(&only_solver) {
                continue;
            }
            let mut params = loop_params(r.params, lead.then_some(Configuration::StayBehind));
            params.mpc.qp_solver = solver;
            let reference = reference_params(&params);
            let mut b = Buffers::new();
            let mut ego = r.ego;
            let (mut within, mut defect, mut worst) = (0usize, 0usize, 0.0f64);
            let (mut outcomes, mut ref_outcomes) = ([0u32; 5], [0u32; 5]);
            for cycle in 0..cycles {
                let t = 0.1 * cycle as f64;
                let obstacles = if lead {
                    lead_car_at(t)
                } else {
                    reference_scene::reference_obstacles_at(t)
                };
                let mut c = copy(&b);
                let st_ref = c.plan_cycle(&reference, map, ego, t, &obstacles);
                let st = b.plan_cycle(&params, map, ego, t, &obstacles);
                assert!(st.is_success() && st_ref.is_success(), "cycle {cycle}");
                let (got, best) = (b.out.stats.max_violation, c.out.stats.max_violation);
                let excess = got - best;
                within += usize::from(excess <= 1e-3);
                defect += usize::from(excess > 1e-2);
                worst = worst.max(excess);
                outcomes[(b.out.outcome as usize).min(4)] += 1;
                ref_outcomes[(c.out.outcome as usize).min(4)] += 1;
                if std::env::var_os("PLAN_TRACE").is_some() && (excess > 1e-3 || all) {
                    println!(
                        "  cycle {cycle}: violation {got:.4} reference {best:.4} outcome {} / {} \
                         (fallback reason {} / {}) SQP {} / {} merit {:.6e} / {:.6e} v {:.3}",
                        b.out.outcome,
                        c.out.outcome,
                        b.out.fallback_reason,
                        c.out.fallback_reason,
                        b.out.stats.sqp_iterations,
                        c.out.stats.sqp_iterations,
                        b.out.stats.merit,
                        c.out.stats.merit,
                        ego.v
                    );
                }
                ego = advance(&b.out, 0.1);
            }
            println!(
                "| {} | {name} | {cycles} | {within} ({:.1} %) | {defect} | {worst:.4} | {outcomes:?} | {ref_outcomes:?} |",
                if lead { "lead car (StayBehind)" } else { "reference (StayAhead)" },
                100.0 * within as f64 / cycles as f64
            );
        }
    }
}
