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

use closed_loop::{advance, lead_car_at, loop_params, Buffers};
use lab2car::config::Configuration;
use lab2car::raster::RasterView;

fn main() {
    let mut args = std::env::args().skip(1);
    let cycles: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(30);
    let lead = args.next().as_deref() == Some("lead");
    let r = reference_scene::reference();
    let mut base = r.params;
    if std::env::var_os("PLAN_FIXED").is_some() {
        base.mpc.fixed_iterations = 1;
    }
    // As in the plan benchmark: the lead-car loop in StayBehind.
    let params = loop_params(base, lead.then_some(Configuration::StayBehind));
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut b = Buffers::new();
    let mut ego = r.ego;
    let (mut sqp, mut admm, mut outcomes) = (0u64, 0u64, [0u32; 5]);
    for cycle in 0..cycles {
        let t = 0.1 * cycle as f64;
        let obstacles = if lead {
            lead_car_at(t)
        } else {
            reference_scene::reference_obstacles_at(t)
        };
        let st = b.plan_cycle(&params, map, ego, t, &obstacles);
        assert!(st.is_success(), "cycle {cycle}: {st:?}");
        let out = &b.out;
        if std::env::var_os("PLAN_TRACE").is_some() {
            let causes: Vec<String> = (0..out.deviation.len())
                .filter(|&k| out.deviation[k].cause != 0)
                .map(|k| format!("{k}:{}", out.deviation[k].cause))
                .collect();
            println!(
                "cycle {cycle} x {:.2} v {:.2} outcome {} fallback {} {:?} causes {}",
                ego.x,
                ego.v,
                out.outcome,
                out.fallback_reason,
                out.stats,
                causes.join(",")
            );
        }
        sqp += out.stats.sqp_iterations as u64;
        admm += out.stats.admm_iterations as u64;
        outcomes[(out.outcome as usize).min(4)] += 1;
        ego = advance(out, 0.1);
    }
    println!(
        "{cycles} cycles ({}): SQP {sqp} ADMM {admm} outcomes {outcomes:?}",
        if lead { "lead car" } else { "reference" }
    );
}
