//! `l2c_plan` benchmark: the reference problem (16-waypoint sketch,
//! 16 obstacles x 41 steps x 8 hull points, 800 x 160 raster at 0.25 m) in
//! a closed loop of 300 cycles at 10 Hz (three 10 s runs, the raster being
//! 200 m long): each cycle re-sketches from the ego, shifts the obstacle
//! predictions to the current time, plans, and advances the ego along the
//! plan by 0.1 s. Prints the median and p99 of the whole plan and of each
//! stage (fit, extraction, MPC), the SQP / QP iteration counts and the
//! outcomes, each loop with the interior-point QP solver and with the ADMM
//! (the default). Wall-clock figures on a shared machine; the worst case is
//! measured as an instruction count (`benches/instructions.sh`).
//!
//! Run: `cargo bench --bench plan` (`PLAN_SQP_CAP`, `PLAN_ADMM_CAP` override
//! the SQP and ADMM iteration caps of the reference parameters).

use lab2car::maneuver::{extract_maneuver, ManeuverInput};
use lab2car::mpc::solve::{solve_maneuver, MpcScratch};
use lab2car::obstacles::ObstacleSet;
use lab2car::raster::RasterView;
use lab2car::{fit_baseline, Status};
use std::hint::black_box;
use std::time::Instant;

#[path = "reference_scene.rs"]
mod reference_scene;
use reference_scene::{reference, reference_obstacles_at};
#[path = "closed_loop.rs"]
mod closed_loop;
use closed_loop::{advance, lead_car_at, loop_params, percentile, sketch_from, Buffers};

fn main() {
    use lab2car::config::{L2C_QP_SOLVER_ADMM, L2C_QP_SOLVER_IPM};
    for (solver, label) in [(L2C_QP_SOLVER_IPM, "IPM"), (L2C_QP_SOLVER_ADMM, "ADMM")] {
        run_loop(
            &format!("reference problem (16 obstacles, StayAhead), QP solver {label}"),
            &reference_obstacles_at,
            None,
            solver,
        );
        run_loop(
            &format!("lead car braking to a stop (StayBehind: feasible), QP solver {label}"),
            &lead_car_at,
            Some(lab2car::config::Configuration::StayBehind),
            solver,
        );
    }
}

/// The closed loop on the reference scene's road with `obstacles_at`, in
/// the reference parameters' configuration or in `configuration`, with QP
/// solver `qp_solver` (`L2C_QP_SOLVER_*`).
fn run_loop(
    name: &str,
    obstacles_at: &dyn Fn(f64) -> Box<ObstacleSet>,
    configuration: Option<lab2car::config::Configuration>,
    qp_solver: u32,
) {
    let r = reference();
    let map = RasterView::new(&r.cells, 800, 160, 0.25, -50.0, -20.0).unwrap();
    let Buffers {
        mut baseline,
        mut scratch,
        mut maneuver,
        mut mpc,
        mut out,
    } = Buffers::new();
    let mut params = loop_params(r.params, configuration);
    params.mpc.qp_solver = qp_solver;
    let (mut t_fit, mut t_ext, mut t_mpc, mut t_all) = (vec![], vec![], vec![], vec![]);
    let (mut sqp_it, mut admm_it) = (vec![], vec![]);
    let mut outcomes = [0usize; 5];
    let mut errors = 0;
    for run in 0..3 {
        let mut ego = r.ego;
        *mpc = MpcScratch::new();
        for cycle in 0..100 {
            let time = run as f64 * 100.0 + 0.1 * cycle as f64;
            let sketch = sketch_from(ego.x);
            let obstacles = obstacles_at(0.1 * cycle as f64);
            let input = ManeuverInput {
                ego,
                speed_limit: 15.0,
                obstacles: obstacles.valid(),
                map: Some(map),
            };
            let t0 = Instant::now();
            let fit = fit_baseline(
                &mut baseline,
                &params,
                black_box(&sketch),
                Some(ego.heading),
            );
            let t1 = Instant::now();
            let st = extract_maneuver(&baseline, &params, &input, &mut scratch, &mut maneuver);
            let t2 = Instant::now();
            mpc.set_sketch(&baseline, &sketch);
            let st2 = solve_maneuver(
                &baseline,
                &params,
                &maneuver,
                &ego,
                time,
                fit == Status::StationarySketch,
                &mut mpc,
                &mut out,
            );
            let t3 = Instant::now();
            if !fit.is_success() || st != Status::Ok || !st2.is_success() {
                errors += 1;
                break;
            }
            t_fit.push((t1 - t0).as_secs_f64() * 1e6);
            t_ext.push((t2 - t1).as_secs_f64() * 1e6);
            t_mpc.push((t3 - t2).as_secs_f64() * 1e6);
            t_all.push((t3 - t0).as_secs_f64() * 1e6);
            sqp_it.push(out.stats.sqp_iterations as f64);
            admm_it.push(out.stats.admm_iterations as f64);
            outcomes[(out.outcome as usize).min(4)] += 1;
            ego = advance(&out, 0.1);
        }
    }
    let n = t_all.len();
    println!("plan closed loop, {name}: {n} cycles ({errors} errors)");
    for (name, v) in [
        ("l2c_plan (whole)", &mut t_all),
        ("  fit_baseline", &mut t_fit),
        ("  extract_maneuver", &mut t_ext),
        ("  mpc (sqp + output)", &mut t_mpc),
    ] {
        let med = percentile(v, 0.5);
        let p99 = percentile(v, 0.99);
        let max = percentile(v, 1.0);
        println!("{name:<22} median {med:8.1} us   p99 {p99:8.1} us   max {max:8.1} us");
    }
    println!(
        "SQP iterations median {} max {}; QP iterations median {} max {}",
        percentile(&mut sqp_it, 0.5),
        percentile(&mut sqp_it, 1.0),
        percentile(&mut admm_it, 0.5),
        percentile(&mut admm_it, 1.0)
    );
    println!(
        "outcomes: converged {} max_iterations {} violated {} fallback {} stop {}",
        outcomes[0], outcomes[1], outcomes[2], outcomes[3], outcomes[4]
    );
    let budget = 1000.0;
    println!(
        "target: median <= {budget} us (ratio {:.2}); workspace {} B",
        percentile(&mut t_all, 0.5) / budget,
        std::mem::size_of::<lab2car::ffi::WorkspaceStorage>()
    );
}
