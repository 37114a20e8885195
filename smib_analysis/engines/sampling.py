"""From an engine's raw lane (times, segment indices, integrated states) to the sampled columns of a result.

Shared by both engines so that a lane's outputs (what the controller saw, the
inputs, the actual stage's powers and ``V_t``) are computed the same way
whichever engine integrated it: with the closed loop's compiled ``outputs``
(numpy backend, all samples of a lane at once).  With actuator limits the held
``B_L`` and the clipped ``u_f`` are what is reported.  Samples where the state or
an output is not finite (the singular set, a blow-up) are dropped, so no returned
array holds NaN or inf; the lane's message says where the run stopped.
"""

from __future__ import annotations

import numpy as np

from ..saturation import limit_time_of_modes
from .result import COLUMNS, STATE_COLUMNS

__all__ = ["assemble_lane", "dense_samples"]


def dense_samples(pieces, grid, segs):
    """``(ts, segidx, ys)`` of the events engine's pieces: each segment's start, grid points, end.

    ``pieces``: ``[(iseg, t_a, t_b, dense, y_b, mode)]`` in time order.  Event times appear
    twice (end of one segment, start of the next: the stage changes there).
    """
    ts_all, seg_all, ys_all = [], [], []
    by_seg: dict[int, list] = {}
    for p in pieces:
        by_seg.setdefault(p[0], []).append(p)
    for iseg, ps in by_seg.items():
        t0, t1 = segs[iseg][0].t0, ps[-1][2]
        if t1 <= t0:  # stopped at the segment's start (a stop test already true there)
            ts, ys = np.array([t0]), np.array(ps[-1][4], float).reshape(1, 4)
        else:
            inner = np.empty(0) if grid is None else grid[(grid > t0) & (grid < t1)]
            ts = np.concatenate(([t0], inner, [t1]))
            ys = np.empty((ts.size, 4))
            for _, ta, tb, sol, yb, _ in ps:
                sel = (ts >= ta) & (ts <= tb)
                if sel.any() and sol is not None:
                    ys[sel] = sol(ts[sel]).T
                ys[ts == tb] = yb
        ts_all.append(ts)
        seg_all.append(np.full(ts.size, iseg))
        ys_all.append(ys)
    if not ts_all:
        return np.empty(0), np.empty(0, int), np.empty((0, 4))
    return np.concatenate(ts_all), np.concatenate(seg_all), np.concatenate(ys_all)


def assemble_lane(loop, plant, segs, ts, segidx, ys, *, y_end, t_stop, status, message, nfev, scenario,
                  y0, modes=(), switches=0, outputs=True) -> dict:
    """One lane of :func:`smib_analysis.engines.result.stack` from integrated states ``ys`` (deviation speed).

    Parameters
    ----------
    segs : list
        ``loop.segments(scenario, plant)``: ``(segment, pp, pc)`` per interval.
    ts, segidx, ys : arrays (N,), (N,), (N, 4)
        Sample times (s), segment index and integrated state of each sample.
    y_end : array (4,)
        Integrated state at ``t_stop``.
    modes : sequence of (t_a, t_b, mode)
        Limit modes of the integrated pieces (for ``limit_time``).
    """
    ws = plant.omega_s
    lim = loop.limits
    ys = np.array(ys, float).reshape(-1, 4)
    if lim is not None:  # the held state: excursions past a bound are O(atol) integration error
        ys[:, 3] = np.clip(ys[:, 3], lim.bl_min, lim.bl_max)
    keep = np.all(np.isfinite(ys), axis=1)
    cols = COLUMNS if outputs else STATE_COLUMNS
    block = np.empty((ts.size, len(cols)))
    block[:, 0], block[:, 1], block[:, 2:6] = ts, segidx, ys
    block[:, 3] += ws
    if outputs and ts.size:
        out = _outputs(loop, segs, segidx, ys)
        uf = out[:, 4:5] if lim is None else np.clip(out[:, 4:5], lim.uf_min, lim.uf_max)
        out = np.concatenate([out[:, :4], uf, out[:, 4:]], axis=1)  # x, u_f, u_f_cmd, u_r, powers, V_t
        block[:, 6:] = out
        keep &= np.all(np.isfinite(out), axis=1)
    y0 = np.asarray(y0, float)
    eq = {"delta": float(y0[0]), "omega": float(y0[1] + ws), "E": float(y0[2]), "B_L": float(y0[3])}
    if segs:
        o = loop.outputs(y0, segs[0][1], segs[0][2])
        eq.update(u_f=float(o["u_f_cmd"]), u_r=float(o["u_r"]), V_t=float(o["V_t"]), P_E=float(o["P_E"]))
    seg_info = [{"t0": s.t0, "t1": s.t1, "stage": s.stage.name, "V_th": s.stage.V_th, "X_th": s.stage.X_th,
                 "P_m": s.pm_factor * plant.P_m, "location": s.stage.location, "reactance": s.stage.reactance}
                for s, _, _ in segs[:int(segidx.max()) + 1 if segidx.size else 1]]
    final = np.array(y_end, float)
    final[1] += ws
    return {"data": block[keep], "final": final, "status": status, "message": message, "t_stop": float(t_stop),
            "nfev": int(nfev), "segments": seg_info, "events": [e.as_dict() for e in scenario.events],
            "limit_time": {} if lim is None else limit_time_of_modes(modes), "limit_switches": int(switches),
            "equilibrium": eq,
            "scenario": scenario.name}


def _outputs(loop, segs, segidx, ys):
    """Outputs of every sample ``(N, 10)`` with each sample's segment vectors (numpy backend)."""
    fn = loop.functions("numpy").outputs
    pp = np.array([s[1] for s in segs])[segidx]
    pc = np.array([s[2] for s in segs])[segidx]
    k = np.asarray(loop.k, float)
    with np.errstate(all="ignore"):
        vals = fn(ys.T, pp.T, pc.T, np.broadcast_to(k[:, None], (k.size, ys.shape[0])))
        return np.array(np.broadcast_arrays(*[np.asarray(v, float) for v in vals])).T.reshape(ys.shape[0], -1)
