"""The jobs of the pipeline's simulations step: a loop spec and run options that pickle to a worker process.

Every job carries a :class:`~smib_analysis.spec.LoopSpec` (controller, ``T_r`` reading,
measurement model, limits, ``lag``, ``convention``, ``e_dynamics``), never loose fields:
:class:`SimulationJob` runs one case of the spec's loop through
:func:`smib_analysis.simulate.simulate`; :class:`LinearJob` gives the same loop's small-signal
summary at ``x_e``; :class:`CCTJob` one critical clearing time of the spec's controller at its
reading.  :func:`group_jobs` puts the jobs of one controller in one task, so that its law is
compiled once per worker (halved while there are fewer tasks than workers).
"""

from __future__ import annotations

from dataclasses import dataclass

from .spec import LoopSpec

__all__ = ["SimulationJob", "LinearJob", "CCTJob", "group_jobs", "run_group", "LoopSpec"]


@dataclass(frozen=True)
class SimulationJob:
    """One simulation of the pipeline (a spec and run options: it pickles to a worker).

    ``spec`` is the loop; ``t_end``, ``dt_out`` (s) the horizon and output step; ``run_budget``
    the wall-clock seconds (s) before the ``fallback`` method is tried.
    """

    variant: str
    case: str
    spec: LoopSpec
    t_end: float
    dt_out: float
    method: str
    fallback: str | None
    run_budget: float

    @property
    def controller(self) -> str:
        """The spec's controller name (``"open_loop"`` for the open loop)."""
        return self.spec.name

    def loop(self):
        """The :class:`~smib_analysis.closedloop.ClosedLoop` of this job (:meth:`LoopSpec.build`)."""
        return self.spec.build()

    def run(self):
        """Simulate; past ``run_budget`` or on ``status == "failed"``, re-run with ``fallback``.

        The fallback result is kept unless it fails too; ``result.options["fallback_from"]``
        then says why the first method was abandoned.
        """
        from .simulate import simulate

        loop = self.loop()
        kw = dict(t_end=self.t_end, dt_out=self.dt_out)
        budget = None if self.fallback is None else self.run_budget
        r = simulate(self.case, loop, method=self.method, wall_budget=budget, **kw)
        if self.fallback is None or self.fallback == self.method or r.status != "failed":
            return r
        r2 = simulate(self.case, loop, method=self.fallback, **kw)
        if r2.status == "failed":
            return r
        r2.options["fallback_from"] = f"{self.method} failed ({r.message})"
        return r2


@dataclass(frozen=True)
class LinearJob:
    """The small-signal summary of one variant's closed loop (``spec``) at ``x_e``."""

    variant: str
    spec: LoopSpec

    @property
    def controller(self) -> str:
        """The spec's controller name."""
        return self.spec.name

    def run(self):
        """``{"max_real", "min_damping", "eigenvalues"}`` of :func:`smib_analysis.linear.statespace`, or ``None``.

        ``None`` (missing evidence) when the loop has no equilibrium at its operating point.  From the matrices
        (:func:`~smib_analysis.linear.statespace_data`): a worker does not import python-control for them.
        """
        from .claims import linear_summary
        from .errors import SmibInputError
        from .linear import statespace_data
        from .modal import modal_analysis
        try:
            st = statespace_data(self.spec.build())
            m = modal_analysis(st["A"], states=st["states"])
        except SmibInputError:
            return None
        return dict(linear_summary(m), eigenvalues=[complex(z) for z in m.eigenvalues])


@dataclass(frozen=True)
class CCTJob:
    """One critical clearing time (:func:`smib_analysis.studies.cct.critical_clearing_time`) of ``spec``."""

    spec: LoopSpec
    reclose: bool

    @property
    def controller(self) -> str:
        """The spec's controller name."""
        return self.spec.name

    def run(self):
        """The :class:`~smib_analysis.studies.cct.CCTPoint` (bolted fault at mid-line, the study's defaults)."""
        from .studies.cct import critical_clearing_time
        return critical_clearing_time(self.spec.name, reclose=self.reclose, params=self.spec.design_parameters(),
                                      measurement=self.spec.measurement)


@dataclass(frozen=True)
class _Group:
    """The jobs of one controller: one task, so that its law is compiled once in the worker."""

    jobs: tuple

    @property
    def size(self) -> int:
        return len(self.jobs)


def run_group(group: _Group) -> list:
    """Run every job of ``group`` in order (in a worker)."""
    return [j.run() for j in group.jobs]


def group_jobs(jobs, key=lambda j: j.controller, min_tasks: int = 1) -> list:
    """The jobs in one task per ``key`` (default the controller: its law compiled once per worker), in first-seen order.

    With fewer keys than ``min_tasks`` (the workers), the largest task (the first of equals) is halved until there are
    ``min_tasks`` tasks or none holds more than one job, so that every worker has work (a rebuild that runs
    one user law only); each half then compiles the law in its own worker.  A task is halved by taking every
    other job (the first, third, ... and the second, fourth, ...), so that the halves cost alike when the jobs
    come in runs of unequal cost (a law's runs to the figures' horizon, then its runs to the long horizon: the
    halves of a user law's 60 jobs took 2.8 s and 5.5 s of CPU, every other job 4.0 s and 3.8 s; measured
    2026-12-22); each half keeps the jobs' order.
    """
    groups = {}
    for j in jobs:
        groups.setdefault(key(j), []).append(j)
    tasks = list(groups.values())
    while len(tasks) < min_tasks:
        k = max(range(len(tasks)), key=lambda i: len(tasks[i]), default=None)
        if k is None or len(tasks[k]) < 2:
            break
        g = tasks[k]
        tasks[k:k + 1] = [g[0::2], g[1::2]]
    return [_Group(tuple(g)) for g in tasks]
