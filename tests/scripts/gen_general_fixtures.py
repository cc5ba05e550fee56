#!/usr/bin/env python3
"""Reference values of general fuzzy systems from pyfuzzylite 8, for `faac_dsl::fuzzy::eval`.

Writes `faac-dsl/tests/fixtures/general/`:
- `terms.txt`: `Class params | x | mu` for every term type at breakpoints, between them, out of
  range, at ±inf and NaN;
- `norms.txt`: `tnorm|snorm|hedge Name | a | b | value`;
- `<engine>.fz.txt`: an FLL engine of our own, a line `#data`, a header line of variable names,
  then rows `inputs… outputs…` from `engine.process()` on a grid.

Values are written with repr() (shortest round-trip). Points within 1e-6 of a breakpoint are
avoided: pyfuzzylite 8 compares exactly where fuzzylite C++ uses ε; those cases, lock-previous
and the other documented [py8] vs C++ differences are tested by hand in the Rust tests.

Run: /work/venv-fl/bin/python tests/scripts/gen_general_fixtures.py (pyfuzzylite 8.0.6, numpy).
"""

import itertools
import math
import pathlib

import fuzzylite as fl
import numpy as np

OUT = pathlib.Path(__file__).resolve().parents[2] / "faac-dsl" / "tests" / "fixtures" / "general"
NAN, INF = float("nan"), float("inf")


def fmt(v):
    return repr(float(v))


# ---------------------------------------------------------------------------------------------
# Terms, norms, hedges.
# ---------------------------------------------------------------------------------------------
TERMS = [
    "Triangle 0 1 3", "Triangle 0 1 3 0.5", "Triangle -inf 1 3", "Triangle 0 1 inf", "Triangle 1 1 3",
    "Trapezoid 0 1 2 4", "Trapezoid -inf 1 2 4", "Trapezoid 0 1 2 inf", "Trapezoid 0 0 2 2 0.7",
    "Rectangle 1 3", "Gaussian 2 0.5", "GaussianProduct 1 0.5 3 1", "GaussianProduct 3 0.5 1 1",
    "Bell 2 1 3", "Sigmoid 2 4", "Sigmoid 2 -3", "SigmoidDifference 1 5 4 3", "SigmoidDifference 3 5 4 1",
    "SigmoidProduct 1 5 -4 3", "ZShape 1 3", "SShape 1 3", "PiShape 0 1 2 4", "Ramp 1 3", "Ramp 3 1",
    "Cosine 2 2", "Spike 2 1", "Concave 1 3", "Concave 3 1", "Binary 2 inf", "Binary 2 -inf",
    "SemiEllipse 1 3", "Arc 1 3", "Arc 3 1", "Discrete 0 0 1 1 2 0.5 4 0.25",
    "Discrete 0 0.2 1 1 2 0.5 4 0.25 0.8", "Constant 0.7",
]
XS = [-INF, -1.0, 0.0, 0.25, 0.5, 0.75, 1.0, 1.3, 1.5, 2.0, 2.2, 2.5, 2.9, 3.0, 3.5, 4.0, 5.0, INF, NAN]


def term(spec):
    cls, _, params = spec.partition(" ")
    t = fl.settings.factory_manager.term.construct(cls)
    t.configure(params)
    return t


def gen_terms():
    lines = []
    for spec in TERMS:
        t = term(spec)
        for x in XS:
            with np.errstate(all="ignore"):
                mu = float(t.membership(np.array([x]))[0])
            lines.append(f"{spec} | {fmt(x)} | {fmt(mu)}")
    (OUT / "terms.txt").write_text("\n".join(lines) + "\n")


TNORMS = ["Minimum", "AlgebraicProduct", "BoundedDifference", "DrasticProduct", "EinsteinProduct",
          "HamacherProduct", "NilpotentMinimum"]
SNORMS = ["Maximum", "AlgebraicSum", "BoundedSum", "DrasticSum", "EinsteinSum", "HamacherSum",
          "NilpotentMaximum", "NormalizedSum", "UnboundedSum"]
