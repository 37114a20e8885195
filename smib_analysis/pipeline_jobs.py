"""The jobs of the pipeline's simulations step: plain parameters that pickle to a worker process.

:class:`SimulationJob` builds one variant's :class:`~smib_analysis.closedloop.ClosedLoop`
(``T_r`` reading, measurement model, limits, ``lag``, ``convention``, ``e_dynamics``) and runs
one case through :func:`smib_analysis.simulate.simulate`; :class:`LinearJob` gives the same
loop's small-signal summary at ``x_e``; :class:`CCTJob` one critical clearing time at one reading.  :func:`group_jobs` puts the jobs of one controller in
one task, so that its law is compiled once per worker.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["SimulationJob", "LinearJob", "CCTJob", "group_jobs", "run_group"]


def _limits_arg(limits):
    from .saturation import Limits
    return None if limits == "off" else (True if limits == "default" else Limits(**limits))


@dataclass(frozen=True)
class SimulationJob:
    """One simulation of the pipeline (parameters only: it pickles to a worker).

    ``limits`` is ``"off"``, ``"default"`` or a dict of :class:`~smib_analysis.saturation.Limits`
    fields (pu); ``run_budget`` the wall-clock seconds (s) before the ``fallback`` method is tried;
    ``lag``, ``convention``, ``e_dynamics`` the model options of :mod:`smib_analysis.model`.
    """

    variant: str
    case: str
    controller: str
    tr_reading: str
    measurement: str
    limits: object
    t_end: float
    dt_out: float
    method: str
    fallback: str | None
    run_budget: float
    lag: str = "corrected"
    convention: str = "printed"
    e_dynamics: str = "paper"

    def loop(self):
        """The :class:`~smib_analysis.closedloop.ClosedLoop` of this job (a numeric design is made at its plant)."""
        from .closedloop import ClosedLoop
        from .parameters import PlantParameters
        return ClosedLoop(self.controller, self.measurement, PlantParameters.paper(self.tr_reading),
                          limits=_limits_arg(self.limits), lag=self.lag, convention=self.convention,
                          e_dynamics=self.e_dynamics)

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
    """The small-signal summary of one variant's closed loop at ``x_e`` (same fields as :class:`SimulationJob`)."""

    variant: str
    controller: str
    tr_reading: str
    measurement: str
    limits: object
    lag: str = "corrected"
    convention: str = "printed"
    e_dynamics: str = "paper"

    def run(self):
        """``{"max_real", "min_damping", "eigenvalues"}`` of :func:`smib_analysis.linear.statespace`, or ``None``.

        ``None`` (missing evidence) when the loop has no equilibrium at its operating point.
        """
        from .claims import linear_summary
        from .errors import SmibInputError
        from .linear import statespace
        from .modal import modal_analysis
        job = SimulationJob(self.variant, "1", self.controller, self.tr_reading, self.measurement, self.limits,
                            10.0, 0.01, "LSODA", None, 1.0, self.lag, self.convention, self.e_dynamics)
        try:
            m = modal_analysis(statespace(job.loop()))
        except SmibInputError:
            return None
        return dict(linear_summary(m), eigenvalues=[complex(z) for z in m.eigenvalues])


@dataclass(frozen=True)
class CCTJob:
    """One critical clearing time (:func:`smib_analysis.studies.cct.critical_clearing_time`) at one reading."""

    controller: str
    tr_reading: str
    measurement: str
    reclose: bool

    def run(self):
        """The :class:`~smib_analysis.studies.cct.CCTPoint` (bolted fault at mid-line, the study's defaults)."""
        from .parameters import PlantParameters
        from .studies.cct import critical_clearing_time
        return critical_clearing_time(self.controller, reclose=self.reclose,
                                      params=PlantParameters.paper(self.tr_reading), measurement=self.measurement)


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


def group_jobs(jobs, key=lambda j: j.controller) -> list:
    """The jobs in one task per ``key`` (default the controller: its law compiled once per worker), in first-seen order."""
    groups = {}
    for j in jobs:
        groups.setdefault(key(j), []).append(j)
    return [_Group(tuple(g)) for g in groups.values()]
