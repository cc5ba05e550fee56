"""Import a MATLAB .fis file and evaluate it over a NumPy grid.

    python examples/python/fis_grid.py [tests/fixtures/import/tipper.fis]
"""

import sys

import numpy as np

import faac

path = sys.argv[1] if len(sys.argv) > 1 else "tests/fixtures/import/tipper.fis"
m = faac.load(path).map()
print(m)
(an, alo, ahi), (bn, blo, bhi) = m.inputs
a = np.linspace(alo, ahi, 6)[:, None]
b = np.linspace(blo, bhi, 6)[None, :]
grid = m(a, b)  # broadcast: a 6 x 6 table
np.set_printoptions(precision=3, suppress=True, linewidth=120)
print(f"rows: {an} = {a.ravel()}, columns: {bn} = {b.ravel()}")
print(grid)
