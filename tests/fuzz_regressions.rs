//! Regression tests of the fuzz targets in `fuzz/` (cargo-fuzz, libFuzzer).
//!
//! Every input replays through the fuzz harness itself (`fuzz/src/harness.rs`,
//! included below by `#[path]`), so the bytes are mapped to exactly the
//! inputs the fuzzer built and the same contract is checked: no panic, a
//! known status, the output untouched on an error, a finite trajectory
//! within the jerk and steer-rate limits on success, bit-identical replays.
//!
//! Crash inputs found by the fuzzer are saved in `fuzz/regressions/` and get
//! one test each below; the seed tests keep the harness itself compiled and
//! working from `cargo test`.

#[path = "../fuzz/src/harness.rs"]
mod harness;

/// Seeds of the fuzz corpus: whole scenes (sketch, obstacles, raster).
#[test]
fn plan_seeds_keep_the_contract() {
    harness::run_plan(include_bytes!("../fuzz/seeds/plan/seed-03"));
    harness::run_plan(include_bytes!("../fuzz/seeds/plan/seed-07"));
}

#[test]
fn fit_baseline_seeds_keep_the_contract() {
    for seed in [
        &include_bytes!("../fuzz/seeds/fit_baseline/seed-00")[..],
        &include_bytes!("../fuzz/seeds/fit_baseline/seed-01")[..],
        &include_bytes!("../fuzz/seeds/fit_baseline/seed-02")[..],
        &include_bytes!("../fuzz/seeds/fit_baseline/seed-03")[..],
    ] {
        harness::run_fit_baseline(seed);
    }
}

/// Seeds of the placement target: the sketch ahead of, behind, beside,
/// reversed against, rotated about or far from the ego.
#[test]
fn placement_seeds_keep_the_contract() {
    for seed in [
        &include_bytes!("../fuzz/seeds/placement/seed-00")[..],
        &include_bytes!("../fuzz/seeds/placement/seed-01")[..],
        &include_bytes!("../fuzz/seeds/placement/seed-02")[..],
        &include_bytes!("../fuzz/seeds/placement/seed-03")[..],
        &include_bytes!("../fuzz/seeds/placement/seed-04")[..],
        &include_bytes!("../fuzz/seeds/placement/seed-05")[..],
    ] {
        harness::run_placement(seed);
    }
}

/// Edge inputs: empty, all zeros, all 0xFF (specials everywhere).
#[test]
fn degenerate_byte_strings_keep_the_contract() {
    for data in [&[][..], &[0u8; 64][..], &[0xFFu8; 512][..]] {
        harness::run_plan(data);
        harness::run_fit_baseline(data);
        harness::run_placement(data);
    }
}

/// Found by the `plan` target with the independent checker (10 minutes'
/// run, 257 executions): a `CONSTRAINT_VIOLATED` plan whose acceleration
/// reaches -6.389 m/s^2 at point 17 against `accel_min` = -6 (the header
/// promises the actuator limits on every success code). The same plan has
/// a lateral acceleration of 79 m/s^2, turns by 6.8 rad and jumps 3.3 m
/// between points 7 and 8 against the kinematic bicycle (issue 11 item 4).
/// Found on main at 7d48cce; passes since the physical-limits gate. Since
/// the ego's limits are checked (`L2C_ERR_EGO_LATERAL_ACCEL`) the harness
/// scales the decoded steering into the band, so this input now replays
/// the same scene from an ego steering within its limits (a `FALLBACK`
/// whose checks all hold).
#[test]
fn checker_accel_beyond_its_limit_on_a_violated_plan() {
    harness::run_plan(include_bytes!(
        "../fuzz/regressions/plan-checker-accel-a525fcaf"
    ));
}

/// Found by the `plan` target (strict checker, first 2.5 minutes of the
/// issue-16 run; minimised to 133 bytes): an `L2C_OK` plan (outcome
/// MAX_ITERATIONS) whose step 18 has v = 0.0124 m/s, a = -0.462 m/s^2,
/// jerk = 4 m/s^3: its chain dips to 0.0124 - 0.462^2 / 8 = -0.0143 m/s
/// inside the step and ends at about 0 (point 19: v = 0), while the
/// checker's bicycle stands at the dip and restarts when a turns positive
/// (0.0142 m/s at point 19). The known standstill dither (the OCP bounds v
/// only at the grid points), here 14 mm/s: counted by
/// `standstill_dither`, not a panic; it panics with `L2C_FUZZ_STRICT`.
#[test]
fn standstill_dither_is_counted_not_a_failure() {
    harness::run_plan(include_bytes!(
        "../fuzz/regressions/plan-standstill-dither-f9978c36"
    ));
}

