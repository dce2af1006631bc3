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

/// Edge inputs: empty, all zeros, all 0xFF (specials everywhere).
#[test]
fn degenerate_byte_strings_keep_the_contract() {
    for data in [&[][..], &[0u8; 64][..], &[0xFFu8; 512][..]] {
        harness::run_plan(data);
        harness::run_fit_baseline(data);
    }
}

/// Found by the `plan` target with the independent checker (10 minutes'
/// run, 257 executions): a `CONSTRAINT_VIOLATED` plan whose acceleration
/// reaches -6.389 m/s^2 at point 17 against `accel_min` = -6 (the header
/// promises the actuator limits on every success code). The same plan has
/// a lateral acceleration of 79 m/s^2, turns by 6.8 rad and jumps 3.3 m
/// between points 7 and 8 against the kinematic bicycle (issue 11 item 4).
/// Found on main at 7d48cce; passes since the physical-limits gate.
#[test]
fn checker_accel_beyond_its_limit_on_a_violated_plan() {
    harness::run_plan(include_bytes!(
        "../fuzz/regressions/plan-checker-accel-a525fcaf"
    ));
}
