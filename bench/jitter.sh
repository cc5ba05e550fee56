#!/usr/bin/env bash
# Loop jitter of `faac run` with and without --realtime (docs/deploy.md, "Real time").
#
#   bench/jitter.sh [ROUNDS] [CPU]      (default 3 rounds; --cpu CPU, default the last CPU)
#
# Runs the quickstart (the real-time virtual robot's default world, runtime/examples/fender.toml,
# --timing simulator) ROUNDS times in each of three arms, interleaved round by round so that a
# change of the machine's load falls on every arm alike: plain, --realtime, --realtime --cpu CPU.
# Each run's period percentiles and missed cycles come from its metrics.json (`timing`); the
# table gives the median over the rounds per arm and its p99.9 as a ratio to the plain arm's,
# plus every single run. Appends the table, with the command, nproc, CPU model, date and load, to
# BENCHMARKS.md; its outputs go to a new folder out/jitter/<UTC time>. Not part of the test suite
# (SCHED_FIFO beside a spinning simulator on a small machine can starve it).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${1:-3}
cpu=${2:-$(( $(nproc) - 1 ))}
[[ $rounds =~ ^[1-9][0-9]?$ ]] || { echo "usage: bench/jitter.sh [ROUNDS 1-99] [CPU]" >&2; exit 2; }
[[ $cpu =~ ^[0-9]+$ ]] && (( cpu < $(nproc) )) || { echo "CPU $cpu: this machine has CPUs 0 to $(( $(nproc) - 1 ))" >&2; exit 2; }
faac=./target/release/faac
cargo build --release -q -p faac-cli
stamp=$(date -u +%Y%m%dT%H%M%SZ)
out=out/jitter/$stamp
[[ -e $out ]] && { echo "$out exists" >&2; exit 1; }
mkdir -p "$out"
config=runtime/examples/fender.toml
arms=("plain" "realtime" "realtime-cpu")
flags=("" "--realtime" "--realtime --cpu $cpu")
load_start=$(cut -d' ' -f1-3 /proc/loadavg)
# The virtual robot runs under SCHED_FIFO 60 in every arm where that is allowed (a late simulator
# tick is a missed cycle of every arm alike, not the loop's jitter); below the loop's 80.
vr_prefix=()
if chrt -f 60 true 2>/dev/null; then vr_prefix=(chrt -f 60); fi

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

one_run() { # ARM_INDEX ROUND
  local i=$1 r=$2 rtde script dash vr dir
  rtde=$(free_port); script=$(free_port); dash=$(free_port)
  dir=$out/${arms[$i]}-$r
  "${vr_prefix[@]}" $faac virtual-robot --port "$rtde" --script-port "$script" --dashboard-port "$dash" --seconds 60 \
    2> "$dir.robot.log" &
  vr=$!
  for _ in $(seq 100); do (exec 3<>"/dev/tcp/127.0.0.1/$rtde") 2>/dev/null && break; sleep 0.05; done
  # shellcheck disable=SC2086 # the flags are words
  $faac run --robot 127.0.0.1 --port "$rtde" --script-port "$script" --dashboard-port "$dash" \
    --config "$config" --timing simulator --quiet --out "$dir" ${flags[$i]} 2> "$dir.log" || true
  kill "$vr" 2>/dev/null || true
  wait "$vr" 2>/dev/null || true
}

for r in $(seq "$rounds"); do
  for i in 0 1 2; do one_run "$i" "$r"; done
done
load_end=$(cut -d' ' -f1-3 /proc/loadavg)

python3 - "$out" "$rounds" "$cpu" "$stamp" "$load_start" "$load_end" "${vr_prefix[*]:-none}" <<'EOF' | tee "$out/table.md"
import json, os, statistics, sys
out, rounds, cpu, stamp, l0, l1, vrp = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6], sys.argv[7]
arms = ["plain", "realtime", "realtime-cpu"]
label = {"plain": "`faac run`", "realtime": "`--realtime`", "realtime-cpu": f"`--realtime --cpu {cpu}`"}
model = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
nproc = os.cpu_count()
kernel = os.uname().release
def runs(arm):
    rows = []
    for r in range(1, rounds + 1):
        d = f"{out}/{arm}-{r}"
        log = open(d + ".log").read() if os.path.exists(d + ".log") else ""
        rt = [l for l in log.splitlines() if l.startswith("realtime:")]
        try:
            m = json.load(open(f"{d}/metrics.json"))
        except OSError:
            rows.append(None); continue
        t = m["timing"]["period_us"]
        rows.append((t["p50"], t["p99"], t["p99_9"], t["max"], m["timing"]["missed"], m["outcome"], rt))
    return rows
res = {a: runs(a) for a in arms}
med = lambda xs: statistics.median(xs) if xs else float("nan")
print(f"\n### Loop jitter, `bench/jitter.sh {rounds} {cpu}` ({stamp})\n")
print(f"Machine: {nproc} CPUs ({model}), kernel {kernel}, load average (1/5/15 min) {l0} at the start, {l1} at the end.")
print(f"Virtual robot scheduling: `{vrp}`.")
print("Each arm: the quickstart (`faac virtual-robot` default world + `faac run --config runtime/examples/fender.toml --timing simulator --quiet`, 8000 cycles at 500 Hz), arms interleaved round by round; period = wall time between two data packages as the loop sees them (metrics.json `timing`).\n")
print("| arm | runs | period p50 / p99 / p99.9 / max (µs), medians | p99.9 / plain's | missed cycles, median (each run) | outcomes |")
print("|---|---|---|---|---|---|")
base = med([r[2] for r in res["plain"] if r])
for a in arms:
    ok = [r for r in res[a] if r]
    p = [med([r[k] for r in ok]) for k in range(4)]
    missed = [r[4] for r in ok]
    outc = ", ".join(sorted(set(r[5] for r in ok))) or "no metrics"
    print(f"| {label[a]} | {len(ok)} | {p[0]:.0f} / {p[1]:.0f} / {p[2]:.0f} / {p[3]:.0f} | {p[2]/base:.2f} | {med(missed):.0f} ({', '.join(str(m) for m in missed)}) | {outc} |")
print("\nEvery run (period p50 / p99 / p99.9 / max µs, missed):\n")
for a in arms:
    cells = ["—" if r is None else f"{r[0]:.0f} / {r[1]:.0f} / {r[2]:.0f} / {r[3]:.0f}, {r[4]}" for r in res[a]]
    print(f"- {label[a]}: " + "; ".join(cells))
rt = next((r[6] for r in res["realtime-cpu"] if r), [])
print("\nWhat `--realtime --cpu` reported (first run): " + ("; ".join(f"`{l}`" for l in rt) or "nothing"))
EOF
cat "$out/table.md" >> BENCHMARKS.md
echo "appended to BENCHMARKS.md; runs in $out" >&2
