#!/usr/bin/env python3
"""fuzzylite's example engines: faac against their published datasets and against fuzzylite's C++.

For every engine of EXAMPLES (a folder of .fll files, each beside its .fld dataset) this runs
  - faac:       `faac eval ENGINE.fll` on the dataset's inputs;
  - fuzzylite:  the C++ command-line tool (Debian's `fuzzylite` package, 6.0) on the same rows;
and reports, per engine,
  - whether each reproduces the dataset within TOL_DATA (1e-6) of each output's range;
  - on RANDOM seeded rows, in range and up to 20 % of the range beyond both ends, the worst
    |faac - fuzzylite| relative to each output's range (where the range is infinite or empty:
    relative to max(1, |value|)); it must stay within TOL_CPP (1e-9) for every engine both read.

fuzzylite 6.0 reads a bare integral defuzzifier (`defuzzifier: Centroid`) with resolution 100,
fuzzylite 7 and the datasets with 1000 (the example files are fuzzylite 7's); the copy given to
the C++ tool states the resolution, `Centroid 1000`, which is what the file means. Nothing else
is changed.

Exit status 1 if faac reproduces fewer datasets than the C++ tool, if an engine the C++ tool
reads differs from it by more than TOL_CPP on the random rows, or if faac cannot read an engine
the C++ tool reads.

With ORACLE (a folder, created if missing), for every engine whose dataset the C++ tool misses
(beyond TOL_DATA), the tool's own outputs on the dataset's rows are written there as
`<path with / as _>.cpp.fld` (12 decimals): `.ci/steps/fuzzylite_examples.sh` checks faac against
those instead of the dataset (docs/import.md, "pyfuzzylite and fuzzylite's C++").

Usage: fuzzylite_cpp.py EXAMPLES FAAC FUZZYLITE [ROWS [ORACLE]]
"""

import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

TOL_DATA = 1e-6
TOL_CPP = 1e-9
TMP = tempfile.mkdtemp(prefix="fuzzylite_cpp.")
INTEGRALS = "Centroid|Bisector|SmallestOfMaximum|MeanOfMaximum|LargestOfMaximum"


def variables(text):
    """(inputs, outputs) as lists of (name, lo, hi), in declaration order."""
    ins, outs = [], []
    current = None
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line.startswith("InputVariable:"):
            current = [line.split(":", 1)[1].strip(), -math.inf, math.inf]
            ins.append(current)
        elif line.startswith("OutputVariable:"):
            current = [line.split(":", 1)[1].strip(), -math.inf, math.inf]
            outs.append(current)
        elif line.startswith("RuleBlock:"):
            current = None
        elif line.startswith("range:") and current is not None:
            lo, hi = line.split(":", 1)[1].split()[:2]
            current[1], current[2] = float(lo), float(hi)
    return ins, outs


def read_table(path):
    """Header and rows of a whitespace-separated table (values as floats)."""
    with open(path) as f:
        lines = [l.split() for l in f.read().splitlines() if l.strip()]
    if not lines:
        return [], []
    return lines[0], [[float(v) for v in row] for row in lines[1:]]


def error(a, b, lo, hi):
    if math.isnan(a) and math.isnan(b) or a == b:
        return 0.0
    if math.isnan(a) or math.isnan(b):
        return math.inf
    span = hi - lo
    if not math.isfinite(span) or span <= 0:
        span = max(1.0, abs(a))
    return abs(a - b) / span


def worst(outs, header_a, rows_a, header_b, rows_b):
    """Worst error over the output columns both tables have, row by row; inf if the row counts
    differ or an output is missing."""
    if len(rows_a) != len(rows_b):
        return math.inf
    w = 0.0
    for name, lo, hi in outs:
        if name not in header_a or name not in header_b:
            return math.inf
        ia, ib = header_a.index(name), header_b.index(name)
        for ra, rb in zip(rows_a, rows_b):
            w = max(w, error(ra[ia], rb[ib], lo, hi))
    return w


def run_faac(faac, fll, table, out):
    with open(table) as src, open(out, "w") as dst:
        r = subprocess.run([faac, "eval", fll], stdin=src, stdout=dst, stderr=subprocess.PIPE, text=True)
    return r.returncode == 0, r.stderr.strip()


def run_cpp(fuzzylite, fll, table, out):
    r = subprocess.run(
        [fuzzylite, "-i", fll, "-of", "fld", "-d", table, "-o", out, "-decimals", "12"],
        capture_output=True,
        text=True,
    )
    ok = r.returncode == 0 and os.path.exists(out) and os.path.getsize(out) > 0
    return ok, (r.stdout + r.stderr).strip()


