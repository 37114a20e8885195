"""Robustness to plant-parameter error: the plant is drawn around nominal, the controllers keep the nominal values.

Draws (:func:`draw_factors`, :func:`draw_plants`): each of ``H, D, X'_d, X_d, T'_0, X_L,
V_inf`` is multiplied by an independent factor uniform in ``[1 - spread, 1 + spread]``
(default spread 0.3); a draw with ``X_d <= X'_d`` is rejected and drawn again (so the
accepted draws are uniform on the box restricted to ``X_d > X'_d``).  The other
parameters (``f, T_r, X_T, delta_e, P_m, B_L0, B_C``) stay nominal.  Draw ``i`` has its own
generator, seeded by the ``i``-th child of ``numpy.random.SeedSequence(seed)`` (the
children ``SeedSequence(seed).spawn(n)`` gives), so a draw does not depend on how the
draws are split into tasks, on the number of workers or on the executor: a study gives
the same bytes on 1 worker, 2 local processes or a Dask cluster of any size.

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

Tasks: the draws of one controller and case in chunks of :data:`CHUNK` draws (fixed, so
the split never depends on the workers), each one vectorised integration
(:func:`smib_analysis.engines.integrate` with ``engine="batch"``) on the chosen executor
(:mod:`smib_analysis.studies.runner`); held in memory, or streamed to a study folder
(``out=``) with one CSV part per task.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..choices import DEFAULT_MEASUREMENT
from .. import bounds
from ..errors import SmibInputError, check_real
from ..executor import DEFAULT_WORKERS, resolve_executor
from ..export import Exported
from ..parameters import PlantParameters
from .common import loops_for
from .robustness_tasks import (COLUMNS, DEFAULT_SPREAD, DRAWN, METRICS, PARSERS, SEEDING, Chunk, assemble_rows,
                               chunk_records, draw_factors, payload_records, run_chunk, summarize_cells)
from .runner import Plan, check_chunk, run_plan

__all__ = ["draw_factors", "draw_plants", "robustness_study", "RobustnessResult", "plot_robustness", "DRAWN",
           "CASES", "DEFAULT_SPREAD", "CHUNK", "load_robustness"]

#: paper cases simulated
CASES = ("1", "2")
#: draws per task (fixed: the split must not depend on the number of workers)
CHUNK = 250


def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise SmibInputError("seed", seed, "a non-negative integer")
    return int(seed)


def draw_plants(n: int, seed: int = 0, spread: float = DEFAULT_SPREAD, nominal=None) -> list[PlantParameters]:
    """``n`` plants with :data:`DRAWN` uniform in ``[1 - spread, 1 + spread]`` x nominal (see the module docstring)."""
    check_real("n", n, lo=0.0)
    n = bounds.check_count("n", n, "MAX_DRAWS")
    spread = check_real("spread", spread, lo=0.0, hi=1.0, lo_open=False, hi_open=True)
    nom = PlantParameters() if nominal is None else nominal
    f = draw_factors(0, n, _check_seed(seed), spread, nom)
    return [nom.replace(**{k: getattr(nom, k) * fk for k, fk in zip(DRAWN, row)}) for row in f]


@dataclass
class RobustnessResult(Exported):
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
        The study's parameters: seed, spread, n, drawn, distribution, seeding, chunk size,
        scenarios (the same on every executor).
    timing : dict
        How it ran: wall time (s), scenarios per second, tasks, executor and workers.
    """

    controllers: list
    cases: list
    factors: np.ndarray
    stable: dict
    status: dict
    metrics: dict
    meta: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)

    def fraction_stable(self) -> dict:
        """``{controller: {case: fraction of draws stable}}``."""
        return {c: {k: float(np.mean(self.stable[(c, k)])) for k in self.cases} for c in self.controllers}

    def summary(self) -> dict:
        """``{"fraction_stable", "status_counts", "meta"}``: what a streamed run computes from its parts."""
        counts = {c: {k: _counts(self.status[(c, k)]) for k in self.cases} for c in self.controllers}
        return {"fraction_stable": self.fraction_stable(), "status_counts": counts, "meta": self.meta}

    def records(self) -> list[list]:
        """One list per (controller, case, draw), in the columns' order (``COLUMNS``)."""
        out = []
        for c in self.controllers:
            for k in self.cases:
                payload = {"factors": self.factors, "stable": self.stable[(c, k)], "status": self.status[(c, k)],
                           "metrics": self.metrics[(c, k)]}
                out.extend(payload_records(c, k, 0, payload))
        return out

    def rows(self) -> list[dict]:
        """One row (dict) per (controller, case, draw)."""
        return [dict(zip(COLUMNS, r)) for r in self.records()]

    def csv_columns(self) -> list:
        """The CSV columns (``COLUMNS``; angles rad, speeds rad/s, times s); protocol: :class:`smib_analysis.export.Exported`."""
        return list(COLUMNS)

    def json_meta(self) -> dict:
        """The JSON ``"meta"``: the study's metadata and the stable fractions."""
        return dict(self.meta, fraction_stable=self.fraction_stable())

    def plot(self, fig=None):
        """The study's figure (:func:`plot_robustness`); a :class:`matplotlib.figure.Figure`."""
        return plot_robustness(self, fig)


def _counts(statuses) -> dict:
    out = {}
    for s in statuses:
        out[s] = out.get(s, 0) + 1
    return dict(sorted(out.items()))


