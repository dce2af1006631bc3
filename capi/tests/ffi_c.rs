//! Runs the C11 and C++17 FFI tests (`ffi_tests/`: `test_ffi.c`,
//! `test_ffi.cpp`, `test_maneuver.c`, `test_maneuver.cpp`, `test_plan.c`,
//! `test_plan.cpp`, and `test_hpp.cpp` for the C++ wrapper) through
//! `make -C ffi_tests check`, so that `cargo test --workspace` covers the C
//! ABI as a C and a C++ compiler see it (ASan + UBSan, linked against the
//! release `liblab2car.a`).
//!
//! The Makefile builds the static library with a nested
//! `cargo build --release -p lab2car-capi`. That is safe while this test runs:
//! cargo releases its build lock before it runs test binaries, and the nested
//! build uses the release profile of the same target directory (`CARGO` and
//! `CARGO_TARGET_DIR`, when set, are passed through unchanged, so the same
//! toolchain and directory are used). Requires `make`, a C11 compiler (`cc`)
//! and a C++17 compiler (`c++`) with AddressSanitizer and UBSan.

use std::io::{BufRead, BufReader, Read};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::thread;

/// Forwards every line of `stream` to the test's output (captured by libtest
/// unless `--nocapture`, shown on failure) and returns them.
fn forward<R: Read + Send + 'static>(
    stream: R,
    to_stderr: bool,
) -> thread::JoinHandle<Vec<String>> {
    thread::spawn(move || {
        let mut lines = Vec::new();
        for line in BufReader::new(stream).lines() {
            let line = match line {
                Ok(l) => l,
                Err(_) => break,
            };
            if to_stderr {
                eprintln!("{line}");
            } else {
                println!("{line}");
            }
            lines.push(line);
        }
        lines
    })
}

/// The programs `make check` runs; each prints one summary line.
const TEST_PROGRAMS: [&str; 7] = [
    "test_ffi.c",
    "test_ffi.cpp",
    "test_maneuver.c",
    "test_maneuver.cpp",
    "test_plan.c",
    "test_plan.cpp",
    "test_hpp.cpp",
];

/// `"N passed, 0 failed"` with N > 0.
fn is_clean_summary(line: &str) -> bool {
    match line.trim().strip_suffix(" passed, 0 failed") {
        Some(n) => n.parse::<u64>().is_ok_and(|n| n > 0),
        None => false,
    }
}

#[test]
fn c_and_cpp_ffi_tests_pass() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let root = root.canonicalize().expect("repository root");
    let ffi_tests = root.join("ffi_tests");
    assert!(
        ffi_tests.join("Makefile").is_file(),
        "missing {}",
        ffi_tests.join("Makefile").display()
    );

    let make = std::env::var_os("MAKE").unwrap_or_else(|| "make".into());
    let mut cmd = Command::new(&make);
    cmd.arg("-C").arg(&ffi_tests).arg("check");
    cmd.current_dir(&root);
    // The same cargo binary (and so toolchain) for the nested build. Cargo
    // sets CARGO for test processes; keep a caller's override if any.
    if let Some(cargo) = std::env::var_os("CARGO") {
        cmd.env("CARGO", cargo);
    }
    // A jobserver of an outer make does not belong to this child.
    cmd.env_remove("MAKEFLAGS")
        .env_remove("MFLAGS")
        .env_remove("MAKELEVEL");
    cmd.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());

    let mut child = cmd.spawn().unwrap_or_else(|e| {
        panic!(
            "cannot run `{} -C {} check`: {e}",
            make.to_string_lossy(),
            ffi_tests.display()
        )
    });
    let out = forward(child.stdout.take().expect("stdout"), false);
    let err = forward(child.stderr.take().expect("stderr"), true);
    let status = child.wait().expect("wait for make");
    let out = out.join().expect("stdout reader");
    let _ = err.join().expect("stderr reader");

    assert!(
        status.success(),
        "`make -C ffi_tests check` failed: {status}"
    );
    let summaries: Vec<&String> = out.iter().filter(|l| is_clean_summary(l)).collect();
    assert_eq!(
        summaries.len(),
        TEST_PROGRAMS.len(),
        "expected a \"N passed, 0 failed\" line from each of {TEST_PROGRAMS:?}, got {summaries:?}"
    );
}