HEDGES = ["not", "very", "somewhat", "extremely", "seldom"]
DEGREES = [0.0, 0.1, 0.25, 0.5, 0.6, 0.75, 0.9, 1.0]


def gen_norms():
    lines = []
    pairs = list(itertools.product(DEGREES, DEGREES))
    a = np.array([p[0] for p in pairs])
    b = np.array([p[1] for p in pairs])
    for kind, names, factory in [("tnorm", TNORMS, fl.settings.factory_manager.tnorm),
                                 ("snorm", SNORMS, fl.settings.factory_manager.snorm)]:
        for name in names:
            with np.errstate(all="ignore"):
                v = factory.construct(name).compute(a, b)
            lines += [f"{kind} {name} | {fmt(x)} | {fmt(y)} | {fmt(z)}" for x, y, z in zip(a, b, v)]
    xs = np.array(DEGREES + [0.3, 0.45, 0.55, 0.95])
    for name in HEDGES:
        with np.errstate(all="ignore"):
            v = fl.settings.factory_manager.hedge.construct(name).hedge(xs)
        lines += [f"hedge {name} | {fmt(x)} | 0.0 | {fmt(z)}" for x, z in zip(xs, v)]
    (OUT / "norms.txt").write_text("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------------
# Engines of our own.
# ---------------------------------------------------------------------------------------------
def inputs2(x_terms, y_terms, x_extra="", y_extra=""):
    return f"""InputVariable: p
  enabled: true
  range: 0 10
  lock-range: false
{x_extra}{x_terms}
InputVariable: q
  enabled: true
  range: -5 5
  lock-range: true
{y_extra}{y_terms}
"""


X_TERMS = """  term: low Trapezoid -inf 0 2 4
  term: mid Triangle 2 5 8
  term: high Ramp 6 9
  term: bump Gaussian 5 1.5
"""
Y_TERMS = """  term: neg ZShape -4 0
  term: zero Bell 0 2 2
  term: pos SShape 0 4
"""
MAMDANI_OUT = """  term: small Triangle 0 1 2
  term: medium Trapezoid 1 2 3 4
  term: large Triangle 3 4 5
  term: blip Rectangle 2.2 2.8 0.6
  term: wave Discrete 0 0 1 0.3 3 0.9 5 0.1
"""


def mamdani_output(name, defuzz, extra="", terms=MAMDANI_OUT, aggregation="Maximum"):
    return f"""OutputVariable: {name}
  enabled: true
  range: 0 5
  lock-range: false
  aggregation: {aggregation}
  defuzzifier: {defuzz}
  default: -1
  lock-previous: false
{extra}{terms}"""


MAMDANI_RULES = """  rule: if p is low and q is neg then {o} is small
  rule: if p is mid and q is very zero then {o} is medium
  rule: if p is high or q is pos then {o} is large
  rule: if p is somewhat bump and q is not pos then {o} is blip with 0.8
  rule: if (p is low or p is high) and q is seldom zero then {o} is wave
  rule: if p is extremely mid or q is not very neg then {o} is very medium with 0.5
  rule: if p is any and q is neg then {o} is wave with 0.3
  rule: if p is any then {o} is small with 0.05
"""


def block(rules, conj="Minimum", disj="Maximum", impl="Minimum", act="General", name="rules", enabled="true"):
    return f"""RuleBlock: {name}
  enabled: {enabled}
  conjunction: {conj}
  disjunction: {disj}
  implication: {impl}
  activation: {act}
{rules}"""


def engines():
    e = {}
    defuzzers = ["Centroid 300", "Bisector 300", "SmallestOfMaximum 300", "MeanOfMaximum 300",
                 "LargestOfMaximum 300"]
    outs = ["c", "b", "som", "mom", "lom"]
    rules = "".join(MAMDANI_RULES.format(o=o) for o in outs)
    e["mamdani_defuzzifiers"] = (inputs2(X_TERMS, Y_TERMS)
                                 + "".join(mamdani_output(o, d) for o, d in zip(outs, defuzzers))
                                 + block(rules))
    # Every t-norm as conjunction and implication, every s-norm as disjunction and aggregation.
    for i, s in enumerate(SNORMS):
        t = TNORMS[i % len(TNORMS)]
        t2 = TNORMS[(i + 3) % len(TNORMS)]
        e[f"norms_{t}_{s}"] = (inputs2(X_TERMS, Y_TERMS)
                              + mamdani_output("c", "Centroid 200", aggregation=s)
                              + block(MAMDANI_RULES.format(o="c"), conj=t, disj=s, impl=t2))
    # Activation methods.
    acts = ["First 2 0.1", "Last 2 0.1", "Highest 2", "Lowest 2", "Proportional", "Threshold > 0.3",
            "Threshold <= 0.6", "Threshold != 0.5", "Threshold == 1"]
    weighted_rules = """  rule: if p is low and q is neg then c is small with 0.97
  rule: if p is mid and q is very zero then c is medium with 0.93
  rule: if p is high or q is pos then c is large with 0.89
  rule: if p is somewhat bump and q is not pos then c is blip with 0.81
  rule: if (p is low or p is high) and q is seldom zero then c is wave with 0.74
  rule: if p is extremely mid or q is not very neg then c is very medium with 0.52
  rule: if p is any and q is neg then c is wave with 0.3
  rule: if p is any then c is small with 0.05
"""
    for a in acts:
        name = "activation_" + a.replace(" ", "_").replace(".", "p").replace(">", "gt").replace("<", "lt") \
            .replace("=", "eq").replace("!", "not")
        e[name] = (inputs2(X_TERMS, Y_TERMS) + mamdani_output("c", "Centroid 250")
                   + block(weighted_rules, act=a))
    # Takagi–Sugeno: constant, linear, function; grouping with and without aggregation.
    ts_terms = """  term: k1 Constant 1.5
  term: k2 Constant -2
  term: lin Linear 0.5 -0.25 1
  term: lin2 Linear 2 0
  term: f Function 1 + x * 2 + p / 10
"""
    ts_rules = """  rule: if p is low then {o} is k1
  rule: if p is mid and q is zero then {o} is lin
  rule: if p is high then {o} is k2
  rule: if q is pos then {o} is lin2
  rule: if p is bump or q is neg then {o} is f with 0.7
  rule: if p is mid then {o} is k1 with 0.4
  rule: if q is zero then {o} is lin with 0.6
"""
    for agg, d in [("none", "WeightedAverage TakagiSugeno"), ("Maximum", "WeightedAverage Automatic"),
                   ("AlgebraicSum", "WeightedSum TakagiSugeno"), ("none", "WeightedSum Automatic")]:
        outv = f"""OutputVariable: z
  enabled: true
  range: -10 10
  lock-range: false
  aggregation: {agg}
  defuzzifier: {d}
  default: nan
  lock-previous: false
{ts_terms}"""
        e[f"ts_{agg}_{d.replace(' ', '_')}"] = inputs2(X_TERMS, Y_TERMS) + outv + block(
            ts_rules.format(o="z"), impl="none")
    # Tsukamoto.
    # [py8] appends every rule to the fuzzy set, zero degrees included, and the Sigmoid and
    # Concave inverses are infinite at 0 (0·inf = NaN): those two get an engine of their own
    # whose rules always fire; the others are finite at 0.
    tk_terms = """  term: r Ramp 0 10
  term: rd Ramp 10 2 0.8
  term: ss SShape 1 9
  term: zs ZShape 2 8 0.9
"""
    tk_rules = """  rule: if p is low then t is r
  rule: if p is mid then t is zs
  rule: if p is high then t is rd
  rule: if q is pos then t is ss
  rule: if q is neg then t is zs
  rule: if p is bump and q is zero then t is r
  rule: if p is mid and q is neg then t is ss with 0.5
"""
    tk_always_terms = """  term: s Sigmoid 5 1.2
  term: sd Sigmoid 4 -0.8 0.9
  term: cv Concave 3 8
  term: cd Concave 8 3 0.7
"""
    tk_always_rules = """  rule: if p is any then t is s with 0.6
  rule: if p is bump then t is cv
  rule: if p is somewhat bump then t is sd with 0.8
  rule: if p is any then t is cd with 0.3
  rule: if p is bump or q is pos then t is s
"""
    for agg, d, terms, rules in [("Maximum", "WeightedAverage Tsukamoto", tk_terms, tk_rules),
                                 ("none", "WeightedSum Automatic", tk_terms, tk_rules),
                                 ("Maximum", "WeightedAverage Automatic", tk_always_terms, tk_always_rules),
                                 ("none", "WeightedSum Tsukamoto", tk_always_terms, tk_always_rules)]:
        outv = f"""OutputVariable: t
  enabled: true
  range: 0 10
  lock-range: true
  aggregation: {agg}
  defuzzifier: {d}
  default: 3.5
  lock-previous: false
{terms}"""
        kind = "monotonic" if terms is tk_terms else "sigmoid_concave"
        e[f"tsukamoto_{kind}_{agg}_{d.replace(' ', '_')}"] = inputs2(X_TERMS, Y_TERMS) + outv + block(
            rules, impl="none")
    # Chaining, two blocks, a disabled block, a disabled input, multiple conclusions, weights,
    # lock-range on an output, defaults.
    chain = (inputs2(X_TERMS, Y_TERMS)
             + mamdani_output("m", "Centroid 400", extra="")
             + """OutputVariable: n
  enabled: true
  range: -1 1
  lock-range: true
  aggregation: AlgebraicSum
  defuzzifier: Centroid 300
  default: 0.25
  lock-previous: false
  term: lo Triangle -1.5 -1 0
  term: hi Triangle 0 1 1.5
OutputVariable: w
  enabled: true
  range: -10 10
  lock-range: false
  aggregation: Maximum
  defuzzifier: WeightedAverage
  default: nan
  lock-previous: false
  term: k Constant 4
  term: l Linear 1 1
"""
             + block("""  rule: if p is low then m is small and n is lo
  rule: if p is mid then m is medium and n is very hi
  rule: if p is high and q is pos then m is large
  rule: if m is small then n is hi with 0.5
  rule: if m is medium or q is zero then w is k
""", name="first")
             + block("""  rule: if m is large then n is hi
  rule: if n is lo and m is small then w is l
  rule: if m is somewhat medium then w is l with 0.3
""", name="second", conj="AlgebraicProduct", disj="Maximum", impl="AlgebraicProduct")
             + block("""  rule: if p is any then n is lo
""", name="off", enabled="false"))
    e["chaining"] = chain
    disabled = (inputs2(X_TERMS, Y_TERMS).replace("InputVariable: q\n  enabled: true",
                                                  "InputVariable: q\n  enabled: false")
                + mamdani_output("c", "Centroid 300")
                + block(MAMDANI_RULES.format(o="c")))
    e["disabled_input"] = disabled
    return e


def grid_x():
    return [-2.0, 0.0, 1.0, 2.0, 3.3, 4.0, 5.0, 5.7, 6.0, 7.5, 8.0, 9.0, 10.0, 12.0, NAN]


def grid_y():
    return [-7.0, -5.0, -4.0, -2.5, -1.0, 0.0, 0.6, 2.0, 3.1, 4.0, 5.0, 9.0, NAN]


def gen_engine(name, text):
    fll = "Engine: " + name + "\n" + text
    engine = fl.FllImporter().from_string(fll)
    rows = [(x, y) for x in grid_x() for y in grid_y()]
    outs = []
    for r in rows:  # one row at a time: the non-General activations take scalars only
        for v, value in zip(engine.input_variables, r):
            v.value = value
        with np.errstate(all="ignore"):
            engine.process()
        outs.append([float(np.asarray(v.value).ravel()[0]) for v in engine.output_variables])
    header = " ".join([v.name for v in engine.input_variables] + [v.name for v in engine.output_variables])
    lines = [fll.rstrip("\n"), "#data", header]
    for r, o in zip(rows, outs):
        lines.append(" ".join(fmt(v) for v in list(r) + list(o)))
    (OUT / f"{name}.fz.txt").write_text("\n".join(lines) + "\n")


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    gen_terms()
    gen_norms()
    for name, text in engines().items():
        gen_engine(name, text)


if __name__ == "__main__":
    main()
