#!/usr/bin/env bash
# List the panic call sites that survive in a linked (LTO) ELF, with source
# lines: which library code can still panic.
#
# Usage: bash .ci/panic-sites.sh ELF
#   e.g. (cd firmware/nopanic && cargo build --release --features diagnose)
#        bash .ci/panic-sites.sh firmware/target/nopanic/thumbv7em-none-eabihf/release/lab2car-nopanic
#
# Method: from `llvm-objdump -d`, the set P of functions that can reach the
# panic handler (rust_begin_unwind) through direct branches; every branch
# from non-core code into a core panic function (panic_bounds_check,
# slice_index_fail, panic_fmt, unwrap_failed, ...) is a "site". Each site is
# symbolized with its inline chain (innermost frame first, frames of the Rust
# sysroot omitted); "checked at" are the conditional branches that jump into
# the site's panic block, i.e. the bounds/arithmetic check itself (useful when
# the call's own line is 0). Indirect calls are not followed (best effort: the
# link-time proof in firmware/nopanic is the authority).
#
# Env: MCPU (default cortex-m7; without it llvm-objdump 14 mis-decodes FPv5
# instructions and loses Thumb alignment).
# Needs llvm-objdump and llvm-symbolizer (PATH or `rustup component add llvm-tools`).
set -euo pipefail

ELF="${1:?usage: panic-sites.sh ELF}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

llvm_tool() {
    local name="$1" p
    if p="$(command -v "$name" 2>/dev/null)"; then printf '%s\n' "$p"; return 0; fi
    p="$(rustc --print sysroot)/lib/rustlib/$(rustc -vV | sed -n 's/^host: //p')/bin/$name"
    [[ -x "$p" ]] && { printf '%s\n' "$p"; return 0; }
    return 1
}
OBJDUMP="$(llvm_tool llvm-objdump)" || { echo "llvm-objdump not found (rustup component add llvm-tools)" >&2; exit 1; }
SYMBOLIZER="$(llvm_tool llvm-symbolizer)" || { echo "llvm-symbolizer not found (rustup component add llvm-tools)" >&2; exit 1; }

# Rust legacy symbol names -> readable; absolute project paths -> relative.
clean() {
    sed -e 's/\$LT\$/</g; s/\$GT\$/>/g; s/\$u20\$/ /g; s/\$u5b\$/[/g; s/\$u5d\$/]/g' \
        -e 's/\$u3b\$/;/g; s/\$u7b\$/{/g; s/\$u7d\$/}/g; s/\$RF\$/\&/g; s/\$C\$/,/g' \
        -e 's/\.\./::/g; s/::h[0-9a-f]\{16\}//g; s/_<impl /<impl /g' -e "s#$ROOT/##g"
}

# Innermost frames outside the Rust sysroot: "file:line<TAB>function" lines.
frames() { # ADDR(hex, no 0x)
    "$SYMBOLIZER" --inlining --functions=linkage -C -e "$ELF" "0x$1" | paste - - |
        awk -F'\t' 'NF == 2 && $2 !~ /^\/rustc\// && $2 != "" { print $2 "\t" $1 }' | clean
}

"$OBJDUMP" -d --no-show-raw-insn -C --mcpu="${MCPU:-cortex-m7}" "$ELF" | awk '
    function hex(s,   i, c, v) {
        v = 0; s = tolower(s); sub(/^0x/, "", s)
        for (i = 1; i <= length(s); i++) { c = index("0123456789abcdef", substr(s, i, 1)); if (!c) break; v = v * 16 + c - 1 }
        return v
    }
    function infra(f) { return f ~ /^(core::|__rustc::|rust_begin_unwind)/ }
    /^[0-9a-f]+ <.*>:$/ {
        name = $0; sub(/^[0-9a-f]+ </, "", name); sub(/>:$/, "", name)
        if (name !~ /^\$/) fn = name       # skip ARM mapping symbols ($t, $d)
        next
    }
    /^ +[0-9a-f]+:/ {
        addr = $1; sub(/:$/, "", addr)
        mn = $2
        if (mn !~ /^(b|bl|blx|cbz|cbnz)(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)?(\.w|\.n)?$/) next
        if ($0 !~ /<[^>]+>/) next
        t = $0; sub(/^[^<]*</, "", t); sub(/>.*$/, "", t); sub(/\+0x[0-9a-f]+$/, "", t)
        ta = $0; if (!match(ta, /0x[0-9a-f]+ </)) next
        ta = substr(ta, RSTART, RLENGTH - 2)
        entry = ($0 !~ /<[^>]+\+0x[0-9a-f]+>/)    # a call/jump to a function entry
        n++; ea[n] = addr; ef[n] = fn; et[n] = t; eta[n] = hex(ta); cond[n] = (mn !~ /^bl/); ent[n] = entry
    }
    END {
        for (i = 1; i <= n; i++) {
            if (ef[i] ~ /rust_begin_unwind/) P[ef[i]] = 1
            if (et[i] ~ /rust_begin_unwind/) P[et[i]] = 1
        }
        do {
            changed = 0
            for (i = 1; i <= n; i++)
                if ((et[i] in P) && !(ef[i] in P) && et[i] != ef[i]) { P[ef[i]] = 1; changed = 1 }
        } while (changed)
        for (i = 1; i <= n; i++) {
            if (!(et[i] in P) || infra(ef[i]) || et[i] == ef[i] || et[i] ~ /^\$/) continue
            if (infra(et[i])) {
                print "site\t" ea[i] "\t" ef[i] "\t" et[i]
                a = hex(ea[i])
                # Branches into the panic block (<= 16 bytes before the call).
                for (j = 1; j <= n; j++)
                    if (cond[j] && eta[j] <= a && eta[j] >= a - 16 && j != i)
                        print "check\t" ea[i] "\t" ea[j]
            } else if (ent[i] && !((ef[i] SUBSEP et[i]) in seen)) {
                seen[ef[i], et[i]] = 1
                print "call\t" ef[i] "\t" et[i]
            }
        }
    }' >"${TMPDIR:-/tmp}/panic-sites.$$"
trap 'rm -f "${TMPDIR:-/tmp}/panic-sites.$$"' EXIT
DB="${TMPDIR:-/tmp}/panic-sites.$$"

nsites=$(grep -c '^site' "$DB" || true)
echo "$nsites panic call site(s) in $(clean <<<"$ELF"):"
grep '^site' "$DB" | while IFS=$'\t' read -r _ addr fn target; do
    chain="$(frames "$addr")"
    printf '  * %s  [%s]  (0x%s in %s)\n' "$(head -1 <<<"$chain" | cut -f1)" \
        "$(clean <<<"$target" | sed 's/.*:://')" "$addr" "$(clean <<<"$fn")"
    awk -F'\t' '$2 == A { print $3 }' A="$addr" "$DB" | while read -r b; do
        f="$(frames "$b" | head -1 | cut -f1)"
        [[ -n "$f" ]] && printf '      checked at %s\n' "$f"
    done | sort -u || true
    awk -F'\t' 'NR == 1 { printf "      in   %-36s %s\n", $1, $2; next } { printf "      from %-36s %s\n", $1, $2 }' <<<"$chain"
done
if grep -q '^call' "$DB"; then
    echo "calls into functions that can panic (caller -> callee):"
    grep '^call' "$DB" | cut -f2,3 | clean | awk -F'\t' '{ printf "    %s -> %s\n", $1, $2 }' | sort -u
fi
