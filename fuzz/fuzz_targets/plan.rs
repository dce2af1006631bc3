//! Fuzz target: `l2c_plan` on a whole `l2c_input` decoded from the bytes
//! (see `fuzz/src/harness.rs` for the mapping and the checked contract).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    lab2car_fuzz::harness::run_plan(data);
});
