//! Stack high-water-mark measurement.
//!
//! cortex-m-rt's `paint-stack` feature makes the Reset handler fill the whole
//! stack region `[_stack_end, _stack_start)` with `STACK_PAINT_VALUE`
//! (0xCCCC_CCCC) in assembly, before any Rust code runs. Stack use scrubs the
//! paint; the lowest word that no longer holds the pattern is the deepest point
//! the stack has reached.
//!
//! * [`peak_bytes`]: deepest stack use since reset, in bytes below
//!   `_stack_start` (includes start-up code, `hprintln!` formatting, ...).
//! * [`measure`]: peak stack used by one closure, in bytes below the SP at
//!   the call -- repaints the free stack below the current SP first, so it can
//!   be used for any number of library calls in a row.
//!
//! Caveat: a frame that reserves stack but never writes its deepest words is
//! under-counted by those words (inherent to painting). Interrupts are not
//! enabled in this firmware, so nothing else uses the stack meanwhile.
//! The paint and scan loops are inline asm that use no stack themselves.

use core::arch::asm;
use core::sync::atomic::{AtomicUsize, Ordering};

pub use cortex_m_rt::STACK_PAINT_VALUE as PAINT;

unsafe extern "C" {
    static mut _stack_start: u32; // top of stack (initial SP), from link.x
    static mut _stack_end: u32; // lowest address the stack may use
}

/// Lowest scrubbed address seen before a `measure` repaint erased it.
static LOWEST_SEEN: AtomicUsize = AtomicUsize::new(usize::MAX);

#[inline(always)]
pub fn stack_top() -> usize {
    core::ptr::addr_of!(_stack_start) as usize
}

#[inline(always)]
pub fn stack_bottom() -> usize {
    core::ptr::addr_of!(_stack_end) as usize
}

/// Total size of the stack region in bytes.
pub fn size_bytes() -> usize {
    stack_top() - stack_bottom()
}

/// Current stack pointer.
#[inline(always)]
pub fn sp() -> usize {
    let sp: usize;
    unsafe { asm!("mov {}, sp", out(reg) sp, options(nomem, nostack, preserves_flags)) };
    sp
}

/// Address of the lowest word in the stack region that is not the paint
/// pattern (or `stack_top()` if the whole region is still painted).
/// Scans upwards from `_stack_end`; uses no stack itself.
#[inline(always)]
fn lowest_used() -> usize {
    let mut p = stack_bottom();
    let top = stack_top();
    unsafe {
        asm!(
            "2:",
            "cmp {p}, {top}",
            "bhs 3f",
            "ldr {w}, [{p}]",
            "cmp {w}, {paint}",
            "bne 3f",
            "adds {p}, {p}, #4",
            "b 2b",
            "3:",
            p = inout(reg) p,
            top = in(reg) top,
            paint = in(reg) PAINT,
            w = out(reg) _,
            options(readonly, nostack),
        );
    }
    p
}

/// Repaint `[_stack_end, SP)` -- strictly below the current stack pointer, so
/// no live frame is touched. Uses no stack itself.
#[inline(always)]
fn repaint_below_sp() {
    unsafe {
        asm!(
            "mov {end}, sp",
            "2:",
            "cmp {p}, {end}",
            "bhs 3f",
            "str {v}, [{p}], #4",
            "b 2b",
            "3:",
            p = inout(reg) stack_bottom() => _,
            end = out(reg) _,
            v = in(reg) PAINT,
            options(nostack),
        );
    }
}

/// Deepest stack use since reset, in bytes (`_stack_start` - lowest used).
#[inline(never)]
pub fn peak_bytes() -> usize {
    let low = lowest_used().min(LOWEST_SEEN.load(Ordering::Relaxed));
    stack_top() - low
}

/// Run `f` and return its result together with the peak number of stack bytes
/// it used below the stack pointer at the call (its own frames, callees, and
/// one small trampoline frame: a few words of overhead).
#[inline(never)]
pub fn measure<R>(f: impl FnOnce() -> R) -> (R, usize) {
    // Remember the global high-water mark before repainting destroys it.
    let low = lowest_used();
    if low < LOWEST_SEEN.load(Ordering::Relaxed) {
        LOWEST_SEEN.store(low, Ordering::Relaxed);
    }
    repaint_below_sp();
    let base = sp();
    // Call through a never-inlined trampoline: otherwise `f` (and whatever
    // LTO inlines into it) could get its locals in *this* frame, above
    // `base`, and they would not be counted.
    let r = core::hint::black_box(call_outlined(f));
    let used = base.saturating_sub(lowest_used());
    (r, used)
}

#[inline(never)]
fn call_outlined<R>(f: impl FnOnce() -> R) -> R {
    f()
}
