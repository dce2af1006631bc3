//! lab2car test firmware for QEMU `mps2-an500` (Cortex-M7, FPv5-D16 FPU).
//!
//! Prints f64 results as bit patterns: `F64 ...` self-checks of the FPU/libm
//! against known host values, then `BITS <label> <hex>` lines of the shared
//! reference scenario (src/scenario.rs; host/ prints the same lines on the
//! build machine and `.ci/firmware-run.sh` diffs them), `STACK fit_baseline
//! <n>` / `STACK project <n>` (peak stack of one call), `FIRMWARE OK`, and
//! `STACK_PEAK_BYTES <n>`, then exits QEMU via semihosting: exit code 0 on
//! success, 1 on panic / mismatch.
//!
//! Run: `cargo run --release` (from firmware/) or `.ci/firmware-run.sh`.
#![no_std]
#![no_main]

mod scenario;
mod stack;

use core::hint::black_box;
use core::panic::PanicInfo;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug::{self, EXIT_FAILURE, EXIT_SUCCESS};
use cortex_m_semihosting::{hio, hprintln};
use lab2car::{fit_baseline, Baseline, Params, Status};

/// Print `F64 <name> <16 hex digits>` and check against the IEEE-754 result
/// computed on the host (x86_64: same libm crate 0.2.16; IEEE ops for / and +).
fn check_f64(name: &str, value: f64, expected_bits: u64) -> bool {
    let bits = value.to_bits();
    let ok = bits == expected_bits;
    hprintln!(
        "F64 {} {:016x}{}",
        name,
        bits,
        if ok { "" } else { " MISMATCH" }
    );
    if !ok {
        hprintln!("  expected {:016x}", expected_bits);
    }
    ok
}

