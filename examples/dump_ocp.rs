//! Writes the MPC reference problems of `tests/nlp_reference/` (see the
//! header of `tests/nlp_reference/solve_ipopt.py`): runs the whole plan on
//! every scene of `tests/nlp_reference/scenes.rs` and writes, per scene,
//! the OCP the SQP solved (parameters, x0, maneuver arrays, hard tubes,
//! curvature table) and the library's solution, as one JSON document.
//!
//! ```text
//! cargo run --release --example dump_ocp [-- OUT.json]
//! ```
//!
//! Default output: `tests/nlp_reference/problems.json`.

#[path = "../tests/nlp_reference/scenes.rs"]
mod scenes;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--settings") {
        // dump_ocp --settings SQP_ITERS ADMM_ITERS ADMM_TOL SQP_TOL [SCENE...]:
        // the merit of each scene under other solver settings (same OCP).
        let num = |i: usize| {
            args.get(i)
                .expect("missing setting")
                .parse::<f64>()
                .unwrap()
        };
        for sc in scenes::scenes() {
            if args.len() > 5 && !args[5..].contains(&sc.name) {
                continue;
            }
            let mut p = sc.params;
            p.mpc.sqp_max_iterations = num(1) as u32;
            p.mpc.admm_max_iterations = num(2) as u32;
            p.mpc.admm_tolerance = num(3);
            p.mpc.sqp_tolerance = num(4);
            let r = scenes::run(&sc, &p);
            println!(
                "{:<28} outcome {} sqp {:>2} admm {:>6} merit {:.12e} viol {:.2e}",
                sc.name,
                r.output.outcome,
                r.output.stats.sqp_iterations,
                r.output.stats.admm_iterations,
                r.output.stats.merit,
                r.output.stats.max_violation
            );
        }
        return;
    }
    let out = args
        .first()
        .cloned()
        .unwrap_or_else(|| "tests/nlp_reference/problems.json".to_string());
    let mut objects = Vec::new();
    for sc in scenes::scenes() {
        let r = scenes::run(&sc, &sc.params);
        eprintln!(
            "{:<28} status {:?} outcome {} sqp {} cost {:.6e} merit {:.6e} viol {:.2e}",
            sc.name,
            r.status,
            r.output.outcome,
            r.output.stats.sqp_iterations,
            r.output.stats.cost,
            r.output.stats.merit,
            r.output.stats.max_violation
        );
        objects.push(scenes::problem_json(&sc, &sc.params, &r));
    }
    let text = format!(
        "{{\"generator\":\"cargo run --release --example dump_ocp\",\"problems\":[\n{}\n]}}\n",
        objects.join(",\n")
    );
    std::fs::write(&out, text).expect("write problems.json");
    eprintln!("wrote {} problems to {out}", objects.len());
}
