"""Robustness to plant-parameter error: the plant is drawn around nominal, the controllers keep the nominal values.

Draws (:func:`draw_plants`): each of ``H, D, X'_d, X_d, T'_0, X_L, V_inf`` is
multiplied by an independent factor uniform in ``[1 - spread, 1 + spread]``
(default spread 0.3, a seeded :class:`numpy.random.Generator`, ``default_rng(seed)``);
a draw with ``X_d <= X'_d`` is rejected and drawn again (so the accepted draws
are uniform on the box restricted to ``X_d > X'_d``).  The other parameters
(``f, T_r, X_T, delta_e, P_m, B_L0, B_C``) stay nominal.

Initial state: the pre-fault steady state a real system would sit at -- the
closed-loop equilibrium of the drawn plant under the controller designed at the
nominal parameters (:meth:`ClosedLoop.find_equilibrium`, root finding from the
plant's own equilibrium).  The open loop holds the *nominal* ``(u_f0, u_r0)`` (the
exciter set point is the nominal one), so its equilibrium also moves.  A draw with
no such equilibrium in ``0 < delta < pi`` counts as unstable ("no equilibrium").

Verdict per draw and case (paper Case 1 and Case 2, 10 s): stable when the run
reaches ``t_end`` with no stop (synchronism, singular set, resonance, failure; see
:mod:`smib_analysis.closedloop`) and ends within :data:`~.cct.BAND` of the initial
equilibrium (both cases end on the pre-fault network and ``P_m``).  Metrics on the
0.01 s grid: largest ``|delta - delta_0|`` (rad), largest ``|omega - omega_s|`` (rad/s),
the 2 % settling time of ``delta`` (s, :func:`smib_analysis.metrics.settling_time`).

All draws of one controller and case run as lanes of one vectorised integration
(:func:`smib_analysis.engines.integrate` with ``engine="batch"``), split over the worker processes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import bounds
from ..closedloop import ClosedLoop
from ..engines import integrate
from ..errors import SmibInputError, check_real
from ..parameters import PlantParameters
from ..scenarios import get_case
from .cct import BAND
from ..executor import DEFAULT_WORKERS, parallel_map
from .common import loops_for, warm, write_table

__all__ = ["draw_plants", "robustness_study", "RobustnessResult", "plot_robustness", "DRAWN", "CASES",
           "DEFAULT_SPREAD"]

#: the parameters drawn (PlantParameters field names)
DRAWN = ("H", "D", "X_d_prime", "X_d", "T_d0", "X_L", "V_inf")
#: paper cases simulated
CASES = ("1", "2")
DEFAULT_SPREAD = 0.3
_METRICS = ("delta_dev_max", "omega_dev_max", "settling_time_delta")


def draw_plants(n: int, seed: int = 0, spread: float = DEFAULT_SPREAD, nominal=None) -> list[PlantParameters]:
    """``n`` plants with :data:`DRAWN` uniform in ``[1 - spread, 1 + spread]`` x nominal (see the module docstring)."""
    check_real("n", n, lo=0.0)
    n = bounds.check_count("n", n, "MAX_DRAWS")
    spread = check_real("spread", spread, lo=0.0, hi=1.0, lo_open=False, hi_open=True)
    nom = PlantParameters() if nominal is None else nominal
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SmibInputError("seed", seed, "a non-negative integer")
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        f = rng.uniform(1.0 - spread, 1.0 + spread, size=len(DRAWN))
        vals = {k: getattr(nom, k) * fk for k, fk in zip(DRAWN, f)}
        if vals["X_d"] > vals["X_d_prime"]:
            out.append(nom.replace(**vals))
    return out


@dataclass
class RobustnessResult:
    """Per controller and case: verdicts and metrics of every draw.

    Attributes
    ----------
    controllers : list of str
    cases : list of str
    factors : ndarray (n, 7)
        The drawn multipliers of :data:`DRAWN`.
    stable : dict (controller, case) -> ndarray of bool (n,)
    status : dict (controller, case) -> list of str
    metrics : dict (controller, case) -> dict name -> ndarray (n,)
        ``delta_dev_max`` (rad), ``omega_dev_max`` (rad/s), ``settling_time_delta`` (s); nan when not stable.
    meta : dict
        seed, spread, n, wall time (s), scenarios per second.
    """

    controllers: list
    cases: list
    factors: np.ndarray
    stable: dict
    status: dict
    metrics: dict
    meta: dict = field(default_factory=dict)

    def fraction_stable(self) -> dict:
        """``{controller: {case: fraction of draws stable}}``."""
        return {c: {k: float(np.mean(self.stable[(c, k)])) for k in self.cases} for c in self.controllers}

    def rows(self) -> list[dict]:
        """One row per (controller, case, draw)."""
        out = []
        for c in self.controllers:
            for k in self.cases:
                for i in range(self.factors.shape[0]):
                    r = {"controller": c, "case": k, "draw": i, "stable": bool(self.stable[(c, k)][i]),
                         "status": self.status[(c, k)][i]}
                    r.update({f"factor_{d}": float(self.factors[i, j]) for j, d in enumerate(DRAWN)})
                    r.update({m: float(self.metrics[(c, k)][m][i]) for m in _METRICS})
                    out.append(r)
        return out

    def to_csv(self, path=None) -> str:
        """CSV of :meth:`rows` (angles rad, speeds rad/s, times s); atomic write to ``path``."""
        return write_table(self.rows(), path, "csv")

    def to_json(self, path=None) -> str:
        """JSON ``{"meta" (with the stable fractions), "rows"}``; atomic write to ``path``."""
        return write_table(self.rows(), path, "json", dict(self.meta, fraction_stable=self.fraction_stable()))

    def to_pandas(self):
        """:meth:`rows` as a :class:`pandas.DataFrame` (the optional extra ``smib-analysis[pandas]``); ``attrs``: meta."""
        from ..optional import require
        df = require("pandas", "RobustnessResult.to_pandas()").DataFrame(self.rows())
        df.attrs = dict(self.meta)
        return df

    def plot(self, fig=None):
        """The study's figure (:func:`plot_robustness`); a :class:`matplotlib.figure.Figure`."""
        return plot_robustness(self, fig)


