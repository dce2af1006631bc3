//! The C library of lab2car: `liblab2car.a` (firmware, C/C++ stacks) and
//! `liblab2car.so` (host FFI users such as Python's ctypes).
//!
//! All exported functions live in the core crate's `ffi` module; this crate
//! only links them into C artefacts and answers the panic-handler question:
//!
//! * on a hosted target (Linux), `std` is linked and provides the handler;
//!   the release profile uses `panic = "abort"`;
//! * on a bare-metal target (`target_os = "none"`), this crate defines a
//!   handler that spins, because a C firmware has no Rust runtime. No panic
//!   is reachable from the exported functions (CI links a program whose
//!   handler is an undefined symbol to prove it), so it never runs.
//!
//! A Rust firmware depends on the core rlib `lab2car` instead and keeps its
//! own `#[panic_handler]`.
#![no_std]
#![forbid(unsafe_code)]

#[cfg(not(target_os = "none"))]
extern crate std;

pub use lab2car_core::ffi::*;

#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
