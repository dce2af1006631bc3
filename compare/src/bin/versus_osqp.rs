//! LQP (ADMM + Riccati) against OSQP 0.6 (the `osqp` crate, bundled C
//! sources) on the same MPC-like QPs (`tests/lqp.rs`'s `mpc_problem` with
//! hard rows: N = 40, 6 states, 2 controls, 19-21 rows per stage, tube and
//! actuator bounds active at some stages). OSQP gets the stacked
//! formulation (dynamics as equality rows) with the same eps_abs = eps_rel
//! = 1e-3, polish on, at most 4000 iterations, rho 0.1, sigma 1e-6, alpha
//! 1.6, and a rho update every 25 iterations (instead of its time-based
//! default, for repeatability). Cold: a fresh `osqp::Problem` (setup +
//! solve, as every SQP subproblem is a new QP) against our cold solve;
//! warm: re-solve warm-started from the solution (OSQP set up once).
//! Prints medians, the ratio and both objectives. Needs cmake. Run (from
//! `compare/`): `cargo run --release --bin versus_osqp`.
#![allow(dead_code)]

#[allow(unused)]
#[path = "../../../tests/lqp.rs"]
mod cases;
#[path = "../osqp_data.rs"]
mod osqp_data;

use cases::*;
use lab2car::lqp::{solve, LqpProblem, LqpSettings, LqpStatus, LqpWorkspace};
use osqp::{Problem as OsqpProblem, Settings as OsqpSettings, Status};
use osqp_data::{osqp_data, OsqpData};
use std::hint::black_box;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn per_call(reps: u32, mut f: impl FnMut()) -> f64 {
    f();
    let t = Instant::now();
    for _ in 0..reps {
        f();
    }
    t.elapsed().as_secs_f64() / reps as f64
}

fn osqp_settings(s: &LqpSettings) -> OsqpSettings {
    OsqpSettings::default()
        .verbose(false)
        .eps_abs(s.eps_abs)
        .eps_rel(s.eps_rel)
        .eps_prim_inf(s.eps_prim_inf)
        .max_iter(s.max_iterations)
        .polish(s.polish)
        .rho(s.rho)
        .sigma(s.sigma)
        .alpha(s.alpha)
        .adaptive_rho_interval(Some(s.adaptive_rho_interval))
        .adaptive_rho_tolerance(s.adaptive_rho_tolerance)
}

fn osqp_new(d: &OsqpData, s: &OsqpSettings) -> OsqpProblem {
    OsqpProblem::new(&d.p, &d.q, &d.a, &d.l, &d.u, s).expect("osqp setup")
}

/// (objective, iterations, x, y) of a solve.
fn osqp_result(prob: &mut OsqpProblem) -> (f64, u32, Vec<f64>, Vec<f64>) {
    let status = prob.solve();
    let it = status.iter();
    match status {
        Status::Solved(sol) => (sol.obj_val(), it, sol.x().to_vec(), sol.y().to_vec()),
        other => panic!("osqp: {:?}", std::mem::discriminant(&other)),
    }
}

fn versus_osqp() {
    let mut rng = Lcg(0x05_9b);
    let problems: Vec<Box<LqpProblem>> =
        (0..20).map(|_| mpc_problem(&mut rng, Rows::Hard)).collect();
    let s = LqpSettings::defaults();
    let os = osqp_settings(&s);
    let os_warm = os.clone().warm_start(true);
    let mut ws = Box::new(LqpWorkspace::new());
    let (mut ours, mut theirs, mut ours_warm, mut theirs_warm) = (vec![], vec![], vec![], vec![]);
    let (mut it_ours, mut it_theirs, mut it_ours_warm, mut it_theirs_warm) =
        (vec![], vec![], vec![], vec![]);
    let (mut f_ours, mut f_theirs, mut f_diff) = (vec![], vec![], vec![]);
    for p in &problems {
        let q = stacked(p);
        let d = osqp_data(q.nv, &q.p, &q.q, &q.rows);
        ours.push(per_call(10, || {
            black_box(solve(p, &s, &mut ws, false));
        }));
        let info = solve(p, &s, &mut ws, false);
        assert_eq!(info.status, LqpStatus::Solved);
        it_ours.push(info.iterations as f64);
        let solved = ws.clone();
        ours_warm.push(per_call(10, || {
            ws.clone_from(&solved);
            black_box(solve(p, &s, &mut ws, true));
        }));
        ws.clone_from(&solved);
        it_ours_warm.push(solve(p, &s, &mut ws, true).iterations as f64);
        theirs.push(per_call(10, || {
            let mut prob = osqp_new(&d, &os);
            black_box(prob.solve());
        }));
        let mut prob = osqp_new(&d, &os);
        let (f, it, x, y) = osqp_result(&mut prob);
        it_theirs.push(it as f64);
        let mut prob = osqp_new(&d, &os_warm);
        theirs_warm.push(per_call(10, || {
            prob.warm_start(&x, &y);
            black_box(prob.solve());
        }));
        prob.warm_start(&x, &y);
        it_theirs_warm.push(osqp_result(&mut prob).1 as f64);
        f_ours.push(info.objective);
        f_theirs.push(f);
        f_diff.push((info.objective - f).abs() / f.abs().max(1.0));
    }
    let (o, t, ow, tw) = (
        median(ours),
        median(theirs),
        median(ours_warm),
        median(theirs_warm),
    );
    println!(
        "vs osqp 0.6 (20 MPC-like QPs, N=40, nx=6, nu=2, 19-21 hard rows/stage, eps 1e-3, polish): \
         cold: ours {:.1} us (median {} iterations), osqp setup+solve {:.1} us (median {} \
         iterations), ratio osqp/ours {:.2}; warm from the solution: ours {:.1} us ({} \
         iterations, incl. a workspace copy), osqp {:.1} us ({} iterations), ratio {:.2}; \
         median objectives ours {:.6} osqp {:.6}, median rel difference {:.1e}, max {:.1e}",
        o * 1e6,
        median(it_ours),
        t * 1e6,
        median(it_theirs),
        t / o,
        ow * 1e6,
        median(it_ours_warm),
        tw * 1e6,
        median(it_theirs_warm),
        tw / ow,
        median(f_ours),
        median(f_theirs),
        median(f_diff.clone()),
        f_diff.iter().cloned().fold(0.0, f64::max)
    );
}

fn main() {
    versus_osqp();
}
