#!/usr/bin/env bash
# Checks that editing a .fz file rebuilds the crate that invokes include_fz! on it.
#
# A tiny crate is written into a temporary directory: it depends on faac-macros by absolute path,
# compiles a copy of rules/faac.fz with include_fz!("rules.fz") and prints mafm at one point. It is
# built and run (with its own CARGO_TARGET_DIR under the temporary directory), then one rule cell
# of the copied file is edited (mafm, row dfe = ZE, column fe = ZE: ZE -> PB), the crate is built
# and run again, and the printed output must have changed. Takes a minute or two on a cold cache.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

mkdir -p "$tmp/probe/src"
cp "$root/rules/faac.fz" "$tmp/probe/rules.fz"
cp "$root/Cargo.lock" "$tmp/probe/Cargo.lock"
cat > "$tmp/probe/Cargo.toml" <<TOML
[package]
name = "fz-rebuild-probe"
version = "0.0.0"
edition = "2021"
publish = false

[dependencies]
faac-macros = { path = "$root/faac-macros" }

[workspace]
TOML
cat > "$tmp/probe/src/main.rs" <<'RS'
faac_macros::include_fz!("rules.fz");

fn main() {
    println!("{:.12}", rules::mafm(0.0, 0.0));
}
RS

export CARGO_TARGET_DIR="$tmp/target"
run() { cargo run --quiet --manifest-path "$tmp/probe/Cargo.toml"; }
before="$(run)"
# The ZE row of the mafm table: `ZE | NB  NS  ZE  NS  NB`; its middle cell becomes PB.
sed -i '0,/^\( *ZE | NB  NS  \)ZE\(  NS  NB\)$/s//\1PB\2/' "$tmp/probe/rules.fz"
grep -q '^ *ZE | NB  NS  PB  NS  NB$' "$tmp/probe/rules.fz" || { echo "rebuild_on_edit: the edit did not apply"; exit 1; }
after="$(run)"
echo "mafm(0, 0) before the edit: $before, after: $after"
if [ "$before" = "$after" ]; then
    echo "rebuild_on_edit: FAIL, the output did not change after editing the rules file"
    exit 1
fi
echo "rebuild_on_edit: ok, editing the .fz file rebuilt the crate"
