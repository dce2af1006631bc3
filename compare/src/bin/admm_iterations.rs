//! How many ADMM iterations the MPC's QPs need: the last QP of every tenth
//! cycle of the plan benchmark's reference loop (`benches/closed_loop.rs`)
//! solved to eps_abs = eps_rel = 1e-4 (the MPC's tolerance) from a cold
//! start by this library's LQP and by OSQP 0.6 (Ruiz scaling on, polish
//! on, rho updates every 25 iterations) on the identical stacked QP
//! (`tests/lqp.rs`: dynamics as equality rows, explicit slacks for the
//! penalised rows), both capped at 20,000 iterations. Prints the iteration
//! counts (`cap` = not solved). This is why the MPC's defaults cap each QP
//! and run real-time iterations. Run:
//! (from `compare/`) `cargo run --release --bin admm_iterations`.
#![allow(dead_code)]

#[allow(unused)]
#[path = "../../../tests/lqp.rs"]
mod cases;
#[path = "../osqp_data.rs"]
mod osqp_data;

use crate::closed_loop::{advance, Buffers};
use cases::{closed_loop, reference_scene};
use lab2car::lqp::{solve, LqpProblem, LqpSettings, LqpStatus, LqpWorkspace};
use lab2car::raster::RasterView;
use osqp::{Problem, Settings, Status};
use osqp_data::osqp_data;

const CAP: u32 = 20_000;
const EPS: f64 = 1e-4;

/// The last QP of cycles 5, 15, ..., 95 of the reference loop.
fn collect() -> Vec<Box<LqpProblem>> {
    let r = reference_scene::reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut b = Buffers::new();
    let mut ego = r.ego;
    let mut qps = vec![];
    for cycle in 0..100 {
        let t = 0.1 * cycle as f64;
        let obstacles = reference_scene::reference_obstacles_at(t);
        let st = b.plan_cycle(&r.params, map, ego, t, &obstacles);
        assert!(st.is_success(), "cycle {cycle}: {st:?}");
        if cycle % 10 == 5 {
            qps.push(Box::new(b.mpc.sqp.problem));
        }
        ego = advance(&b.out, 0.1);
    }
    qps
}

/// OSQP's iterations on the stacked form of `p`, or None at the cap.
fn osqp_iterations(p: &LqpProblem) -> Option<u32> {
    let q = cases::stacked(p);
    let d = osqp_data(q.nv, &q.p, &q.q, &q.rows);
    let settings = Settings::default()
        .verbose(false)
        .eps_abs(EPS)
        .eps_rel(EPS)
        .max_iter(CAP)
        .adaptive_rho_interval(Some(25));
    let mut prob = Problem::new(&d.p, &d.q, &d.a, &d.l, &d.u, &settings).expect("osqp setup");
    let status = prob.solve();
    let it = status.iter();
    match status {
        Status::Solved(_) => Some(it),
        _ => None,
    }
}

fn show(v: Option<u32>) -> String {
    v.map_or("cap".to_string(), |n| n.to_string())
}

fn main() {
    let qps = collect();
    let settings = LqpSettings {
        eps_abs: EPS,
        eps_rel: EPS,
        max_iterations: CAP,
        ..LqpSettings::defaults()
    };
    let mut ws = Box::new(LqpWorkspace::new());
    println!("ADMM iterations to eps {EPS:e} (cap {CAP}), last QP of reference-loop cycles 5, 15, ..., 95");
    println!("{:>6} {:>10} {:>10}", "cycle", "lab2car", "osqp 0.6");
    for (j, p) in qps.iter().enumerate() {
        let info = solve(p, &settings, &mut ws, false);
        let ours = (info.status == LqpStatus::Solved).then_some(info.iterations);
        println!(
            "{:>6} {:>10} {:>10}",
            10 * j + 5,
            show(ours),
            show(osqp_iterations(p))
        );
    }
}
