#!/usr/bin/env bash
# The C API (runtime/capi, docs/c-api.md) from C: builds libfaac in release, compiles the C test
# program with cc against include/faac.h, links it once statically (libfaac.a) and once
# dynamically (libfaac.so), and runs both on the fixture recorded from the Rust simulation: every
# output must match bit for bit. Also checks that the header compiles as C++ (the ros2_control
# example's language; the example itself needs ROS 2 and is not built here).
set -euo pipefail
cd "$(dirname "$0")/../.."

if ! command -v cc >/dev/null 2>&1; then
    apt-get update -qq && apt-get install -y -qq gcc g++ >/dev/null
fi

cargo build --release --quiet -p faac-capi
lib=target/release
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

flags=(-std=c11 -O2 -Wall -Wextra -Wpedantic -Werror -I runtime/capi/include)
src=runtime/capi/tests/c/step_fixture.c
fixture=runtime/capi/tests/fixtures/sim_steps.txt

# Static: the archive holds Rust's standard library; these are the system libraries it needs
# (`cargo rustc -p faac-capi --lib --crate-type staticlib -- --print native-static-libs`).
cc "${flags[@]}" "$src" "$lib/libfaac.a" -lm -lpthread -ldl -lrt -lutil -lgcc_s -o "$tmp/static"
echo "-- linked statically (libfaac.a)"
"$tmp/static" "$fixture"

cc "${flags[@]}" "$src" -L "$lib" -lfaac -Wl,-rpath,"$PWD/$lib" -o "$tmp/shared"
echo "-- linked dynamically (libfaac.so)"
"$tmp/shared" "$fixture"

if command -v c++ >/dev/null 2>&1; then
    echo '#include "faac.h"' | c++ -std=c++17 -Wall -Wextra -Werror -I runtime/capi/include -x c++ -fsyntax-only -
    echo "-- faac.h compiles as C++17"
fi
