//! How many ADMM iterations the MPC's QPs need: the last QP of every tenth
//! cycle of the plan benchmark's reference loop (`benches/closed_loop.rs`)
//! solved to eps_abs = eps_rel = 1e-4 (the MPC's tolerance) from a cold
//! start by this library's LQP and by OSQP 0.6 (Ruiz scaling on, polish
//! on, rho updates every 25 iterations) on the identical stacked QP
//! (`tests/lqp.rs`: dynamics as equality rows, explicit slacks for the
//! penalised rows), both capped at 20,000 iterations. Prints the iteration
//! counts (`cap` = not solved). This is why the MPC's defaults cap each QP
//! and run real-time iterations. Run:
//! `cargo run --release --example admm_iterations`.
#![allow(dead_code)]

#[allow(unused)]
#[path = "../tests/lqp.rs"]
mod cases;
#[path = "../benches/closed_loop.rs"]
mod closed_loop;
#[path = "../benches/reference_scene.rs"]
mod reference_scene;

use closed_loop::{advance, sketch_from};
use lab2car::lqp::{solve, LqpProblem, LqpSettings, LqpStatus, LqpWorkspace};
use lab2car::maneuver::{Maneuver, ManeuverInput, ManeuverScratch};
use lab2car::mpc::output::Output;
use lab2car::mpc::solve::MpcScratch;
use lab2car::plan::{plan, PlanBuffers};
use lab2car::raster::RasterView;
use lab2car::Baseline;
use osqp::{CscMatrix, Problem, Settings, Status};

const CAP: u32 = 20_000;
const EPS: f64 = 1e-4;

/// The last QP of cycles 5, 15, ..., 95 of the reference loop.
fn collect() -> Vec<Box<LqpProblem>> {
    let r = reference_scene::reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let mut baseline = Box::new(Baseline::zeroed());
    let mut scratch = Box::new(ManeuverScratch::ZEROED);
    let mut maneuver = Box::new(Maneuver::ZEROED);
    let mut mpc = Box::new(MpcScratch::new());
    let mut out = Box::new(Output::ZEROED);
    let mut ego = r.ego;
    let mut qps = vec![];
    for cycle in 0..100 {
        let t = 0.1 * cycle as f64;
        let obstacles = reference_scene::reference_obstacles_at(t);
        let input = ManeuverInput {
            ego,
            speed_limit: 15.0,
            obstacles: &obstacles,
            map: Some(map),
        };
        let mut b = PlanBuffers {
            params: &r.params,
            baseline: &mut baseline,
            maneuver_scratch: &mut scratch,
            maneuver: &mut maneuver,
            mpc: &mut mpc,
        };
        let st = plan(&mut b, &sketch_from(ego.x), &input, t, &mut out);
        assert!(st.is_success(), "cycle {cycle}: {st:?}");
        if cycle % 10 == 5 {
            qps.push(Box::new(mpc.sqp.problem));
        }
        ego = advance(&out, 0.1);
    }
    qps
}

/// CSC from (row, col, value) triplets without duplicates.
fn csc(nrows: usize, ncols: usize, mut t: Vec<(usize, usize, f64)>) -> CscMatrix<'static> {
    t.sort_by_key(|&(r, c, _)| (c, r));
    let mut indptr = vec![0usize; ncols + 1];
    let (mut indices, mut data) = (vec![], vec![]);
    for (r, c, v) in t {
        indptr[c + 1] += 1;
        indices.push(r);
        data.push(v);
    }
    for c in 0..ncols {
        indptr[c + 1] += indptr[c];
    }
    CscMatrix {
        nrows,
        ncols,
        indptr: indptr.into(),
        indices: indices.into(),
        data: data.into(),
    }
}

/// OSQP's iterations on the stacked form of `p`, or None at the cap.
fn osqp_iterations(p: &LqpProblem) -> Option<u32> {
    let q = cases::stacked(p);
    let mut at = vec![];
    let (mut l, mut u) = (vec![], vec![]);
    for (r, (row, lo, hi)) in q.rows.iter().enumerate() {
        for &(j, v) in row {
            at.push((r, j, v));
        }
        l.push(lo.max(-1e30));
        u.push(hi.min(1e30));
    }
    let pm = csc(q.nv, q.nv, q.p.clone());
    let am = csc(q.rows.len(), q.nv, at);
    let settings = Settings::default()
        .verbose(false)
        .eps_abs(EPS)
        .eps_rel(EPS)
        .max_iter(CAP)
        .adaptive_rho_interval(Some(25));
    let mut prob = Problem::new(&pm, &q.q, &am, &l, &u, &settings).expect("osqp setup");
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
