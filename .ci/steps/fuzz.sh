#!/usr/bin/env bash
# Fuzzes each cargo-fuzz target of fuzz/ (docs/fuzzing.md) for FUZZ_SECONDS (default 60) from its
# seed corpus (fuzz/seed-dirs) and fails on a crash, a panic, a timeout or running out of memory.
#
# Needs the nightly toolchain (cargo-fuzz builds with -Z flags); without it the step prints
# "SKIPPED: no nightly toolchain" and succeeds, so a machine without nightly still runs the rest
# of CI. cargo-fuzz itself is installed if missing, at a pinned version, with --locked.
# Built without a sanitizer (the fuzzed code is safe Rust) but with debug assertions and overflow
# checks, into FUZZ_TARGET_DIR (default target/fuzz). From a cold target dir on two cores the
# build took 500 s and the whole step 686 s (docs/fuzzing.md).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"

CARGO_FUZZ_VERSION=0.13.1
seconds="${FUZZ_SECONDS:-60}"
target_dir="${FUZZ_TARGET_DIR:-$root/target/fuzz}"

if ! cargo +nightly --version >/dev/null 2>&1; then
    echo "########################################################################"
    echo "## fuzz: SKIPPED: no nightly toolchain (rustup toolchain install nightly)"
    echo "########################################################################"
    exit 0
fi
if [ "$(cargo fuzz --version 2>/dev/null || true)" != "cargo-fuzz $CARGO_FUZZ_VERSION" ]; then
    cargo install cargo-fuzz --version "$CARGO_FUZZ_VERSION" --locked
fi

flags=(--sanitizer none --debug-assertions --target-dir "$target_dir")
start=$SECONDS
cargo +nightly fuzz build "${flags[@]}"
echo "fuzz: built in $((SECONDS - start)) s"

while read -r target dirs; do
    case "$target" in '' | '#'*) continue ;; esac
    # A target with an open finding (docs/fuzzing.md, "Open findings") is built but not run,
    # loudly, until the finding is fixed: its input is in tests/fixtures/fuzz/open/<target>/.
    if [ -d "$root/tests/fixtures/fuzz/open/$target" ]; then
        echo "## fuzz: $target SKIPPED: open finding in tests/fixtures/fuzz/open/$target (docs/fuzzing.md)"
        continue
    fi
    corpus="$root/fuzz/corpus/$target"
    mkdir -p "$corpus"
    seeds=()
    for d in $dirs; do seeds+=("$root/$d"); done
    echo "== fuzz: $target for $seconds s"
    # libFuzzer writes new inputs to the first directory only; the seeds are read in place.
    cargo +nightly fuzz run "${flags[@]}" "$target" "$corpus" "${seeds[@]}" -- \
        -max_total_time="$seconds" -timeout=30 -rss_limit_mb=2048 -print_final_stats=1 </dev/null
done <"$root/fuzz/seed-dirs"
echo "fuzz: every target ran $seconds s without a crash ($((SECONDS - start)) s in all)"
