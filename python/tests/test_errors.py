"""A file that does not compile raises faac.FzError whose message is the diagnostic the Rust
side renders (the snapshots of tests/tests/it/snapshots, written by the Rust diagnostics test),
with the first error's line, column and code as attributes."""

import pathlib
import re

import pytest

import faac
from conftest import ROOT

SNAPSHOTS = ROOT / "tests/tests/it/snapshots"
PREFIX = "it__diagnostics__bad_inputs_are_rejected_with_the_expected_code@"


def cases():
    for snap in sorted(SNAPSHOTS.glob(PREFIX + "*.snap")):
        name = snap.name[len(PREFIX) : -len(".snap")]
        if (ROOT / "tests/fixtures/err" / name).exists():
            yield pytest.param(name, snap, id=name)


def body(snap: pathlib.Path) -> str:
    text = snap.read_text()
    return text.split("\n---\n", 1)[1]


@pytest.mark.parametrize("name,snap", list(cases()))
def test_fixture_raises_the_rendered_diagnostic(name, snap, monkeypatch):
    monkeypatch.chdir(ROOT)
    rel = f"tests/fixtures/err/{name}"
    expected_code = re.search(r"// expect: (\S+)", (ROOT / rel).read_bytes().decode("utf-8", "replace"))
    with pytest.raises(faac.FzError) as info:
        faac.load(rel)
    e = info.value
    rendered = body(snap)
    first = re.search(r"^error\[([^\]]+)\]:.*\n\s*--> (.*):(\d+):(\d+)$", rendered, re.M)
    assert first, rendered
    assert e.code == first.group(1)
    if expected_code:
        assert e.code == expected_code.group(1)
    assert (e.line, e.column) == (int(first.group(3)), int(first.group(4)))
    assert e.path == rel
    assert e.diagnostics[0][:3] == (e.line, e.column, e.code)
    if "warning[" not in rendered:
        # The message is the Rust rendering exactly (errors_report adds only a warning count).
        assert str(e).startswith(rendered.rstrip("\n")), str(e)


def test_fll_and_fis_errors_are_positioned(tmp_path):
    bad = tmp_path / "bad.fis"
    bad.write_text("[System]\nName='x'\nType='mamdani'\nNumInputs=oops\n")
    with pytest.raises(faac.FzError) as info:
        faac.load(bad)
    e = info.value
    assert e.line == 4 and e.column >= 1 and e.code
    assert f"{bad}:4:" in str(e)
    fll = tmp_path / "bad.fll"
    fll.write_text("Engine: e\nInputVariable: a\n  range: 1 x\n")
    with pytest.raises(faac.FzError) as info:
        faac.load(fll)
    assert info.value.line == 3 and f"{fll}:3:" in str(info.value)


def test_other_bad_arguments(tmp_path):
    with pytest.raises(OSError, match="cannot read"):
        faac.load(tmp_path / "missing.fz")
    (tmp_path / "x.txt").write_text("")
    with pytest.raises(ValueError, match="extension"):
        faac.load(tmp_path / "x.txt")
    with pytest.raises(ValueError, match="format"):
        faac.load(tmp_path / "x.txt", format="yaml")
    with pytest.raises(ValueError, match="no controller variants"):
        faac.load(ROOT / "tests/fixtures/import/tipper.fis").controller("faac")
    with pytest.raises(ValueError, match="no controller variant `nope`"):
        faac.shipped().controller("nope")
