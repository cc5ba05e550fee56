"""The Python benchmark of issue 22: MAFM over 10^6 NumPy points on our three engines against
pyfuzzylite 8 (one point at a time, and vectorised) and scikit-fuzzy's ControlSystemSimulation,
side by side in one run, and a controller step called from Python. Writes BENCHMARKS.md rows
(Markdown) to stdout and, with --out FILE, to a new file (an existing one is refused).

    pip install ./python pyfuzzylite==8.* scikit-fuzzy scipy networkx
    python bench/python_bench.py [--points 1000000] [--repeat 5] [--out FILE]

Every figure is the median of `--repeat` runs (3 for the slow peers). The peers are sampled on
fewer points where a million would take hours: the sample sizes are in the table, and the
ratios compare time per point. Run from the repository root.
"""

import argparse
import datetime
import os
import platform
import re
import statistics
import subprocess
import sys
import time

import numpy as np

import faac


def median_time(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "uptime unavailable"


def machine():
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"nproc {os.cpu_count()}, CPU {cpu}, Python {platform.python_version()}, numpy {np.__version__}, load average {load:.1f} at the start (`uptime`: {uptime()})"


def pyfuzzylite_engine(fll):
    import fuzzylite as fl

    return fl, fl.FllImporter().from_string(fll)


def fl_one_at_a_time(fl_engine, x, y):
    a, b = fl_engine.input_variables
    out = fl_engine.output_variables[0]
    res = np.empty(len(x))
    for i in range(len(x)):
        a.value = float(x[i])
        b.value = float(y[i])
        fl_engine.process()
        res[i] = np.asarray(out.value).reshape(-1)[0]
    return res


def fl_vectorised(fl_engine, x, y):
    a, b = fl_engine.input_variables
    a.value = x
    b.value = y
    fl_engine.process()
    return np.asarray(fl_engine.output_variables[0].value, dtype=float)


def skfuzzy_system(m, fl_engine, resolution):
    """scikit-fuzzy's ControlSystem of the same map: the same triangles on each variable's
    universe (sampled at `resolution` points, skfuzzy's representation), the same rules (AND
    min, implication min, aggregation max, centroid)."""
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    def var(kind, v, lo, hi):
        u = np.linspace(lo, hi, resolution)
        sv = kind(u, v.name)
        for t in v.terms:
            sv[t.name] = fuzz.trimf(u, [t.left, t.top, t.right])
        return sv

    (an, alo, ahi), (bn, blo, bhi) = m.inputs
    (on, olo, ohi), = m.outputs
    fa, fb = fl_engine.input_variables
    fo = fl_engine.output_variables[0]
    A, B = var(ctrl.Antecedent, fa, alo, ahi), var(ctrl.Antecedent, fb, blo, bhi)
    O = var(ctrl.Consequent, fo, olo, ohi)
    O.defuzzify_method = "centroid"
    rules = []
    pat = re.compile(r"if (\w+) is (\w+) and (\w+) is (\w+) then (\w+) is (\w+)")
    for r in fl_engine.rule_blocks[0].rules:
        g = pat.fullmatch(r.text.strip())
        if not g:
            raise SystemExit(f"rule not of the form the benchmark translates: {r.text}")
        va, ta, vb, tb, _, to = g.groups()
        left = (A if va == an else B)[ta]
        right = (B if vb == bn else A)[tb]
        rules.append(ctrl.Rule(left & right, O[to]))
    # cache=False: the simulation otherwise memoises inputs, and the repeats would time lookups.
    return ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules), cache=False), an, bn, on


def sk_one_at_a_time(sim, an, bn, on, x, y):
    res = np.empty(len(x))
    for i in range(len(x)):
        sim.input[an] = float(x[i])
        sim.input[bn] = float(y[i])
        sim.compute()
        res[i] = sim.output[on]
    return res


