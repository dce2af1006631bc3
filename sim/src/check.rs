//! The independent output checker (`lab2car-check`, issues 11 and 16) on
//! every plan of the closed loop, through its one adapter
//! (`lab2car_check::lab2car`), and the per-run tally of what it finds
//! (`PlanCounts`).

use lab2car::maneuver::EgoState;
use lab2car::mpc::output::Output;
use lab2car::obstacles::ObstacleSet;
use lab2car::{Params, Status};
use lab2car_check as chk;
use lab2car_check::lab2car::Checked;

use crate::results::PlanCounts;
use crate::world::Grid;

/// Overlap [m] of the footprint with an obstacle or a blocked cell above
/// which a plan reported as success is counted (`PlanCounts::overlap_*`).
pub const OVERLAP_TOLERANCE: f64 = 0.05;

/// The checker's tolerances in the closed loop: the defaults of
/// `lab2car_check::Tolerances`, overlaps up to `OVERLAP_TOLERANCE`.
pub fn tolerances() -> chk::Tolerances {
    chk::Tolerances {
        obstacle_penetration: OVERLAP_TOLERANCE,
        map_penetration: OVERLAP_TOLERANCE,
        ..chk::Tolerances::default()
    }
}

/// Runs the checker on one output. `obstacles` and `map` are those the
/// plan is to be checked against (None: not checked); `sketch` the
/// planner's waypoints (x, y), which set the loop bound
/// (`Tolerances::following`: a plan may turn as much as its sketch).
pub fn check_output(
    sketch: &[[f64; 2]],
    params: &Params,
    ego: &EgoState,
    obstacles: Option<&ObstacleSet>,
    map: Option<&Grid>,
    out: &Output,
) -> chk::Report {
    let mut c = Checked::new(params, ego, sketch);
    c.obstacles = obstacles;
    c.raster = map.map(|g| chk::Raster {
        cells: &g.cells,
        width: g.width,
        height: g.height,
        resolution: g.resolution,
        origin_x: g.origin_x,
        origin_y: g.origin_y,
    });
    c.tolerances = tolerances();
    c.check(out)
}

/// Adds one checked plan with status `status` to `counts`. With
/// `L2C_CHECK_LOG` set in the environment, every checked plan is also
/// printed to stderr (one `l2c-check` line: status, then each failed check
/// with its value and point index, or `passed`).
pub fn tally(counts: &mut PlanCounts, report: &chk::Report, status: Status) {
    if std::env::var_os("L2C_CHECK_LOG").is_some() {
        let failed: Vec<String> = report
            .checks()
            .iter()
            .filter(|(_, c)| !c.pass)
            .map(|(n, c)| format!("{n}={:.4e}@{:?}", c.value, c.at))
            .collect();
        let failed = if failed.is_empty() {
            "passed".to_string()
        } else {
            failed.join(" ")
        };
        eprintln!("l2c-check {status:?} {failed}");
    }
    counts.checked += 1;
    let add = |c: &mut u32, failed: bool| *c += u32::from(failed);
    add(&mut counts.off_ego, !report.starts_at_ego());
    add(&mut counts.non_finite, !report.finite.pass);
    add(
        &mut counts.limit_speed,
        !(report.speed_min.pass && report.speed_max.pass),
    );
    add(&mut counts.limit_accel, !report.accel.pass);
    add(&mut counts.limit_jerk, !report.jerk.pass);
    add(&mut counts.limit_steer, !report.steer.pass);
    add(&mut counts.limit_steer_rate, !report.steer_rate.pass);
    add(
        &mut counts.limit_lateral,
        !(report.lateral_accel.pass && report.lateral_accel_path.pass),
    );
    add(&mut counts.limit_loop, !report.heading_range.pass);
    add(
        &mut counts.non_kinematic,
        !report.kinematically_consistent(),
    );
    let success = matches!(status, Status::Ok | Status::StationarySketch);
    add(
        &mut counts.overlap_obstacle,
        success && !report.obstacle.pass,
    );
    add(&mut counts.overlap_map, success && !report.map.pass);
}
