"""Performance metrics of a simulated response: peaks, overshoot, settling time, effort, voltage dip.

Definitions (``t0`` = the first event time, ``y0`` = the value at ``t = 0``, the
pre-event equilibrium; ``y_f`` = the last sample, the final value):

peak deviation
    the signed ``y - y0`` of largest magnitude over ``t >= t0``.
final offset
    ``y_f - y0``.
settling time (``band`` = 0.02 or 0.05)
    the band is relative to the largest deviation from the final value,
    ``A = max_{t >= t0} |y - y_f|``: the settling time is the time, counted from
    ``t0``, after which ``|y - y_f| <= band * A`` for good (linear interpolation of
    the crossing).  For a step from ``y0`` to ``y_f`` with less than 100 % overshoot
    ``A = |y_f - y0|``, the classic definition.  ``nan`` when the response leaves
    the band within the last 5 % of the horizon (not settled within it) or the
    run stopped early.
overshoot (a fraction, not %)
    if the response has a net change (``|y_f - y0| > 0.1 A``, :data:`STEP_RATIO`): the classic
    step overshoot ``max(0, max (y - y_f) sign(y_f - y0)) / |y_f - y0|``; otherwise
    (a disturbance the system recovers from) the largest excursion past ``y_f``
    on the side opposite to the peak deviation, after the peak, relative to the peak:
    ``max_{t > t_peak} (-(y - y_f) sign(peak)) / |peak|`` (0 if it never crosses).
control effort
    peak and time integral of ``|u_f - u_f0|`` (pu, pu s) and ``|B_L - B_L0|``
    with ``B_L0`` the equilibrium ``B_L = B_C`` (pu, pu s).

Units follow the signals: rad for ``delta``, rad/s for ``omega - omega_s``, pu for
``V_t`` and ``P_E``; times in s.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["settling_time", "settled_after", "overshoot", "peak_deviation", "signal_metrics", "control_effort",
           "result_metrics", "exact_metrics", "stored_exact", "BANDS", "UNSETTLED_TAIL", "STEP_RATIO"]

#: settling bands (fractions of the largest deviation from the final value)
BANDS = (0.02, 0.05)
#: a net change larger than STEP_RATIO times the largest deviation makes a response a "step"
STEP_RATIO = 0.1
#: a response that leaves the band in the last UNSETTLED_TAIL of the horizon has not settled
UNSETTLED_TAIL = 0.05


def _after(t, y, t0):
    t, y = np.asarray(t, float), np.asarray(y, float)
    m = t >= t0
    return t[m], y[m]


def settling_time(t, y, band: float = 0.02, t0: float = 0.0, y_final: float | None = None) -> float:
    """Settling time (s, from ``t0``) into ``band`` times the largest deviation from the final value."""
    t, y = _after(t, y, t0)
    if t.size < 2 or not np.all(np.isfinite(y)):
        return math.nan
    yf = y[-1] if y_final is None else y_final
    dev = np.abs(y - yf)
    amp = dev.max()
    if amp == 0.0:
        return 0.0
    ts = settled_after(t, dev, band * amp, t0, UNSETTLED_TAIL)
    return math.nan if ts is None else ts


def settled_after(t, dev, lim: float, t0: float, tail: float) -> float | None:
    """Time (s, from ``t0``) after which ``dev <= lim`` holds to the end of ``t``; ``None`` if it never does.

    The last exit is interpolated linearly between the sample outside and the next one inside;
    0.0 when ``dev`` never exceeds ``lim``; ``None`` when it is outside at the last sample or
    enters only in the last ``tail`` fraction of the window (a crossing there is not settling).
    """
    out = np.nonzero(dev > lim)[0]
    if out.size == 0:
        return 0.0
    i = out[-1]
    if i == t.size - 1:
        return None
    # crossing of dev = lim between samples i (outside) and i + 1 (inside)
    d0, d1 = dev[i], dev[i + 1]
    ts = t[i] + (t[i + 1] - t[i]) * (d0 - lim) / (d0 - d1) if d0 != d1 else t[i + 1]
    if ts > t[-1] - tail * (t[-1] - t[0]):
        return None
    return float(ts - t0)


def peak_deviation(t, y, t0: float = 0.0, y0: float | None = None) -> float:
    """The signed ``y - y0`` of largest magnitude for ``t >= t0`` (units of ``y``)."""
    t_all, y_all = np.asarray(t, float), np.asarray(y, float)
    ref = y_all[0] if y0 is None else y0
    _, ya = _after(t_all, y_all, t0)
    d = ya - ref
    return float(d[np.argmax(np.abs(d))]) if d.size else math.nan


def overshoot(t, y, t0: float = 0.0, y0: float | None = None) -> float:
    """Overshoot as a fraction (see the module docstring for the two cases)."""
    t_all, y_all = np.asarray(t, float), np.asarray(y, float)
    ref = y_all[0] if y0 is None else y0
    ta, ya = _after(t_all, y_all, t0)
    if ya.size < 2 or not np.all(np.isfinite(ya)):
        return math.nan
    yf = ya[-1]
    amp = np.abs(ya - yf).max()
    step = yf - ref
    if abs(step) > STEP_RATIO * amp:
        return float(max(0.0, np.max((ya - yf) * np.sign(step))) / abs(step))
    d = ya - yf
    k = int(np.argmax(np.abs(d)))
    if d[k] == 0.0:
        return 0.0
    rest = -d[k + 1:] * np.sign(d[k])
    return float(max(0.0, rest.max()) / abs(d[k])) if rest.size else 0.0


def signal_metrics(t, y, t0: float = 0.0, y0: float | None = None, stopped_early: bool = False) -> dict:
    """All metrics of one signal: ``peak_deviation, max, min, final, final_offset, overshoot, settling_2, settling_5``."""
    y = np.asarray(y, float)
    if y.size == 0:  # no sample kept (a lane stopped at t = 0 where its outputs are undefined)
        return {k: math.nan for k in ("max", "min", "final", "final_offset", "peak_deviation", "overshoot")
                + tuple(f"settling_{round(b * 100)}" for b in BANDS)}
    ref = y[0] if y0 is None else y0
    out = {"max": float(np.nanmax(y)), "min": float(np.nanmin(y)), "final": float(y[-1]),
           "final_offset": float(y[-1] - ref), "peak_deviation": peak_deviation(t, y, t0, ref),
           "overshoot": overshoot(t, y, t0, ref)}
    for b in BANDS:
        out[f"settling_{round(b * 100)}"] = math.nan if stopped_early else settling_time(t, y, b, t0)
    return out


def control_effort(t, u, u0: float) -> tuple[float, float]:
    """``(max |u - u0|, integral of |u - u0| dt)`` (units of ``u``, and ``u`` times s)."""
    t, d = np.asarray(t, float), np.abs(np.asarray(u, float) - u0)
    if d.size == 0:
        return math.nan, math.nan
    if t.size < 2:
        return float(d.max()) if d.size else math.nan, 0.0
    return float(d.max()), float(np.sum(0.5 * (d[1:] + d[:-1]) * np.diff(t)))


def _nan_max(y) -> float:
    """``nanmax`` of ``y``, NaN for an empty (or all-NaN) array instead of an error."""
    y = np.asarray(y, float)
    return float(np.nanmax(y)) if np.any(np.isfinite(y)) else math.nan


def exact_metrics(result) -> dict:
    """``{"result": result_metrics(...), "extra": e_*, bl_* signal metrics}`` of a one-lane result's samples.

    What the events engine stores per lane (``SimulationResult(exact=...)``), computed from its
    dense output on the fixed metric grid (:func:`smib_analysis.engines.metric_grid`).
    """
    t0 = result.events[0]["t"] if result.events else 0.0
    early = result.status != "ok"
    extra = {}
    for prefix, y in (("e", result.E), ("bl", result.B_L)):
        for k, v in signal_metrics(result.t, y, t0, stopped_early=early).items():
            extra[f"{prefix}_{k}"] = v
    return {"result": result_metrics(result), "extra": extra}


def stored_exact(result) -> dict | None:
    """The engine's metrics of a one-lane ``result`` (:func:`exact_metrics`), or ``None`` (then: the samples)."""
    lanes = getattr(result, "_lanes", None)
    if not lanes or result.n_lanes != 1:
        return None
    return (lanes.get("exact") or [None])[0]


