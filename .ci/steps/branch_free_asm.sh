#!/usr/bin/env bash
# Checks that the compiled shipped maps are branch-free in machine code.
#
# How it works: the controller library (which expands `include_fz!("../../rules/faac.fz")` in
# runtime/control/src/maps.rs, the declared `centroid exact` defuzzifiers) is compiled in release mode
# for x86-64 with `--emit asm`. The map functions are public, non-generic and not `#[inline]`, so
# each is emitted as its own symbol `faac_control::maps::faac::<map>`; for every map named in the
# rules file, the script demangles the assembly, cuts out the function's body (from its label to
# `.cfi_endproc`), counts its instructions and fails if any conditional jump (j<cc>, jcxz/jecxz/
# jrcxz, loop<cc>) occurs. It fails too if a map's symbol is missing (inlined away or renamed) or
# if no map function is found at all. (The sampled modes, compiled only by the tests, contain one
# constant-trip loop by design and are checked at the syntax level by tests/tests/it/branch_free.rs.)
set -euo pipefail
cd "$(dirname "$0")/../.."

arch="$(uname -m)"
if [ "$arch" != "x86_64" ]; then
    echo "branch_free_asm: host is $arch, not x86_64; skipped"
    exit 0
fi

target_dir="${CARGO_TARGET_DIR:-target}"
cargo rustc -p faac-control --lib --release --quiet -- --emit asm -C debuginfo=0 >/dev/null
asm="$(ls -t "$target_dir"/release/deps/faac_control-*.s | head -n 1)"
[ -f "$asm" ] || { echo "branch_free_asm: no assembly produced"; exit 1; }

demangle() { if command -v rustfilt >/dev/null 2>&1; then rustfilt; elif command -v c++filt >/dev/null 2>&1; then c++filt; else cat; fi; }

maps="$(sed -n 's/^map[[:space:]]\+\([A-Za-z_][A-Za-z0-9_]*\)[[:space:]]*(.*/\1/p' rules/faac.fz)"
[ -n "$maps" ] || { echo "branch_free_asm: no map declared in rules/faac.fz"; exit 1; }

found=0
failed=0
for map in $maps; do
    # The mangled label of faac_control::maps::faac::<map> contains "4maps4faac<len><map>17h".
    label="$(grep -E "^_ZN[0-9A-Za-z_]*4maps4faac${#map}${map}17h[0-9a-f]+E:" "$asm" | head -n 1 | tr -d ':')"
    if [ -z "$label" ]; then
        echo "FAIL $map: symbol faac_control::maps::faac::$map not found in $asm"
        failed=1
        continue
    fi
    found=$((found + 1))
    body="$(awk -v l="$label:" '$0 == l {on = 1; next} on && /\.cfi_endproc/ {exit} on' "$asm")"
    instructions="$(printf '%s\n' "$body" | grep -E '^[[:space:]]+[a-z]' | grep -vE '^[[:space:]]+\.' || true)"
    count="$(printf '%s\n' "$instructions" | grep -c . || true)"
    jumps="$(printf '%s\n' "$instructions" | grep -E '^[[:space:]]+(j(a|ae|b|be|c|e|g|ge|l|le|na|nae|nb|nbe|nc|ne|ng|nge|nl|nle|no|np|ns|nz|o|p|pe|po|s|z|cxz|ecxz|rcxz)|loop|loope|loopne|loopz|loopnz)[[:space:]]' || true)"
    name="$(printf '%s\n' "$label" | demangle)"
    if [ -n "$jumps" ]; then
        echo "FAIL $map ($name): $count instructions, conditional jumps:"
        printf '%s\n' "$jumps"
        failed=1
    else
        echo "ok   $map ($name): $count instructions, no conditional jumps"
    fi
done
[ "$found" -gt 0 ] || { echo "branch_free_asm: no map function found"; exit 1; }
exit "$failed"
