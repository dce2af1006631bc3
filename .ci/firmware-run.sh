#!/usr/bin/env bash
# Build firmware/ (Cortex-M7, release) and run it under QEMU mps2-an500.
#
# Usage: bash .ci/firmware-run.sh [OUTPUT_FILE]   (default: firmware/out.txt)
#
# - stdout of the firmware (semihosting) is written to OUTPUT_FILE and echoed;
# - exits with QEMU's exit code (the firmware's semihosting exit status:
#   0 = EXIT_SUCCESS, 1 = EXIT_FAILURE / panic; 124 = timeout);
# - fails if the output lacks "FIRMWARE OK".
# Env: FIRMWARE_TIMEOUT (seconds, default 120).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FW="$ROOT/firmware"
TARGET=thumbv7em-none-eabihf
OUT="${1:-$FW/out.txt}"
TIMEOUT="${FIRMWARE_TIMEOUT:-120}"

log() { printf '[firmware-run] %s\n' "$*" >&2; }

# 1. Rust target (no-op when already installed).
if ! rustup target list --installed | grep -qx "$TARGET"; then
    log "rustup target add $TARGET"
    rustup target add "$TARGET" >&2
fi

# 2. QEMU (last stdout line of install-qemu.sh is the binary's path).
QEMU="$(bash "$ROOT/.ci/install-qemu.sh" | tail -1)"
[[ -x "$QEMU" ]] || { log "install-qemu.sh gave no usable binary: '$QEMU'"; exit 1; }
log "QEMU: $QEMU ($("$QEMU" --version | head -1))"

# 3. Build. Run cargo from firmware/ so firmware/.cargo/config.toml applies
#    (target, -Tlink.x, target-cpu=cortex-m7); --manifest-path alone would not.
log "cargo build --release (firmware/)"
(cd "$FW" && cargo build --release --target "$TARGET" >&2)
ELF="$FW/target/$TARGET/release/lab2car-firmware"
[[ -f "$ELF" ]] || { log "no ELF at $ELF"; exit 1; }
if command -v llvm-size >/dev/null 2>&1; then
    llvm-size "$ELF" >&2 || true
fi

# 4. Run under QEMU with a timeout; QEMU's exit code is the firmware's.
mkdir -p "$(dirname "$OUT")"
log "running under QEMU (timeout ${TIMEOUT}s), output -> $OUT"
set +e
timeout "$TIMEOUT" "$QEMU" \
    -machine mps2-an500 -cpu cortex-m7 -nographic \
    -semihosting-config enable=on,target=native \
    -kernel "$ELF" </dev/null | tee "$OUT"
rc=${PIPESTATUS[0]}
set -e

if [[ $rc -ne 0 ]]; then
    [[ $rc -eq 124 ]] && log "QEMU timed out after ${TIMEOUT}s"
    log "FAILED: QEMU exit code $rc"
    exit "$rc"
fi
if ! grep -q '^FIRMWARE OK' "$OUT"; then
    log "FAILED: output lacks 'FIRMWARE OK'"
    exit 1
fi
log "OK ($(grep '^STACK_PEAK_BYTES' "$OUT" || echo 'no STACK_PEAK_BYTES line'))"