def scalar_calls(m, x, y):
    """`m` called from Python one point at a time (Python floats in, a float out)."""
    xs, ys = x.tolist(), y.tolist()
    res = [0.0] * len(xs)
    for i in range(len(xs)):
        res[i] = m(xs[i], ys[i])
    return res


def step_time(repeat):
    c = faac.shipped().controller("faac", x_c0=[0.0, 0.0, 1e-3])
    f_ext, x, f_d = np.array([0.0, 0.0, 5.0]), np.array([0.0, 0.0, 1e-3]), np.array([0.0, 0.0, 20.0])
    r_ee = np.diag([1.0, -1.0, -1.0])
    n = 100_000

    def run():
        for _ in range(n):
            c.step(f_ext, x, f_d, x, r_ee)

    return median_time(run, repeat) / n


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--fl-points", type=int, default=2000, help="pyfuzzylite one point at a time")
    ap.add_argument("--fl-vector-points", type=int, default=20_000, help="pyfuzzylite vectorised (memory: points x its 1000 samples)")
    ap.add_argument("--sk-points", type=int, default=300, help="scikit-fuzzy")
    ap.add_argument("--scalar-points", type=int, default=100_000, help="ours, one Python call per point")
    ap.add_argument("--out", help="also write the rows to this new file")
    args = ap.parse_args()
    if args.out and os.path.lexists(args.out):
        sys.exit(f"{args.out} exists: choose a new file")

    started = f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC; {machine()}"
    rng = np.random.default_rng(22)
    program = faac.load("rules/faac.fz")
    ref = program.map("mafm")
    (_, alo, ahi), (_, blo, bhi) = ref.inputs
    x = rng.uniform(alo, ahi, args.points)
    y = rng.uniform(blo, bhi, args.points)
    shipped = faac.shipped().map("mafm")
    try:
        compiled = program.compile().map("mafm")
        compiled(x[:10], y[:10])  # build (or find) the cached library before timing
    except RuntimeError as e:  # no rustc, or a build without the compiled engine: say so
        compiled = None
        print(f"compiled engine unavailable: {e}", file=sys.stderr)

    rows = []  # (what, engine, points, seconds per point)
    slow = max(1, min(3, args.repeat))
    exact = ref(x, y)
    for name, m, rep in (("ours, reference evaluator", ref, slow), ("ours, compiled (`program.compile()`)", compiled, args.repeat), ("ours, shipped (`faac.shipped()`)", shipped, args.repeat)):
        if m is None:
            rows.append((name + ": unavailable in this build", 0, float("nan")))
            continue
        rows.append((name, args.points, median_time(lambda: m(x, y), rep) / args.points))
    ns1 = args.scalar_points
    for name, m in (("ours, reference evaluator, one Python call per point", ref), ("ours, shipped, one Python call per point", shipped)):
        rows.append((name, ns1, median_time(lambda: scalar_calls(m, x[:ns1], y[:ns1]), slow) / ns1))
    agree = {"shipped vs reference": float(np.max(np.abs(shipped(x, y) - exact)))}
    agree["reference, one call per point vs arrays"] = float(np.max(np.abs(np.array(scalar_calls(ref, x[:ns1], y[:ns1])) - exact[:ns1])))
    if compiled is not None:
        agree["compiled vs reference"] = float(np.max(np.abs(compiled(x, y) - exact)))

    fll = ref.to_fll()
    fl, eng = pyfuzzylite_engine(fll)
    n1 = args.fl_points
    fl_one = fl_one_at_a_time(eng, x[:n1], y[:n1])
    rows.append((f"pyfuzzylite {fl.__version__}, one point at a time", n1, median_time(lambda: fl_one_at_a_time(eng, x[:n1], y[:n1]), slow) / n1))
    nv = args.fl_vector_points
    fl_vec = fl_vectorised(eng, x[:nv], y[:nv])
    rows.append((f"pyfuzzylite {fl.__version__}, vectorised", nv, median_time(lambda: fl_vectorised(eng, x[:nv], y[:nv]), slow) / nv))
    resolution = fl_engine_resolution(fll)
    agree["pyfuzzylite vs exact"] = float(np.max(np.abs(fl_vec - exact[:nv])))
    agree["pyfuzzylite one-at-a-time vs vectorised"] = float(np.max(np.abs(fl_one - fl_vec[:n1])))
    ours_midpoint = program.map("mafm", defuzz=f"midpoint:{resolution}")(x[:nv], y[:nv])
    agree[f"pyfuzzylite vs ours at midpoint:{resolution}"] = float(np.max(np.abs(fl_vec - ours_midpoint)))

    try:
        sim, an, bn, on = skfuzzy_system(ref, eng, 1001)
        ns = args.sk_points
        sk = sk_one_at_a_time(sim, an, bn, on, x[:ns], y[:ns])
        rows.append(("scikit-fuzzy 0.5 ControlSystemSimulation (universes of 1001 points)", ns, median_time(lambda: sk_one_at_a_time(sim, an, bn, on, x[:ns], y[:ns]), slow) / ns))
        agree["scikit-fuzzy vs exact"] = float(np.max(np.abs(sk - exact[:ns])))
    except ImportError as e:
        rows.append((f"scikit-fuzzy: not installed ({e})", 0, float("nan")))

    step = step_time(args.repeat)

    by = {what: sec for what, _, sec in rows}
    fl1 = next(sec for what, _, sec in rows if what.startswith("pyfuzzylite") and "one point" in what)
    flv = next(sec for what, _, sec in rows if what.startswith("pyfuzzylite") and "vectorised" in what)
    lines = [
        f"Command: `python {' '.join(sys.argv)}` ({started}). "
        "Medians of the repeats; the peers on the samples shown (same seeded uniform points over the universes).",
        "",
        "| MAFM over uniform points | points | ns / point | points / s | vs pyfuzzylite one at a time | vs pyfuzzylite vectorised |",
        "|---|---|---|---|---|---|",
    ]
    for what, n, s in rows:
        if s != s:
            lines.append(f"| {what} | – | – | – | – | – |")
            continue
        lines.append(f"| {what} | {n:,} | {s * 1e9:,.1f} | {1 / s:,.0f} | {fl1 / s:,.1f}× | {flv / s:,.1f}× |")
    lines += ["", f"`Controller.step` from Python (variant `faac`, NumPy arrays in, a `Step` out): {step * 1e9:,.0f} ns per call (median of {args.repeat} runs of 100 000 calls).", ""]
    lines += ["Largest absolute differences in d_lambda_m3 (kg; universe [-0.5, 0.5]):", ""]
    lines += [f"- {k}: {v:.3g}" for k, v in agree.items()]
    lines += ["", "Against the goals of issue 22 (this run):", ""]
    goal = lambda ok: "met" if ok else "NOT met"  # noqa: E731
    r_ref = fl1 / by["ours, reference evaluator"]
    lines.append(f"- reference evaluator >= 1000x pyfuzzylite one point at a time: {r_ref:,.0f}x, {goal(r_ref >= 1000)}")
    for what in ("ours, compiled (`program.compile()`)", "ours, shipped (`faac.shipped()`)"):
        if what in by:
            r, pps = flv / by[what], 1 / by[what]
            lines.append(f"- {what[6:]} >= 100x vectorised pyfuzzylite: {r:,.0f}x, {goal(r >= 100)}; >= 1e7 points/s: {pps:,.0f}, {goal(pps >= 1e7)}")
    lines.append(f"- `step` from Python < 2 us: {step * 1e6:.2f} us, {goal(step < 2e-6)}")
    lines += ["", f"`uptime` at the end: {uptime()}"]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        with open(args.out, "x") as f:
            f.write(text)


def fl_engine_resolution(fll):
    m = re.search(r"defuzzifier:\s*\w+\s+(\d+)", fll)
    return int(m.group(1)) if m else 100


if __name__ == "__main__":
    main()
