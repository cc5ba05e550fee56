#!/usr/bin/env python3
"""Checks `faac export --to fll` against fuzzylite itself (not run by CI: needs pyfuzzylite).

For each map of a .fz file: export it as FLL, load it with pyfuzzylite's FllImporter, and
compare fuzzylite's output over a grid with `faac surface --defuzz midpoint:100` (fuzzylite's
centroid is the midpoint rule, so the two must agree to rounding) and, with the resolution as
exported, with `faac surface` (the map's own defuzzifier, exact for the shipped rules).

Usage: pip install pyfuzzylite==8.0.6
       python3 tests/scripts/fuzzylite_agreement.py [FAAC_BINARY] [FILE.fz] [GRID]
"""

import csv
import io
import subprocess
import sys

import fuzzylite as fl


def run(faac, *args):
    return subprocess.run([faac, *args], check=True, capture_output=True, text=True).stdout


def worst(engine, rows):
    err = 0.0
    for x0, x1, y in rows:
        engine.input_variables[0].value = float(x0)
        engine.input_variables[1].value = float(x1)
        engine.process()
        value = engine.output_variables[0].value  # a NumPy scalar array in pyfuzzylite 8
        value = value.item() if hasattr(value, "item") else value
        err = max(err, abs(float(value) - float(y)))
    return err


def main():
    faac = sys.argv[1] if len(sys.argv) > 1 else "target/debug/faac"
    fz = sys.argv[2] if len(sys.argv) > 2 else "rules/faac.fz"
    grid = sys.argv[3] if len(sys.argv) > 3 else "41"
    maps = [line.split()[1].split("(")[0] for line in run(faac, "check", fz).splitlines() if line.startswith("map ")]
    ok = True
    for m in maps:
        fll = run(faac, "export", fz, "--to", "fll", "--map", m)
        engine = fl.FllImporter().from_string(fll)
        out = engine.output_variables[0]
        span = out.maximum - out.minimum
        as_exported = worst(engine, list(csv.reader(io.StringIO(run(faac, "surface", fz, "--map", m, "--grid", grid))))[1:])
        out.defuzzifier.resolution = 100
        rows = list(csv.reader(io.StringIO(run(faac, "surface", fz, "--map", m, "--grid", grid, "--defuzz", "midpoint:100"))))[1:]
        midpoint = worst(engine, rows)
        print(f"{m}: {len(rows)} points; |fuzzylite - faac midpoint:100| <= {midpoint:.3e}, "
              f"|fuzzylite as exported - faac| <= {as_exported:.3e} (span {span})")
        ok = ok and midpoint <= 1e-12 * span
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
