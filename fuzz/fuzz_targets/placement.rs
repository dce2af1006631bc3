//! Fuzz target: `l2c_plan` with the sketch placed anywhere relative to the
//! ego (ahead, behind, beside, reversed, rotated, far away, with and
//! without timestamps); see `run_placement` in `fuzz/src/harness.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    lab2car_fuzz::harness::run_placement(data);
});
