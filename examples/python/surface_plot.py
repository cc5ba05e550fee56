"""Plot a map's surface with matplotlib into a PNG (a new file: an existing one is refused).

    python examples/python/surface_plot.py OUT.png [rules/faac.fz] [mafm]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import faac

if len(sys.argv) < 2:
    sys.exit(__doc__)
out = sys.argv[1]
path = sys.argv[2] if len(sys.argv) > 2 else "rules/faac.fz"
name = sys.argv[3] if len(sys.argv) > 3 else "mafm"
if os.path.lexists(out):
    sys.exit(f"{out} exists: choose a new file")

m = faac.load(path).map(name)  # the reference evaluator; .compile().map(name) is the compiled engine
(xn, xlo, xhi), (yn, ylo, yhi) = m.inputs
(zn, _, _), = m.outputs
x, y = np.meshgrid(np.linspace(xlo, xhi, 200), np.linspace(ylo, yhi, 200))
z = m(x, y)

fig = plt.figure(figsize=(7, 5))
ax = fig.add_subplot(projection="3d")
ax.plot_surface(x, y, z, cmap="viridis", linewidth=0)
ax.set_xlabel(xn)
ax.set_ylabel(yn)
ax.set_zlabel(zn)
ax.set_title(f"{name} ({m.defuzzifiers[0]})")
with open(out, "xb") as f:  # "x": never overwrite
    fig.savefig(f, format="png", dpi=110, bbox_inches="tight")
print(f"wrote {out}: {name} over {z.size} points, {zn} in [{z.min():.4g}, {z.max():.4g}]")
