"""The compiled backend of both engines: one Dormand-Prince 5(4) lane integrator in machine code (numba).

The closed loop's right-hand side and diagnostics are generated as numba source by
:mod:`smib_analysis.codegen` (flavour ``"numba"``, cached on disk with the rest of the
generated code), and :func:`run_lane` integrates one lane entirely in compiled code:
the tableau, error norm and step-size rule of :class:`scipy.integrate.RK45`, segments
between scenario events (steps end exactly on them; the step control restarts there),
the stop tests of :meth:`ClosedLoop.guards` after every accepted step -- with the same
thresholds, passed in from :mod:`smib_analysis.closedloop` -- and, when a test fires, the
crossing located on the method's 4th-order dense output by bisection (to 1e-12 of the
step), so a stop's time and state are interpolated, not the end of the step.  Samples
are taken on the output grid from the dense output, plus each segment's ends (event
times appear twice, as in the event-located engine).

The lane takes any state dimension (read off ``y0``): a :class:`~smib_analysis.closedloop.ClosedLoop`
(the SMIB's four states, its guards from the kernel's diagnostics) or a loop whose kernel writes
its stop-test margins itself (``loop.margin_diagnostics``: the two-area loop of
:class:`smib_analysis.systems.two_area_loop.TwoAreaLoop`, one synchronism margin per machine).

Pure NumPy/SciPy remains the fall-back (:func:`available` is ``False`` without numba,
or with ``SMIB_ANALYSIS_NO_NUMBA=1``); actuator limits always use SciPy (their switches
are located by :mod:`.events`).  Numba compiles the integrator once per machine (its
cache beside this file, or numba's user cache folder) and each closed loop's kernel once
per user (the generated module's ``__pycache__`` in the package cache).
"""

from __future__ import annotations

import math
import os

import numpy as np

__all__ = ["available", "run_lane", "STATUS", "ENV_OFF"]

#: environment variable that turns the compiled backend off (``1``, ``true``, ``yes``)
ENV_OFF = "SMIB_ANALYSIS_NO_NUMBA"
#: status codes returned by the compiled lane
STATUS = {0: "ok", 1: "settled", 2: "guard", 3: "nonfinite", 4: "budget", 5: "underflow"}
_IMPL: dict = {}


def available() -> bool:
    """``True`` when numba imports and ``SMIB_ANALYSIS_NO_NUMBA`` is not set."""
    if os.environ.get(ENV_OFF, "").strip().lower() in ("1", "true", "yes", "on"):
        return False
    if "ok" not in _IMPL:
        try:
            import numba  # noqa: F401
            _IMPL["ok"] = True
        except ImportError:
            _IMPL["ok"] = False
    return _IMPL["ok"]


def _lane_impl():
    """The compiled lane (:mod:`.dopri_numba`); a damaged numba cache of it is removed and rebuilt."""
    if "lane" not in _IMPL:
        import importlib
        import sys

        from ..cache.numba_files import import_healing
        name = f"{__package__}.dopri_numba"

        def load():
            try:
                return importlib.import_module(name).lane
            except BaseException:
                sys.modules.pop(name, None)
                raise
        path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "dopri_numba.py")
        _IMPL["lane"] = import_healing(load, path, "the compiled lane (smib_analysis/engines/dopri_numba.py)")
    return _IMPL["lane"]


def _stop_tests(loop) -> tuple:
    """``(kind, ng, nd)`` of the compiled lane's stop tests (:func:`.dopri_numba.margins`) for ``loop``.

    A :class:`~smib_analysis.closedloop.ClosedLoop` (the SMIB): kind 0, the guards of
    :meth:`ClosedLoop.guards` from its diagnostics (``ng = -1``: counted in the lane), ``nd = 3 +`` the
    law's divisors.  A loop whose kernel writes its stop-test margins as its diagnostics (a
    multi-machine loop, ``loop.margin_diagnostics`` of them, one per :meth:`guards` entry): kind 1.
    """
    m = getattr(loop, "margin_diagnostics", None)
    if m is not None:
        return 1, int(m), int(m)
    return 0, -1, 3 + loop.kernel.n_law_divisors


