#!/usr/bin/env bash
# Per-point speed (issue 20 item 9), side by side in one run: criterion's medians for the compiled
# general systems of `tests/bench/benches/systems.rs` (ns per evaluation = median / 16) and
# fuzzylite's own `benchmark` command on MATLAB's tipper at resolution 200 over a table of ROWS
# rows (default 100000; its mean nanoseconds per pass / ROWS), run before and after criterion;
# the ratio fuzzylite / compiled for tipper_r200, and each target of the issue checked.
#
# Usage: tests/scripts/bench_per_point.sh [--append]   (--append adds the rows to BENCHMARKS.md)
# Needs: fuzzylite (`apt-get install -y fuzzylite`), python3, cargo.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
rows="${ROWS:-100000}"
command -v fuzzylite >/dev/null || { echo "bench_per_point: fuzzylite is missing (apt-get install -y fuzzylite)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
sed 's/Centroid 1000/Centroid 200/' tests/fixtures/import/tipper.fll >"$work/tipper200.fll"
grep -q "Centroid 200" "$work/tipper200.fll"
python3 - "$rows" >"$work/table.fld" <<'PY'
import random, sys
r = random.Random(20)
print("service food")
for _ in range(int(sys.argv[1])):
    print(f"{r.uniform(0, 10):.6f} {r.uniform(0, 10):.6f}")
PY
# fuzzylite's result row: ... units ("nanoseconds"), sum(t), mean(t), sd(t), t1..t3; the mean is
# the nanoseconds of one pass over the table (its columns before `units` vary with the engine).
fl() {
    fuzzylite benchmark "$work/tipper200.fll" "$work/table.fld" 3 | tail -1 \
        | awk -F'\t' '{for (i = 1; i < NF; i++) if ($i == "nanoseconds") {print $(i + 2); found = 1}} END {exit !found}' >>"$work/fl"
}
cargo bench -q -p faac-bench --bench systems --no-run
fl
cargo bench -q -p faac-bench --bench systems -- --warm-up-time 1 --measurement-time 3 >"$work/criterion.txt" 2>&1
fl
python3 - "$work" "$rows" "${1:-}" <<'PY'
import json, os, statistics, sys, datetime
work, rows, append = sys.argv[1], int(sys.argv[2]), sys.argv[3] == "--append"
fl = [float(x) / rows for x in open(f"{work}/fl").read().split()]
def ns(group, fn):
    path = f"target/criterion/{group}/{fn}/new/estimates.json"
    return json.load(open(path))["median"]["point_estimate"] / 16
targets = {  # system: (what, target ns, or None)
    "pl5x5_exact": ("2 inputs, 5×5 triangles, exact centroid, exact semantics (lattice kernel)", 20),
    "pl5x5": ("the same under fuzzylite's semantics (general kernel)", 30),
    "tipper_r200": ("MATLAB's tipper, Centroid 200 (midpoint rule)", 150),
    "tipper_exact": ("MATLAB's tipper, exact centroid", 50),
}
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
fl_med = statistics.median(fl)
out = [f"Run {date}; `nproc` = {os.cpu_count()}, CPU \"{cpu}\"; load average at the end "
       f"{os.getloadavg()[0]:.1f}; command `tests/scripts/bench_per_point.sh`; fuzzylite 6.0 "
       f"`benchmark` on {rows} rows, before and after criterion: "
       + ", ".join(f"{x:.0f}" for x in fl) + " ns per row.", "",
       "| system | compiled (ns) | reference evaluator (ns) | evaluator / compiled | target | met |",
       "|---|---|---|---|---|---|"]
for name, (what, target) in targets.items():
    c, e = ns(name, "compiled"), ns(name, "eval")
    extra = ""
    met = c <= target
    if name == "tipper_r200":
        ratio = fl_med / c
        extra = f"; fuzzylite {fl_med:.0f} ns = {ratio:.0f}× compiled"
        met = met or ratio >= 35
        tgt = f"≤ {target} ns or ≥ 35× fuzzylite{extra}"
    else:
        tgt = f"≤ {target} ns"
    out.append(f"| `{name}`: {what} | {c:.1f} | {e:.0f} | {e / c:.0f}× | {tgt} | {'yes' if met else '**no**'} |")
text = "\n".join(out) + "\n"
print(text)
if append:
    with open("BENCHMARKS.md", "a") as f:
        f.write("\n" + text)
PY
