#!/usr/bin/env bash
# Batch evaluation against fuzzylite's command (issue 20 item 8): MATLAB's tipper
# (tests/fixtures/import/tipper.fll, fuzzylite's Centroid 1000) over one table of ROWS random
# rows (default 1000000), evaluated by `fuzzylite -i tipper.fll -of fld -d table.fld -o out.fld`,
# `faac eval tipper.fll table.fld` (reference) and `faac eval tipper.fll table.fld --engine
# compiled`, the three interleaved, RUNS times (default 5); wall time and peak RSS from
# /usr/bin/time; medians. The compiled engine's library is built once before the timed runs, in a
# cache of its own, so its build does not count. The values are compared too: fuzzylite with
# `-decimals 9` and both engines of ours on the first 10000 rows.
#
# Usage: tests/scripts/bench_eval.sh [--append]   (--append adds the rows to BENCHMARKS.md)
# Needs: a release build (`cargo build --release -p faac-cli`), fuzzylite (`apt-get install -y
# fuzzylite`), /usr/bin/time (`apt-get install -y time`), python3.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
rows="${ROWS:-1000000}"
runs="${RUNS:-5}"
faac="$root/target/release/faac"
fll="$root/tests/fixtures/import/tipper.fll"
for need in "$faac" /usr/bin/time; do
    [ -x "$need" ] || { echo "bench_eval: $need is missing (see the header)" >&2; exit 2; }
done
command -v fuzzylite >/dev/null || { echo "bench_eval: fuzzylite is missing (apt-get install -y fuzzylite)" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export FAAC_CACHE_DIR="$work/cache"

# The table: a header and ROWS rows of two uniform values in [0, 10], from a fixed seed.
python3 - "$rows" >"$work/table.fld" <<'EOF'
import random, sys
r = random.Random(20)
n = int(sys.argv[1])
out = sys.stdout
out.write("service food\n")
for _ in range(n):
    out.write(f"{r.uniform(0, 10):.6f} {r.uniform(0, 10):.6f}\n")
EOF

# The compiled engine's library, built once (not timed).
head -2 "$work/table.fld" | "$faac" eval "$fll" --engine compiled >/dev/null

run() { # name, command...: one timed run; appends "name seconds kilobytes" to $work/times
    local name="$1"
    shift
    /usr/bin/time -f "%e %M" -o "$work/t" "$@" >"$work/out.$name" 2>"$work/err.$name" \
        || { echo "bench_eval: $name failed:" >&2; cat "$work/err.$name" >&2; exit 1; }
    echo "$name $(cat "$work/t")" >>"$work/times"
}
for i in $(seq "$runs"); do
    run fuzzylite fuzzylite -i "$fll" -of fld -d "$work/table.fld" -o "$work/out.fl.fld"
    run reference "$faac" eval "$fll" "$work/table.fld"
    run compiled "$faac" eval "$fll" "$work/table.fld" --engine compiled
done

# The values: the first 10000 rows, fuzzylite with 9 decimals.
head -10001 "$work/table.fld" >"$work/small.fld"
fuzzylite -i "$fll" -of fld -d "$work/small.fld" -o "$work/small.fl.fld" -decimals 9 >/dev/null
"$faac" eval "$fll" "$work/small.fld" >"$work/small.ref.fld"
"$faac" eval "$fll" "$work/small.fld" --engine compiled >"$work/small.cmp.fld"

python3 - "$work" "$rows" "$runs" "${1:-}" <<'EOF'
import statistics, sys, subprocess, datetime, os
work, rows, runs, append = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4] == "--append"
times = {}
for line in open(f"{work}/times"):
    name, sec, kb = line.split()
    times.setdefault(name, []).append((float(sec), int(kb)))
def last_col(path):
    lines = [l.split() for l in open(path) if l.strip() and not l.startswith("#")]
    return [float(l[-1]) for l in lines[1:]]
fl, ref, cmp_ = (last_col(f"{work}/small.{k}.fld") for k in ("fl", "ref", "cmp"))
assert len(fl) == len(ref) == len(cmp_) == 10000, (len(fl), len(ref), len(cmp_))
def worst(a, b):
    return max(abs(x - y) for x, y in zip(a, b) if not (x != x and y != y))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
fl_med = statistics.median(s for s, _ in times["fuzzylite"])
date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
out = []
out.append(f"Run {date}; `nproc` = {os.cpu_count()}, CPU \"{cpu}\"; load average at the end "
           f"{os.getloadavg()[0]:.1f}; {rows} rows, {runs} runs of each, interleaved; "
           f"command `tests/scripts/bench_eval.sh`.")
out.append("")
out.append("| engine | median wall (s) | runs (s) | fuzzylite / engine | median peak RSS (MB) |")
out.append("|---|---|---|---|---|")
for name in ("fuzzylite", "reference", "compiled"):
    secs = [s for s, _ in times[name]]
    med = statistics.median(secs)
    rss = statistics.median(k for _, k in times[name]) / 1024
    label = {"fuzzylite": "fuzzylite 6.0 CLI", "reference": "`faac eval` (reference)",
             "compiled": "`faac eval --engine compiled`"}[name]
    out.append(f"| {label} | {med:.2f} | {' '.join(f'{s:.2f}' for s in secs)} | "
               f"{fl_med / med:.2f}x | {rss:.1f} |")
out.append("")
out.append(f"Values on the first 10000 rows (fuzzylite `-decimals 9`): worst |fuzzylite - reference| = "
           f"{worst(fl, ref):.2e}, |fuzzylite - compiled| = {worst(fl, cmp_):.2e}, "
           f"|reference - compiled| = {worst(ref, cmp_):.2e} (tip in [0, 30]).")
text = "\n".join(out) + "\n"
print(text)
if append:
    with open("BENCHMARKS.md", "a") as f:
        f.write("\n" + text)
EOF
