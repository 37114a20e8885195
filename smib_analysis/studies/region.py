"""Slices of the region of attraction in ``(delta_0, omega_0 - omega_s)`` for each controller.

Grid: ``delta_0`` (rad) and ``omega_0 - omega_s`` (rad/s) on a rectangular grid, ``E`` and
``B_L`` at the pre-fault closed-loop equilibrium (:meth:`ClosedLoop.find_equilibrium`);
healthy pre-fault network, nominal ``P_m``, no events, horizon ``t_end`` (default 10 s).
Converged: the state enters :data:`~.cct.BAND` about the equilibrium before ``t_end``
with no stop (synchronism, singular set, resonance, failure); all grid points of a
controller are lanes of vectorised integrations (:func:`smib_analysis.engines.integrate`, ``engine="batch"``),
in tasks of :data:`CHUNK` points (fixed: never split by the number of workers) on the chosen executor
(:mod:`smib_analysis.studies.runner`); held in memory, or streamed to a study folder (``out=``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import bounds
from ..engines import integrate
from ..errors import SmibInputError, check_real
from ..executor import DEFAULT_WORKERS, resolve_executor
from ..export import Exported
from ..parameters import PlantParameters
from ..scenarios import Scenario
from ..spec import LoopSpec
from .cct import BAND
from .common import loops_for
from .runner import Plan, check_chunk, run_plan

__all__ = ["region_study", "RegionResult", "plot_region", "load_region", "DEFAULT_DELTA_RANGE",
           "DEFAULT_OMEGA_RANGE", "CHUNK", "COLUMNS"]

#: default delta_0 range (rad) and omega_0 - omega_s range (rad/s)
DEFAULT_DELTA_RANGE = (0.05, 3.09)
DEFAULT_OMEGA_RANGE = (-15.0, 15.0)
#: grid points per task (fixed: the split must not depend on the number of workers)
CHUNK = 500
#: the columns of the study's table
COLUMNS = ("controller", "delta0", "omega0", "converged", "status")
_PARSERS = (str, float, float, {"True": True, "False": False}.get, str)


@dataclass
class RegionResult(Exported):
    """Converged flags on the grid, per controller.

    Attributes
    ----------
    delta0 : ndarray (nd,)
        rad.
    omega0 : ndarray (nw,)
        ``omega_0 - omega_s`` (rad/s).
    converged : dict controller -> ndarray of bool (nw, nd)
    status : dict controller -> ndarray of str (nw, nd)
    equilibrium : dict controller -> ndarray (4,)
    meta : dict
        The study's parameters (horizon (s), band, points, grid, chunk size).
    timing : dict
        How it ran: wall time (s), tasks, executor.
    """

    delta0: np.ndarray
    omega0: np.ndarray
    converged: dict
    status: dict
    equilibrium: dict
    meta: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)

    def area_fraction(self) -> dict:
        """Fraction of grid points that converge, per controller."""
        return {c: float(np.mean(v)) for c, v in self.converged.items()}

    def summary(self) -> dict:
        """``{"area_fraction", "status_counts", "meta"}``: what a streamed run computes from its parts."""
        counts = {c: dict(zip(*np.unique(s.astype(str), return_counts=True))) for c, s in self.status.items()}
        return {"area_fraction": self.area_fraction(),
                "status_counts": {c: {str(k): int(v) for k, v in sorted(d.items())} for c, d in counts.items()},
                "meta": self.meta}

    def records(self) -> list[list]:
        """One list per (controller, grid point) in the columns' order (``COLUMNS``)."""
        d0, w0 = self.delta0.tolist(), self.omega0.tolist()
        return [[c, d, w, bool(self.converged[c][i, j]), str(self.status[c][i, j])]
                for c in self.converged for i, w in enumerate(w0) for j, d in enumerate(d0)]

    def rows(self) -> list[dict]:
        """One row (dict) per (controller, grid point)."""
        return [dict(zip(COLUMNS, r)) for r in self.records()]

    def csv_columns(self) -> list:
        """The CSV columns (``COLUMNS``; rad, rad/s); the protocol is :class:`smib_analysis.export.Exported`."""
        return list(COLUMNS)

    def json_meta(self) -> dict:
        """The JSON ``"meta"``: the study's metadata and the stable area fractions."""
        return dict(self.meta, area_fraction=self.area_fraction())

    def plot(self, fig=None):
        """The study's figure (:func:`plot_region`); a :class:`matplotlib.figure.Figure`."""
        return plot_region(self, fig)


