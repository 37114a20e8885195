"""The event-located scalar engine: one lane at a time with :func:`scipy.integrate.solve_ivp`.

Integration is piecewise between scenario events (never across a discontinuity of
the network or of ``P_m``), restarted from the state reached at each event.  The
stop tests of the closed loop (:meth:`ClosedLoop.guards`) are terminal
``solve_ivp`` events, so the time of a stop is located by root finding, and a
stop already true at the start of a segment ends the lane there.  With a settling
``band`` the lane also stops (status ``settled``) when, after the last event, the
state enters the band about ``target``.

Actuator limits (:class:`~smib_analysis.saturation.Hybrid`) make the right-hand side
piecewise smooth; the integration is restarted at every limit switch located by
events, so no step crosses a kink or a jump, and the time spent in each limit
mode is exact.

Default integrator: :data:`DEFAULT_METHOD` = LSODA (Adams/BDF with automatic stiffness
switching), ``rtol = 1e-8``, ``atol = 1e-10``.  The open-loop SVC pole ``-1/T_r``
(-50 1/s at the default ``T_r``) makes the plant mildly stiff: at rest an explicit
method takes steps outside its stability region and lets round-off grow to the
tolerance (DOP853: drift 7e-8 rad in 10 s at x_e; LSODA: 1e-10).
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from .. import choices as _choices
from ..bounds import NFEV_BUDGET_FLOOR
from ..saturation import MAX_LIMIT_SWITCHES, Hybrid

__all__ = ["run_lane", "SCIPY_METHODS", "DEFAULT_METHOD", "MAX_NFEV"]

#: the SciPy methods of :func:`scipy.integrate.solve_ivp` this engine runs
SCIPY_METHODS = _choices.SCIPY_METHODS
DEFAULT_METHOD = _choices.DEFAULT_METHOD
#: smallest budget of right-hand-side evaluations per lane (a paper case needs ~500-5000; the budget
#: of a run is :func:`smib_analysis.bounds.nfev_budget` of its horizon); exceeding it stops the lane
#: with status "failed" and the message "evaluation budget exhausted"
MAX_NFEV = NFEV_BUDGET_FLOOR

_MATH_ERRORS = (ZeroDivisionError, ValueError, OverflowError)


class _Stop(Exception):
    def __init__(self, status, message):
        super().__init__(message)
        self.status, self.message = status, message


def run_lane(loop, scenario, plant, y0, *, grid, rtol, atol, method=DEFAULT_METHOD, max_step=math.inf,
             band=None, target=None, delta_low=None, freeze=(), max_nfev=MAX_NFEV, deadline=None) -> dict:
    """Integrate one lane; returns the raw trace for :func:`smib_analysis.engines.sampling.lane_result`.

    Parameters
    ----------
    loop : ClosedLoop
    scenario : Scenario
        Its ``t_end`` is the horizon (s).
    plant : PlantParameters
        The lane's plant.
    y0 : sequence of 4 floats
        Initial ``(delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))``.
    grid : ndarray or None
        Output times (s); ``None`` samples only the segment ends.
    rtol, atol, method, max_step
        :func:`scipy.integrate.solve_ivp` options (atol in the states' units).
    band, target : sequences of 4 floats, optional
        Stop as ``settled`` once, after the last event, ``|y - target| <= band`` componentwise.
    delta_low : float, optional
        Lower synchronism bound (rad) instead of ``DELTA_MARGIN``.
    freeze : sequence of int
        State indices held constant (the classical model: ``(2, 3)`` holds ``E`` and ``B_L``).
    max_nfev : int
        Evaluation budget.
    deadline : (float, float), optional
        ``(time.perf_counter() value, the wall budget in s)``: past that time the lane stops.
    """
    f = loop.functions("math")
    k = loop.k
    guards = loop.guards() if delta_low is None else loop.guards(delta_low)
    segs = loop.segments(scenario, plant)
    lim = loop.limits
    y = np.array(y0, float)
    counter = {"nfev": 0, "switches": 0}
    frozen = tuple(freeze or ())
    with np.errstate(all="ignore"):  # numpy-scalar overflow / division: caught as non-finite values instead
        pieces, stop, t_stop, y = _segments(f, k, guards, segs, lim, y, band, target, frozen, counter, max_nfev,
                                            deadline, loop.closed, dict(method=method, rtol=rtol, atol=atol,
                                                                        max_step=max_step))
    status, message = ("ok", "reached t_end") if stop is None else stop
    return {"pieces": pieces, "segments": segs, "grid": grid, "y_end": y, "t_stop": t_stop, "status": status,
            "message": message, "nfev": counter["nfev"], "switches": counter["switches"]}


def _segments(f, k, guards, segs, lim, y, band, target, frozen, counter, max_nfev, deadline, closed, solver_kw):
    """Integrate segment after segment until a stop; returns ``(pieces, stop, t_stop, y)``."""
    pieces, stop, t_stop = [], None, 0.0
    for iseg, (seg, pp, pc) in enumerate(segs):
        settle = band is not None and iseg == len(segs) - 1
        events, labels = _events(f, pp, pc, k, guards, band if settle else None, target)
        stop = _check_start(events, labels, seg.t0, y)
        if stop is not None:
            pieces.append((iseg, seg.t0, seg.t0, None, y.copy(), None))
        else:
            new, stop = _integrate(f, pp, pc, k, lim, events, labels, seg, y, frozen, counter, max_nfev,
                                   deadline, closed, solver_kw)
            pieces += [(iseg,) + p for p in new]
            if new:
                y = np.array(new[-1][3], float)
            else:
                pieces.append((iseg, seg.t0, seg.t0, None, y.copy(), None))
        t_stop = seg.t0 if not pieces or pieces[-1][0] != iseg else pieces[-1][2]
        if stop is not None:
            if stop[2] is not None:
                t_stop = stop[2]
            stop = (stop[0], f"{stop[1]} in segment {iseg} (stage {seg.stage.name!r}, {seg.t0:g} s to "
                             f"{seg.t1:g} s) at t = {t_stop:.6g} s")
            break
    return pieces, stop, t_stop, y


def _events(f, pp, pc, k, guards, band, target):
    cache = {"y": None, "d": None}

    def diag(y):
        if cache["y"] is None or not np.array_equal(cache["y"], y):
            try:
                d = f.diag(y, pp, pc, k)
            except _MATH_ERRORS:
                d = [0.0, 0.0, -1.0] + [0.0] * 8
            cache["y"], cache["d"] = np.array(y, float), d
        return cache["d"]

    events, labels = [], []
    for g in guards:
        def ev(t, y, g=g):
            return float(g.margin(y, diag(y)))
        ev.terminal = True
        events.append(ev)
        labels.append((g.status, g.describe))
    if band is not None:
        b, tg = np.asarray(band, float), np.asarray(target, float)

        def settle(t, y):
            return float(np.max(np.abs(np.asarray(y) - tg) / b) - 1.0)
        settle.terminal = True
        events.append(settle)
        labels.append(("settled", lambda y: "entered the settling band about the target"))
    return events, labels


def _check_start(events, labels, t0, y):
    for ev, (status, describe) in zip(events, labels):
        if ev(t0, y) <= 0.0:
            return (status, describe(y), None)
    return None


def _integrate(f, pp, pc, k, lim, events, labels, seg, y, frozen, counter, max_nfev, deadline, closed, solver_kw):
    """One segment; returns ``(pieces, stop)`` with pieces ``(t_a, t_b, dense, y_b, mode)``."""
    last_t = [seg.t0]
    isfinite = math.isfinite

    def before(t, y_):
        last_t[0] = t
        counter["nfev"] += 1
        if counter["nfev"] > max_nfev:
            raise _Stop("failed", f"evaluation budget exhausted: more than {max_nfev} right-hand-side evaluations "
                                  "(smib_analysis.bounds.nfev_budget of t_end); stopped, not judged")
        if deadline is not None and counter["nfev"] % 32 == 0 and time.perf_counter() > deadline[0]:
            raise _Stop("failed", f"wall-clock budget exhausted: wall_budget = {deadline[1]!r} s; stopped, not judged")

    def after(dy, y_):
        if not all(map(isfinite, dy)):
            raise _Stop("failed", f"non-finite derivative at state {tuple(map(float, y_))}")

    def plant(yy, u):
        try:
            return f.plant(yy, u, pp)
        except _MATH_ERRORS as exc:
            raise _Stop("failed", f"plant undefined at {tuple(map(float, yy))}: {exc}") from None

    def control(yy):
        try:
            return f.control(yy, pp, pc, k)
        except _MATH_ERRORS as exc:
            raise _Stop("singular" if closed else "failed", f"controller law failed at y = {tuple(map(float, yy))}: "
                                                            f"{exc}") from None
    hybrid = None if lim is None else Hybrid(lim, control, plant)
    t, pieces, mode, switching = seg.t0, [], None, []
    try:
        if hybrid is None:
            rhs = _rhs(f, pp, pc, k, frozen, before, after, closed)
        else:
            mode, y = hybrid.initial_mode(y)
        while True:
            if hybrid is not None:
                switching = hybrid.events(mode)
                rhs = hybrid.rhs(mode, before, after)
            sol = solve_ivp(rhs, (t, seg.t1), y, dense_output=True, events=events + switching, **solver_kw)
            if sol.t.size >= 2:
                pieces.append((float(sol.t[0]), float(sol.t[-1]), sol.sol, sol.y[:, -1].copy(), mode))
            if sol.status == -1:
                return pieces, ("failed", f"integrator failed: {sol.message}", float(sol.t[-1]))
            if sol.status != 1:
                return pieces, None
            for i, te in enumerate(sol.t_events[:len(events)]):
                if len(te):
                    status, describe = labels[i]
                    return pieces, (status, describe(sol.y_events[i][0]), float(te[0]))
            fired = [i for i, te in enumerate(sol.t_events[len(events):]) if len(te)]
            counter["switches"] += 1
            if counter["switches"] > MAX_LIMIT_SWITCHES:
                return pieces, ("failed", f"more than MAX_LIMIT_SWITCHES = {MAX_LIMIT_SWITCHES} actuator-limit "
                                          "switches (chattering at a bound)", float(sol.t[-1]))
            t = float(sol.t[-1])
            mode, y = hybrid.switch(switching[fired[0]], sol.y[:, -1])
    except _Stop as exc:  # raised inside a step: the samples end where the last piece ended
        return pieces, (exc.status, exc.message, last_t[0])
    except (ValueError, ArithmeticError) as exc:  # e.g. SciPy's event root finding on a blown-up state
        return pieces, ("failed", f"integrator failed: {type(exc).__name__}: {exc}", last_t[0])


def _rhs(f, pp, pc, k, frozen, before, after, closed):
    fn = f.rhs

    def rhs(t, y):
        before(t, y)
        try:
            dy = fn(y, pp, pc, k)
        except _MATH_ERRORS as exc:
            raise _Stop("singular" if closed else "failed",
                        f"closed-loop right-hand side undefined at y = {tuple(map(float, y))}: {exc}") from None
        for i in frozen:
            dy[i] = 0.0
        after(dy, y)
        return dy
    return rhs


def method_label(method: str) -> str:
    """The integrator this engine runs for ``method`` (a compiled method falls back to SciPy's RK45)."""
    return f"{_stand_in(method)} (SciPy)" if method in _choices.COMPILED_METHODS else method


def _stand_in(method: str) -> str:
    return "RK45" if method in _choices.COMPILED_METHODS else method


def run_lanes(loop, lanes, request) -> list:
    """Every lane ``(scenario, plant, y0)`` by :func:`run_lane`, as :class:`~.lanes.Lane` records."""
    from .grids import lane_metrics, metric_grid
    from .lanes import Lane
    from .sampling import dense_samples
    r = request
    deadline = None if r.wall_budget is None else (r.started + r.wall_budget, r.wall_budget)
    out = []
    for i, (sc, pl, y) in enumerate(lanes):
        raw = run_lane(loop, sc, pl, y, grid=r.grid, rtol=r.rtol, atol=r.atol, method=_stand_in(r.method),
                       max_step=r.max_step, band=r.band, target=r.target_of(i), delta_low=r.delta_low,
                       freeze=r.freeze, deadline=deadline, max_nfev=r.nfev(sc.t_end))
        ts, segidx, ys = dense_samples(raw["pieces"], None if r.grid is None else r.grid[r.grid < sc.t_end],
                                       raw["segments"])
        modes = [(p[1], p[2], p[5]) for p in raw["pieces"] if p[5] is not None]
        lane = Lane(sc, pl, y, raw["segments"], ts, segidx, ys, raw["y_end"], raw["t_stop"], raw["status"],
                    raw["message"], raw["nfev"], modes, raw["switches"])
        if r.metrics:  # the metrics from the dense output on the fixed metric grid, not from the output grid
            mg = metric_grid(sc.t_end)
            lane.exact = lane_metrics(loop, lane, *dense_samples(raw["pieces"], mg[mg < sc.t_end], raw["segments"]))
        out.append(lane)
    return out
