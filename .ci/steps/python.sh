#!/usr/bin/env bash
# The Python package `faac` (python/, docs/python.md): in a fresh virtual environment, installs
# it the way the README says (`pip install ./python`: maturin builds the abi3 extension), with
# numpy, pytest and ur-rtde (the virtual-robot test skips, saying so, where that wheel does not
# exist for this Python), and runs python/tests. The equivalence fixtures are checked against
# this checkout's `faac eval` first, so a stale fixture fails here.
set -euo pipefail
cd "$(dirname "$0")/../.."

if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq python3-venv python3-pip >/dev/null
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 -m venv "$tmp/venv"
py="$tmp/venv/bin/python"
"$py" -m pip install -q --upgrade pip
"$py" -m pip install -q numpy pytest
"$py" -m pip install -q ur-rtde || echo "-- ur-rtde has no wheel for $("$py" -V); the virtual-robot test will skip"
echo "-- pip install ./python"
"$py" -m pip install -q ./python

echo "-- the equivalence fixtures are what this checkout's faac eval writes"
cargo build --quiet -p faac-cli
fresh="$tmp/fixtures"
mkdir -p "$fresh"
FIXTURES_DIR="$fresh" bash python/tests/fixtures/make.sh target/debug/faac
for f in python/tests/fixtures/eval_*.fld; do
    cmp "$f" "$fresh/$(basename "$f")" || { echo "stale fixture $f: run bash python/tests/fixtures/make.sh"; exit 1; }
done

# A private cache for the compiled engine's libraries, so the run starts from none.
export FAAC_CACHE_DIR="$tmp/cache"
"$py" -m pytest -q python/tests
