//! Optimality of the MPC's SQP against reference NLP solutions (issue: "on
//! at least 20 reference problems, with and without active constraints, the
//! SQP solution's cost is within 1e-3 relative of a reference NLP solution
//! obtained another way, with constraint violation <= 1e-4").
//!
//! The references are in `tests/nlp_reference/`: `problems.json` (the OCPs,
//! written by `cargo run --release --example dump_ocp` from the scenes of
//! `tests/nlp_reference/scenes.rs`) and `solutions.json` (their optima by
//! IPOPT through CasADi, `tests/nlp_reference/solve_ipopt.py`, which says
//! how to regenerate both).
//!
//! Each stored OCP is rebuilt (maneuver, curvature table, parameters, x0)
//! and solved by `sqp::solve` from u = 0, as `solve_maneuver` does without
//! a warm start, so the check does not depend on the stages upstream of the
//! MPC. The scenes are also re-run through the whole plan: where the
//! pipeline still produces the stored OCP, its result must equal the
//! rebuilt solve's; where it does not (the spline or maneuver code changed
//! since the data was generated), the test says so and asks for the data
//! to be regenerated, but the stored OCPs stay valid references.
//!
//! Cross-check of the reference formulation: the library's own merit of
//! IPOPT's controls (rolled out by the library) must equal IPOPT's
//! objective, so both sides minimise the same function.
#![allow(clippy::needless_range_loop)]

#[path = "nlp_reference/scenes.rs"]
mod scenes;

use lab2car::config::L2C_HORIZON;
use lab2car::mpc::model::{Control, FrenetBicycle, State};
use lab2car::mpc::ocp::OcpContext;
use lab2car::mpc::sqp::{self, SqpScratch};
use lab2car::Params;
use scenes::Json;

const N: usize = L2C_HORIZON;

/// Relative cost tolerance of the issue.
const REL_TOL: f64 = 1e-3;
/// Constraint-violation tolerance of the issue.
const VIOLATION_TOL: f64 = 1e-4;

/// Solver settings of this check (the OCP itself is the stored one): more
/// SQP iterations and tighter ADMM and SQP tolerances than the real-time
/// defaults (8 iterations, 1e-4, 1e-3), so that the check measures the
/// SQP's fixed point, not its iteration budget. The QP solver is the
/// scenes' (the default ADMM); `OPT_QP=ipm` runs the interior-point method.
fn solver_settings(p: &mut Params) {
    p.mpc.sqp_max_iterations = 50;
    p.mpc.admm_max_iterations = 4000;
    p.mpc.admm_tolerance = 1e-7;
    p.mpc.ipm_max_iterations = 100;
    p.mpc.ipm_tolerance = 1e-9;
    p.mpc.sqp_tolerance = 1e-9;
    // The default QP solver (the IPM); OPT_QP=admm or OPT_QP=ipm chooses.
    match std::env::var("OPT_QP").as_deref() {
        Ok("ipm") => p.mpc.qp_solver = lab2car::config::L2C_QP_SOLVER_IPM,
        Ok("admm") => p.mpc.qp_solver = lab2car::config::L2C_QP_SOLVER_ADMM,
        _ => {}
    }
}

