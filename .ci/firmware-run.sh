#!/usr/bin/env bash
# Cortex-M7 checks of lab2car under QEMU mps2-an500, plus host parity and a
# link-time no-panic proof.
#
# Usage: bash .ci/firmware-run.sh [OUTPUT_FILE]   (default: firmware/out.txt)
#
#  1. firmware/ (Cortex-M7, release) is built and run under QEMU; its
#     semihosting stdout goes to OUTPUT_FILE. It must exit 0 and print
#     "FIRMWARE OK".
#  2. firmware/host/ (the same src/scenario.rs, built for this machine) is
#     built and run; stdout goes to OUTPUT_FILE with .txt -> .host.txt.
#  3. The `BITS <label> <hex>` lines of both are diffed: any difference fails.
#     Both Cargo.lock files must resolve the same libm version.
#  4. firmware/nopanic/ is linked with a panic handler that references an
#     undefined symbol (l2c_panic_is_reachable): the link succeeds only if no
#     panic path of the C ABI survives fat LTO. Controls first: the harness
#     alone must link, a deliberate panic (feature canary) must not. The proof
#     is built at every opt-level in NOPANIC_OPT_LEVELS. When it fails, the
#     surviving panic call sites are listed by .ci/panic-sites.sh (file:line and
#     inline chain, from a build whose handler is defined, feature diagnose) on
#     stdout and in OUTPUT_FILE with .txt -> .nopanic.txt. When it links, the
#     binary is also run under QEMU (exit 0 = every call returned Ok).
#
# Every step runs even if an earlier one failed; the summary at the end lists
# the failures. Exit status: 0 when all passed; QEMU's exit code when the
# firmware run failed (124 = timeout); 1 otherwise.
#
# Env: FIRMWARE_TIMEOUT  seconds per QEMU run (default 120)
#      NOPANIC_OPT_LEVELS opt-levels of the no-panic proof (default "s 3";
#                         "s" is the firmware's own profile)
#      HOST_PERTURB      LABEL: the host program flips the lowest bit of that
#                         one value (self-test: the parity diff must then fail)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FW="$ROOT/firmware"
TARGET=thumbv7em-none-eabihf
OUT="${1:-$FW/out.txt}"
HOST_OUT="${OUT%.txt}.host.txt"
[[ "$HOST_OUT" != "$OUT" ]] || HOST_OUT="$OUT.host.txt"
TIMEOUT="${FIRMWARE_TIMEOUT:-120}"
NOPANIC_OPT_LEVELS="${NOPANIC_OPT_LEVELS:-s 3}"
UNDEF_SYM=l2c_panic_is_reachable

log() { printf '[firmware-run] %s\n' "$*" >&2; }
FAILURES=()
fail() { FAILURES+=("$*"); log "FAILED: $*"; }
QEMU_RC=0

# An LLVM tool: from PATH, else rustup's llvm-tools component (if installed).
llvm_tool() {
    local name="$1" p
    if p="$(command -v "$name" 2>/dev/null)"; then printf '%s\n' "$p"; return 0; fi
    p="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/$name"
    [[ -x "$p" ]] && { printf '%s\n' "$p"; return 0; }
    return 1
}
SIZE_TOOL="$(llvm_tool llvm-size || true)"

text_size() { # ELF -> text bytes (llvm-size Berkeley format, first column)
    [[ -n "$SIZE_TOOL" && -f "$1" ]] || { echo "?"; return; }
    "$SIZE_TOOL" "$1" | awk 'NR == 2 { print $1 }'
}

run_qemu() { # ELF OUTFILE -> sets QEMU_STATUS
    set +e
    timeout "$TIMEOUT" "$QEMU" \
        -machine mps2-an500 -cpu cortex-m7 -nographic \
        -semihosting-config enable=on,target=native \
        -kernel "$1" </dev/null >"$2"
    QEMU_STATUS=$?
    set -e
    [[ $QEMU_STATUS -eq 124 ]] && log "QEMU timed out after ${TIMEOUT}s ($1)"
    return 0
}

# ------------------------------------------------------------------ 0. tools
if ! rustup target list --installed | grep -qx "$TARGET"; then
    log "rustup target add $TARGET"
    rustup target add "$TARGET" >&2
fi
QEMU="$(bash "$ROOT/.ci/install-qemu.sh" | tail -1)"
[[ -x "$QEMU" ]] || { log "install-qemu.sh gave no usable binary: '$QEMU'"; exit 1; }
log "QEMU: $QEMU ($("$QEMU" --version | head -1))"

