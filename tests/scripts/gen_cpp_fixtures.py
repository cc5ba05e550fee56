#!/usr/bin/env python3
"""fuzzylite C++'s outputs for the engine fixtures of `faac-dsl/tests/fixtures/general/`.

For every `<engine>.fz.txt` (an FLL engine, `#data`, a header and rows of inputs and
pyfuzzylite 8's outputs), runs the C++ command-line tool on the same input rows, in order on one
engine, and writes `<engine>.cpp.txt`: the header, then one row per input row with the C++
outputs (17 significant digits). Engines the tool cannot read get no file (the test says which).

The values are the tool's output; neither the tool nor its code is committed.
Run: python3 tests/scripts/gen_cpp_fixtures.py [FUZZYLITE]  (Debian's `fuzzylite` package, 6.0)
"""

import os
import pathlib
import subprocess
import sys
import tempfile

DIR = pathlib.Path(__file__).resolve().parents[2] / "faac-dsl" / "tests" / "fixtures" / "general"


def main():
    tool = sys.argv[1] if len(sys.argv) > 1 else "fuzzylite"
    tmp = pathlib.Path(tempfile.mkdtemp())
    for path in sorted(DIR.glob("*.fz.txt")):
        fll, data = path.read_text().split("#data\n", 1)
        lines = data.splitlines()
        names = lines[0].split()
        n_in = sum(1 for l in fll.splitlines() if l.startswith("InputVariable:"))
        n_out = sum(1 for l in fll.splitlines() if l.startswith("OutputVariable:"))
        engine = tmp / "e.fll"
        engine.write_text(fll)
        rows = [l.split()[:n_in] for l in lines[1:] if l.strip()]
        table = tmp / "in.fld"
        table.write_text(" ".join(names[:n_in]) + "\n" + "\n".join(" ".join(r) for r in rows) + "\n")
        out = tmp / "out.fld"
        if out.exists():
            out.unlink()
        r = subprocess.run([tool, "-i", str(engine), "-of", "fld", "-d", str(table), "-o", str(out),
                            "-decimals", "17"], capture_output=True, text=True)
        target = path.with_name(path.name.replace(".fz.txt", ".cpp.txt"))
        if r.returncode != 0 or not out.exists():
            print(f"{path.name}: the C++ tool cannot run it: {(r.stdout + r.stderr).strip()[:160]}")
            if target.exists():
                target.unlink()
            continue
        got = [l.split() for l in out.read_text().splitlines() if l.strip()]
        header, body = got[0], got[1:]
        assert len(body) == len(rows), (path.name, len(body), len(rows))
        with target.open("w") as f:
            f.write(" ".join(header[n_in:n_in + n_out]) + "\n")
            for row in body:
                f.write(" ".join(row[n_in:n_in + n_out]) + "\n")
        print(f"{path.name}: {len(body)} rows")


if __name__ == "__main__":
    main()