@dataclass(frozen=True)
class _Chunk:
    """One task: the draws ``index`` of one controller and case (parameters only, no compiled code)."""

    controller: str
    case: str
    nominal: PlantParameters
    plants: tuple
    index: tuple
    measurement: str = "measured"

    @property
    def size(self) -> int:
        """Scenarios in the task (for the progress count)."""
        return len(self.index)


def _job(chunk: _Chunk):
    """Worker: equilibria and one batched integration of the chunk's draws."""
    from ..metrics import settling_time
    loop = ClosedLoop(chunk.controller, chunk.measurement, chunk.nominal)
    n = len(chunk.index)
    stable = np.zeros(n, bool)
    status = ["no equilibrium"] * n
    mets = {m: np.full(n, np.nan) for m in _METRICS}
    lanes, y0 = [], []
    for j, i in enumerate(chunk.index):
        e = loop.with_plant(chunk.plants[i]).find_equilibrium()
        if e is not None:
            lanes.append(j)
            y0.append(e)
    if lanes:
        plants = [chunk.plants[chunk.index[j]] for j in lanes]
        res = integrate(loop, get_case(chunk.case), engine="batch", plants=plants, y0=np.array(y0), dt_out=0.01,
                        outputs=False)
        band = np.asarray(BAND)
        for q, j in enumerate(lanes):
            ln = res.lane(q)
            st = ln.status
            dev = ln.final - (y0[q] + [0.0, plants[q].omega_s, 0.0, 0.0])
            good = st == "ok" and bool(np.all(np.abs(dev) <= band))
            status[j] = st if st != "ok" or good else "not settled"
            stable[j] = good
            if good:
                mets["delta_dev_max"][j] = float(np.max(np.abs(ln.delta - y0[q][0])))
                mets["omega_dev_max"][j] = float(np.max(np.abs(ln.speed_deviation)))
                mets["settling_time_delta"][j] = settling_time(ln.t, ln.delta, 0.02, t0=0.5)
    return chunk, stable, status, mets