#[entry]
fn main() -> ! {
    hprintln!(
        "lab2car-firmware: stack {} bytes [{:#010x}, {:#010x}), sp {:#010x}",
        stack::size_bytes(),
        stack::stack_bottom(),
        stack::stack_top(),
        stack::sp()
    );

    // black_box keeps the inputs opaque so the operations run on the target
    // (FPU / libm), not in the compiler's constant folder.
    let two = black_box(2.0f64);
    let one = black_box(1.0f64);
    let three = black_box(3.0f64);
    let tiny = black_box(1e-310f64); // subnormal: catches flush-to-zero

    let mut ok = true;
    ok &= check_f64("sqrt(2)", libm::sqrt(two), 0x3ff6_a09e_667f_3bcd);
    ok &= check_f64("1/3", one / three, 0x3fd5_5555_5555_5555);
    ok &= check_f64("sin(1)", libm::sin(one), 0x3fea_ed54_8f09_0cee);
    // libm::exp(1) is 1 ulp above the correctly rounded e (glibc gives ...769);
    // the libm crate gives ...76a on the host too, so that is what we expect.
    ok &= check_f64("exp(1)", libm::exp(one), 0x4005_bf0a_8b14_576a);
    ok &= check_f64(
        "0.1+0.2",
        black_box(0.1f64) + black_box(0.2f64),
        0x3fd3_3333_3333_3334,
    );
    ok &= check_f64("1e-310/3", tiny / three, 0x0000_0622_d925_a20e);

    // Self-test of the stack probe: a call that writes a 1 KiB local buffer
    // must measure at least 1 KiB (plus a little frame overhead).
    let ((), used) = stack::measure(|| {
        let mut buf = [0u8; 1024];
        for (i, b) in buf.iter_mut().enumerate() {
            *b = black_box(i as u8);
        }
        black_box(&mut buf);
    });
    hprintln!("STACK_CALL selftest_1KiB {}", used);
    if !(1024..1024 + 256).contains(&used) {
        hprintln!("  stack probe self-test out of range");
        ok = false;
    }

    // Example of measuring the peak stack of a single call.
    let (v, used) = stack::measure(|| libm::sin(black_box(0.5f64)));
    hprintln!(
        "STACK_CALL libm::sin {} (result {:016x})",
        used,
        v.to_bits()
    );

    // ===================================================================
    // lab2car: the reference scenario shared with the host program
    // (src/scenario.rs; host/ prints the same BITS lines on x86_64).
    // ===================================================================
    // The baseline (tens of KiB, see the BASELINE line) lives in .bss (a
    // MaybeUninit static), not on the stack; `singleton!` hands out the one
    // &'static mut to it.
    let baseline: &'static mut Baseline = match cortex_m::singleton!(: Baseline = Baseline::zeroed())
    {
        Some(b) => b,
        None => panic!("baseline singleton taken twice"),
    };
    hprintln!(
        "BASELINE size_of {} bytes",
        core::mem::size_of::<Baseline>()
    );
    let outcome = scenario::run(baseline, &mut |label, bits| {
        hprintln!("BITS {} {:016x}", label, bits);
    });
    hprintln!(
        "SCENARIO digest {:016x} emitted {} failures {}",
        outcome.digest,
        outcome.emitted,
        outcome.failures
    );
    if outcome.failures != 0 {
        hprintln!("  scenario reported failures");
        ok = false;
    }

    // Peak stack of one fit (largest over the cases) and of one projection
    // (largest over every case's queries).
    let params = Params::default();
    let mut fit_peak = 0usize;
    let mut project_peak = 0usize;
    let mut index = 0;
    while let Some(case) = scenario::case(index) {
        let (status, used) = stack::measure(|| {
            fit_baseline(
                black_box(&mut *baseline),
                black_box(&params),
                black_box(&case.sketch),
                black_box(case.ego_heading),
            )
        });
        if status != Status::Ok {
            hprintln!("  {}: fit_baseline returned {:?}", case.name, status);
            ok = false;
        }
        fit_peak = fit_peak.max(used);
        for &(qx, qy) in scenario::queries(index, &case).iter() {
            let b: &Baseline = baseline;
            let (fp, used) = stack::measure(|| {
                black_box(b).project(black_box(qx), black_box(qy), b.projection_iterations)
            });
            black_box(fp);
            project_peak = project_peak.max(used);
        }
        index += 1;
    }
    hprintln!("STACK fit_baseline {}", fit_peak);
    hprintln!("STACK project {}", project_peak);

    // The maneuver scene (extraction with map and obstacles), bits and stack.
    let mem: &'static mut scenario::ManeuverMemory = match cortex_m::singleton!(: scenario::ManeuverMemory = scenario::ManeuverMemory::ZEROED)
    {
        Some(m) => m,
        None => panic!("maneuver memory singleton taken twice"),
    };
    let (moutcome, used) = stack::measure(|| {
        scenario::run_maneuver(black_box(&mut *mem), &mut |label, bits| {
            hprintln!("BITS {} {:016x}", label, bits);
        })
    });
    hprintln!(
        "MANEUVER digest {:016x} emitted {} failures {}",
        moutcome.digest,
        moutcome.emitted,
        moutcome.failures
    );
    if moutcome.failures != 0 {
        ok = false;
    }
    // The measured closure includes the semihosting prints of the BITS lines;
    // the extraction alone is measured below without them.
    let _ = used;
    let (_, extract_used) =
        stack::measure(|| scenario::run_maneuver(black_box(&mut *mem), &mut |_, _| {}));
    hprintln!("STACK extract_maneuver {}", extract_used);

    // A whole plan (fit, extraction, MPC; two warm-started cycles) on the
    // same scene: bits, digest and peak stack.
    let pm: &'static mut scenario::PlanMemory = match cortex_m::singleton!(: scenario::PlanMemory = scenario::PlanMemory::ZEROED)
    {
        Some(m) => m,
        None => panic!("plan memory singleton taken twice"),
    };
    let poutcome = scenario::run_plan(
        black_box(&mut *mem),
        black_box(&mut *pm),
        &mut |label, bits| {
            hprintln!("BITS {} {:016x}", label, bits);
        },
    );
    hprintln!(
        "PLAN digest {:016x} emitted {} failures {}",
        poutcome.digest,
        poutcome.emitted,
        poutcome.failures
    );
    if poutcome.failures != 0 {
        ok = false;
    }
    let (_, plan_used) = stack::measure(|| {
        scenario::run_plan(black_box(&mut *mem), black_box(&mut *pm), &mut |_, _| {})
    });
    hprintln!("STACK plan {}", plan_used);

    if !ok {
        panic!("self-checks failed (see MISMATCH / self-test lines above)");
    }

    hprintln!("FIRMWARE OK");
    hprintln!("STACK_PEAK_BYTES {}", stack::peak_bytes());
    debug::exit(EXIT_SUCCESS);
    loop {
        cortex_m::asm::bkpt();
    }
}

#[panic_handler]
fn panic(info: &PanicInfo) -> ! {
    // Use a fresh host stream, not hprintln!: the panic may have happened
    // inside hprintln!'s critical section (its RefCell is then borrowed).
    if let Ok(mut out) = hio::hstdout() {
        use core::fmt::Write;
        let _ = writeln!(out, "PANIC: {}", info);
    }
    debug::exit(EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}