# ------------------------------------------------------- 1. firmware in QEMU
# Run cargo from firmware/ so firmware/.cargo/config.toml applies (target,
# -Tlink.x, target-cpu=cortex-m7); --manifest-path alone would not.
ELF="$FW/target/$TARGET/release/lab2car-firmware"
FW_TEXT="?"
mkdir -p "$(dirname "$OUT")"
: >"$OUT"
log "cargo build --release (firmware/)"
rm -f "$ELF"
if (cd "$FW" && cargo build --release --target "$TARGET" >&2) && [[ -f "$ELF" ]]; then
    [[ -n "$SIZE_TOOL" ]] && "$SIZE_TOOL" "$ELF" >&2
    FW_TEXT="$(text_size "$ELF")"
    log "running firmware under QEMU (timeout ${TIMEOUT}s), output -> $OUT"
    run_qemu "$ELF" "$OUT"
    cat "$OUT"
    if [[ $QEMU_STATUS -ne 0 ]]; then
        QEMU_RC=$QEMU_STATUS
        fail "firmware: QEMU exit code $QEMU_STATUS"
    elif ! grep -q '^FIRMWARE OK' "$OUT"; then
        fail "firmware: output lacks 'FIRMWARE OK'"
    fi
else
    fail "firmware: build failed"
fi

# ------------------------------------------------------------ 2. host program
# firmware/host/.cargo/config.toml selects the host target and puts the build
# output in firmware/target/host/.
log "cargo build --release (firmware/host/)"
: >"$HOST_OUT"
HOST_ARGS=()
[[ -n "${HOST_PERTURB:-}" ]] && HOST_ARGS=(--perturb "$HOST_PERTURB") && log "HOST_PERTURB=$HOST_PERTURB"
if (cd "$FW/host" && cargo build --release >&2); then
    HOST_BIN="$(cd "$FW/host" && cargo build --release --message-format=json 2>/dev/null |
        sed -n 's/.*"executable":"\([^"]*\)".*/\1/p' | tail -1)"
    log "running $HOST_BIN, output -> $HOST_OUT"
    if ! "$HOST_BIN" "${HOST_ARGS[@]}" >"$HOST_OUT"; then
        fail "host: program failed"
    fi
else
    fail "host: build failed"
fi

# ------------------------------------------------------------------ 3. parity
lock_libm() { awk '/^name = "libm"$/ { getline; print $3 }' "$1" | tr -d '"' | sort -u | paste -sd, -; }
FW_LIBM="$(lock_libm "$FW/Cargo.lock" 2>/dev/null || true)"
HOST_LIBM="$(lock_libm "$FW/host/Cargo.lock" 2>/dev/null || true)"
if [[ -z "$FW_LIBM" || "$FW_LIBM" != "$HOST_LIBM" ]]; then
    fail "parity: libm versions differ (firmware '$FW_LIBM', host '$HOST_LIBM')"
fi
FW_BITS="$(grep '^BITS ' "$OUT" || true)"
HOST_BITS="$(grep '^BITS ' "$HOST_OUT" || true)"
N_FW=$(grep -c . <<<"$FW_BITS" || true)
N_HOST=$(grep -c . <<<"$HOST_BITS" || true)
PARITY="not checked"
if [[ $N_FW -eq 0 || $N_HOST -eq 0 ]]; then
    fail "parity: no BITS lines (firmware $N_FW, host $N_HOST)"
elif DIFF="$(diff <(printf '%s\n' "$FW_BITS") <(printf '%s\n' "$HOST_BITS"))"; then
    PARITY="identical ($N_FW BITS lines, libm $FW_LIBM)"
    log "parity: firmware == host, $N_FW BITS lines"
else
    PARITY="DIFFERENT"
    log "parity diff (< firmware, > host):"
    printf '%s\n' "$DIFF" | head -40 >&2
    fail "parity: firmware and host BITS differ ($(grep -c '^<' <<<"$DIFF") lines)"
fi

# ------------------------------------------------------- 4. no-panic proof
NP="$FW/nopanic"
NP_ELF="$FW/target/nopanic/$TARGET/release/lab2car-nopanic"
NP_RESULT=()
NP_REPORT="${OUT%.txt}.nopanic.txt"   # the panic sites, when the proof fails
: >"$NP_REPORT"

