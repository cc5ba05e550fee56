#!/usr/bin/env python3
"""Reference datasets for `faac import` / `faac eval`, made offline with pyfuzzylite 8.0.6.

For every FLL engine of ours in tests/fixtures/import/, writes ENGINE.fld: a header naming the
inputs and outputs, then one row per point of a grid over the inputs (every term parameter that
lies in the range, evenly spaced points, points just outside the range, and a NaN row), with
fuzzylite's outputs written in full precision (repr).

For tipper.fis it also writes tipper.matlab.fld: the outputs MATLAB's evalfis computes, by an
independent numpy transcription of its documented Mamdani steps (101 points over the output
range, both ends included; the range midpoint when no rule fires; no NaN row, as MATLAB does not
document NaN inputs), and checks it against the
value MATLAB's documentation prints for evalfis(tipper, [1 2]) = 5.5586.

The tests read the committed .fld files and need no Python. Usage:
    pip install pyfuzzylite==8.0.6 numpy
    python3 tests/scripts/gen_import_fixtures.py
"""

import glob
import itertools
import math
import os

import fuzzylite as fl
import numpy as np

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fixtures", "import")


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
    pts = set(np.linspace(lo, hi, n).tolist()) | term_points(var)
    span = hi - lo
    pts |= {lo - 0.1 * span, hi + 0.1 * span}
    return sorted(pts)


def fmt(v):
    v = float(v)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v)


def dataset(engine):
    n_in = len(engine.input_variables)
    per_axis = {1: 101, 2: 23, 3: 9}.get(n_in, 5)
    axes = [axis(v, per_axis) for v in engine.input_variables]
    points = list(itertools.product(*axes))
    points.append(tuple(float("nan") for _ in axes))
    rows = []
    for p in points:
        for v, x in zip(engine.input_variables, p):
            v.value = x
        engine.process()
        rows.append(list(p) + [float(np.asarray(o.value).reshape(-1)[0]) for o in engine.output_variables])
    header = [v.name for v in engine.input_variables] + [v.name for v in engine.output_variables]
    return header, rows


def write_fld(path, header, rows):
    with open(path, "w") as f:
        f.write(" ".join(header) + "\n")
        for r in rows:
            f.write(" ".join(fmt(v) for v in r) + "\n")


def matlab_tipper(service, food):
    """evalfis of MATLAB's tipper, transcribed from the Fuzzy Logic Toolbox documentation."""
    gauss = lambda x, s, c: math.exp(-((x - c) ** 2) / (2 * s * s))

    def trap(x, a, b, c, d):
        # trapmf: 0 outside [a, d], whatever the vertical sides.
        if x < a or x > d:
            return 0.0
        left = 1.0 if b == a else (x - a) / (b - a)
        right = 1.0 if d == c else (d - x) / (d - c)
        return max(0.0, min(left, 1.0, right))

    tri = lambda x, a, b, c: max(0.0, min((x - a) / (b - a), (c - x) / (c - b)))
    if math.isnan(service) or math.isnan(food):
        return float("nan")
    poor, good, excellent = (gauss(service, 1.5, c) for c in (0, 5, 10))
    rancid, delicious = trap(food, 0, 0, 1, 3), trap(food, 7, 9, 10, 10)
    w = [max(poor, rancid), good, max(excellent, delicious)]
    ys = np.linspace(0, 30, 101)
    mu = [max(min(w[0], tri(y, 0, 5, 10)), min(w[1], tri(y, 10, 15, 20)), min(w[2], tri(y, 20, 25, 30))) for y in ys]
    area = sum(mu)
    if area == 0:
        return 15.0
    return sum(m * y for m, y in zip(mu, ys)) / area


def main():
    for path in sorted(glob.glob(os.path.join(HERE, "*.fll"))):
        engine = fl.FllImporter().from_file(path)
        header, rows = dataset(engine)
        write_fld(path[:-4] + ".fld", header, rows)
        print(f"{os.path.basename(path)}: {len(rows)} rows")
    published = matlab_tipper(1, 2)
    assert abs(published - 5.5586) < 5e-5, published
    engine = fl.FllImporter().from_file(os.path.join(HERE, "tipper.fll"))
    header, rows = dataset(engine)
    # MATLAB does not document what evalfis does with NaN inputs: no NaN row here.
    rows = [r[:2] + [matlab_tipper(r[0], r[1])] for r in rows if not math.isnan(r[0])]
    write_fld(os.path.join(HERE, "tipper.matlab.fld"), header, rows)
    print(f"tipper.matlab.fld: {len(rows)} rows; evalfis([1 2]) = {published:.4f} (MATLAB prints 5.5586)")


if __name__ == "__main__":
    main()
