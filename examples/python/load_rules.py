"""Load the FAAC rules, list what they hold, evaluate MAFM and explain one point.

    python examples/python/load_rules.py [rules/faac.fz]
"""

import sys

import faac

path = sys.argv[1] if len(sys.argv) > 1 else "rules/faac.fz"
program = faac.load(path)
print(program)
for name in program.maps:
    m = program.map(name)
    print(f"  {m.name}: inputs {m.inputs} -> outputs {m.outputs}, {m.defuzzifiers[0]}")

mafm = program.map("mafm")
print("mafm(2.0 N, -300 N/s) =", mafm(2.0, -300.0), "kg")
e = mafm.explain(2.0, -300.0)
fired = [(block, text, d) for block, text, d in e["rules"] if d > 0]
print(f"{len(fired)} of {len(e['rules'])} rules fire:")
for _, text, d in fired:
    print(f"  {d:.4f}  {text}")
