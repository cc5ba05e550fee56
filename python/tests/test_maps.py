"""Maps from Python agree with the Rust reference (`faac eval`) to 1e-12 of the output's range,
on every engine: the reference evaluator, the compiled engine and the shipped code."""

import math
import pathlib

import numpy as np
import pytest

import faac
from conftest import FIXTURES, ROOT

TOL = 1e-12

def fixtures(with_engines=False):
    for line in (FIXTURES / "maps.txt").read_text().splitlines():
        file, name = line.split()
        table = FIXTURES / f"eval_{pathlib.Path(file).name.replace('.', '_')}_{name}.fld"
        ident = f"{pathlib.Path(file).name}:{name}"
        if not with_engines:
            yield pytest.param(ROOT / file, name, table, id=ident)
            continue
        engines = ["reference", "compiled"] + (["shipped"] if file == "rules/faac.fz" else [])
        for e in engines:
            yield pytest.param(ROOT / file, name, table, e, id=f"{ident}:{e}")


def read_table(path):
    lines = [l for l in path.read_text().splitlines() if l.strip() and not l.startswith("#")]
    header = lines[0].split()
    rows = np.array([[float(v) for v in l.split()] for l in lines[1:]])
    return header, rows


def worst_error(got, want, lo, hi):
    """The largest |got - want| / (hi - lo); NaN equals NaN, NaN against a number is inf."""
    both_nan = np.isnan(got) & np.isnan(want)
    one_nan = np.isnan(got) ^ np.isnan(want)
    with np.errstate(invalid="ignore"):  # inf - inf where both are the same infinity
        err = np.where(both_nan | (got == want), 0.0, np.abs(got - want) / (hi - lo))
    err = np.where(one_nan, np.inf, err)
    return float(np.max(err))


def on_engine(file, name, engine):
    program = faac.load(file)
    if engine == "reference":
        return program.map(name)
    if engine == "compiled":
        return program.compile().map(name)
    return faac.shipped().map(name)


@pytest.mark.parametrize("file,name,table,engine", list(fixtures(with_engines=True)))
def test_arrays_agree_with_faac_eval(file, name, table, engine):
    header, rows = read_table(table)
    m = on_engine(file, name, engine)
    assert m.engine == engine
    n = len(m.inputs)
    assert [i[0] for i in m.inputs] == header[:n]
    assert [o[0] for o in m.outputs] == header[n:]
    got = m(*[rows[:, k] for k in range(n)])
    got = got if isinstance(got, tuple) else (got,)
    for o, (oname, lo, hi) in enumerate(m.outputs):
        err = worst_error(np.asarray(got[o]), rows[:, n + o], lo, hi)
        assert err <= TOL, f"{engine} {name}.{oname}: worst error {err:.3e} of the range"


@pytest.mark.parametrize("file,name,table", list(fixtures()))
def test_scalars_agree_with_arrays(file, name, table):
    header, rows = read_table(table)
    m = faac.load(file).map(name)
    n = len(m.inputs)
    sample = rows[:: max(1, len(rows) // 200)]
    for r in sample:
        y = m(*[float(v) for v in r[:n]])
        y = y if isinstance(y, tuple) else (y,)
        for o in range(len(m.outputs)):
            want = r[n + o]
            assert (math.isnan(y[o]) and math.isnan(want)) or y[o] == want, (r, y)


def test_shape_broadcast_and_grid():
    mafm = faac.shipped().map("mafm")
    fe = np.linspace(-5.5, 5.5, 11)[:, None]
    dfe = np.linspace(-1000, 1000, 7)[None, :]
    z = mafm(fe, dfe)
    assert z.shape == (11, 7) and z.dtype == np.float64
    assert z[3, 2] == mafm(float(fe[3, 0]), float(dfe[0, 2]))
    assert mafm(np.float64(1.0), [2.0, 3.0]).shape == (2,)


def test_names_ranges_and_defuzz():
    p = faac.load(ROOT / "rules/faac.fz")
    assert p.maps == ["mafm", "dmrfm", "rqsfm"]
    assert "faac" in p.variants and "aac1" in p.variants
    m = p.map("mafm")
    assert m.inputs == [("fe", -5.5, 5.5), ("dfe", -1000.0, 1000.0)]
    assert m.outputs == [("d_lambda_m3", -0.5, 0.5)]
    exact = m(1.3, -250.0)
    sampled = p.map("mafm", defuzz="samples:101")(1.3, -250.0)
    fine = p.map("mafm", defuzz="midpoint:200000")(1.3, -250.0)
    assert sampled != exact and abs(fine - exact) < 1e-6 < abs(sampled - exact) + 1e-6
    for bad in ("samples:1", "midpoint:0", "exactly", "samples:x"):
        with pytest.raises(ValueError, match="defuzz"):
            p.map("mafm", defuzz=bad)
    with pytest.raises(KeyError, match="mafm, dmrfm, rqsfm"):
        p.map("nope")
    with pytest.raises(ValueError, match="takes 2 inputs"):
        m(1.0)


def test_explain_reports_memberships_and_rules():
    m = faac.load(ROOT / "tests/fixtures/import/tipper.fis").map()
    e = m.explain(3.0, 8.0)
    assert set(e) == {"inputs", "rules", "outputs", "text"}
    assert e["inputs"]["service"]["value"] == 3.0
    degrees = e["inputs"]["service"]["terms"]
    assert all(0.0 <= d <= 1.0 for d in degrees.values()) and max(degrees.values()) > 0
    assert len(e["rules"]) == 3 and all(len(r) == 3 for r in e["rules"])
    assert e["outputs"]["tip"]["value"] == m(3.0, 8.0)
    assert "rule" in e["text"] and "tip" in e["text"]
