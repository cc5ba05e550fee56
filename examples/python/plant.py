"""Run a controller variant on the simulated plant (a flat surface, the paper's inner loop and
sensor) and summarise the force tracking.

    python examples/python/plant.py [faac] [steps]
"""

import sys

import numpy as np

import faac

variant = sys.argv[1] if len(sys.argv) > 1 else "faac"
steps = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
program = faac.shipped()
tr = faac.simulate(program, variant, steps, k_e=3e4, f_d=[(0.0, 20.0)], sensing="filtered", seed=1, frame=False)
t, f = tr["t"], tr["f_true"]
late = t >= t[-1] / 2
print(f"{variant}: {steps} steps of {t[1] - t[0]:.4g} s on a 30 kN/m surface, F_d = 20 N")
print(f"  first contact at {t[np.argmax(f > 1.0)]:.3f} s, peak force {f.max():.2f} N")
print(f"  second half: mean force {f[late].mean():.3f} N, RMS error {np.sqrt(np.mean((f[late] - 20.0) ** 2)):.3f} N")
print(f"  lambda_m3 from {tr['lambda_m3'][0]:.3f} to {tr['lambda_m3'][-1]:.3f} kg, tank {tr['tank'][-1]:.4f} J")
try:
    frame = faac.simulate(program, variant, 10, frame=True)
    print("  as a pandas DataFrame:", list(frame.columns)[:6], "...")
except ImportError:
    print("  (pandas is not installed: traces come as a dict of arrays)")

# The same controller stepped from Python, one call per sample time.
c = program.controller(variant, x_c0=[0.0, 0.0, 1e-3])
s = c.step([0.0, 0.0, 5.0], [0.0, 0.0, 1e-3], [0.0, 0.0, 20.0], [0.0, 0.0, 1e-3], np.diag([1.0, -1.0, -1.0]))
print(f"  one step: x_c = {s.x_c}, lambda_m3 = {s.lambda_m3:.4f} kg, tank = {s.tank:.4f} J, gates = {c.gates}")
