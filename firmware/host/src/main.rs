//! Host half of the firmware parity check: runs the reference scenario of
//! `firmware/src/scenario.rs` (the very same file the firmware compiles) and
//! prints `BITS <label> <16 hex digits>` lines, which `.ci/firmware-run.sh`
//! diffs against the firmware's output under QEMU.
//!
//! Optional argument `--perturb LABEL`: flips the lowest bit of that one
//! value in the output (to check that the comparison catches a difference).

#[path = "../../src/scenario.rs"]
mod scenario;

use std::io::Write;

fn main() {
    let perturb = {
        let args: Vec<String> = std::env::args().collect();
        args.iter()
            .position(|a| a == "--perturb")
            .map(|i| args.get(i + 1).cloned().expect("--perturb needs a LABEL"))
    };
    let mut baseline = Box::new(lab2car::Baseline::zeroed());
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut perturbed = false;
    let outcome = scenario::run(&mut baseline, &mut |label, bits| {
        let bits = if perturb.as_deref() == Some(label) {
            perturbed = true;
            bits ^ 1
        } else {
            bits
        };
        writeln!(out, "BITS {label} {bits:016x}").expect("write stdout");
    });
    writeln!(
        out,
        "SCENARIO digest {:016x} emitted {} failures {}",
        outcome.digest, outcome.emitted, outcome.failures
    )
    .expect("write stdout");
    let mut mem = Box::new(scenario::ManeuverMemory::ZEROED);
    let moutcome = scenario::run_maneuver(&mut mem, &mut |label, bits| {
        let bits = if perturb.as_deref() == Some(label) {
            perturbed = true;
            bits ^ 1
        } else {
            bits
        };
        writeln!(out, "BITS {label} {bits:016x}").expect("write stdout");
    });
    writeln!(
        out,
        "MANEUVER digest {:016x} emitted {} failures {}",
        moutcome.digest, moutcome.emitted, moutcome.failures
    )
    .expect("write stdout");
    let mut pm = Box::new(scenario::PlanMemory::ZEROED);
    let poutcome = scenario::run_plan(&mut mem, &mut pm, &mut |label, bits| {
        let bits = if perturb.as_deref() == Some(label) {
            perturbed = true;
            bits ^ 1
        } else {
            bits
        };
        writeln!(out, "BITS {label} {bits:016x}").expect("write stdout");
    });
    writeln!(
        out,
        "PLAN digest {:016x} emitted {} failures {}",
        poutcome.digest, poutcome.emitted, poutcome.failures
    )
    .expect("write stdout");
    out.flush().expect("flush stdout");
    if let Some(label) = perturb {
        if !perturbed {
            eprintln!("--perturb: no label {label:?} was emitted");
            std::process::exit(2);
        }
    }
    if outcome.failures != 0 {
        eprintln!("scenario reported {} failures", outcome.failures);
        std::process::exit(1);
    }
}
