"""Critical clearing time of the tie fault at the SVC's bus on the two-area system, per controller, by bisection.

The scenario and the runs are :mod:`smib_analysis.systems.two_area_fault`'s (fault at ``T_FAULT`` = 0.5 s,
cleared after ``t_c`` by tripping one 7-8 tie circuit, optionally reclosed 0.5 s later; horizon
:data:`SETTLE` s after the last event).  The search is the SMIB's (:func:`smib_analysis.studies.cct.critical_clearing_time`):

* **criterion** (one run, :attr:`FaultRun.stable`): synchronism kept to the horizon -- every
  ``|delta_i - delta_COI| < pi`` rad -- with no integration failure (the law's singular set, a blow-up
  beyond :data:`~smib_analysis.systems.two_area_fault.MAX_NFEV` evaluations).  There is no settling band: with
  ``D = 0`` and no governor the common frequency does not return, and the open loop's inter-area mode
  (``zeta`` = 0.021) does not settle in the horizon; the final speed spread is recorded beside each CCT;
* **x_e first**: when the controller's closed loop is not locally asymptotically stable at ``x_e``
  (:func:`~smib_analysis.systems.two_area_fault.x_e_stable`) every ``t_c`` counts as unstable -- CCT = 0 with
  that reason, as the SMIB's study does for an unstable post-fault equilibrium;
* **search**: stable at ``t_max`` -> ``censored`` (CCT >= ``t_max``); unstable at
  :data:`~smib_analysis.studies.cct.T_MIN` -> CCT = 0; else bisection until the bracket is at most ``tol``
  (default :data:`TOL` = 2 ms).  The CCT is the largest clearing time found stable: the true CCT (under the
  monotonicity the bisection assumes) is in ``[cct, cct + tol)``; ``bracket`` holds both ends.

One task per (controller, reclosing, measurement model), run on an executor
(:func:`smib_analysis.executor.resolve_executor`: serial, local processes or Dask).
"""

from __future__ import annotations

from dataclasses import dataclass

from .. import bounds
from ..choices import DEFAULT_MEASUREMENT, MEASUREMENTS
from ..errors import SmibInputError, check_choice, check_real
from ..executor import DEFAULT_WORKERS, resolve_executor
from ..export import Exported
from .cct import T_MIN

__all__ = ["TwoAreaCCTPoint", "TwoAreaCCTResult", "critical_clearing_time", "two_area_cct_study", "TOL", "T_MAX",
           "SETTLE", "CCTTask"]

#: bisection tolerance (s): the stated precision of every CCT of this study
TOL = 2e-3
#: longest clearing time searched (s)
T_MAX = 1.0
#: horizon after the last event (s)
SETTLE = 10.0


@dataclass(frozen=True)
class TwoAreaCCTPoint:
    """One CCT: ``cct`` (s; the true one in ``[cct, cct + tol)``), ``bracket`` ``(stable, unstable)`` clearing
    times (s; ``None`` where the search ended at an end of the range), ``censored`` (stable at ``t_max``),
    ``reason`` (why the first unstable clearing time failed), ``runs``, ``speed_spread_end`` (rad/s, of the
    run at ``cct``), ``max_coi_angle`` (rad, of that run)."""

    controller: str
    measurement: str
    reclose: bool
    cct: float
    bracket: tuple
    censored: bool
    reason: str
    runs: int
    tol: float
    max_coi_angle: float
    speed_spread_end: float

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["bracket"] = list(self.bracket)
        return d


@dataclass
class TwoAreaCCTResult(Exported):
    """The CCT table (:class:`TwoAreaCCTPoint` per controller x reclosing x measurement) and ``meta``."""

    points: list
    meta: dict

    def rows(self) -> list[dict]:
        return [{"controller": p.controller, "measurement": p.measurement, "reclose": p.reclose, "cct_s": p.cct,
                 "stable_s": p.bracket[0], "unstable_s": p.bracket[1], "censored": p.censored, "tol_s": p.tol,
                 "runs": p.runs, "max_coi_angle_rad": p.max_coi_angle, "speed_spread_end_rad_s": p.speed_spread_end,
                 "reason": p.reason} for p in self.points]

    def get(self, controller, reclose, measurement=DEFAULT_MEASUREMENT):
        return next((p for p in self.points if p.controller == controller and p.reclose == reclose
                     and p.measurement == measurement), None)


