"""The controller from Python is the Rust controller: stepping it over the inputs the Rust
simulation fed it (runtime/capi/tests/fixtures/sim_steps.txt, recorded from faac_control::sim
by runtime/capi/tests/it/fixture.rs, which fails when the fixture is stale) gives the recorded
outputs bit for bit."""

import struct

import numpy as np
import pytest

import faac
from conftest import ROOT

FIXTURE = ROOT / "runtime/capi/tests/fixtures/sim_steps.txt"
# FaacState's 20 doubles, in field order, as Step attributes (x_c is three).
FIELDS = ["lambda_m3", "r_md", "lambda_d3", "lambda_k3", "lambda_s", "tank", "eta_t", "beta_r",
          "beta_f", "beta_m", "eps", "std", "f_e", "dfe", "d_lambda_m3", "d_r_md", "d_lambda_s"]


def f64(h: str) -> float:
    return struct.unpack("<d", struct.pack("<Q", int(h, 16)))[0]


def runs():
    runs, cur = [], None
    for line in FIXTURE.read_text().splitlines():
        if line.startswith("run "):
            _, name, variant, steps = line.split()
            cur = {"name": name, "variant": variant, "steps": []}
            runs.append(cur)
        elif line.startswith("start "):
            v = [f64(h) for h in line.split()[1:]]
            cur["x_c0"], cur["r_ee"] = np.array(v[:3]), np.array(v[3:]).reshape(3, 3, order="F")
        elif line.startswith("s "):
            inp, out, flags = line[2:].split("|")
            cur["steps"].append(([f64(h) for h in inp.split()], [int(h, 16) for h in out.split()], int(flags)))
    return runs


def bits(x: float) -> int:
    return struct.unpack("<Q", struct.pack("<d", x))[0]


@pytest.mark.parametrize("run", runs(), ids=lambda r: r["name"])
def test_steps_are_bit_identical_to_the_rust_sim(run):
    c = faac.shipped().controller(run["variant"], x_c0=run["x_c0"], r_ee=run["r_ee"])
    assert run["steps"], "empty fixture"
    for k, (inp, want, flags) in enumerate(run["steps"]):
        f_ext, x, f_d, x_r = (np.array(inp[i : i + 3]) for i in (0, 3, 6, 9))
        r_ee = np.array(inp[12:21]).reshape(3, 3, order="F")
        s = c.step(f_ext, x, f_d, x_r, r_ee)
        got = list(s.x_c) + [getattr(s, f) for f in FIELDS]
        assert [bits(v) for v in got] == want, f"step {k}"
        got_flags = s.valid | s.in_contact << 1 | s.maps_ran << 2 | s.recovering << 3
        assert got_flags == flags, f"step {k}"
    assert c.lambda_m3 == s.lambda_m3 and c.tank == s.tank and c.gates == (s.beta_r, s.beta_f, s.beta_m)


def test_reset_replays_the_same_steps():
    run = runs()[0]
    c = faac.shipped().controller(run["variant"], x_c0=run["x_c0"], r_ee=run["r_ee"])
    first = []
    for inp, _, _ in run["steps"][:50]:
        args = [inp[i : i + 3] for i in (0, 3, 6, 9)] + [np.array(inp[12:21]).reshape(3, 3, order="F")]
        first.append(c.step(*args).x_c.tolist())
    c.reset()
    again = []
    for inp, _, _ in run["steps"][:50]:
        args = [inp[i : i + 3] for i in (0, 3, 6, 9)] + [np.array(inp[12:21]).reshape(3, 3, order="F")]
        again.append(c.step(*args).x_c.tolist())
    assert first == again


def test_reference_and_compiled_engines_drive_the_controller():
    """The same rules on the reference evaluator and on the compiled engine: the controllers
    agree with the shipped one to 1e-9 relative on the fixture's first run."""
    run = runs()[0]
    rules = faac.load(ROOT / "rules/faac.fz")
    ctrls = [p.controller(run["variant"], x_c0=run["x_c0"], r_ee=run["r_ee"])
             for p in (faac.shipped(), rules, rules.compile())]
    for inp, _, _ in run["steps"][:200]:
        args = [np.array(inp[i : i + 3]) for i in (0, 3, 6, 9)] + [np.array(inp[12:21]).reshape(3, 3, order="F")]
        a, b, cc = (c.step(*args) for c in ctrls)
        for s in (b, cc):
            assert np.allclose(s.x_c, a.x_c, rtol=1e-9, atol=1e-15)
            assert s.lambda_m3 == pytest.approx(a.lambda_m3, rel=1e-9)


def test_bad_step_arguments():
    c = faac.shipped().controller("faac")
    z = [0.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="f_ext"):
        c.step([1.0, 2.0], z, z, z, np.eye(3))
    with pytest.raises(ValueError, match="r_ee"):
        c.step(z, z, z, z, np.eye(2))
    s = c.step([float("nan"), 0, 0], z, z, z, np.eye(3))
    assert not s.valid


def test_simulate_returns_traces():
    tr = faac.simulate(faac.shipped(), "faac", 300, seed=3, frame=False)
    assert len(tr["t"]) == 300 and tr["finite"].all()
    assert tr["f_true"].max() > 1.0 and tr["lambda_m3"].shape == (300,)
    again = faac.shipped().simulate("faac", 300, seed=3)
    assert all(np.array_equal(tr[k], again[k]) for k in tr)
    with pytest.raises(ValueError, match="sensing"):
        faac.shipped().simulate("faac", 10, sensing="loud")
