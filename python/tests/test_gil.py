"""An array evaluation releases the GIL while it runs in Rust, shown without timing.

The design. `sys.setswitchinterval` is set so large that the interpreter never takes the GIL
from a running thread: a thread gives it up only when it blocks (waiting on a lock or an
event) or when an extension releases it. Thread A sets `started`, evaluates a large array, then
sets `a_done = True`: all without blocking in Python. The main thread waits on `started` (which
releases the GIL) and, once it holds the GIL again, records whether `a_done` is still False.

- If the evaluation held the GIL, A would keep it from `started.set()` through `a_done = True`
  (no switch is forced, nothing in between blocks), so the main thread could only run after
  `a_done` is True: the test fails, every time.
- If it releases the GIL (`py.allow_threads`), the main thread takes it while A is inside Rust
  and sees `a_done` False: the test passes. The evaluation lasts far longer than a thread needs
  to wake (hundreds of thousands of rows on the reference evaluator); should the main thread
  still lose that race on a loaded machine, the attempt is repeated with twice the rows.

It cannot hang: A always ends (a finite evaluation), and every wait has a timeout that is only
a guard against a hung extension, never what decides the result.
"""

import sys
import threading

import numpy as np

import faac
from conftest import ROOT

GUARD = 300.0  # seconds: only against a hang


def attempt(m, rows: int) -> bool:
    """True if the main thread ran while `m(x, y)` over `rows` points was in flight."""
    started = threading.Event()
    state = {"a_done": False}
    x = np.linspace(-6.0, 6.0, rows)
    y = np.linspace(-1200.0, 1200.0, rows)

    def a():
        started.set()
        m(x, y)
        state["a_done"] = True

    t = threading.Thread(target=a)
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e6)
    try:
        t.start()
        assert started.wait(GUARD)
        seen_in_flight = not state["a_done"]
    finally:
        sys.setswitchinterval(old)
    t.join(GUARD)
    assert not t.is_alive()
    return seen_in_flight


def test_array_evaluation_releases_the_gil():
    m = faac.load(ROOT / "rules/faac.fz").map("mafm")
    rows = 200_000
    for _ in range(4):
        if attempt(m, rows):
            return
        rows *= 2
    raise AssertionError("the main thread never ran while an evaluation was inside Rust: the GIL is held")


def test_the_check_fails_for_a_call_that_holds_the_gil():
    """The control: the same check on a call that holds the GIL throughout (a pure-Python loop,
    which under the huge switch interval never yields) says it never saw the call in flight."""

    def holds_the_gil(x, y):
        total = 0
        for i in range(2_000_000):
            total += i
        return total

    assert not attempt(holds_the_gil, 10)