# Builds firmware/nopanic with FEATURES at OPT; prints the build log to
# $NP_LOG. Returns 0 if it linked, 2 if the link failed on $UNDEF_SYM, 1 on
# any other build failure.
NP_LOG="$(mktemp)"
trap 'rm -f "$NP_LOG"' EXIT
np_build() { # OPT FEATURES
    rm -f "$NP_ELF"
    local feat=()
    [[ -n "$2" ]] && feat=(--features "$2")
    if (cd "$NP" && CARGO_PROFILE_RELEASE_OPT_LEVEL="$1" \
            cargo build --release --target "$TARGET" "${feat[@]}") >"$NP_LOG" 2>&1 \
            && [[ -f "$NP_ELF" ]]; then
        return 0
    fi
    if grep -q "undefined symbol: $UNDEF_SYM" "$NP_LOG"; then return 2; fi
    return 1
}

NP_OK=1
log "no-panic: controls (harness-only must link, canary must not)"
if np_build s harness-only; then
    log "no-panic control: harness-only links"
else
    cat "$NP_LOG" >&2
    fail "no-panic: control 'harness-only' (no library calls) did not link: the detector itself is broken"
    NP_OK=0
fi
set +e; np_build s canary; rc=$?; set -e
if [[ $rc -eq 2 ]]; then
    log "no-panic control: canary fails to link on $UNDEF_SYM (as it must)"
else
    tail -20 "$NP_LOG" >&2
    fail "no-panic: control 'canary' (a deliberate panic) did not fail on $UNDEF_SYM (rc $rc): the detector is broken"
    NP_OK=0
fi

for opt in $NOPANIC_OPT_LEVELS; do
    log "no-panic proof: cargo build --release (firmware/nopanic/, opt-level=$opt, lto=fat, codegen-units=1, panic=abort)"
    set +e; np_build "$opt" ""; rc=$?; set -e
    case $rc in
    0)
        size="$(text_size "$NP_ELF")"
        run_qemu "$NP_ELF" /dev/null
        if [[ $QEMU_STATUS -eq 0 ]]; then
            NP_RESULT+=("opt-level=$opt: LINKS (no panic path survives), text $size B, QEMU run OK")
        else
            NP_RESULT+=("opt-level=$opt: LINKS (no panic path survives), text $size B, but QEMU run exit $QEMU_STATUS")
            fail "no-panic (opt-level=$opt): binary links but its QEMU run returned $QEMU_STATUS (a C ABI call did not return Ok)"
        fi
        ;;
    2)
        NP_RESULT+=("opt-level=$opt: LINK FAILED: a panic path of the library survives (undefined $UNDEF_SYM)")
        fail "no-panic (opt-level=$opt): the link failed on '$UNDEF_SYM': panic paths survive (sites below)"
        NP_OK=0
        grep -E 'undefined symbol|referenced by' "$NP_LOG" | head -4 >&2
        set +e; np_build "$opt" diagnose; drc=$?; set -e
        {
            echo "=== surviving panic call sites, opt-level=$opt (library frames, innermost first) ==="
            if [[ $drc -eq 0 ]]; then
                bash "$ROOT/.ci/panic-sites.sh" "$NP_ELF" 2>&1 || true
                run_qemu "$NP_ELF" /dev/null
                echo "  (diagnose build: QEMU exit $QEMU_STATUS; 0 = the calls return Ok and take no panic path for these inputs)"
            else
                echo "  diagnose build failed:"
                tail -20 "$NP_LOG"
            fi
        } | tee -a "$NP_REPORT"
        ;;
    *)
        NP_RESULT+=("opt-level=$opt: BUILD FAILED (not the panic check)")
        tail -30 "$NP_LOG" >&2
        fail "no-panic (opt-level=$opt): build failed for another reason (see log above)"
        NP_OK=0
        ;;
    esac
done

# ----------------------------------------------------------------- summary
echo
echo "==================== firmware-run summary ===================="
echo "digest        $(awk '$1 == "BITS" && $2 == "digest" { print $3 }' "$OUT") (firmware)  $(awk '$1 == "BITS" && $2 == "digest" { print $3 }' "$HOST_OUT") (host)"
echo "parity        $PARITY"
grep -E '^STACK' "$OUT" | sed 's/^/stack         /' || true
echo "text size     $FW_TEXT bytes (lab2car-firmware, llvm-size)"
for r in "${NP_RESULT[@]}"; do echo "no-panic      $r"; done
[[ -s "$NP_REPORT" ]] && echo "no-panic      panic call sites: $NP_REPORT"
if [[ ${#FAILURES[@]} -eq 0 ]]; then
    echo "result        OK"
    exit 0
fi
for f in "${FAILURES[@]}"; do echo "FAILED        $f"; done
[[ $QEMU_RC -ne 0 ]] && exit "$QEMU_RC"
exit 1