/// Found by the `plan` target (strict checker, after 24 minutes and 7,591
/// executions of the issue-16 run): a `CONSTRAINT_VIOLATED` plan that
/// accelerates at 3 m/s^2 from 3.8 to 5.0 m/s while its steering returns
/// from the limit 0.6 rad at the rate limit 0.5 rad/s: at point 38 (v =
/// 4.958, steer -0.4392) v^2 tan|steer| / L = 4.053 m/s^2 against the
/// limit 4 (1.3 % over; the largest steering the limit allows there is
/// atan(4 (2.85) / 4.958^2) = 0.4341 rad, which the rate limit cannot
/// reach in time). The SQP's limit projection bounded the steering but not
/// the speed; it now bounds the jerk where the steering cannot return fast
/// enough (`project_limits`, test `accelerating_at_full_lock_slows_to_the_
/// speed_the_steering_can_follow` in `tests/limits.rs`), and the harness
/// again panics on the model's lateral acceleration beyond
/// `violation_tolerance` on every success code. (On the code since the
/// SQP's corner-curvature term this input's plan no longer reaches the
/// excess: 4.000 m/s^2 at the limit before the fix too.)
#[test]
fn lateral_limit_with_the_steering_at_its_rate() {
    harness::run_plan(include_bytes!(
        "../fuzz/regressions/plan-lateral-rate-8d495264"
    ));
}

/// Found by the `placement` target after 55 minutes of the issue-16 run:
/// a `FALLBACK` from v = 0.0005 m/s at a = -6 m/s^2, steer -0.6, dt 0.77
/// s. The checker's bicycle put the stop only to one of its 20 RK4
/// substeps (0.0385 s) and integrated the negative speeds of that substep
/// (4.4 mm back), turning the heading by 1.05e-3 rad against the plan's
/// standstill (tolerance 1e-3): a defect of the checker, which now locates
/// the stop at the chain's first zero crossing in closed form
/// (`a_stop_within_a_long_step_is_located_exactly` in `checker/tests`).
#[test]
fn checker_standstill_within_a_long_step() {
    harness::run_placement(include_bytes!(
        "../fuzz/regressions/placement-standstill-heading-ce9cc0dd"
    ));
}

/// Found by the `plan` target after 46 minutes of its second issue-16
/// run: a `CONSTRAINT_VIOLATED` plan at rest (v = 0, a = -0.04, jerk 4
/// m/s^3, steer 0.6) whose speed chain restarts within the step (v = 0.072
/// m/s at its end, 4.5 mm travelled) while its map-frame pose stayed put:
/// heading 1.09e-3 rad off the bicycle (tolerance 1e-3). A defect of the
/// library: `MapPose::advance` stood for the whole step from rest braking
/// ("a stop's acceleration stays <= 0 once at rest"), while the states'
/// speed restarts when the jerk turns the acceleration positive; it now
/// integrates the phases of `standstill_step` (move, stand, move), unit
/// test `a_restart_from_rest_within_the_step_moves_the_pose`.
#[test]
fn restart_from_rest_within_a_step_moves_the_pose() {
    harness::run_plan(include_bytes!(
        "../fuzz/regressions/plan-restart-heading-56e2a0e3"
    ));
}

/// Open (found by the `placement` target 70 s into its issue-16 run on
/// 6726d6c): an `L2C_OK` plan from v = 12.8 m/s braking at -4.35 m/s^2,
/// at the lateral limit (3.94 m/s^2, steering -0.595), whose heading turns
/// by 4.279 rad against the sketch's loop bound `Tolerances::following`
/// (its path's turn + pi / 2 = 4.248 rad). Not from this changes:
/// main at be7574e gives the same plan (4.278 rad). Diagnosis: the ego
/// stands 27 m from the sketch's start heading -2.81 rad (towards it), the
/// sketch leaves northwards (1.96 rad) and turns right by 2.68 rad to
/// -0.66; the plan joins it (a turn of 1.52 rad from the ego's heading to
/// the sketch's) and follows it, 4.28 rad in all. The loop bound counts
/// the sketch's own turn only, not the ego's connection to it: a defect of
/// the bound (`Tolerances::following` as the harness calls it), whose fix
/// is to measure the turn of the polyline from the ego (its position
/// along its heading) through the sketch.
#[test]
#[ignore = "open: the loop bound leaves out the ego's turn onto the sketch"]
fn open_placement_heading_range_beyond_the_sketch() {
    harness::run_placement(include_bytes!(
        "../fuzz/regressions/open/placement-heading-range-257ac279"
    ));
}
