//! The sizes table of `docs/performance.md` (bytes of every caller-owned C
//! struct and of the workspace's internal parts), rendered as the markdown
//! rows between the document's `BEGIN sizes` / `END sizes` markers. Shared
//! by `examples/sizes.rs` (which prints it) and `tests/performance_doc.rs`
//! (which checks that the document holds it).
#![allow(dead_code)]

use std::mem::size_of;

/// (what, bytes, note) per row.
pub fn rows() -> Vec<(&'static str, usize, String)> {
    vec![
        ("`l2c_params`", size_of::<lab2car::Params>(), String::new()),
        ("`l2c_sketch`", size_of::<lab2car::Sketch>(), String::new()),
        (
            "`l2c_baseline`",
            size_of::<lab2car::Baseline>(),
            "caller-owned; its tables are opaque words".into(),
        ),
        (
            "`l2c_obstacle`",
            size_of::<lab2car::obstacles::Obstacle>(),
            format!(
                "one prediction; the caller's array holds up to `L2C_MAX_OBSTACLES` = {}",
                lab2car::config::L2C_MAX_OBSTACLES
            ),
        ),
        (
            "`l2c_input`",
            size_of::<lab2car::ffi::PlanInput>(),
            "the predictions and the raster stay in the caller's memory".into(),
        ),
        (
            "`l2c_maneuver`",
            size_of::<lab2car::maneuver::Maneuver>(),
            String::new(),
        ),
        (
            "`l2c_output`",
            size_of::<lab2car::mpc::output::Output>(),
            String::new(),
        ),
        (
            "`l2c_warm_start`",
            size_of::<lab2car::mpc::solve::WarmStartState>(),
            String::new(),
        ),
        (
            "`l2c_workspace`",
            size_of::<lab2car::ffi::WorkspaceStorage>(),
            "opaque, `L2C_WORKSPACE_SIZE`".into(),
        ),
        (
            "workspace contents (internal)",
            size_of::<lab2car::workspace::Workspace>(),
            "of which the rows below".into(),
        ),
        (
            "in the workspace: the MPC scratch (the SQP's QP and its solver memory, warm start, curvature table)",
            size_of::<lab2car::mpc::solve::MpcScratch>(),
            String::new(),
        ),
        (
            "in the MPC scratch: the QP (`LqpProblem`)",
            size_of::<lab2car::lqp::LqpProblem>(),
            String::new(),
        ),
        (
            "in the MPC scratch: the QP solvers' memory (`LqpWorkspace`)",
            size_of::<lab2car::lqp::LqpWorkspace>(),
            String::new(),
        ),
        (
            "in the workspace: the last maneuver",
            size_of::<lab2car::maneuver::Maneuver>(),
            String::new(),
        ),
        (
            "in the workspace: the baseline",
            size_of::<lab2car::Baseline>(),
            String::new(),
        ),
        (
            "in the workspace: the extraction's scratch",
            size_of::<lab2car::maneuver::ManeuverScratch>(),
            String::new(),
        ),
    ]
}

/// The rows as markdown table lines, with the header.
pub fn markdown() -> String {
    let mut s = String::from("| what | bytes | note |\n| --- | ---: | --- |\n");
    for (what, bytes, note) in rows() {
        s.push_str(&format!("| {what} | {bytes} | {note} |\n"));
    }
    s
}
