//! Input mapping and contract checks of the lab2car fuzz targets.
//!
//! `harness.rs` is also included by `tests/fuzz_regressions.rs` of the main
//! crate, so that every crash input replays through the same mapping.

pub mod harness;