def random_rows(ins, n, seed):
    rng = random.Random(seed)
    rows = []
    for _ in range(n):
        row = []
        for _, lo, hi in ins:
            if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
                lo, hi = -10.0, 10.0
            span = hi - lo
            row.append(rng.uniform(lo - 0.2 * span, hi + 0.2 * span))
        rows.append(row)
    return rows


def write_table(path, names, rows):
    with open(path, "w") as f:
        f.write(" ".join(names) + "\n")
        for row in rows:
            f.write(" ".join(repr(v) for v in row) + "\n")


def fmt(w):
    return "-" if w is None else ("inf" if w == math.inf else f"{w:.2e}")


def main():
    examples, faac, fuzzylite = sys.argv[1:4]
    nrows = int(sys.argv[4]) if len(sys.argv) > 4 else 2000
    oracle = sys.argv[5] if len(sys.argv) > 5 else None
    if oracle:
        os.makedirs(oracle, exist_ok=True)
    tmp = TMP
    engines = []
    for root, _, files in os.walk(examples):
        for f in files:
            if f.endswith(".fll") and os.path.exists(os.path.join(root, f[:-4] + ".fld")):
                engines.append(os.path.relpath(os.path.join(root, f), examples))
    engines.sort()
    counts = {"faac": 0, "cpp": 0, "both_read": 0}
    failures = []
    print(f"{'engine':44} {'faac vs data':>13} {'C++ vs data':>13} {'faac vs C++ (random)':>21}")
    for i, rel in enumerate(engines):
        fll = os.path.join(examples, rel)
        fld = fll[:-4] + ".fld"
        with open(fll) as f:
            text = f.read()
        ins, outs = variables(text)
        stem = os.path.join(tmp, rel.replace("/", "_")[:-4])
        cpp_fll = stem + ".cpp.fll"
        with open(cpp_fll, "w") as f:
            f.write(re.sub(rf"^(\s*defuzzifier:\s*(?:{INTEGRALS}))\s*$", r"\1 1000", text, flags=re.M))
        header, rows = read_table(fld)
        ok_f, err_f = run_faac(faac, fll, fld, stem + ".faac.fld")
        ok_c, err_c = run_cpp(fuzzylite, cpp_fll, fld, stem + ".cpp.fld")
        w_f = worst(outs, header, rows, *read_table(stem + ".faac.fld")) if ok_f else None
        w_c = worst(outs, header, rows, *read_table(stem + ".cpp.fld")) if ok_c else None
        counts["faac"] += w_f is not None and w_f <= TOL_DATA
        counts["cpp"] += w_c is not None and w_c <= TOL_DATA
        if oracle and w_c is not None and w_c > TOL_DATA:
            shutil.copyfile(stem + ".cpp.fld", os.path.join(oracle, rel.replace("/", "_")[:-4] + ".cpp.fld"))
        w_r = None
        if ok_c and not ok_f:
            failures.append(f"{rel}: faac cannot read an engine the C++ tool reads: {err_f[:200]}")
        if ok_f and ok_c:
            counts["both_read"] += 1
            names = [v[0] for v in ins]
            table = stem + ".random.fld"
            write_table(table, names, random_rows(ins, nrows, 1000 + i))
            ok_rf, err_rf = run_faac(faac, fll, table, stem + ".random.faac.fld")
            ok_rc, err_rc = run_cpp(fuzzylite, cpp_fll, table, stem + ".random.cpp.fld")
            if ok_rf and ok_rc:
                w_r = worst(outs, *read_table(stem + ".random.cpp.fld"), *read_table(stem + ".random.faac.fld"))
            else:
                w_r = math.inf
            if w_r > TOL_CPP:
                failures.append(f"{rel}: faac differs from the C++ tool by {fmt(w_r)} of the range on random rows")
        why = "" if ok_c else f"  (C++ cannot read it: {err_c.splitlines()[-1][:80] if err_c else 'no output'})"
        print(f"{rel:44} {fmt(w_f):>13} {fmt(w_c):>13} {fmt(w_r):>21}{why}")
    print(
        f"within {TOL_DATA:g} of their datasets: faac {counts['faac']} of {len(engines)}, "
        f"fuzzylite C++ {counts['cpp']} of {len(engines)}; "
        f"{counts['both_read']} engines read by both, compared on {nrows} random rows each"
    )
    if counts["faac"] < counts["cpp"]:
        failures.append(f"faac reproduces {counts['faac']} datasets, fewer than the C++ tool's {counts['cpp']}")
    for f in failures:
        print("FAIL " + f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    try:
        main()
    finally:
        shutil.rmtree(TMP, ignore_errors=True)