def critical_clearing_time(system, controller: str, reclose: bool = True, *, measurement: str = DEFAULT_MEASUREMENT,
                           t_max: float = T_MAX, tol: float = TOL, settle: float = SETTLE) -> TwoAreaCCTPoint:
    """The CCT (s) of ``controller`` (:data:`~smib_analysis.systems.two_area_fault.FAULT_CONTROLLERS`) for the tie
    fault at the SVC's bus (module docstring)."""
    from ..systems import two_area_fault as F
    tol = check_real("tol", tol, lo=bounds.MIN_CCT_TOL, lo_open=False)
    t_max = check_real("t_max", t_max, lo=T_MIN, hi=bounds.MAX_CCT_T_MAX, hi_open=False)
    model = F.closed_loop_model(system, controller, measurement)
    ok, re_ = F.x_e_stable(system, controller)
    if not ok:
        return TwoAreaCCTPoint(controller, measurement, bool(reclose), 0.0, (None, None), False,
                               f"x_e not asymptotically stable (rightmost Re lambda = {re_:.4g} 1/s): every "
                               "clearing time counts as unstable", 0, tol, float("nan"), float("nan"))

    def run(t_c):
        return F.simulate_fault(system, controller, t_c, reclose, measurement=measurement, settle=settle, dt_out=None,
                                model=model)
    top = run(t_max)
    if top.stable:
        return TwoAreaCCTPoint(controller, measurement, bool(reclose), t_max, (t_max, None), True, "stable at t_max",
                               1, tol, top.max_coi_angle, top.speed_spread_end)
    reason = top.message
    low = run(T_MIN)
    if not low.stable:
        return TwoAreaCCTPoint(controller, measurement, bool(reclose), 0.0, (None, T_MIN), False, low.message, 2, tol,
                               low.max_coi_angle, low.speed_spread_end)
    lo, hi, best, runs = T_MIN, t_max, low, 2
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        r = run(mid)
        runs += 1
        if r.stable:
            lo, best = mid, r
        else:
            hi, reason = mid, r.message
    return TwoAreaCCTPoint(controller, measurement, bool(reclose), lo, (lo, hi), False, reason, runs, tol,
                           best.max_coi_angle, best.speed_spread_end)


@dataclass(frozen=True)
class CCTTask:
    """One task: a controller, reclosing, a measurement model and the search settings (picklable)."""

    controller: str
    reclose: bool
    measurement: str
    t_max: float
    tol: float
    settle: float
    svc_bus: int

    @property
    def size(self) -> int:
        return 1

    def describe(self) -> str:
        return f"two-area CCT of {self.controller} ({self.measurement}, reclose={self.reclose})"


def _task(task: CCTTask) -> TwoAreaCCTPoint:
    from ..systems.two_area import TwoAreaSystem
    return critical_clearing_time(TwoAreaSystem(svc_bus=task.svc_bus), task.controller, task.reclose,
                                  measurement=task.measurement, t_max=task.t_max, tol=task.tol, settle=task.settle)


def two_area_cct_study(controllers=None, *, reclose=(True, False), measurements=(DEFAULT_MEASUREMENT,),
                       t_max: float = T_MAX, tol: float = TOL, settle: float = SETTLE, svc_bus: int | None = None,
                       executor=None, workers: int = DEFAULT_WORKERS, scheduler=None, progress=None) -> TwoAreaCCTResult:
    """Every controller's CCT with and without reclosing under every measurement model, on an executor.

    Parameters
    ----------
    controllers : sequence of str, optional
        Default :data:`~smib_analysis.systems.two_area_fault.FAULT_CONTROLLERS`.  The open loop and the AVR + PSS
        do not read a measurement model: they run once (under the first of ``measurements``).
    measurements : sequence of str
        :data:`smib_analysis.choices.MEASUREMENTS` keys.
    t_max, tol, settle : float
        Search end, bisection tolerance, horizon after the last event (s).
    executor, workers, scheduler
        As :func:`smib_analysis.studies.cct.cct_study`.
    """
    import time

    from ..systems import two_area_fault as F
    from ..systems.two_area import DEFAULT_SVC_BUS
    names = list(F.FAULT_CONTROLLERS if controllers is None else controllers)
    for c in names:
        check_choice("controller", c, F.FAULT_CONTROLLERS)
    tol = check_real("tol", tol, lo=bounds.MIN_CCT_TOL, lo_open=False)  # before any work
    t_max = check_real("t_max", t_max, lo=T_MIN, hi=bounds.MAX_CCT_T_MAX, hi_open=False)
    settle = check_real("settle", settle, lo=0.0, hi=1e3, hi_open=False)
    meas = list(measurements)
    if not meas:
        raise SmibInputError("measurements", meas, "at least one of " + ", ".join(MEASUREMENTS))
    for m in meas:
        check_choice("measurement", m, MEASUREMENTS)
    tasks = []
    for c in names:
        for m in (meas if c.startswith("decentralised") else meas[:1]):
            for rc in reclose:
                tasks.append(CCTTask(c, bool(rc), m, float(t_max), float(tol), float(settle),
                                     DEFAULT_SVC_BUS if svc_bus is None else int(svc_bus)))
    bounds.check_count("tasks", len(tasks), "MAX_TASKS")
    ex = resolve_executor(executor, workers, scheduler)
    t0, c0 = time.perf_counter(), time.process_time()
    out = [None] * len(tasks)
    with ex:
        for i, p in ex.imap(_task, tasks, progress=progress, describe=CCTTask.describe):
            out[i] = p
    return TwoAreaCCTResult(out, {"tol_s": tol, "t_max_s": t_max, "settle_s": settle, "t_fault_s": F.T_FAULT,
                                  "reclose_delay_s": F.RECLOSE_DELAY, "slip_angle_rad": F.SLIP_ANGLE,
                                  "method": F.RUN_METHOD, "rtol": F.RUN_RTOL, "atol": F.RUN_ATOL,
                                  "executor": ex.describe(), "wall_s": time.perf_counter() - t0,
                                  "cpu_s_parent": time.process_time() - c0})