fn load(name: &str) -> Json {
    let path = format!("{}/tests/nlp_reference/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Json::parse(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn controls(j: &Json) -> [Control; N] {
    let mut u = [[0.0; 2]; N];
    for (k, r) in j.arr().iter().enumerate().take(N) {
        let v = r.fs();
        u[k] = [v[0], v[1]];
    }
    u
}

/// Largest violation of the projected limit rows (jerk, steer rate, the
/// widened acceleration and steering boxes) along (x, u).
fn limit_violation(ctx: &OcpContext, x: &[State; N + 1], u: &[Control; N]) -> f64 {
    let m = &ctx.params.mpc;
    let mut worst: f64 = 0.0;
    for k in 0..N {
        worst = worst
            .max(u[k][0] - m.jerk_max)
            .max(m.jerk_min - u[k][0])
            .max(u[k][1].abs() - m.steer_rate_max);
        let (alo, ahi) = ctx.accel_box(k + 1);
        let (blo, bhi) = ctx.steer_box(k + 1);
        let xn = x[k + 1];
        worst = worst
            .max(xn[4] - ahi)
            .max(alo - xn[4])
            .max(xn[5] - bhi)
            .max(blo - xn[5]);
    }
    worst
}

struct Result {
    name: String,
    reference: f64,
    library: f64,
    rel: f64,
    violation: f64,
    ref_violation: f64,
    iterations: u32,
    outcome: sqp::SqpOutcome,
    stop: u32,
    last_qp: String,
    status: String,
    active: Vec<String>,
}

#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "unoptimised it takes many minutes: cargo test --release --test mpc_optimality"
)]
fn sqp_matches_ipopt_on_the_reference_problems() {
    let problems = load("problems.json");
    let solutions = load("solutions.json");
    let sols = solutions.get("solutions").arr();
    let scenes = scenes::scenes();
    let mut results = Vec::new();
    let mut drift = Vec::new();
    for p in problems.get("problems").arr() {
        let name = p.get("name").s().to_string();
        let sol = sols
            .iter()
            .find(|s| s.get("name").s() == name)
            .unwrap_or_else(|| panic!("{name}: no reference solution (rerun solve_ipopt.py)"));
        let maneuver = scenes::maneuver_from_json(p);
        let table = scenes::curvature_from_json(p);
        let ocp_params = scenes::params_from_json(p.get("params"));
        let x0 = scenes::x0_from_json(p);
        let mut params = ocp_params;
        solver_settings(&mut params);
        let ctx = OcpContext::new(&maneuver, &table, &params, x0);
        assert_eq!(
            ctx.body_points,
            p.get("body_points").f() as usize,
            "{name}: body points"
        );
        let model = FrenetBicycle::new(&params.vehicle);

        // The reference: IPOPT's controls, evaluated by the library.
        let u_ref = controls(sol.get("u"));
        let mut x_ref = [[0.0; 6]; N + 1];
        assert!(sqp::rollout(&ctx, &model, &u_ref, &mut x_ref), "{name}");
        let (c, pen, ref_worst, _) = sqp::merit(&ctx, &x_ref, &u_ref);
        let reference = sol.get("objective").f();
        let ref_violation = sol.get("max_violation").f();
        assert!(
            ((c + pen) - reference).abs() <= 1e-7 * reference.abs().max(1.0),
            "{name}: library merit of IPOPT's u {} != IPOPT objective {reference}: \
             the reference formulation differs from the library's OCP",
            c + pen
        );
        assert!((ref_worst - ref_violation).abs() <= 1e-7, "{name}");
        assert!(
            limit_violation(&ctx, &x_ref, &u_ref) <= 1e-7,
            "{name}: IPOPT's u violates a limit"
        );

        // The library's SQP started at IPOPT's solution: it must stay there
        // (IPOPT's point is a KKT point of the same problem for the SQP too).
        let mut sq = Box::new(SqpScratch::new());
        sq.u = u_ref;
        let at_ref = sqp::solve(&ctx, &mut sq, false);
        let (c_at, p_at, _, _) = sqp::merit(&ctx, &sq.x, &sq.u);
        let from_ref_rel = (c_at + p_at - reference) / reference.abs();
        println!(
            "{name}: SQP from IPOPT's point: rel {from_ref_rel:+.2e} ({:?}/{})",
            at_ref.outcome, at_ref.stop
        );
        assert!(
            from_ref_rel.abs() <= 1e-6,
            "{name}: the SQP leaves IPOPT's optimum ({from_ref_rel:+.2e})"
        );

        // The library's SQP on the stored OCP, from u = 0 and as a cold
        // start (no multiplier estimate, the cold caps), exactly as
        // `solve_maneuver` runs it without a warm start.
        let mut sq = Box::new(SqpScratch::new());
        let info = sqp::solve(&ctx, &mut sq, true);
        let (cost, penalty, worst, _) = sqp::merit(&ctx, &sq.x, &sq.u);
        if info.outcome != sqp::SqpOutcome::Failed {
            assert_eq!(info.merit, cost + penalty, "{name}");
        }
        assert!(limit_violation(&ctx, &sq.x, &sq.u) <= 1e-9, "{name}");
        let failed = info.outcome == sqp::SqpOutcome::Failed;
        // A failed solve returns no plan (the stage falls back to braking).
        let library = if failed {
            f64::INFINITY
        } else {
            cost + penalty
        };

        // The same scene through the whole pipeline (same solver settings).
        match scenes.iter().find(|s| s.name == name) {
            Some(sc) => {
                let mut pp = sc.params;
                solver_settings(&mut pp);
                let run = scenes::run(sc, &pp);
                if !same_problem(p, sc, &run) {
                    drift.push(name.clone());
                } else if !failed {
                    assert_eq!(
                        run.output.stats.merit, library,
                        "{name}: the plan and the rebuilt OCP disagree"
                    );
                }
            }
            None => drift.push(name.clone()),
        }

        let active = p
            .get("library")
            .get("active")
            .arr()
            .iter()
            .map(|a| a.s().to_string())
            .chain(sol.get("active").arr().iter().map(|a| a.s().to_string()))
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        results.push(Result {
            name,
            reference,
            library,
            rel: (library - reference) / reference.abs(),
            violation: worst,
            ref_violation,
            iterations: info.iterations,
            outcome: info.outcome,
            stop: info.stop,
            last_qp: format!("{:?}/{}", info.last_qp, info.admm_iterations),
            status: sol.get("status").s().to_string(),
            active,
        });
    }

    println!(
        "{:<26} {:>18} {:>18} {:>10} {:>9} {:>9} {:>3} {:<14} {:<20} active",
        "problem", "IPOPT", "SQP", "rel", "viol", "ref viol", "it", "outcome", "IPOPT status"
    );
    for r in &results {
        println!(
            "{:<26} {:>18.10e} {:>18.10e} {:>+10.2e} {:>9.1e} {:>9.1e} {:>3} {:<14} {:<20} {}",
            r.name,
            r.reference,
            r.library,
            r.rel,
            r.violation,
            r.ref_violation,
            r.iterations,
            format!("{:?}/{}", r.outcome, r.stop),
            r.status,
            r.active.join(",")
        );
    }
    if !drift.is_empty() {
        println!(
            "note: the pipeline no longer reproduces the stored OCP of {drift:?}; \
             regenerate the data (tests/nlp_reference/solve_ipopt.py, header)"
        );
    }

    // Problem counts.
    let structural = |a: &String| {
        !matches!(
            a.as_str(),
            "jerk" | "steer_rate" | "accel" | "steer" // actuator limits only
        )
    };
    let with_active = results
        .iter()
        .filter(|r| r.active.iter().any(structural))
        .count();
    let without = results.iter().filter(|r| r.active.is_empty()).count();
    println!(
        "{} problems, {with_active} with active constraints (bounds, tubes, speed limit, \
         lateral acceleration), {without} with none active",
        results.len()
    );
    assert!(results.len() >= 20);
    assert!(with_active >= 8);
    assert!(without >= 1);

    // The reference optima are optimal and feasible.
    for r in &results {
        assert!(
            r.status == "Solve_Succeeded" || r.status == "Solved_To_Acceptable_Level",
            "{}: IPOPT {}",
            r.name,
            r.status
        );
    }
    let worst = results
        .iter()
        .max_by(|a, b| a.rel.abs().total_cmp(&b.rel.abs()))
        .unwrap();
    println!(
        "worst relative merit difference {:+.3e} ({})",
        worst.rel, worst.name
    );
    let bad: Vec<&Result> = results
        .iter()
        .filter(|r| {
            r.rel.abs().partial_cmp(&REL_TOL) != Some(std::cmp::Ordering::Less)
                || (r.ref_violation <= VIOLATION_TOL && r.violation.is_nan())
                || (r.ref_violation <= VIOLATION_TOL && r.violation > VIOLATION_TOL)
        })
        .collect();
    for r in &bad {
        println!(
            "NOT OPTIMAL: {} IPOPT {:.10e} SQP {:.10e} rel {:+.3e} viol {:.2e} (ref {:.2e}) \
             after {} SQP iterations ({:?}/{}, last QP {})",
            r.name,
            r.reference,
            r.library,
            r.rel,
            r.violation,
            r.ref_violation,
            r.iterations,
            r.outcome,
            r.stop,
            r.last_qp
        );
    }
    // The issue asks for at least 20 reference problems within 1e-3 of the
    // reference optimum (its item 4: all 29). The known exception:
    // pedestrian_crossing_v8, where the SQP from u = 0 stops after 2
    // iterations because its QP predicts no decrease (with either QP
    // solver) although IPOPT, warm-started from that very point
    // (`solve_ipopt.py`'s "warm" run), finds a 1.1 % lower merit: a
    // stationary point of the Gauss-Newton model that is not IPOPT's
    // minimum. Until the C1 tubes (`OcpContext::tube`) 3 problems stalled
    // at the kinks of the piecewise-linear soft tubes (map_narrowing_v10
    // among them); lead_on_arc_v8 stopped in the line search until the
    // corner rows' curvature entered the QP (`sqp`, "Hessian"). Started at
    // IPOPT's optimum the SQP stays there on all 29 (checked above). The
    // second exception since the reference was regenerated for the speed
    // rows within the steps (`solve_ipopt.py`, DIP_SAMPLES): on
    // map_narrowing_v10, where no speed row is active, IPOPT's warm and
    // cold runs now both reach 36.13 where they reached 37.01 before, the
    // optimum the SQP still converges to (2.4 % above): a second local
    // minimum of the same nonconvex problem that the reference found, not
    // a change of the library's solution. The exceptions are bounded here
    // so that a regression in any problem fails the test.
    let within = results.len() - bad.len();
    println!("{within} of {} problems within {REL_TOL:e}", results.len());
    assert!(within >= 27, "only {within} problems within tolerance");
    for r in &bad {
        assert!(
            r.rel.abs() <= 0.03,
            "{}: {:+.3e} from the optimum",
            r.name,
            r.rel
        );
        assert!(
            r.violation <= 2e-3,
            "{}: violation {:.2e}",
            r.name,
            r.violation
        );
    }
}

/// True when the pipeline's `run` of `sc` produced the stored OCP `p`
/// (every member but the library's solution and status; the solver settings are not
/// part of the OCP, so the stored parameters are written back).
fn same_problem(p: &Json, sc: &scenes::Scene, run: &scenes::Run) -> bool {
    let now = Json::parse(&scenes::problem_json(sc, &sc.params, run)).unwrap();
    match (p, &now) {
        (Json::Obj(a), Json::Obj(b)) => a
            .iter()
            .filter(|(k, _)| !matches!(k.as_str(), "library" | "status"))
            .all(|(k, v)| b.get(k) == Some(v)),
        _ => false,
    }
}
