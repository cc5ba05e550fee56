#!/usr/bin/env bash
# Checks the package boundaries with Cargo's own dependency graph:
# - the controller library (faac-control) links no compiler crate and no tooling crate;
# - the UR driver (faac-ur) links no compiler crate;
# - the C library (faac-capi) links faac-control and what faac-control links, nothing else;
# - in both, the compiler (faac-dsl) is reached only through the faac-macros proc-macro, which
#   runs at build time and links nothing into the library.
# `-e normal,no-proc-macro` is the graph of what is linked. Proc-macros are left out of it
# because they run in the compiler: thiserror's and nalgebra's derive macros use syn too.
set -euo pipefail
cd "$(dirname "$0")/../.."

tooling='faac-dsl|faac-cli|pest|pest_derive|codespan-reporting|clap|plotters|rayon|serde|serde_json|toml|indicatif|csv|anyhow|syn|prettyplease|proc-macro2|quote|dejavu|base64|ctrlc'
compiler='faac-dsl|pest|pest_derive|codespan-reporting|syn|prettyplease|proc-macro2|quote'

failed=0
linked() { # package: the names of the crates it links, sorted
    cargo tree -p "$1" -e normal,no-proc-macro --prefix none --format '{p}' | awk '{print $1}' | sort -u
}
check() { # package, forbidden pattern
    local linked
    linked="$(linked "$1")"
    local bad
    bad="$(printf '%s\n' "$linked" | grep -xE "$2" || true)"
    if [ -n "$bad" ]; then
        echo "FAIL $1 links: $(echo $bad)"
        cargo tree -p "$1" -e normal,no-proc-macro -i "$(printf '%s\n' "$bad" | head -n 1)" || true
        failed=1
    else
        echo "ok   $1 links $(printf '%s\n' "$linked" | grep -c .) crates, none of: ${2//|/ }"
    fi
    # With proc-macros included, faac-dsl may appear only below faac-macros.
    local paths
    paths="$(cargo tree -p "$1" -e normal -i faac-dsl --prefix depth --format '{p}' 2>/dev/null | awk '$0 ~ /^1/ {print $1}' | sort -u || true)"
    if [ -n "$paths" ] && [ "$paths" != "1faac-macros" ]; then
        echo "FAIL $1 reaches faac-dsl other than through the faac-macros proc-macro: $(echo $paths | sed "s/\b1//g")"
        failed=1
    fi
}
check faac-control "$tooling"
check faac-ur "$compiler"
check faac-capi "$tooling"
extra="$(comm -23 <(linked faac-capi) <(linked faac-control) | grep -vx faac-capi || true)"
if [ -n "$extra" ]; then
    echo "FAIL faac-capi links more than faac-control does: $(echo $extra)"
    failed=1
else
    echo "ok   faac-capi links faac-control's crates and nothing else"
fi
exit "$failed"
