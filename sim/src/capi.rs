//! lab2car through its C ABI, as a C or C++ stack calls it: a heap
//! `l2c_workspace` initialised in place by `l2c_init`, the warm start set by
//! `l2c_set_warm_start`, one cycle by `l2c_plan`. Record and replay use this
//! path, so a record from the field replays through the very entry point
//! that produced it.
//!
//! The only `unsafe` code of the simulation is here: each block calls one
//! exported function with pointers to live, aligned objects.

use std::alloc::{alloc_zeroed, dealloc, Layout};

use lab2car::ffi::{
    l2c_init, l2c_plan, l2c_set_warm_start, MapInput, PlanInput, WarmStartState,
    WorkspaceStorage as Workspace,
};
use lab2car::mpc::output::Output;
use lab2car::{Params, Status};

/// A heap-allocated, initialised `l2c_workspace`.
pub struct CWorkspace {
    ptr: *mut Workspace,
}

impl CWorkspace {
    /// Allocates a workspace and initialises it with `l2c_init`.
    pub fn new(params: &Params) -> Result<CWorkspace, Status> {
        let layout = Layout::new::<Workspace>();
        // SAFETY: the layout has a non-zero size (the workspace is ~520 KB).
        let ptr = unsafe { alloc_zeroed(layout) }.cast::<Workspace>();
        if ptr.is_null() {
            return Err(Status::ErrNullPointer);
        }
        let ws = CWorkspace { ptr };
        // SAFETY: `ptr` is writable, aligned memory of `sizeof(l2c_workspace)`
        // bytes, exclusively ours; `params` is a live, aligned object.
        let st = unsafe { l2c_init(ws.ptr, params) };
        if st == Status::Ok {
            Ok(ws)
        } else {
            Err(st)
        }
    }

    /// `l2c_set_warm_start`.
    pub fn set_warm_start(&mut self, warm: &WarmStartState) -> Status {
        // SAFETY: `self.ptr` is our initialised workspace (exclusive through
        // `&mut self`); `warm` is a live, aligned object.
        unsafe { l2c_set_warm_start(self.ptr, warm) }
    }

    /// `l2c_plan` on `input` into `out`.
    pub fn plan(&mut self, input: &PlanInput, out: &mut Output) -> Status {
        // SAFETY: as in `set_warm_start`; `input.map.cells`, when not NULL,
        // points to `width * height` bytes kept alive by the caller (see
        // `plan_input`), and `out` is a live, exclusive object.
        unsafe { l2c_plan(self.ptr, input, out) }
    }
}

impl Drop for CWorkspace {
    fn drop(&mut self) {
        // SAFETY: allocated in `new` with the same layout, freed once.
        unsafe { dealloc(self.ptr.cast::<u8>(), Layout::new::<Workspace>()) }
    }
}

/// The `l2c_map` description of a raster borrowed for the duration of a
/// call (the pointer is valid while `cells` is), or the "no map" value.
pub fn map_input(map: Option<&crate::world::Grid>) -> MapInput {
    match map {
        Some(g) => MapInput {
            cells: g.cells.as_ptr(),
            cells_len: g.cells.len(),
            width: g.width as u32,
            height: g.height as u32,
            resolution: g.resolution,
            origin_x: g.origin_x,
            origin_y: g.origin_y,
        },
        None => MapInput {
            cells: std::ptr::null(),
            cells_len: 0,
            width: 0,
            height: 0,
            resolution: 0.0,
            origin_x: 0.0,
            origin_y: 0.0,
        },
    }
}
