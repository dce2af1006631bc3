//! The independent output checker (`lab2car-check`, issues 11 and 16) in
//! the integration tests: its one adapter (`lab2car_check::lab2car`) and the
//! assertion every plan of the integration tests goes through.

use lab2car::maneuver::EgoState;
use lab2car::mpc::output::{Output, L2C_OUTCOME_CONSTRAINT_VIOLATED, L2C_OUTCOME_FALLBACK};
use lab2car::obstacles::ObstacleSet;
use lab2car::{Params, Sketch};
use lab2car_check as chk;
use lab2car_check::lab2car::{sketch_points, Checked};

/// A raster (lab2car's cell convention, which the checker shares).
pub fn raster(
    cells: &[u8],
    width: usize,
    height: usize,
    resolution: f64,
    origin_x: f64,
    origin_y: f64,
) -> chk::Raster<'_> {
    chk::Raster {
        cells,
        width,
        height,
        resolution,
        origin_x,
        origin_y,
    }
}

/// Runs the checker on one lab2car output through the one adapter
/// (`lab2car_check::lab2car`), with the loop bound of the plan's sketch
/// (`Tolerances::following`).
pub fn check_output(
    params: &Params,
    e: &EgoState,
    sketch: &Sketch,
    set: &ObstacleSet,
    map: Option<chk::Raster<'_>>,
    out: &Output,
) -> chk::Report {
    let xy = sketch_points(sketch);
    let mut c = Checked::new(params, e, &xy);
    c.obstacles = Some(set);
    c.raster = map;
    c.check(out)
}

/// The contract every returned plan (`out.valid == 1`) is held to: point 0
/// is the ego, every vehicle limit holds and each point follows from the
/// one before under the kinematic bicycle. A plan whose outcome is
/// `CONSTRAINT_VIOLATED` or `FALLBACK` may overlap an obstacle or the map,
/// so overlaps are printed, not asserted; an overlap reported as success is
/// a failure of `collision_free` the tests assert themselves where they
/// expect it (`require_collision_free`).
///
/// With `L2C_CHECK_MEASURE=1` in the environment it only prints one
/// `checker-failures [what] outcome N: [names]` line per plan that fails a
/// check (overlaps included), for counting, and asserts nothing.
pub fn assert_plan_contract(what: &str, report: &chk::Report, out: &Output) {
    if std::env::var_os("L2C_CHECK_MEASURE").is_some() {
        let failures: Vec<String> = report
            .checks()
            .iter()
            .filter(|(_, c)| !c.pass)
            .map(|(n, c)| format!("{n}={:.4e}@{:?}", c.value, c.at))
            .collect();
        if !failures.is_empty() {
            eprintln!(
                "checker-failures [{what}] outcome {}: {failures:?}",
                out.outcome
            );
        }
        eprintln!("checker-plan [{what}]");
        return;
    }
    println!("checker [{what}] outcome {}:\n{report}", out.outcome);
    assert!(
        report.starts_at_ego(),
        "{what}: the plan does not start at the ego:\n{report}"
    );
    assert!(
        report.within_limits(),
        "{what}: the plan leaves the vehicle limits ({:?}):\n{report}",
        report.limit_failures()
    );
    assert!(
        report.kinematically_consistent(),
        "{what}: the plan does not follow the kinematic bicycle:\n{report}"
    );
}

/// Asserts that a plan reported as success (not `CONSTRAINT_VIOLATED`, not
/// `FALLBACK`) keeps its footprint off the obstacles and the map.
pub fn require_collision_free(what: &str, report: &chk::Report, out: &Output) {
    let admits_overlap =
        out.outcome == L2C_OUTCOME_CONSTRAINT_VIOLATED || out.outcome == L2C_OUTCOME_FALLBACK;
    if !admits_overlap {
        assert!(
            report.collision_free(),
            "{what}: outcome {} but the footprint overlaps:\n{report}",
            out.outcome
        );
    }
}
