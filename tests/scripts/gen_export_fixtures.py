#!/usr/bin/env python3
"""Fixtures of `faac export`: what other tools compute on the files it writes, made offline.

For each source below, `faac export SOURCE --to fll -o DIR/` and `--to fis -o DIR/` write one file
per map into tests/fixtures/export/<source stem>/ (committed: the test checks that an export still
writes them byte for byte). Then, for each map NAME:

- NAME.fll.fld: pyfuzzylite 8.0.6 reads NAME.fll (a `# faac-...` comment is a comment to it) and
  gives the grid over the inputs (every term parameter in range, evenly spaced points, points
  outside the range); fuzzylite's C++ console (Debian's `fuzzylite` 6.0, the oracle of
  fuzzylite's semantics) evaluates NAME.fll on it; pyfuzzylite's worst difference is printed;
- NAME.fis.fll: fuzzylite's C++ console reads NAME.fis and writes it as FLL with 17 decimals
  (pyfuzzylite has no FIS reader; this is the route the fuzzylite notes give), and NAME.fis.fld:
  the C++ console's values on that FLL, on the same kind of grid.

The grid keeps every point at least 1e-5 of the span away from a breakpoint unless it is the
breakpoint itself, so that fuzzylite's tolerant comparisons (1e-6) and pyfuzzylite's exact ones
agree on it.

The Rust test (runtime/cli/tests/it/cli_export.rs) needs neither tool: it exports again, compares
the files, reads each back with `faac import`, and evaluates each with `faac eval --check` against
these datasets. Usage (from the repository root, after `cargo build -p faac-cli`):
    pip install pyfuzzylite==8.0.6 numpy; apt-get install -y fuzzylite
    python3 tests/scripts/gen_export_fixtures.py
"""

import itertools
import math
import os
import shutil
import subprocess
import sys
import tempfile

import fuzzylite as fl
import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
OUT = os.path.join(ROOT, "tests", "fixtures", "export")
FAAC = os.environ.get("FAAC_BIN", os.path.join(ROOT, "target", "debug", "faac"))
# (source, formats): FIS holds one rule block and one aggregation and defuzzifier for all
# outputs, so the two-block engines are exported to FLL only (their FIS export is refused).
SOURCES = [
    ("rules/faac.fz", ["fll", "fis"]),
    ("faac-dsl/tests/data/tipper.fz", ["fll"]),
    ("tests/fixtures/import/tipper.fis", ["fll", "fis"]),
    ("tests/fixtures/import/hybrid_blocks.fll", ["fll"]),
]


def term_points(var):
    pts = set()
    for t in var.terms:
        for tok in t.parameters().split():
            try:
                v = float(tok)
            except ValueError:
                continue
            if math.isfinite(v) and var.minimum <= v <= var.maximum:
                pts.add(v)
    return pts


def axis(var, n):
    lo, hi = var.minimum, var.maximum
    breaks = term_points(var)
    span = hi - lo
    even = [x for x in np.linspace(lo, hi, n).tolist() if all(abs(x - b) > 1e-5 * span or x == b for b in breaks)]
    return sorted(set(even) | breaks | {lo - 0.1 * span, hi + 0.1 * span})


def fmt(v):
    v = float(v)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def dataset(engine, fll, path):
    """The grid's rows with fuzzylite C++'s outputs (Debian's `fuzzylite` 6.0, the oracle of
    fuzzylite's semantics: docs/import.md) for the FLL file `fll` that pyfuzzylite read as
    `engine`. No NaN row: fuzzylite 6.0's min and max drop a NaN operand, so no tool we can run
    computes our NaN rule (gen_cpp_datasets.py says the same). pyfuzzylite's own values on the
    grid are compared and the worst difference printed: pyfuzzylite and the C++ differ, and we
    follow the C++."""
    n_in = len(engine.input_variables)
    per_axis = {1: 101, 2: 17, 3: 7}.get(n_in, 4)
    axes = [axis(v, per_axis) for v in engine.input_variables]
    points = list(itertools.product(*axes))
    names_in = [v.name for v in engine.input_variables]
    header = names_in + [v.name for v in engine.output_variables]
    with tempfile.TemporaryDirectory() as tmp:
        table, out = os.path.join(tmp, "in.fld"), os.path.join(tmp, "out.fld")
        with open(table, "w") as f:
            f.write(" ".join(names_in) + "\n" + "".join(" ".join(fmt(x) for x in p) + "\n" for p in points))
        subprocess.run(["fuzzylite", "-i", fll, "-of", "fld", "-d", table, "-o", out, "-decimals", "17"],
                       check=True, stdout=subprocess.DEVNULL)
        cpp = [l.split() for l in open(out).read().splitlines() if l.strip()][1:]
    assert len(cpp) == len(points), (fll, len(cpp), len(points))
    engine.restart()
    worst = 0.0
    with open(path, "w") as f:
        f.write(" ".join(header) + "\n")
        for p, row in zip(points, cpp):
            outs = [float(x) for x in row[n_in:]]
            for v, x in zip(engine.input_variables, p):
                v.value = x
            engine.process()
            for o, y in zip(engine.output_variables, outs):
                py = float(np.asarray(o.value).reshape(-1)[0])
                span = o.maximum - o.minimum
                if math.isfinite(py) and math.isfinite(y) and span > 0:
                    worst = max(worst, abs(py - y) / span)
            f.write(" ".join(fmt(x) for x in list(p) + outs) + "\n")
    return len(points), worst


def export(source, to, dest):
    subprocess.run([FAAC, "export", source, "--to", to, "-o", dest + "/", "--force"], cwd=ROOT, check=True)


def main():
    if not shutil.which("fuzzylite"):
        sys.exit("needs fuzzylite's console: apt-get install -y fuzzylite")
    for source, formats in SOURCES:
        stem = os.path.splitext(os.path.basename(source))[0] + "_" + os.path.splitext(source)[1][1:]
        dest = os.path.join(OUT, stem)
        shutil.rmtree(dest, ignore_errors=True)
        os.makedirs(dest)
        for to in formats:
            export(source, to, dest)
        for name in sorted(os.listdir(dest)):
            path = os.path.join(dest, name)
            if name.endswith(".fll"):
                engine = fl.FllImporter().from_file(path)
                rows, worst = dataset(engine, path, path + ".fld")
                print(f"{path}: pyfuzzylite read it, fuzzylite 6 evaluated it, {rows} rows; pyfuzzylite within {worst:.2e} of range")
            elif name.endswith(".fis"):
                with tempfile.TemporaryDirectory() as tmp:
                    converted = os.path.join(tmp, "c.fll")
                    subprocess.run(
                        ["fuzzylite", "-i", path, "-if", "fis", "-o", converted, "-of", "fll", "-decimals", "17"],
                        check=True,
                        stdout=subprocess.DEVNULL,
                    )
                    shutil.copy(converted, path + ".fll")
                engine = fl.FllImporter().from_file(path + ".fll")
                rows, worst = dataset(engine, path + ".fll", path + ".fld")
                print(f"{path}: fuzzylite 6 read and evaluated it, {rows} rows; pyfuzzylite within {worst:.2e} of range")


if __name__ == "__main__":
    main()
