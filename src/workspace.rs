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
}

/// 8-byte words reserved for the MPC's memory inside `l2c_workspace`.
pub const L2C_MPC_STORAGE_WORDS: usize = 29_477;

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
