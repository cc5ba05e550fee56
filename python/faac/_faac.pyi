"""Type stubs of the extension module faac._faac (the Rust side of the package)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Vec3 = Union[Sequence[float], npt.NDArray[np.float64]]
Mat3 = Union[Sequence[Sequence[float]], npt.NDArray[np.float64]]

class FzError(Exception):
    """A file that does not compile or read. ``str(e)`` is the positioned diagnostic that
    ``faac`` prints; the attributes are the first error's."""

    line: Optional[int]
    """1-based line of the first error."""
    column: Optional[int]
    """1-based column (in characters) of the first error."""
    code: Optional[str]
    """The first error's stable kebab-case code (``unknown-term``, ``invalid-utf8``, ...)."""
    path: str
    """The file, as given."""
    diagnostics: List[Tuple[int, int, str, str]]
    """Every error as (line, column, code, message)."""

def load(path: Union[str, "os.PathLike[str]"], format: Optional[str] = None) -> Program:
    """Reads a ``.fz``, fuzzylite ``.fll`` or MATLAB ``.fis`` file (``format`` ``"fz"``,
    ``"fll"`` or ``"fis"``, else from the extension) on the reference evaluator. Raises
    ``FzError`` for a file that does not compile, ``OSError`` for one that cannot be read
    (or is larger than 64 MiB), ``ValueError`` for an unknown format."""

def shipped() -> Program:
    """The shipped rules (``rules/faac.fz`` as compiled into the library): maps on the
    generated code, controllers on the compiled maps."""

class Program:
    """The maps and variants of one file, evaluated by one engine."""

    @property
    def path(self) -> str: ...
    @property
    def engine(self) -> str:
        """``"reference"``, ``"compiled"`` or ``"shipped"``."""
    @property
    def maps(self) -> List[str]:
        """The maps' names, in declaration order."""
    @property
    def variants(self) -> List[str]:
        """The controller variants' names (none for FLL and FIS files)."""
    def map(self, name: Optional[str] = None, defuzz: Optional[str] = None) -> Map:
        """The map ``name`` (the only one if the file holds one). ``defuzz`` replaces each
        integral defuzzifier's sampling: ``"exact"``, ``"samples:N"`` or ``"midpoint:N"``."""
    def compile(self) -> Program:
        """The same program on the compiled engine (a cached, verified shared library per
        map, built once with rustc)."""
    def controller(
        self, variant: str, x_c0: Optional[Vec3] = None, r_ee: Optional[Mat3] = None
    ) -> Controller:
        """A controller of ``variant`` at rest at ``x_c0`` (default the origin) with tool
        rotation ``r_ee`` (3×3, columns the tool's axes; default the tool pointing down)."""
    def simulate(
        self,
        variant: str,
        steps: int,
        k_e: float = 1e4,
        gap: float = 1e-3,
        f_d: Sequence[Tuple[float, float]] = ...,
        sensing: str = "filtered",
        seed: int = 0,
    ) -> Dict[str, npt.NDArray[Any]]:
        """``variant`` on the simulated plant over a flat surface; traces per step."""

class Map:
    """A fuzzy map. Call it with one value or array per input."""

    @property
    def name(self) -> str: ...
    @property
    def engine(self) -> str: ...
    @property
    def inputs(self) -> List[Tuple[str, float, float]]:
        """(name, lo, hi) of each input, in argument order, SI units."""
    @property
    def outputs(self) -> List[Tuple[str, float, float]]:
        """(name, lo, hi) of each output, in result order."""
    @property
    def defuzzifiers(self) -> List[str]:
        """Each output's defuzzifier as ``.fz`` writes it."""
    def __call__(self, *x: Union[float, ArrayLike]) -> Any:
        """Python numbers in: a float (a tuple for several outputs). Arrays in: broadcast,
        float64, evaluated row by row in order with the GIL released; an array of the
        broadcast shape per output."""
    def explain(self, *x: float) -> Dict[str, Any]:
        """Memberships, rule degrees and fuzzy sets at one point (the reference evaluator):
        keys ``inputs``, ``rules``, ``outputs``, ``text``."""
    def to_fll(self) -> str:
        """The map as a fuzzylite FLL engine (what ``faac export --to fll`` writes)."""

class Step:
    """One step's command and state (SI units)."""

    @property
    def x_c(self) -> npt.NDArray[np.float64]:
        """The command position x_c (m), world frame."""
    lambda_m3: float
    lambda_d3: float
    lambda_k3: float
    r_md: float
    lambda_s: float
    tank: float
    eta_t: float
    eps: float
    std: float
    f_e: float
    dfe: float
    d_lambda_m3: float
    d_r_md: float
    d_lambda_s: float
    beta_r: float
    beta_f: float
    beta_m: float
    in_contact: bool
    valid: bool
    maps_ran: bool
    recovering: bool

