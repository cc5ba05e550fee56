"""FAAC from Python: fuzzy systems evaluated and compiled, the FAAC controller, the plant, the
virtual robot and the study.

Every call goes to the Rust crates of the FAAC workspace (the extension module ``faac._faac``);
nothing is implemented twice. See docs/python.md.

    import faac
    p = faac.load("rules/faac.fz")
    p.maps                       # ['mafm', 'dmrfm', 'rqsfm']
    mafm = p.map("mafm")
    mafm(2.0, -30.0)             # scalars in, a float out
    mafm(fe_array, dfe_array)    # arrays in (broadcast), an array out, the GIL released
    fast = p.compile().map("mafm")   # the same map through the compiled engine
    r = faac.study("out-study", quick=True)   # the study, as `faac study --quick`
    r.claims                     # the paper's claims with their verdicts, one dict per setting
"""

from __future__ import annotations

from typing import Any, Dict, Iterable, Optional, Tuple

from ._faac import (
    Controller,
    FzError,
    Map,
    Program,
    Step,
    StudyResult,
    VirtualRobot,
    load,
    shipped,
    study,
)

__all__ = [
    "Controller",
    "FzError",
    "Map",
    "Program",
    "Step",
    "StudyResult",
    "VirtualRobot",
    "load",
    "shipped",
    "simulate",
    "study",
]


def simulate(
    program: Program,
    variant: str,
    steps: int,
    *,
    k_e: float = 1e4,
    gap: float = 1e-3,
    f_d: Iterable[Tuple[float, float]] = ((0.0, 20.0),),
    sensing: str = "filtered",
    seed: int = 0,
    frame: Optional[bool] = None,
) -> Any:
    """Runs ``variant`` of ``program`` on the simulated plant (``Program.simulate``) and returns
    its traces: a pandas DataFrame indexed by time when pandas is installed (or ``frame=True``),
    else (or with ``frame=False``) a dict of NumPy arrays, one value per step."""
    traces: Dict[str, Any] = program.simulate(
        variant, steps, k_e=k_e, gap=gap, f_d=list(f_d), sensing=sensing, seed=seed
    )
    if frame is False:
        return traces
    try:
        import pandas as pd
    except ImportError:
        if frame:
            raise
        return traces
    return pd.DataFrame(traces).set_index("t")
