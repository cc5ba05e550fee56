#!/usr/bin/env bash
# The acceptance check of the general compiler: fuzzylite's published example engines, each with
# its dataset of recorded outputs (.fld), through `faac import` and `faac eval`, side by side with
# fuzzylite's C++ (Debian's `fuzzylite` package, 6.0: the oracle of our fuzzylite semantics,
# installed here if missing).
#
# The engines are not ours and are not committed: they are taken from the pyfuzzylite 8.0.6 wheel
# on PyPI (its `fuzzylite/examples/` folder holds the FLL engines and their datasets), unpacked
# into a temporary directory.
#
# 1. tests/scripts/fuzzylite_cpp.py runs faac and the C++ tool on every dataset and on 2000
#    seeded random rows per engine (in range and up to 20 % of the range beyond both ends), and
#    fails if faac differs from the C++ tool by more than 1e-9 of an output's range on any engine
#    both read, reproduces fewer datasets than the C++ tool, or cannot read an engine it reads.
# 2. For every engine with a dataset:
#      faac import ENGINE.fll -o ENGINE.fz          (must succeed)
#      faac eval ENGINE.fz --check TOL < REFERENCE   (the .fz written)
#      faac eval ENGINE.fll --check TOL < REFERENCE  (the FLL read directly)
#    and through the compiled engine (`--engine compiled`) for a sample of them and for every
#    engine judged against the C++ tool. REFERENCE is the dataset with TOL = 1e-6 of each
#    output's range; where the C++ tool itself misses the dataset, it is the C++ tool's output
#    on the dataset's rows with TOL = 1e-9. Those engines are found by running the tool, not
#    listed here; the step prints them as "C++ misses the dataset". They are, with pyfuzzylite
#    8.0.6 and fuzzylite 6.0 (docs/import.md, "pyfuzzylite and fuzzylite's C++"):
#    - terms/discrete, takagi_sugeno/matlab/juggler: the FLL files hold parameters rounded to 3
#      decimals; no implementation reproduces the datasets from them;
#    - tank, tanksg, tipper1, invkine1, invkine2: pyfuzzylite fires rules of degree <= 1e-6,
#      the C++ does not (faac --semantics exact reproduces these datasets);
#    - laundry: fuzzylite 6.0's MeanOfMaximum is the middle of the first plateau of the maximum,
#      pyfuzzylite's the mean of all maximal points;
#    - tsukamoto: fuzzylite 6.0's Tsukamoto inverses, not pyfuzzylite's (inf where C++ gives a
#      range end).
#    faac-dsl's test `it::fuzzylite_cpp` pins each of these causes on a small engine.
#
# Environment: FAAC_EXAMPLES=DIR uses DIR instead of downloading (a folder of .fll + .fld);
# FAAC_BIN=PATH uses that faac binary (default: target/debug/faac, which `cargo test --workspace`
# has already built; the dev profile is optimised, and a second, release build would cost CI
# minutes and gigabytes); FUZZYLITE=PATH the C++ tool (default: `fuzzylite` on PATH).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

faac="${FAAC_BIN:-}"
if [ -z "$faac" ]; then
    (cd "$root" && cargo build -q -p faac-cli)
    faac="$root/target/debug/faac"
fi

examples="${FAAC_EXAMPLES:-}"
if [ -z "$examples" ]; then
    python3 -m pip download -q --no-deps --only-binary=:all: pyfuzzylite==8.0.6 -d "$tmp/wheel"
    python3 - "$tmp/wheel" "$tmp/x" <<'PY'
import glob, sys, zipfile
whl = glob.glob(sys.argv[1] + "/pyfuzzylite-*.whl")[0]
with zipfile.ZipFile(whl) as z:
    for n in z.namelist():
        if n.startswith("fuzzylite/examples/") and n.endswith((".fll", ".fld")):
            z.extract(n, sys.argv[2])
PY
    examples="$tmp/x/fuzzylite/examples"
fi

fuzzylite="${FUZZYLITE:-fuzzylite}"
if ! command -v "$fuzzylite" >/dev/null; then
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo -n"
    $sudo apt-get update -q >/dev/null
    $sudo apt-get install -y -q fuzzylite >/dev/null
fi
version="$("$fuzzylite" --help 2>&1 || true)"
case "$version" in
*"version: 6."*) ;;
*) echo "fuzzylite_examples: need fuzzylite 6 (Debian's package) as $fuzzylite" >&2; exit 1 ;;
esac

oracle="$tmp/oracle"
cpp_ok=true
python3 "$root/tests/scripts/fuzzylite_cpp.py" "$examples" "$faac" "$fuzzylite" 2000 "$oracle" || cpp_ok=false

# check LABEL FILE REFERENCE TOL [ARGS...]: faac eval FILE --check TOL < REFERENCE, the worst error
# kept in $tmp/worst.
check() {
    local label="$1" file="$2" reference="$3" tol="$4"
    shift 4
    if "$faac" eval "$file" "$@" --check "$tol" <"$reference" >/dev/null 2>"$tmp/err"; then
        (grep -o "worst error [^ ]*" "$tmp/err" || true) | awk '{print $3}' >>"$tmp/worst"
        return 0
    fi
    status="$label failed: $(grep -v '^ok' "$tmp/err" | head -c 300)"
    return 1
}

total=0
failed=0
against_cpp=0
compiled_done=0
while IFS= read -r fll; do
    fld="${fll%.fll}.fld"
    [ -f "$fld" ] || continue
    total=$((total + 1))
    rel="${fll#"$examples"/}"
    name="$(echo "${rel%.fll}" | tr '/' '_')"
    fz="$tmp/$name.fz"
    reference="$fld" tol=1e-6 judge=""
    if [ -f "$oracle/$name.cpp.fld" ]; then
        reference="$oracle/$name.cpp.fld" tol=1e-9 judge="C++ misses the dataset; faac = C++ within 1e-9: "
        against_cpp=$((against_cpp + 1))
    fi
    : >"$tmp/worst"
    status=ok
    if ! "$faac" import "$fll" -o "$fz" 2>"$tmp/err"; then
        status="import failed: $(head -c 300 "$tmp/err")"
    elif check "eval of the .fz" "$fz" "$reference" "$tol" && check "eval of the .fll" "$fll" "$reference" "$tol"; then
        if [ -n "$judge" ] || [ "$compiled_done" -lt 6 ]; then
            if check "compiled eval" "$fz" "$reference" "$tol" --engine compiled; then
                status="ok (also compiled)"
                compiled_done=$((compiled_done + 1))
            fi
        fi
    fi
    worst="$(sort -g "$tmp/worst" | tail -1)"
    case "$status" in ok*) ;; *) failed=$((failed + 1)) ;; esac
    printf '%-45s worst %-10s %s%s\n' "$rel" "${worst:--}" "$judge" "$status"
done < <(find "$examples" -name '*.fll' | sort)

echo "fuzzylite examples: $((total - against_cpp - failed)) of $total within 1e-6 of their datasets; $against_cpp where fuzzylite's C++ misses the dataset too, judged against it (1e-9); $failed failed; C++ comparison $($cpp_ok && echo passed || echo FAILED)"
[ "$total" -gt 0 ] && [ "$failed" -eq 0 ] && $cpp_ok