class Controller:
    """A FAAC controller of one variant; step it once per ``sample_time``."""

    def step(self, f_ext: Vec3, x: Vec3, f_d: Vec3, x_r: Vec3, r_ee: Mat3) -> Step:
        """Measured force and position, desired force, reference position, tool rotation in;
        the command and state out."""
    def reset(self, x_c0: Optional[Vec3] = None, r_ee: Optional[Mat3] = None) -> None:
        """Back to rest, as newly created (at a new pose if given)."""
    @property
    def last(self) -> Step: ...
    @property
    def variant(self) -> str: ...
    @property
    def sample_time(self) -> float: ...
    @property
    def x_c(self) -> npt.NDArray[np.float64]: ...
    @property
    def lambda_m3(self) -> float: ...
    @property
    def r_md(self) -> float: ...
    @property
    def lambda_d3(self) -> float: ...
    @property
    def lambda_k3(self) -> float: ...
    @property
    def lambda_s(self) -> float: ...
    @property
    def tank(self) -> float: ...
    @property
    def gates(self) -> Tuple[float, float, float]:
        """(β'_r, β'_f, β_m) of the last step."""

class VirtualRobot:
    """The virtual UR robot on a loopback address, serving from construction until
    ``close()`` or the end of a ``with`` block."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 30004,
        script_port: int = 30002,
        dashboard_port: int = 29999,
        model: str = "ur10e",
        surface_z: float = 0.195,
        stiffness: float = 1e4,
        lockstep: bool = False,
    ) -> None: ...
    @property
    def rtde_addr(self) -> Tuple[str, int]: ...
    @property
    def script_addr(self) -> Tuple[str, int]: ...
    @property
    def dashboard_addr(self) -> Tuple[str, int]: ...
    @property
    def pose(self) -> List[float]:
        """TCP pose (x, y, z, rx, ry, rz), m and rad."""
    @property
    def time(self) -> float: ...
    def close(self) -> None: ...
    def __enter__(self) -> "VirtualRobot": ...
    def __exit__(self, *args: Any) -> bool: ...


class StudyResult:
    """What ``study`` produced (the values ``faac study`` writes into the folder)."""

    out: "os.PathLike[str]"
    """The output folder, as given."""
    report_md: "os.PathLike[str]"
    """``report.md``."""
    report_html: "os.PathLike[str]"
    """``report.html``."""
    files: List["os.PathLike[str]"]
    """Every file written, relative to ``out`` (besides ``manifest.json``)."""
    timing: Dict[str, float]
    """Wall time of each stage (s) and ``threads`` (``timing.json``)."""
    claims: List[Dict[str, Any]]
    """The paper's claims, one dict per claim and fairness setting (the columns of
    ``claims.csv``, typed): ``claim``, ``setting``, ``statement``, ``paper``, ``ours``,
    ``ci_low``, ``ci_high``, ``seeds``, ``margin``, ``margin_low``, ``margin_high``, ``delta``,
    ``unit``, ``verdict`` (``holds``, ``fails``, ``fails (does not track)``, ``inconclusive``,
    ``undecided``), ``holm_level``, ``holm_low``, ``holm_high``, ``verdict_holm``, ``rival``,
    ``untracked``, ``detail``, ``per_seed`` (a list of (seed, value))."""
    figs: List[Dict[str, Any]]
    """Figs. 4–6: one dict per run (the rows of ``metrics.json``)."""
    polish: List[Dict[str, Any]]
    """The polishing pass of Table 9: one dict per controller and seed (``polishing.json``)."""
    sweep: List[Dict[str, Any]]
    """The ablation sweep's summary (``sweep_summary.json``)."""

def study(
    out: Union[str, "os.PathLike[str]"],
    *,
    quick: bool = False,
    cases: Optional[Sequence[str]] = None,
    controllers: Optional[Sequence[str]] = None,
    rules: Optional[Union[str, "os.PathLike[str]"]] = None,
    engine: Optional[str] = None,
    sensitivity: str = "default",
    threads: Optional[int] = None,
    force: bool = False,
    progress: bool = False,
) -> StudyResult:
    """Runs the comparative study into ``out`` with the function ``faac study --out OUT`` runs,
    the GIL released. ``out`` must be absent, empty or a previous study output (replaced;
    ``force`` for any other folder; never through a link). ``quick``: ``--quick``; ``cases``:
    sensing cases (``["A", "B", "C"]`` or ``["A,C"]``); ``controllers``: the variants of
    Figs. 4–6 (default aac1, faac_m, faac); ``rules``: a ``.fz`` file for the reference
    evaluator; ``engine``: ``"compiled"`` (default without ``rules``) or ``"reference"``;
    ``sensitivity``: ``"default"`` (the main job's part), ``"full"`` (``--sensitivity``) or
    ``"off"``; ``threads``: worker threads (default rayon's: ``RAYON_NUM_THREADS`` or one per
    core); ``progress``: progress lines on stderr. Raises ``FzError`` for rules that do not
    compile, ``ValueError`` for a bad argument or an unknown controller, ``OSError`` for a
    refused output folder or a failed write."""
