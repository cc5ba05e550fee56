"""faac.study: the study run by the function `faac study` runs, its metrics returned, the
output rule kept, bad arguments refused before anything is written, the GIL released.

The run is the quickest the study offers (`--quick`, Case A only, no sensitivity part, one
thread): a few seconds in a release build.
"""

import csv
import json
import sys
import threading

import pytest

import faac
from conftest import ROOT

GUARD = 600.0  # seconds: only against a hang
VERDICTS = {"holds", "fails", "fails (does not track)", "inconclusive", "undecided"}


def quick(out, **kw):
    return faac.study(out, quick=True, cases=["A"], sensitivity="off", threads=1, **kw)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One quick study, run on a worker thread under the GIL check of test_gil.py: with a
    switch interval so large that the interpreter never takes the GIL from a running thread,
    the main thread can run while the worker is inside `study` only if `study` released it."""
    out = tmp_path_factory.mktemp("study") / "out"
    started = threading.Event()
    state = {}

    def worker():
        started.set()
        try:
            state["result"] = quick(out)
        except BaseException as e:  # reported by the tests below
            state["error"] = e
        state["done"] = True

    t = threading.Thread(target=worker)
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e6)
    try:
        t.start()
        assert started.wait(GUARD)
        in_flight = "done" not in state
    finally:
        sys.setswitchinterval(old)
    t.join(GUARD)
    assert not t.is_alive()
    if "error" in state:
        raise state["error"]
    return out, state["result"], in_flight


def test_the_study_releases_the_gil(run):
    _, _, in_flight = run
    assert in_flight, "the main thread never ran while the study was inside Rust: the GIL is held"


def test_the_result_is_what_the_run_wrote(run):
    out, r, _ = run
    assert str(r.out) == str(out)
    assert r.report_md.is_file() and r.report_html.is_file()
    assert r.files, "no files listed"
    for f in r.files:
        assert (out / f).is_file(), f
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["written_by"] == "faac study"
    assert sorted(f["path"] for f in manifest["files"]) == sorted(str(f) for f in r.files)
    assert r.timing["threads"] == 1
    assert r.timing == json.loads((out / "timing.json").read_text())
    assert r.figs == json.loads((out / "metrics.json").read_text())["rows"]
    assert r.polish == json.loads((out / "polishing.json").read_text())["rows"]
    assert r.sweep == json.loads((out / "sweep_summary.json").read_text())["rows"]


def test_the_claims_are_the_rows_of_claims_csv(run):
    out, r, _ = run
    with open(out / "claims.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(r.claims) == len(rows) > 0
    number = lambda s: None if s == "" else float(s)  # noqa: E731
    for c, row in zip(r.claims, rows):
        assert c["verdict"] in VERDICTS and c["verdict_holm"] in VERDICTS
        for k in ("claim", "setting", "verdict", "verdict_holm", "statement"):
            assert c[k] == row[k], (k, c[k], row[k])
        for k in ("paper", "ours", "ci_low", "ci_high", "margin", "delta"):
            assert c[k] == number(row[k]), (k, c[k], row[k])
        assert c["seeds"] == int(row["seeds"]) == len(c["per_seed"])
    decided = [c for c in r.claims if c["verdict"] != "undecided"]
    assert decided, "every claim undecided"


def test_a_previous_study_output_is_replaced(tmp_path):
    out = tmp_path / "again"
    first = quick(out)
    second = quick(out)
    assert sorted(map(str, first.files)) == sorted(map(str, second.files))
    assert json.loads((out / "manifest.json").read_text())["written_by"] == "faac study"


def test_a_folder_no_study_wrote_is_refused_and_kept(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    with pytest.raises(OSError, match="force"):
        quick(out)
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert (out / "notes.txt").read_text() == "keep me"


def test_a_link_as_output_is_refused(tmp_path):
    target = tmp_path / "target"
    target.mkdir()
    link = tmp_path / "link"
    link.symlink_to(target)
    with pytest.raises(OSError):
        quick(link)
    assert list(target.iterdir()) == []


@pytest.mark.parametrize(
    "kw, error, words",
    [
        ({"cases": ["D"]}, ValueError, "unknown sensing case `D`"),
        ({"cases": []}, ValueError, "no sensing case"),
        ({"engine": "fast"}, ValueError, "unknown engine `fast`"),
        ({"sensitivity": "some"}, ValueError, "unknown sensitivity `some`"),
        ({"threads": 0}, ValueError, "threads must be at least 1"),
        ({"controllers": ["nosuch"]}, ValueError, "nosuch"),
        ({"engine": "compiled", "rules": ROOT / "rules/faac.fz"}, ValueError, "reference evaluator"),
        ({"rules": ROOT / "no/such.fz"}, OSError, "cannot read"),
    ],
)
def test_bad_arguments_raise_and_write_nothing(tmp_path, kw, error, words):
    out = tmp_path / "never"
    args = {"quick": True, "cases": ["A"], "sensitivity": "off", **kw}
    with pytest.raises(error, match=words.replace("`", ".")):
        faac.study(out, **args)
    assert not out.exists()


def test_rules_that_do_not_compile_raise_fzerror(tmp_path):
    bad = ROOT / "tests/fixtures/err/bad_formula.fz"
    out = tmp_path / "never"
    with pytest.raises(faac.FzError) as e:
        faac.study(out, quick=True, rules=bad)
    assert e.value.line is not None and e.value.code
    assert "bad_formula.fz" in str(e.value)
    assert not out.exists()