@dataclass(frozen=True)
class _Task:
    """Grid points ``start .. stop - 1`` (omega-major) of one controller (parameters only)."""

    controller: str
    params: PlantParameters
    grid: tuple  # (delta_lo, delta_hi, nd, omega_lo, omega_hi, nw)
    t_end: float
    start: int
    stop: int

    @property
    def size(self) -> int:
        """Scenarios in the task."""
        return self.stop - self.start

    def describe(self) -> str:
        """The chunk and its parameters, for error messages."""
        return (f"region: controller {self.controller!r}, grid points {self.start}-{self.stop - 1} of "
                f"{self.grid[2]} x {self.grid[5]}, t_end {self.t_end!r} s")


def _axes(grid):
    dlo, dhi, nd, wlo, whi, nw = grid
    return np.linspace(dlo, dhi, nd), np.linspace(wlo, whi, nw)


def _job(task: _Task) -> dict:
    """Worker: the loop's equilibrium, then one batched integration of the task's grid points."""
    loop = LoopSpec(task.controller, params=task.params).build()
    eq = loop.find_equilibrium()
    if eq is None:
        return {"status": ["no equilibrium"] * task.size, "equilibrium": None}
    d0, w0 = _axes(task.grid)
    nd = len(d0)
    y0 = np.array([[d0[k % nd], w0[k // nd], eq[2], eq[3]] for k in range(task.start, task.stop)])
    res = integrate(loop, Scenario("region", (), task.t_end), engine="batch", y0=y0, dt_out=None, outputs=False,
                    band=np.asarray(BAND), target=eq)
    return {"status": [str(s) for s in np.atleast_1d(res.status)], "equilibrium": np.asarray(eq, float)}


def _records(task: _Task, res: dict) -> list[list]:
    d0, w0 = (a.tolist() for a in _axes(task.grid))
    nd = len(d0)
    return [[task.controller, d0[k % nd], w0[k // nd], s == "settled", s]
            for k, s in zip(range(task.start, task.stop), res["status"])]


def _extra(task: _Task, res: dict) -> dict:
    return {"equilibrium": res["equilibrium"]}


def _summarize(cells, names, points) -> dict:
    conv, counts = {c: 0 for c in names}, {c: {} for c in names}
    for c, _, _, ok, s in cells:
        conv[c] += ok == "True"
        counts[c][s] = counts[c].get(s, 0) + 1
    return {"area_fraction": {c: conv[c] / points for c in names},
            "status_counts": {c: dict(sorted(counts[c].items())) for c in names}}


def _axis_points(name, value) -> int:
    """Grid points on one axis: an integer >= 2 (one point spans no area: its area fraction is not defined)."""
    v = check_real(name, value, lo=1.0, lo_open=False)
    if v != int(v) or v < 2:
        raise SmibInputError(name, value, "an integer >= 2 (a grid of one point per axis spans no area, so its "
                                          "area fraction is not defined)")
    return int(v)


def region_study(controllers=None, *, n_delta=41, n_omega=41, delta_range=DEFAULT_DELTA_RANGE,
                 omega_range=DEFAULT_OMEGA_RANGE, t_end=10.0, params=None, workers=DEFAULT_WORKERS, executor=None,
                 scheduler=None, out=None, resume=False, chunk_size=None, quiet=True):
    """Region-of-attraction slices (see the module docstring) for ``controllers`` (default: open loop + registry).

    At most :data:`~smib_analysis.bounds.MAX_REGION_POINTS` grid points ``n_delta * n_omega``
    in memory (:data:`~smib_analysis.bounds.MAX_STREAMED_REGION_POINTS` with ``out``) and a
    horizon ``t_end`` (s) of at most :data:`~smib_analysis.bounds.MAX_T_END`.  ``workers``,
    ``executor``, ``scheduler``, ``out``, ``resume``, ``chunk_size`` (grid points per task,
    default :data:`CHUNK`) as in :func:`~smib_analysis.studies.robustness.robustness_study`.

    Returns
    -------
    RegionResult or StreamedStudy
        In memory; or, with ``out``, the summary from the parts (:func:`load_region` reads them back).
    """
    from ..controllers import available_controllers
    names = ["open_loop", *available_controllers()] if controllers is None else list(controllers)
    p = PlantParameters() if params is None else params
    nd, nw = (_axis_points(k, v) for k, v in (("n_delta", n_delta), ("n_omega", n_omega)))
    points = bounds.check_study_size("n_delta * n_omega", nd * nw, "MAX_REGION_POINTS", "MAX_STREAMED_REGION_POINTS",
                                     out is not None)
    t_end = bounds.check_horizon("t_end", t_end)
    grid = (*(check_real("delta_range", v) for v in delta_range), nd,
            *(check_real("omega_range", v) for v in omega_range), nw)
    grid = (float(grid[0]), float(grid[1]), nd, float(grid[3]), float(grid[4]), nw)
    chunk = check_chunk(chunk_size, CHUNK)
    bounds.check_count("tasks", len(names) * math.ceil(points / chunk), "MAX_TASKS")
    ex = resolve_executor(executor, workers, scheduler)
    tasks = [_Task(c, p, grid, float(t_end), s, min(points, s + chunk)) for c in names for s in range(0, points, chunk)]
    meta = {"t_end_s": float(t_end), "band": BAND, "points": points, "delta_range": list(grid[:2]), "n_delta": nd,
            "omega_range": list(grid[3:5]), "n_omega": nw, "chunk_size": chunk}
    plan = Plan("region", dict(meta, controllers=names, params=p.as_dict()), tasks, _job, _records, COLUMNS, _PARSERS,
                lambda cells: dict(_summarize(cells, names, points), meta=meta), describe=_Task.describe,
                extra=_extra, loops=list(loops_for(names, params=p).values()),
                scenarios=points * len(names))
    if out is not None:
        return run_plan(plan, ex, out=out, resume=resume, quiet=quiet)
    parts, timing = run_plan(plan, ex, resume=resume, quiet=quiet)
    d0, w0 = _axes(grid)
    stat = {c: np.full(points, "no equilibrium", dtype=object) for c in names}
    eqs = {}
    for task, res in zip(tasks, parts):
        stat[task.controller][task.start:task.stop] = res["status"]
        eqs.setdefault(task.controller, res["equilibrium"])
    stat = {c: v.reshape(nw, nd) for c, v in stat.items()}
    return RegionResult(d0, w0, {c: v == "settled" for c, v in stat.items()}, stat, eqs, meta, timing)


def load_region(study) -> RegionResult:
    """A streamed region study (:class:`~.runner.StreamedStudy`) read back from its parts, in memory.

    Refused above :data:`~smib_analysis.bounds.MAX_REGION_POINTS` grid points.
    """
    p = study.parameters
    points = bounds.check_count("n_delta * n_omega", p["points"], "MAX_REGION_POINTS")
    nd, nw, names = p["n_delta"], p["n_omega"], p["controllers"]
    d0, w0 = _axes((*p["delta_range"], nd, *p["omega_range"], nw))
    stat = {c: np.full(points, "", dtype=object) for c in names}
    k = {c: 0 for c in names}
    for c, _, _, _, s in study.iter_cells():
        stat[c][k[c]] = s
        k[c] += 1
    per = math.ceil(points / p["chunk_size"])
    eqs = {}
    for i, c in enumerate(names):
        e = study.extra(i * per)["equilibrium"]
        eqs[c] = None if e is None else np.asarray(e, float)
    stat = {c: v.reshape(nw, nd) for c, v in stat.items()}
    meta = {k: v for k, v in p.items() if k not in ("controllers", "params")}
    meta["band"] = tuple(meta["band"])
    return RegionResult(d0, w0, {c: v == "settled" for c, v in stat.items()}, stat, eqs, meta, dict(study.timing))


def plot_region(result: RegionResult, fig=None):
    """One panel per controller: converged grid points (filled) in the (delta_0 (rad), omega_0 - omega_s (rad/s)) plane."""
    from matplotlib.figure import Figure

    from ..plotting import controller_label
    names = list(result.converged)
    ncol = min(4, len(names))
    nrow = -(-len(names) // ncol)
    fig = Figure(figsize=(3 * ncol, 2.6 * nrow)) if fig is None else fig
    for i, c in enumerate(names):
        ax = fig.add_subplot(nrow, ncol, i + 1)
        ax.pcolormesh(result.delta0, result.omega0, result.converged[c].astype(float), cmap="Greys", vmin=0, vmax=1.5,
                      shading="nearest")
        if result.equilibrium[c] is not None:
            ax.plot(result.equilibrium[c][0], 0.0, "r+")
        ax.set_title(controller_label(c), fontsize=8)
        ax.set_xlabel("δ0 (rad)")
        ax.set_ylabel("ω0 − ω_s (rad/s)")
    fig.tight_layout()
    return fig
