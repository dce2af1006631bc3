//! The workspace: every buffer of the pipeline in one caller-owned object
//! (DESIGN.md, "The pipeline"). Its size is fixed at compile time so that C
//! can place it in a `static`; it is initialised in place by `l2c_init` and
//! never copied by value. Two workspaces never interact.

use crate::config::Params;
use crate::maneuver::{Maneuver, ManeuverScratch};
use crate::mpc::solve::MpcScratch;
use crate::spline::Baseline;

/// Value of `Workspace::magic` after `l2c_init` ("L2C" and the ABI version 1).
pub const L2C_WORKSPACE_MAGIC: u32 = 0x4C32_4301;

/// All memory of one planner instance. Treat as opaque: initialise with
/// `l2c_init`, then pass to the other functions. All-zero bytes are a valid
/// (uninitialised) value.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct Workspace {
    /// `L2C_WORKSPACE_MAGIC` once initialised.
    pub magic: u32,
    /// The validated parameters given to `l2c_init`.
    pub params: Params,
    /// The baseline of the last cycle.
    pub baseline: Baseline,
    /// Scratch of the maneuver extraction.
    pub maneuver: ManeuverScratch,
    /// The maneuver of the last `l2c_plan` (for drawing; valid = 1 after a plan).
    pub last_maneuver: Maneuver,
    /// MPC memory (opaque to C; see `MpcStorage`).
    pub mpc: MpcStorage,
    /// Number of `l2c_update_params` calls since `l2c_init` (the
    /// parameters' generation); with the baseline's fingerprint it makes
    /// the stamp that ties a maneuver to the state it was extracted in.
    pub params_generation: u64,
}

impl Workspace {
    /// The stamp of the current state (`Maneuver::workspace_stamp`): the
    /// baseline's fingerprint mixed with the parameters' generation (never
    /// 0, the Rust API's unstamped value). It depends on the contents and
    /// the call sequence only (no address, no clock), so the same calls
    /// give the same stamps in every workspace and run (outputs stay
    /// bit-identical); a maneuver solves on a workspace that holds the
    /// bit-identical baseline it was extracted on, after as many parameter
    /// updates.
    pub fn stamp(&self) -> u64 {
        let mixed = self.baseline.fingerprint()
            ^ self.params_generation.wrapping_mul(0x9e37_79b9_7f4a_7c15);
        if mixed == 0 {
            1
        } else {
            mixed
        }
    }
}

/// 8-byte words reserved for the MPC's memory inside `l2c_workspace`.
pub const L2C_MPC_STORAGE_WORDS: usize = 28_805;

/// Total size budget of `l2c_workspace` (issue: at most 512 KiB).
///
/// cbindgen:ignore
pub const WORKSPACE_BUDGET_BYTES: usize = 512 * 1024;

/// Storage of the MPC's memory (an `MpcScratch`, whose layout is private):
/// opaque 64-bit words to C (so 8-byte aligned); all-zero is its initial value.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct MpcStorage {
    /// Opaque contents.
    pub words: [u64; L2C_MPC_STORAGE_WORDS],
}

const _: () = assert!(core::mem::size_of::<MpcScratch>() <= 8 * L2C_MPC_STORAGE_WORDS);
const _: () = assert!(core::mem::align_of::<MpcScratch>() <= 8);
const _: () = assert!(core::mem::size_of::<Workspace>() <= WORKSPACE_BUDGET_BYTES);

impl Workspace {
    /// True once `l2c_init` succeeded on this workspace.
    pub fn is_initialised(&self) -> bool {
        self.magic == L2C_WORKSPACE_MAGIC
    }
}
