#!/usr/bin/env python3
"""fuzzylite C++'s outputs in the FLL datasets of `tests/fixtures/import/` (Debian's `fuzzylite`, 6.0).

For every ENGINE.fll beside an ENGINE.fld there (made by gen_import_fixtures.py with pyfuzzylite 8),
runs the C++ command-line tool on the dataset's input rows, in order on one engine, and replaces
each output cell by the tool's value (17 significant digits). Rows with a NaN input are dropped:
fuzzylite 6.0's min and max drop a NaN operand, so that a rule can fire on a NaN input, where
fuzzylite 7.0, pyfuzzylite and faac propagate it (docs/import.md), and no tool we can run computes
our NaN rule; the evaluator's unit tests check it by hand.

The values are the tool's output; neither the tool nor its code is committed.
Run: python3 tests/scripts/gen_cpp_datasets.py [FUZZYLITE]
"""

import math
import pathlib
import subprocess
import sys
import tempfile

DIR = pathlib.Path(__file__).resolve().parents[1] / "fixtures" / "import"


def main():
    tool = sys.argv[1] if len(sys.argv) > 1 else "fuzzylite"
    tmp = pathlib.Path(tempfile.mkdtemp())
    for fll in sorted(DIR.glob("*.fll")):
        fld = fll.with_suffix(".fld")
        if not fld.exists():
            continue
        text = fll.read_text()
        n_in = sum(1 for l in text.splitlines() if l.startswith("InputVariable:"))
        lines = [l.split() for l in fld.read_text().splitlines() if l.strip()]
        header, rows = lines[0], lines[1:]
        table = tmp / "in.fld"
        table.write_text(" ".join(header[:n_in]) + "\n" + "\n".join(" ".join(r[:n_in]) for r in rows) + "\n")
        out = tmp / "out.fld"
        if out.exists():
            out.unlink()
        r = subprocess.run([tool, "-i", str(fll), "-of", "fld", "-d", str(table), "-o", str(out),
                            "-decimals", "17"], capture_output=True, text=True)
        if r.returncode != 0 or not out.exists():
            print(f"{fll.name}: the C++ tool cannot run it, dataset kept: {(r.stdout + r.stderr).strip()[:160]}")
            continue
        got = [l.split() for l in out.read_text().splitlines() if l.strip()][1:]
        assert len(got) == len(rows), (fll.name, len(got), len(rows))
        kept = []
        for row, cpp in zip(rows, got):
            if any(math.isnan(float(v)) for v in row[:n_in]):
                continue
            row[n_in:] = [repr(float(v)) for v in cpp[n_in:n_in + len(row) - n_in]]
            kept.append(row)
        fld.write_text(" ".join(header) + "\n" + "\n".join(" ".join(r) for r in kept) + "\n")
        print(f"{fll.name}: {len(kept)} rows from the C++ tool ({len(rows) - len(kept)} NaN rows dropped)")


if __name__ == "__main__":
    main()
