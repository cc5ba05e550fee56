#!/usr/bin/env python3
"""fuzzylite C++'s outputs for the regression engines of `faac-dsl/tests/fixtures/fuzzylite_cpp/`.

Each engine there is an FLL file `<name>.fll` (written for this project, one construct where
pyfuzzylite 8 and fuzzylite's C++ disagree) with its input rows `<name>.in.fld`. This runs the
C++ command-line tool (Debian's `fuzzylite` package, 6.0) on the rows and writes
`<name>.cpp.fld`: the tool's table (inputs and outputs, 17 decimals) as it printed it.
`faac-dsl/tests/it/fuzzylite_cpp.rs` reads them back. Only the tool's output is committed.

Run: python3 tests/scripts/gen_cpp_regressions.py [FUZZYLITE]
"""

import pathlib
import subprocess
import sys

DIR = pathlib.Path(__file__).resolve().parents[2] / "faac-dsl" / "tests" / "fixtures" / "fuzzylite_cpp"


def main():
    tool = sys.argv[1] if len(sys.argv) > 1 else "fuzzylite"
    engines = sorted(DIR.glob("*.fll"))
    if not engines:
        sys.exit(f"no engines in {DIR}")
    for fll in engines:
        rows = fll.with_suffix(".in.fld")
        out = fll.with_suffix(".cpp.fld")
        if out.exists():
            out.unlink()
        r = subprocess.run(
            [tool, "-i", str(fll), "-of", "fld", "-d", str(rows), "-o", str(out), "-decimals", "17"],
            capture_output=True,
            text=True,
        )
        if r.returncode != 0 or not out.exists():
            sys.exit(f"{fll.name}: the C++ tool failed: {(r.stdout + r.stderr).strip()[:300]}")
        n = len(out.read_text().splitlines()) - 1
        print(f"{fll.name}: {n} rows")


if __name__ == "__main__":
    main()