def robustness_study(controllers=None, *, n=100, seed=0, spread=DEFAULT_SPREAD, cases=CASES, nominal=None,
                     workers=DEFAULT_WORKERS, quiet=True) -> RobustnessResult:
    """Fraction of drawn plants each controller keeps stable in each case, and the metrics' distribution.

    Parameters
    ----------
    controllers : list of str, optional
        Default: the open loop and every registered controller.
    n, seed, spread : int, int, float
        Draws (at most :data:`~smib_analysis.bounds.MAX_DRAWS`), generator seed, relative
        half-width of the uniform factors.
    cases : sequence of str
        Paper cases ("1", "2").
    workers : int
        Processes; each (controller, case) is split into ``workers`` chunks of lanes.
    """
    from ..controllers import available_controllers
    from ..progress import Progress
    names = ["open_loop", *available_controllers()] if controllers is None else list(controllers)
    for c in cases:
        if str(c) not in CASES:
            raise SmibInputError("case", c, "one of " + ", ".join(CASES))
    nom = PlantParameters() if nominal is None else nominal
    plants = draw_plants(n, seed, spread, nom)
    factors = np.array([[getattr(p, d) / getattr(nom, d) for d in DRAWN] for p in plants]).reshape(len(plants), -1)
    chunks = max(1, int(workers))
    jobs = [_Chunk(c, str(k), nom, tuple(plants), tuple(range(n))[i::chunks]) for c in names for k in cases
            for i in range(chunks) if tuple(range(n))[i::chunks]]
    t = time.perf_counter()
    warm(loops_for(names, params=nom).values())
    with Progress(n * len(names) * len(cases), "robustness", quiet) as prog:
        parts = parallel_map(_job, jobs, workers=workers, progress=prog)
    wall = time.perf_counter() - t
    stable = {(c, str(k)): np.zeros(n, bool) for c in names for k in cases}
    status = {(c, str(k)): [""] * n for c in names for k in cases}
    mets = {(c, str(k)): {m: np.full(n, np.nan) for m in _METRICS} for c in names for k in cases}
    for chunk, st, sts, ms in parts:
        key = (chunk.controller, chunk.case)
        for j, i in enumerate(chunk.index):
            stable[key][i] = st[j]
            status[key][i] = sts[j]
            for m in _METRICS:
                mets[key][m][i] = ms[m][j]
    nsc = n * len(names) * len(cases)
    meta = {"seed": seed, "spread": spread, "n": n, "drawn": DRAWN, "distribution": "uniform factors",
            "wall_time_s": wall, "scenarios": nsc, "scenarios_per_s": nsc / wall if wall > 0 else math.inf}
    return RobustnessResult(names, [str(k) for k in cases], factors, stable, status, mets, meta)


def plot_robustness(result: RobustnessResult, fig=None):
    """Stable fraction per controller and case (bars) and the distribution of the peak ``|delta - delta_0|`` (rad)."""
    from matplotlib.figure import Figure

    from ..plotting import controller_label
    fig = Figure(figsize=(9, 4)) if fig is None else fig
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    fr = result.fraction_stable()
    w = 0.8 / max(1, len(result.cases))
    for j, k in enumerate(result.cases):
        ax1.bar(np.arange(len(result.controllers)) + j * w, [fr[c][k] for c in result.controllers], w,
                label=f"Case {k}")
    names = [controller_label(c) for c in result.controllers]
    ax1.set_xticks(np.arange(len(result.controllers)) + 0.4 - w / 2, names, rotation=60, fontsize=7)
    ax1.set_ylabel("fraction of draws stable (-)")
    ax1.set_ylim(0, 1.05)
    ax1.legend(fontsize=7)
    data = [result.metrics[(c, result.cases[0])]["delta_dev_max"] for c in result.controllers]
    data = [d[np.isfinite(d)] for d in data]
    ax2.boxplot([d if d.size else [np.nan] for d in data])
    ax2.set_xticks(range(1, len(result.controllers) + 1), names, rotation=60, fontsize=7)
    ax2.set_ylabel(f"peak |δ − δ0| in Case {result.cases[0]} (rad)")
    fig.suptitle(f"robustness: {result.meta.get('n')} plants, ±{100 * result.meta.get('spread', 0):.0f} %")
    fig.tight_layout()
    return fig
