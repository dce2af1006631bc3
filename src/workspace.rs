//! The workspace: every buffer of the pipeline in one caller-owned object
//! (DESIGN.md, "The pipeline"). Its size is fixed at compile time so that C
//! can place it in a `static`; it is initialised in place by `l2c_init` and
//! never copied by value. Two workspaces never interact.

use crate::config::Params;
use crate::maneuver::ManeuverScratch;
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
}

impl Workspace {
    /// True once `l2c_init` succeeded on this workspace.
    pub fn is_initialised(&self) -> bool {
        self.magic == L2C_WORKSPACE_MAGIC
    }
}