def result_metrics(result) -> dict:
    """Flat metrics dict of a :class:`~smib_analysis.results.SimulationResult`.

    Keys: ``delta_max, delta_min, delta_final`` (rad), ``omega_dev_max`` (max
    ``|omega - omega_s|``, rad/s), ``vt_min`` (pu), ``settling_time_delta`` (2 % band, s),
    ``settling_time_delta_5``, ``synchronism`` (bool or None), ``uf_min, uf_max,
    bl_min, bl_max`` (pu), ``uf_effort_peak, uf_effort_integral, bl_effort_peak,
    bl_effort_integral`` and ``<signal>_<metric>`` for ``delta``, ``omega`` (deviation),
    ``vt``, ``pe`` (``P_E``) with the metrics of :func:`signal_metrics`; plus
    ``status``, ``t_stop`` and the limit times.

    A lane simulated by the events engine with outputs carries these metrics computed from the
    integrator's dense output on a fixed 1 ms grid (:func:`smib_analysis.engines.metric_grid`),
    independent of the output step ``dt_out``; they are returned as they are.  Otherwise (the
    batch engine) they are computed from the output samples.
    """
    stored = stored_exact(result)
    if stored is not None:
        return dict(stored["result"])
    r = result
    t0 = r.events[0]["t"] if r.events else 0.0
    early = r.status != "ok"
    eq = r.equilibrium
    m = {"status": r.status, "synchronism": r.synchronism, "t_stop": r.t_stop}
    sigs = {"delta": r.delta, "omega": r.speed_deviation, "vt": r.V_t, "pe": r.P_E}
    for name, y in sigs.items():
        for k, v in signal_metrics(r.t, y, t0, stopped_early=early).items():
            m[f"{name}_{k}"] = v
    m.update(delta_max=m["delta_max"], delta_min=m["delta_min"], delta_final=m["delta_final"],
             omega_dev_max=_nan_max(np.abs(r.speed_deviation)), vt_min=m["vt_min"],
             settling_time_delta=m["delta_settling_2"], settling_time_delta_5=m["delta_settling_5"],
             uf_min=-_nan_max(-np.asarray(r.u_f, float)), uf_max=_nan_max(r.u_f),
             bl_min=-_nan_max(-np.asarray(r.B_L, float)), bl_max=_nan_max(r.B_L))
    m["uf_effort_peak"], m["uf_effort_integral"] = control_effort(r.t, r.u_f, eq["u_f"])
    m["bl_effort_peak"], m["bl_effort_integral"] = control_effort(r.t, r.B_L, eq["B_L"])
    for k, v in r.limit_time.items():
        m[f"limit_time_{k}"] = v
    return m