def run_lane(loop, scenario, plant, y0, *, grid, rtol, atol, max_step=math.inf, band=None, target=None,
             delta_low=None, freeze=(), max_nfev=200_000) -> dict:
    """One lane in compiled code; returns the raw lane for :func:`smib_analysis.engines.sampling.assemble_lane`.

    Parameters as :func:`smib_analysis.engines.events.run_lane` (no limits, no wall budget: the caller
    checks the clock between lanes).
    """
    from .. import closedloop as CL
    kern = loop.kernel.numba_function()
    segs = loop.segments(scenario, plant)
    nseg = len(segs)
    tseg = np.array([s.t0 for s, _, _ in segs] + [segs[-1][0].t1], float)
    pp = np.ascontiguousarray([p for _, p, _ in segs], dtype=float)
    pc = np.ascontiguousarray([c for _, _, c in segs], dtype=float)
    th = np.array([CL.DELTA_MARGIN if delta_low is None else delta_low, math.pi - CL.DELTA_MARGIN,
                   CL.XEQ_RATIO, CL.POWER_EPS, CL.LAW_SINGULAR_RATIO])
    scales = np.array(loop.law_scales(), float)
    y0 = np.array(y0, float)
    nx = y0.size
    kind, ng, nd = _stop_tests(loop)
    frozen = np.ones(nx)
    for i in freeze or ():
        frozen[i] = 0.0
    g = np.empty(0) if grid is None else np.ascontiguousarray(grid[grid < scenario.t_end], dtype=float)
    n = g.size + 2 * nseg + 2
    ts, segi, ys, yend = np.empty(n), np.empty(n, np.int64), np.empty((n, nx)), np.empty(nx)
    use_band = band is not None
    b = np.ones(nx) if band is None else np.array(band, float)  # copies: numba wants writable arrays
    tg = np.zeros(nx) if target is None else np.array(target, float)
    status, guard, t_stop, nfev, ns = _lane_impl()(
        kern, y0, tseg, pp, pc, np.asarray(loop.k, float), th, scales, loop.closed, frozen,
        float(rtol), float(atol), float(min(max_step, 1e300)), int(max_nfev // 7), b, tg, use_band, g, ts, segi,
        ys, yend, nd, kind, ng)
    name = STATUS[status]
    iseg = int(segi[ns - 1]) if ns else 0
    if name == "ok":
        st, msg = "ok", "reached t_end"
    elif name == "settled":
        st, msg = "settled", "entered the settling band about the target"
    elif name == "guard":
        gd = loop.guards() if delta_low is None else loop.guards(delta_low)
        st, msg = gd[guard].status, gd[guard].describe(yend)
    elif name == "nonfinite":
        st, msg = "failed", f"non-finite state or derivative near {tuple(map(float, yend))}"
    elif name == "budget":
        st, msg = "failed", (f"evaluation budget exhausted: more than {max_nfev // 7} step attempts "
                             "(smib_analysis.bounds.nfev_budget of t_end, 7 evaluations each); stopped, not judged")
    else:
        st, msg = "failed", "step size underflow (the state or the law is near a singularity)"
    if st != "ok":
        sg = segs[iseg][0]
        msg = (f"{msg} in segment {iseg} (stage {sg.stage.name!r}, {sg.t0:g} s to {sg.t1:g} s) "
               f"at t = {t_stop:.6g} s")
    return {"ts": ts[:ns].copy(), "segidx": segi[:ns].copy(), "ys": ys[:ns].copy(), "y_end": yend.copy(),
            "t_stop": float(t_stop), "status": st, "message": msg, "nfev": int(nfev), "segments": segs}


def run_lanes(loop, lanes, request) -> list:
    """Every lane ``(scenario, plant, y0)`` by :func:`run_lane`, as :class:`~.lanes.Lane` records.

    The wall-clock budget is checked between lanes: the lanes not started are ``failed`` records.
    """
    from .grids import lane_metrics, metric_grid, split_samples
    from .lanes import Lane, budget_lane
    r = request
    out = []
    for i, (sc, pl, y) in enumerate(lanes):
        if r.over_budget():
            out.append(budget_lane(loop, sc, pl, y, r.wall_budget))
            continue
        mg = metric_grid(sc.t_end) if r.metrics else None
        grid = r.grid if mg is None else (np.union1d(r.grid, mg) if r.grid is not None else mg)
        raw = run_lane(loop, sc, pl, y, grid=grid, rtol=r.rtol, atol=r.atol, max_step=r.max_step, band=r.band,
                       target=r.target_of(i), delta_low=r.delta_low, freeze=r.freeze, max_nfev=r.nfev(sc.t_end))
        samples, metric = split_samples(raw, r.grid, mg) if mg is not None else ((raw["ts"], raw["segidx"],
                                                                                   raw["ys"]), None)
        lane = Lane(sc, pl, y, raw["segments"], *samples, raw["y_end"], raw["t_stop"], raw["status"],
                    raw["message"], raw["nfev"])
        if metric is not None:
            lane.exact = lane_metrics(loop, lane, *metric)
        out.append(lane)
    return out