def _plan(names, cases, n, seed, spread, nom, measurement, chunk) -> Plan:
    tasks = [Chunk(c, k, nom, seed, spread, s, min(n, s + chunk), measurement)
             for c in names for k in cases for s in range(0, n, chunk)]
    meta = {"seed": seed, "spread": spread, "n": n, "drawn": DRAWN, "distribution": "uniform factors",
            "seeding": SEEDING, "chunk_size": chunk, "measurement": measurement,
            "scenarios": n * len(names) * len(cases)}
    params = dict(meta, controllers=list(names), cases=list(cases), nominal=nom.as_dict())
    return Plan("robustness", params, tasks, run_chunk, chunk_records, COLUMNS, PARSERS,
                lambda cells: dict(summarize_cells(cells, names, cases, n), meta=meta),
                describe=Chunk.describe, loops=list(loops_for(names, measurement, nom).values()),
                scenarios=meta["scenarios"])


def robustness_study(controllers=None, *, n=100, seed=0, spread=DEFAULT_SPREAD, cases=CASES, nominal=None,
                     measurement=DEFAULT_MEASUREMENT, workers=DEFAULT_WORKERS, executor=None, scheduler=None, out=None,
                     resume=False, chunk_size=None, quiet=True):
    """Fraction of drawn plants each controller keeps stable in each case, and the metrics' distribution.

    Parameters
    ----------
    controllers : list of str, optional
        Default: the open loop and every registered controller.
    n, seed, spread : int, int, float
        Draws (at most :data:`~smib_analysis.bounds.MAX_DRAWS` in memory,
        :data:`~smib_analysis.bounds.MAX_STREAMED_DRAWS` with ``out``), the study's seed,
        the relative half-width of the uniform factors.
    cases : sequence of str
        Paper cases ("1", "2").
    nominal : PlantParameters, optional
        Design parameters and centre of the draws (default: the paper's).
    workers : int
        Local processes, or the workers of the ``LocalCluster`` a Dask run starts.
    executor : {"processes", "serial", "dask"} or Executor, optional
        Where the tasks run (default the local pool; see :class:`smib_analysis.executor.Executor`).
    scheduler : str, optional
        Dask scheduler address (default ``$DASK_SCHEDULER_ADDRESS``, else a ``LocalCluster``).
    out : str or os.PathLike, optional
        Stream the rows to this study folder (:mod:`smib_analysis.studies.store`).
    resume : bool
        With ``out``: skip the tasks already on disk (same parameters required).
    chunk_size : int, optional
        Draws per task (default :data:`CHUNK`; a parameter of the study).

    Returns
    -------
    RobustnessResult or StreamedStudy
        In memory; or, with ``out``, the summary computed from the parts
        (:func:`load_robustness` reads a streamed study back into a :class:`RobustnessResult`).
    """
    from ..controllers import available_controllers
    names = ["open_loop", *available_controllers()] if controllers is None else list(controllers)
    cases = [str(c) for c in cases]
    for c in cases:
        if c not in CASES:
            raise SmibInputError("case", c, "one of " + ", ".join(CASES))
    check_real("n", n, lo=0.0)
    n = bounds.check_study_size("n", n, "MAX_DRAWS", "MAX_STREAMED_DRAWS", out is not None)
    spread = check_real("spread", spread, lo=0.0, hi=1.0, lo_open=False, hi_open=True)
    seed = _check_seed(seed)
    chunk = check_chunk(chunk_size, CHUNK)
    bounds.check_count("tasks", len(names) * len(cases) * math.ceil(n / chunk), "MAX_TASKS")
    nom = PlantParameters() if nominal is None else nominal
    ex = resolve_executor(executor, workers, scheduler)
    plan = _plan(names, cases, n, seed, spread, nom, measurement, chunk)
    if out is not None:
        return run_plan(plan, ex, out=out, resume=resume, quiet=quiet)
    parts, timing = run_plan(plan, ex, resume=resume, quiet=quiet)
    return _assemble(plan, names, cases, n, parts, timing)


def _assemble(plan, names, cases, n, parts, timing) -> RobustnessResult:
    factors = np.full((n, len(DRAWN)), np.nan)
    stable = {(c, k): np.zeros(n, bool) for c in names for k in cases}
    status = {(c, k): [""] * n for c in names for k in cases}
    mets = {(c, k): {m: np.full(n, np.nan) for m in METRICS} for c in names for k in cases}
    for task, p in zip(plan.tasks, parts):
        key, sl = (task.controller, task.case), slice(task.start, task.stop)
        factors[sl] = p["factors"]
        stable[key][sl] = p["stable"]
        status[key][sl] = p["status"]
        for m in METRICS:
            mets[key][m][sl] = p["metrics"][m]
    meta = plan.parameters.copy()
    for k in ("controllers", "cases", "nominal"):
        meta.pop(k)
    return RobustnessResult(names, list(cases), factors, stable, status, mets, meta, timing)


def load_robustness(study) -> RobustnessResult:
    """A streamed robustness study (:class:`~.runner.StreamedStudy`) read back from its parts, in memory.

    Refused above :data:`~smib_analysis.bounds.MAX_DRAWS` draws (the in-memory limit).
    """
    p = study.parameters
    n = bounds.check_count("n", p["n"], "MAX_DRAWS")
    names, cases = p["controllers"], p["cases"]
    factors, stable, status, mets = assemble_rows(study.iter_rows(), names, cases, n, len(DRAWN))
    meta = {k: v for k, v in p.items() if k not in ("controllers", "cases", "nominal")}
    meta["drawn"] = tuple(meta["drawn"])
    return RobustnessResult(list(names), list(cases), factors, stable, status, mets, meta, dict(study.timing))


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
