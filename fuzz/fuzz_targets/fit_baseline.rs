//! Fuzz target: `l2c_fit_baseline` on parameter tweaks, a sketch and an
//! optional ego heading decoded from the bytes, then `l2c_spline_eval` /
//! `l2c_spline_project` on the result (see `fuzz/src/harness.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    lab2car_fuzz::harness::run_fit_baseline(data);
});
