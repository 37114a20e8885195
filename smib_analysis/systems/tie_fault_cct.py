"""Critical clearing time of the two-area tie fault, and a sweep of the clearing time, per controller.

The fault of :func:`.two_area_tds.tie_fault_scenario`: a three-phase fault at ``bus`` (default 8, the
receiving end of the 7-8 tie) from ``t_fault`` (s), cleared by tripping one tie circuit (default
``Line_4``), not reclosed.  A run is **stable** when it reaches ``t_end`` without a stop: no machine's
angle from the centre of inertia reaches :data:`~.two_area_loop.SYNC_LIMIT` (pi rad) and the integration
stays finite (:meth:`TwoAreaLoop.guards`).  With the case's ``D = 0`` the open loop's swings are not
damped, so this is multi-swing stability over the horizon, not convergence.

Each run is the compiled Dormand-Prince lane (:func:`.two_area_tds.run_loop`, ``method="DOPRI5"``,
accuracy ``tol`` in rad; SciPy's RK45 without numba), so a CCT of ~12 runs takes milliseconds per run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import choices as C
from ..errors import check_real
from ..export import Exported

__all__ = ["T_MIN", "T_MAX", "RESOLUTION", "TieCCT", "ClearingSweep", "tie_fault_cct", "clearing_sweep"]

#: shortest clearing time tried (s after the fault)
T_MIN = 1e-3
#: longest clearing time tried (s after the fault): stable there is a censored CCT (>=)
T_MAX = 1.0
#: bisection resolution (s)
RESOLUTION = 1e-3
_TOL = 1e-8
#: the stop status of a loss of synchronism (:meth:`TwoAreaLoop.guards`)
_LOST = "lost_synchronism"


class _NotJudged(Exception):
    pass


def _run(loop, t_clear, bus, circuit, t_fault, t_end, tol):
    from .two_area_tds import run_loop, tie_fault_scenario
    sc = tie_fault_scenario(loop.system.case, bus=bus, circuit=circuit, t_fault=t_fault, t_clear=t_fault + t_clear,
                            t_end=t_end)
    return run_loop(loop, sc, method=C.COMPILED_METHODS[0], tol=tol, dt_out=0.01, voltages=False, nfev_factor=10)


def _coi_max(run, loop) -> float:
    """``max_t max_i |delta_i - delta_COI|`` (rad) of a run."""
    return float(np.max(np.abs(run.delta_coi(loop.system.case.gen["M"]))))


@dataclass(frozen=True)
class TieCCT(Exported):
    """The CCT of one controller: ``cct`` (s after the fault; ``0`` unstable at :data:`T_MIN`; NaN not judged: a run
    failed for another reason than a loss of synchronism, said in ``reason``), ``censored``
    (stable at :data:`T_MAX`: the CCT is at least that), ``reason`` (the first unstable run's stop),
    ``runs`` (integrations), the fault (``bus``, ``circuit``, ``t_fault`` s, ``t_end`` s)."""

    controller: str
    cct: float
    censored: bool
    reason: str
    runs: int
    bus: int
    circuit: str
    t_fault: float
    t_end: float

    def rows(self) -> list:
        return [{k: getattr(self, k) for k in self.csv_columns()}]

    def csv_columns(self) -> tuple:
        return ("controller", "cct", "censored", "reason", "runs", "bus", "circuit", "t_fault", "t_end")


def tie_fault_cct(loop, *, bus: int = 8, circuit: str = "Line_4", t_fault: float = 1.0, t_end: float = 10.0,
                  t_max: float = T_MAX, resolution: float = RESOLUTION, tol: float = _TOL) -> TieCCT:
    """The critical clearing time (s) of ``loop`` (a :class:`~.two_area_loop.TwoAreaLoop`) by bisection.

    Parameters
    ----------
    loop : TwoAreaLoop
        E.g. ``LoopSpec("decentralised-16", system="two-area").build()``.
    bus, circuit : int, str
        The faulted bus and the circuit tripped to clear it (:func:`.two_area_tds.tie_fault_scenario`).
    t_fault, t_end : float
        Fault time and horizon (s).
    t_max : float
        Longest clearing time tried (s after the fault, ``T_MIN < t_max < t_end - t_fault``).
    resolution : float
        Bisection stops when the bracket is this narrow (s; ``1e-4`` to ``0.1``).
    tol : float
        Accuracy of each run in ``delta`` (rad).
    """
    t_end = check_real("t_end", t_end, lo=0.0, hi=1e3)
    t_fault = check_real("t_fault", t_fault, lo=0.0, hi=t_end, lo_open=False)
    t_max = check_real("t_max", t_max, lo=T_MIN, hi=t_end - t_fault)
    resolution = check_real("resolution", resolution, lo=1e-4, hi=0.1, lo_open=False, hi_open=False)
    runs = 0

    def stable(tc):
        nonlocal runs
        runs += 1
        r = _run(loop, tc, bus, circuit, t_fault, t_end, tol)
        if r.status not in ("ok", _LOST):
            raise _NotJudged(f"not judged: the run clearing at {tc:g} s failed ({r.message})")
        return r.status == "ok", r.message

    def result(cct, censored, reason):
        return TieCCT(loop.name, float(cct), censored, reason, runs, int(bus), circuit, float(t_fault), float(t_end))
    try:
        ok, why = stable(T_MIN)
        if not ok:
            return result(0.0, False, why)
        ok, why_hi = stable(t_max)
        if ok:
            return result(t_max, True, f"stable at the longest clearing time tried ({t_max:g} s)")
        lo, hi, reason = T_MIN, t_max, why_hi
        while hi - lo > resolution:
            mid = 0.5 * (lo + hi)
            ok, why = stable(mid)
            if ok:
                lo = mid
            else:
                hi, reason = mid, why
    except _NotJudged as exc:  # an integration failure (stiffness, a singular law) is not a loss of synchronism
        return result(math.nan, False, str(exc))
    return result(lo, False, reason)


@dataclass(frozen=True)
class ClearingSweep(Exported):
    """A sweep of the clearing time: per controller and clearing time (s after the fault), the run's
    ``status`` and ``max |delta_i - delta_COI|`` (rad) over the horizon."""

    table: tuple

    def rows(self) -> list:
        return [dict(r) for r in self.table]

    def csv_columns(self) -> tuple:
        return ("controller", "t_clear", "status", "coi_angle_max", "message")

    def summary(self) -> dict:
        """``{controller: {"stable": count, "runs": count, "last_stable_s": largest stable t_clear or None}}``."""
        out = {}
        for r in self.table:
            s = out.setdefault(r["controller"], {"stable": 0, "runs": 0, "last_stable_s": None})
            s["runs"] += 1
            if r["status"] == "ok":
                s["stable"] += 1
                s["last_stable_s"] = r["t_clear"] if s["last_stable_s"] is None else max(s["last_stable_s"],
                                                                                          r["t_clear"])
        return out


def clearing_sweep(loops, times, *, bus: int = 8, circuit: str = "Line_4", t_fault: float = 1.0,
                   t_end: float = 10.0, tol: float = _TOL) -> ClearingSweep:
    """Every loop of ``loops`` at every clearing time of ``times`` (s after the fault); see :func:`tie_fault_cct`."""
    table = []
    for loop in loops:
        for tc in times:
            tc = check_real("t_clear", tc, lo=0.0, hi=t_end - t_fault)
            r = _run(loop, tc, bus, circuit, t_fault, t_end, tol)
            table.append({"controller": loop.name, "t_clear": float(tc), "status": r.status,
                          "coi_angle_max": _coi_max(r, loop), "message": r.message})
    return ClearingSweep(tuple(table))
