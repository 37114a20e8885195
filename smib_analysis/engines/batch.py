"""The batched engine: many lanes of one closed loop in one vectorised Dormand-Prince integration (NumPy).

Any state dimension (read off the lanes' initial states): the SMIB's four, or a multi-machine
loop's (:class:`smib_analysis.systems.two_area_loop.TwoAreaLoop`), whose stop tests are its guards too.

Explicit Dormand-Prince 5(4) (the tableau of :class:`scipy.integrate.RK45`, with
its error norm and step-size rule), vectorised over *lanes*: every lane has its
own time, step size, event schedule, plant and law parameter vectors and
initial state, so a lane's trajectory does not depend on the other lanes in the
batch (the same elementwise arithmetic as a batch of one).  Steps never cross a
lane's event (they are clamped to end on it).  After every accepted step the
closed loop's stop tests (:meth:`ClosedLoop.guards`, the thresholds of the
event-located engine) run on the lanes; when several fire in one step the one
crossed first (linear interpolation of the margins) names the status.  Unlike the
event-located engine the stop is not located by root finding: ``t_stop`` is the
end of the step that crossed it.  Samples on the output grid come from the
method's 4th-order dense output.  Actuator limits are not supported here (their
switches must be located: use the event-located engine).
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import RK45

from ..bounds import NFEV_BUDGET_FLOOR

__all__ = ["run_batch", "MAX_STEPS"]

#: smallest budget of step attempts per lane before it stops with status "failed" (7 evaluations each:
#: the budget matches the event-located engine's; :func:`smib_analysis.engines.integrate` scales it with
#: the horizon through :func:`smib_analysis.bounds.nfev_budget`)
MAX_STEPS = NFEV_BUDGET_FLOOR // 7
_A, _B, _E, _P = RK45.A, RK45.B, RK45.E, RK45.P
_RUN = -1


def _eval(fn, y, pp, pc, k, n4):
    """``(derivatives (n, n4), diagnostics (nd, n))`` of the compiled ``rhs_diag`` on lanes (``n4`` states)."""
    out = np.array(np.broadcast_arrays(*fn(y.T, pp.T, pc.T, k.T)), float)
    return out[:n4].T, out[n4:]


def run_batch(loop, lanes, *, grid=None, rtol=1e-8, atol=1e-10, max_step=math.inf, h0=1e-3,
              max_steps=MAX_STEPS, band=None, target=None, delta_low=None, wall_budget=None) -> list:
    """Integrate ``lanes`` = ``[(scenario, plant, y0)]`` of ``loop``; returns one raw dict per lane.

    Parameters
    ----------
    grid : ndarray, optional
        Output times (s) common to every lane (each keeps those before its stop).
    rtol, atol, max_step, h0
        Local error tolerances (atol in the states' units), largest and initial step (s).
    max_steps : int
        Step attempts per lane before it stops with status ``failed`` (crawling).
    band, target : arrays (nx,) and (n, nx), optional
        Stop as ``settled`` once, after a lane's last event, ``|y - target| <= band`` componentwise.
    delta_low : float, optional
        Lower synchronism bound (rad) instead of ``DELTA_MARGIN``.
    wall_budget : float, optional
        Wall-clock seconds; lanes still running then stop with status ``failed``.
    """
    fn = loop.functions("numpy").rhs_diag
    guards = loop.guards() if delta_low is None else loop.guards(delta_low)
    n = len(lanes)
    segs = [loop.segments(sc, pl) for sc, pl, _ in lanes]
    m = max(len(s) for s in segs) - 1
    P, Q = len(segs[0][0][1]), len(segs[0][0][2])  # the plant's and the controller's (or inputs') vector lengths
    events, pp, pc = np.full((n, m), np.inf), np.empty((n, m + 1, P)), np.empty((n, m + 1, Q))
    for i, ss in enumerate(segs):
        for j in range(m + 1):
            sg, p1, p2 = ss[min(j, len(ss) - 1)]
            if 0 < j < len(ss):
                events[i, j - 1] = sg.t0
            pp[i, j], pc[i, j] = p1, p2
    t_end = np.array([sc.t_end for sc, _, _ in lanes], float)
    tn_all = np.minimum(np.concatenate([events, t_end[:, None]], axis=1), t_end[:, None])
    last_seg = (np.isfinite(events) & (events < t_end[:, None])).sum(axis=1)
    nx = len(lanes[0][2])  # the state dimension (4 for the SMIB)
    y = np.array([y0 for _, _, y0 in lanes], float).reshape(n, nx)
    k = np.tile(np.asarray(loop.k, float), (n, 1))
    tgt = None if band is None else np.broadcast_to(np.asarray(target, float), (n, nx))
    bnd = None if band is None else np.asarray(band, float)
    t, h = np.zeros(n), np.full(n, min(h0, max_step))
    seg, status = np.zeros(n, int), np.full(n, _RUN)
    why = [None] * n
    steps, nfev = np.zeros(n, int), np.zeros(n, int)
    G = None if grid is None else np.asarray(grid, float)
    samples = None if G is None else np.full((n, G.size, nx), np.nan)
    gnext = np.zeros(n, int)
    if G is not None:
        at0 = G <= 0.0
        samples[:, at0] = y[:, None, :]
        gnext[:] = int(at0.sum())
    ar = np.arange(n)
    deadline = None if wall_budget is None else time.perf_counter() + wall_budget
    with np.errstate(all="ignore"):
        F, D = _eval(fn, y, pp[ar, seg], pc[ar, seg], k, nx)
        nfev += 1
        margins = _margins(guards, y.T, D)
        for i in np.flatnonzero(np.any(margins <= 0.0, axis=0) | ~np.all(np.isfinite(y), axis=1)):
            status[i], why[i] = _start_stop(guards, margins[:, i], y[i])
        act = ar[status == _RUN]
        K = np.empty((7, n, nx))
        it = 0
        while act.size:
            it += 1
            if deadline is not None and it % 16 == 0 and time.perf_counter() > deadline:
                status[act] = 1
                for i in act:
                    why[i] = ("failed", f"wall-clock budget exhausted: wall_budget = {wall_budget!r} s; "
                                        "stopped, not judged")
                break
            ya, ta, sa = y[act], t[act], seg[act]
            ppa, pca, ka = pp[act, sa], pc[act, sa], k[act]
            tn = tn_all[act, sa]
            ha = np.minimum(h[act], tn - ta)
            hit = ha >= tn - ta
            Ka = K[:, :act.size]
            Ka[0] = F[act]
            hc = ha[:, None]
            for s in range(1, 6):
                Ka[s] = _eval(fn, ya + hc * np.tensordot(_A[s, :s], Ka[:s], axes=(0, 0)), ppa, pca, ka, nx)[0]
            yn = ya + hc * np.tensordot(_B, Ka[:6], axes=(0, 0))
            Ka[6], dg = _eval(fn, yn, ppa, pca, ka, nx)
            nfev[act] += 6
            err = hc * np.tensordot(_E, Ka, axes=(0, 0))
            scale = atol + rtol * np.maximum(np.abs(ya), np.abs(yn))
            en = np.sqrt(np.mean((err / scale) ** 2, axis=1))
            ok = en < 1.0  # a non-finite estimate (a stage left the domain) is a rejection: h shrinks
            bad = ~np.isfinite(en)
            fac = np.where(en == 0.0, 10.0, 0.9 * np.where(en > 0, en, 1.0) ** -0.2)
            fac = np.where(ok, np.clip(fac, 0.2, 10.0), np.clip(fac, 0.2, 1.0))
            h[act] = np.minimum(ha * np.where(bad, 0.2, fac), max_step)
            acc = act[ok]
            if acc.size:
                tnew = np.where(hit[ok], tn[ok], ta[ok] + ha[ok])
                if G is not None:
                    _dense(samples, G, gnext, acc, ta[ok], ha[ok], ya[ok], Ka[:, ok], tnew)
                y[acc], t[acc], F[acc] = yn[ok], tnew, Ka[6, ok]
                mnew = _margins(guards, yn[ok].T, dg[:, ok])
                mold = margins[:, acc]
                margins[:, acc] = mnew
                fired = np.any(mnew <= 0.0, axis=0)
                nonfinite = ~np.all(np.isfinite(yn[ok]), axis=1)
                for q in np.flatnonzero(fired | nonfinite):
                    i = acc[q]
                    status[i] = 1
                    why[i] = (("failed", f"non-finite state {tuple(map(float, yn[ok][q]))}") if nonfinite[q]
                              else _first_crossed(guards, mold[:, q], mnew[:, q], yn[ok][q]))
                run = status[acc] == _RUN
                if bnd is not None:
                    inb = run & np.all(np.abs(yn[ok] - tgt[acc]) <= bnd, axis=1) & (seg[acc] >= last_seg[acc])
                    for i in acc[inb]:
                        status[i], why[i] = 1, ("settled", "entered the settling band about the target")
                    run &= ~inb
                crossed = hit[ok] & run
                fin = crossed & (tn[ok] >= t_end[acc])
                for i in acc[fin]:
                    status[i], why[i] = 1, ("ok", "reached t_end")
                sw = acc[crossed & ~fin]
                if sw.size:  # segment switch: new parameters, the stop tests of the new stage
                    seg[sw] += 1
                    h[sw] = min(h0, max_step)  # a discontinuity: restart the step-size control
                    F[sw], Ds = _eval(fn, y[sw], pp[sw, seg[sw]], pc[sw, seg[sw]], k[sw], nx)
                    nfev[sw] += 1
                    ms = _margins(guards, y[sw].T, Ds)
                    margins[:, sw] = ms
                    for q in np.flatnonzero(np.any(ms <= 0.0, axis=0)):
                        status[sw[q]], why[sw[q]] = 1, _start_stop(guards, ms[:, q], y[sw[q]])
            steps[act] += 1
            under = ~ok & (h[act] < 1e-14 * np.maximum(1.0, t[act]))
            over = steps[act] > max_steps
            for q in np.flatnonzero((under | over) & (status[act] == _RUN)):
                i = act[q]
                status[i] = 1
                why[i] = ("failed", "step size underflow (the state or the law is near a singularity)" if under[q]
                          else f"evaluation budget exhausted: more than {max_steps} step attempts "
                               "(the integrator is crawling)")
            act = act[status[act] == _RUN]
    return [_raw(i, lanes, segs, seg, G, samples, t, y, why, nfev) for i in range(n)]


def _margins(guards, yT, D):
    return np.array([np.broadcast_to(np.asarray(g.margin(yT, D), float), yT.shape[1:]) for g in guards])


def _start_stop(guards, m, y):
    if not np.all(np.isfinite(y)):
        return ("failed", f"non-finite state {tuple(map(float, y))}")
    j = int(np.flatnonzero(m <= 0.0)[0])
    return (guards[j].status, guards[j].describe(y))


def _first_crossed(guards, mold, mnew, y):
    """The guard crossed first within the step (linear interpolation of its margin)."""
    fired = np.flatnonzero(mnew <= 0.0)
    frac = [(mold[j] / (mold[j] - mnew[j]) if np.isfinite(mold[j]) and mold[j] > mnew[j] else 1.0) for j in fired]
    j = int(fired[int(np.argmin(frac))])
    return (guards[j].status, guards[j].describe(y))


def _raw(i, lanes, segs, seg, G, samples, t, y, why, nfev):
    sc, pl, y0 = lanes[i]
    ev = np.array([s.t0 for s, _, _ in segs[i][1:]])
    status, message = why[i]
    got = np.empty(0, bool) if G is None else np.isfinite(samples[i, :, 0]) & (G < t[i])
    ts = np.empty(0) if G is None else G[got]
    ys = np.empty((0, len(y0))) if G is None else samples[i][got]
    ts, ys = np.append(ts, t[i]), np.vstack([ys, y[i]])
    segidx = np.searchsorted(ev, ts, side="right")
    segidx[-1] = seg[i]
    if status != "ok":
        sg = segs[i][seg[i]][0]
        message = (f"{message} in segment {seg[i]} (stage {sg.stage.name!r}, {sg.t0:g} s to {sg.t1:g} s) "
                   f"at t = {t[i]:.6g} s")
    return {"ts": ts, "segidx": segidx, "ys": ys, "y_end": y[i].copy(),
            "t_stop": float(t[i]), "status": status, "message": message, "nfev": int(nfev[i]),
            "segments": segs[i], "scenario": sc, "plant": pl, "y0": y0}


def _dense(samples, G, gnext, acc, t0, h, y0, K, t1):
    """Fill grid samples in ``(t0, t1]`` of the accepted lanes from the RK45 dense output."""
    Q = np.einsum("sni,sj->nij", K, _P)  # (na, states, 4)
    g = gnext[acc]
    while True:
        gi = np.minimum(g, G.size - 1)
        need = (g < G.size) & (G[gi] <= t1 + 1e-12 * np.maximum(1.0, np.abs(t1)))
        if not need.any():
            break
        idx = np.nonzero(need)[0]
        th = (G[gi[idx]] - t0[idx]) / h[idx]
        pw = np.stack([th, th ** 2, th ** 3, th ** 4], axis=1)
        samples[acc[idx], gi[idx]] = y0[idx] + h[idx, None] * np.einsum("nij,nj->ni", Q[idx], pw)
        g[idx] += 1
    gnext[acc] = g


def run_lanes(loop, lanes, request) -> list:
    """Every lane ``(scenario, plant, y0)`` in one :func:`run_batch`, as :class:`~.lanes.Lane` records."""
    from .lanes import Lane
    r = request
    horizon = max(sc.t_end for sc, _, _ in lanes)
    raws = run_batch(loop, lanes, grid=r.grid, rtol=r.rtol, atol=r.atol, max_step=r.max_step, band=r.band,
                     target=r.target, delta_low=r.delta_low, wall_budget=r.wall_budget,
                     max_steps=r.nfev(horizon) // 7)
    return [Lane(w["scenario"], w["plant"], w["y0"], w["segments"], w["ts"], w["segidx"], w["ys"], w["y_end"],
                 w["t_stop"], w["status"], w["message"], w["nfev"]) for w in raws]
