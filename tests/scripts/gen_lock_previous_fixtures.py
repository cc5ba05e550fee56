#!/usr/bin/env python3
"""lock-previous across runs of rows that fire nothing: datasets made offline by pyfuzzylite 8.0.6,
checked against fuzzylite's C++ tool (Debian's `fuzzylite`, 6.0) as a second opinion.

For every ENGINE.fll in tests/fixtures/lock_previous/ this writes ENGINE.fld: a header naming the
inputs and outputs, then ROWS rows processed in order by ONE engine (fuzzylite keeps an output's
last finite value across calls; that is what lock-previous holds). The rows are seeded-random
segments: rows that fire some rule, and runs of 1 to 9 rows that fire nothing (inputs in the
terms' gaps, below an activation threshold, or NaN); the table starts with such a run, so the
first value held is the default.

The C++ tool then evaluates the same rows of the same file (`fuzzylite -i ENGINE.fll -d rows`),
and the script fails if any output differs from pyfuzzylite's by more than 1e-9 of its range
(NaN only against NaN). The tests (runtime/cli/tests/it/lock_previous.rs) read the committed
.fld files and need no Python.

Usage: python3 tests/scripts/gen_lock_previous_fixtures.py [FUZZYLITE]   (default /usr/bin/fuzzylite)
"""

import glob
import math
import os
import random
import subprocess
import sys
import tempfile

import fuzzylite as fl
import numpy as np

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fixtures", "lock_previous")
ROWS = 400
SEED = 21
NAN = float("nan")


def quiet(rng):
    """Inputs that fire nothing in the Sugeno engine: x in the gaps (2, 7) and (9, 10] or NaN, y
    outside (-1, 1) or NaN; or x just inside a Triangle's foot, below the threshold (degree
    0.2 or 0.15, which the Mamdani engine fires). A NaN is never paired with a degree above 0:
    there pyfuzzylite 8's Minimum propagates NaN where fuzzylite C++ returns the other operand,
    a documented difference that is not lock-previous's."""
    y = rng.choice([rng.uniform(-5.0, -1.0), rng.uniform(1.0, 5.0), NAN])
    x = rng.choice([rng.uniform(2.0, 7.0), rng.uniform(9.0, 10.0), NAN, 0.2, 8.85])
    if x in (0.2, 8.85) and math.isnan(y):
        y = 3.0
    return x, y


def rows(rng):
    out = []
    silent = True
    while len(out) < ROWS:
        n = rng.randint(1, 9)
        for _ in range(n):
            if silent:
                out.append(quiet(rng))
            else:
                out.append((rng.choice([rng.uniform(0.0, 2.0), rng.uniform(7.0, 9.0)]), rng.uniform(-1.5, 1.5)))
        silent = not silent
    return out[:ROWS]


def fmt(v):
    v = float(v)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def py_dataset(engine, points):
    """The rows processed in order, and for each whether it fired nothing."""
    table, silent = [], []
    for p in points:
        for v, x in zip(engine.input_variables, p):
            v.value = x
        engine.process()
        silent.append(all(not o.fuzzy.terms for o in engine.output_variables))
        table.append(list(p) + [float(np.asarray(o.value).reshape(-1)[0]) for o in engine.output_variables])
    return table, silent


def cpp_dataset(fuzzylite, path, points):
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "rows.fld")
        dst = os.path.join(tmp, "out.fld")
        with open(src, "w") as f:
            for p in points:
                f.write(" ".join(fmt(v) for v in p) + "\n")
        subprocess.run([fuzzylite, "-i", path, "-of", "fld", "-d", src, "-o", dst, "-decimals", "15"], check=True)
        with open(dst) as f:
            lines = [l.split() for l in f.read().splitlines() if l.strip() and not l.startswith("#")]
    return [[float(v) for v in l] for l in lines[1:]]  # the first line is the header


def compare(engine, py, cpp):
    if len(py) != len(cpp):
        sys.exit(f"{engine.name}: pyfuzzylite {len(py)} rows, fuzzylite C++ {len(cpp)}")
    n_in = len(engine.input_variables)
    worst = 0.0
    for i, (a, b) in enumerate(zip(py, cpp)):
        for o, var in enumerate(engine.output_variables):
            x, y = a[n_in + o], b[n_in + o]
            if math.isnan(x) and math.isnan(y):
                continue
            err = abs(x - y) / (var.maximum - var.minimum) if not (math.isnan(x) or math.isnan(y)) else math.inf
            if err > 1e-9:
                sys.exit(f"{engine.name}: row {i + 1} output {var.name}: pyfuzzylite {x}, fuzzylite C++ {y}")
            worst = max(worst, err)
    return worst


def runs(silent):
    """The rows that fire nothing, those in runs of two or more, and the longest run (to show the
    dataset tests what it claims)."""
    lengths, n = [], 0
    for s in silent + [False]:
        if s:
            n += 1
        elif n:
            lengths.append(n)
            n = 0
    return sum(lengths), sum(l for l in lengths if l >= 2), max(lengths, default=0)


def main():
    fuzzylite = sys.argv[1] if len(sys.argv) > 1 else "/usr/bin/fuzzylite"
    for path in sorted(glob.glob(os.path.join(HERE, "*.fll"))):
        engine = fl.FllImporter().from_file(path)
        points = rows(random.Random(f"{SEED}:{os.path.basename(path)}"))
        py, silent = py_dataset(engine, points)
        cpp = cpp_dataset(fuzzylite, path, points)
        worst = compare(engine, py, cpp)
        header = [v.name for v in engine.input_variables] + [v.name for v in engine.output_variables]
        with open(path[:-4] + ".fld", "w") as f:
            f.write(" ".join(header) + "\n")
            for r in py:
                f.write(" ".join(fmt(v) for v in r) + "\n")
        quiet, in_runs, longest = runs(silent)
        print(f"{os.path.basename(path)}: {len(py)} rows, {quiet} fire nothing ({in_runs} in runs of 2 or more, "
              f"the longest {longest}), "
              f"pyfuzzylite against fuzzylite C++: worst {worst:.1e} of the range")


if __name__ == "__main__":
    main()
