//! Adapter from lab2car's types to the independent output checker
//! (`lab2car-check`, issues 11 and 16), and the assertion every plan of
//! the integration tests goes through.

use lab2car::maneuver::EgoState;
use lab2car::mpc::output::{Output, L2C_OUTCOME_CONSTRAINT_VIOLATED, L2C_OUTCOME_FALLBACK};
use lab2car::obstacles::ObstacleSet;
use lab2car::Params;
use lab2car_check as chk;

/// The checker's vehicle geometry from lab2car's parameters.
pub fn vehicle(p: &Params) -> chk::Vehicle {
    chk::Vehicle {
        front_length: p.vehicle.front_length,
        rear_length: p.vehicle.rear_length,
        width: p.vehicle.width,
        wheelbase: p.vehicle.wheelbase,
    }
}

/// The checker's limits from lab2car's MPC parameters (the speed limit of
/// the input is a cost term in lab2car, not a hard limit: not checked).
pub fn limits(p: &Params) -> chk::Limits {
    let m = &p.mpc;
    chk::Limits {
        accel_min: m.accel_min,
        accel_max: m.accel_max,
        jerk_min: m.jerk_min,
        jerk_max: m.jerk_max,
        steer_max: m.steer_max,
        steer_rate_max: m.steer_rate_max,
        lateral_accel_max: m.lateral_accel_max,
        speed_max: f64::INFINITY,
    }
}

/// The checker's ego state.
pub fn ego(e: &EgoState) -> chk::EgoState {
    chk::EgoState {
        x: e.x,
        y: e.y,
        heading: e.heading,
        v: e.v,
        a: e.a,
        steer: e.steer,
    }
}

/// The plan's points (`count` of them).
pub fn plan_points(out: &Output) -> Vec<chk::PlanPoint> {
    let n = (out.count as usize).min(out.points.len());
    out.points[..n]
        .iter()
        .map(|q| chk::PlanPoint {
            t: q.t,
            x: q.x,
            y: q.y,
            yaw: q.yaw,
            v: q.v,
            a: q.a,
            steer: q.steer,
            jerk: q.jerk,
            steer_rate: q.steer_rate,
        })
        .collect()
}

/// The obstacle predictions: lab2car's step k is at the time of plan point k.
pub fn obstacles(set: &ObstacleSet) -> Vec<chk::Obstacle> {
    set.valid()
        .iter()
        .map(|ob| chk::Obstacle {
            id: ob.id,
            steps: ob.steps.iter().map(|s| s.valid_points().to_vec()).collect(),
        })
        .collect()
}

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

/// Runs the checker on one lab2car output.
pub fn check_output(
    params: &Params,
    e: &EgoState,
    set: &ObstacleSet,
    map: Option<chk::Raster<'_>>,
    out: &Output,
) -> chk::Report {
    let obs = obstacles(set);
    let scene = chk::Scene {
        ego: ego(e),
        vehicle: vehicle(params),
        limits: limits(params),
        obstacles: &obs,
        raster: map,
    };
    chk::check(&scene, &plan_points(out), &chk::Tolerances::default())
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
