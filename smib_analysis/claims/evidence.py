"""Evidence for the claims ledger, read off results objects (no physics is recomputed here).

* :func:`window_metrics` -- what the time-domain claims read from one run, up to the
  figures' horizon: completion, peak deviations, settling times (band of
  :mod:`.criteria`, with its absolute floor), offsets at the horizon, the power angle's
  range and the ``V_t`` excursions per network stage;
* :func:`similarity` -- relative distance of two time histories up to the horizon;
* :func:`linear_summary` -- least stable real part and least damping ratio of a modal result;
* :func:`law_complexity` -- several proxies of a law's complexity;
* :func:`variant_evidence` -- the dict one variant's claims read (see :mod:`.ledger`).

Also :func:`run_metrics` (the general metrics of :mod:`smib_analysis.metrics` plus those of
``E`` and ``B_L``), shown in the report's metrics tables.
"""

from __future__ import annotations

import math

import numpy as np

from . import criteria as K

__all__ = ["run_metrics", "window_metrics", "convergence", "CONVERGED", "reread", "WINDOW_PARAMETERS",
           "ASYMPTOTIC_PARAMETERS", "settle_time", "similarity", "SIGNALS", "linear_summary",
           "law_complexity", "complexity_proxies", "variant_evidence", "PROXIES"]

#: the signals of the claims: name -> (getter, key of the pre-event value in ``result.equilibrium``)
SIGNALS = {
    "delta": (lambda r: r.delta, "delta"),
    "omega": (lambda r: r.speed_deviation, None),
    "E": (lambda r: r.E, "E"),
    "B_L": (lambda r: r.B_L, "B_L"),
    "P_E": (lambda r: r.P_E, "P_E"),
    "V_t": (lambda r: r.V_t, "V_t"),
}
#: complexity proxies: key -> (description, unit)
PROXIES = {
    "operations": ("SymPy count_ops of the law as derived (both inputs)", "operations"),
    "terms": ("additive terms at every level of the law's expression tree", "terms"),
    "operations_cse": ("operations after common-subexpression elimination (what a code generator evaluates)",
                       "operations"),
    "design_constants": ("design constants (gains) to choose", "constants"),
    "full_state_model": ("needs every state x1..x4 and the full model f(x), g(x) (1 = yes)", "-"),
}


def run_metrics(result) -> dict:
    """Metrics of one simulation (units as :mod:`smib_analysis.metrics`; ``e_*``, ``bl_*`` in pu)."""
    from ..metrics import result_metrics, signal_metrics, stored_exact

    m = dict(result_metrics(result))
    stored = stored_exact(result)
    if stored is not None:  # from the dense output (smib_analysis.engines.metric_grid)
        for k, v in stored["extra"].items():
            m.setdefault(k, v)
        return m
    t0 = result.events[0]["t"] if result.events else 0.0
    early = result.status != "ok"
    for prefix, y in (("e", result.E), ("bl", result.B_L)):
        for k, v in signal_metrics(result.t, y, t0, stopped_early=early).items():
            m.setdefault(f"{prefix}_{k}", v)
    return m


def settle_time(t, y, y0: float, t0: float, horizon: float, floor: float, band: float = K.SETTLE_BAND,
                stopped: bool = False, tail: float = K.UNSETTLED_TAIL) -> float:
    """Settling time (s, from ``t0``) into ``max(band * A, floor)`` about ``y0`` (see :mod:`.criteria`).

    ``A`` is the largest ``|y - y0|`` on ``[t0, horizon]``; ``inf`` when the signal is outside the
    band at the horizon, leaves it in the last :data:`~.criteria.UNSETTLED_TAIL` of the window,
    or the run stopped before the horizon (``stopped``).
    """
    t, y = np.asarray(t, float), np.asarray(y, float)
    m = (t >= t0) & (t <= horizon + 1e-9)
    t, y = t[m], y[m]
    if stopped or t.size < 2 or not np.all(np.isfinite(y)):
        return math.inf
    from ..metrics import settled_after

    dev = np.abs(y - y0)
    ts = settled_after(t, dev, max(band * float(dev.max()), floor), t0, tail)
    return math.inf if ts is None else ts


def _stage_dev(result, vt0, t0, horizon, stages, exclude=False):
    """max |V_t - V_t0| (pu) on [t0, horizon] in the segments whose stage is (not) in ``stages``; None if none."""
    t, vt, seg = np.asarray(result.t, float), np.asarray(result.V_t, float), np.asarray(result.segment, int)
    names = np.array([s["stage"] for s in result.segments], dtype=object)
    inside = np.isin(names[seg], list(stages))
    sel = (t >= t0) & (t <= horizon + 1e-9) & (~inside if exclude else inside)
    return float(np.max(np.abs(vt[sel] - vt0))) if sel.any() else None


def window_metrics(result, horizon: float, crit: dict | None = None) -> dict:
    """What the time-domain claims read from ``result`` up to ``horizon`` (s).

    Keys: ``status``, ``message``, ``t_stop`` (s), ``completed`` (reached its ``t_end`` with
    status ``ok``), ``reached_horizon``; per signal ``s`` of :data:`SIGNALS`: ``s_peak`` (signed
    largest deviation from the pre-event value after the first event), ``s_settle`` (s,
    :func:`settle_time`), ``s_final`` (offset at the last sample up to the horizon); ``delta_max``,
    ``delta_min`` (rad, whole run up to the horizon); ``vt_dev_open`` (max ``|V_t - V_t0|`` while
    the line is open, ``None`` without such a stage) and ``vt_dev_other`` (after the first event,
    outside the fault and the open line), in pu.  ``crit`` overrides the criterion parameters
    ``SETTLE_BAND``, ``TOL_FINAL`` and ``UNSETTLED_TAIL`` (:data:`~.criteria.PARAMETERS`).
    """
    crit = crit or {}
    band = crit.get("SETTLE_BAND", K.SETTLE_BAND)
    floor = crit.get("TOL_FINAL")
    tail = crit.get("UNSETTLED_TAIL", K.UNSETTLED_TAIL)
    t = np.asarray(result.t, float)
    t0 = result.events[0]["t"] if result.events else 0.0
    reached = bool(result.t_stop >= horizon - 1e-9)
    out = {"status": result.status, "message": result.message, "t_stop": float(result.t_stop),
           "completed": result.status == "ok", "reached_horizon": reached, "horizon": float(horizon)}
    w = t <= horizon + 1e-9
    eq = result.equilibrium
    for name, (get, ref) in SIGNALS.items():
        y = np.asarray(get(result), float)
        y0 = 0.0 if ref is None else float(eq[ref])
        after = w & (t >= t0)
        d = y[after] - y0
        out[f"{name}_peak"] = float(d[np.argmax(np.abs(d))]) if d.size else math.nan
        out[f"{name}_final"] = float(y[w][-1] - y0) if w.any() else math.nan
        out[f"{name}_settle"] = settle_time(t, y, y0, t0, horizon, K.SETTLE_FLOOR[name] if floor is None else floor,
                                            band=band, stopped=not reached, tail=tail)
    dw = np.asarray(result.delta, float)[w]
    out["delta_max"], out["delta_min"] = float(np.max(dw)), float(np.min(dw))
    out["vt_dev_open"] = _stage_dev(result, eq["V_t"], t0, horizon, ("line_open",))
    out["vt_dev_other"] = _stage_dev(result, eq["V_t"], t0, horizon, ("fault", "line_open"), exclude=True)
    return out


def similarity(a, b, horizon: float | None = None, others=()) -> dict:
    """Relative distance of two runs on the same grid up to ``horizon`` (s), per signal of :data:`SIGNALS`.

    ``d = ||y_a - y_b||_2 / S`` with ``y_0`` the pre-event value and the scale
    ``S = max_k ||y_k - y_0||_2`` over ``a``, ``b`` **and** ``others`` (the other laws drawn in
    the same figure panel: for the ledger, the backstepping law of (19)).  0 means identical
    histories.  Normalising by the panel's largest response, not by the pair's own, keeps a
    response held flat from scoring 1 ("maximally different") against one that barely moves:
    the distance is what a reader sees on the figure's scale.  (With the pair's own scale, or
    the sum of both deviations, a flat response is at distance 1 from *any* moving one.)
    A run that did not complete, or grids that differ, give ``inf``; ``others`` that did not
    complete or are on another grid are left out of the scale.

    Returns
    -------
    dict
        ``{"signals": {name: d}, "max": max d}``.
    """
    same = (a.status == "ok" and b.status == "ok" and a.t.shape == b.t.shape and np.allclose(a.t, b.t))
    w = None if not same else (np.ones(a.t.shape, bool) if horizon is None else a.t <= horizon + 1e-9)
    out = {}
    for name, (get, ref) in SIGNALS.items():
        if not same:
            out[name] = math.inf
            continue
        y0 = 0.0 if ref is None else a.equilibrium[ref]
        ya, yb = np.asarray(get(a), float)[w], np.asarray(get(b), float)[w]
        scale = max(np.linalg.norm(ya - y0), np.linalg.norm(yb - y0))
        for o in others:
            if o.status == "ok" and o.t.shape == a.t.shape and np.allclose(o.t, a.t):
                scale = max(scale, float(np.linalg.norm(np.asarray(get(o), float)[w] - y0)))
        out[name] = float(np.linalg.norm(ya - yb) / scale) if scale > 0 else 0.0
    return {"signals": out, "max": max(out.values()) if out else math.inf}


#: outcome of :func:`convergence` for a run that converged
CONVERGED = "converged"


def convergence(result, crit: dict | None = None) -> dict:
    """Whether ``result`` converges to its pre-event ``x_e``, judged on the run up to the long horizon.

    The asymptotic criterion of :mod:`.criteria` ("Asymptotic claims"): per signal of :data:`SIGNALS`
    the time ``t_in`` (s, absolute, interpolated) from which ``|y - y_e|`` stays within its absolute
    band :data:`~.criteria.CONVERGENCE_BAND` (scaled by ``crit["CONVERGENCE_BAND"] / 1e-3``) to the
    horizon ``crit["LONG_HORIZON"]`` (default :data:`~.criteria.LONG_HORIZON`; the run is read up to
    it), and the residual motion ``rest`` (max ``|y - y_e|`` over the last :data:`~.criteria.REST_WINDOW`
    s).  No tail rule: a run inside its band at the horizon and at rest has converged, however late it
    entered.

    Returns
    -------
    dict
        ``status`` (the run's), ``message``, ``t_stop`` (s), ``horizon`` (s), ``delta_min``,
        ``delta_max`` (rad, whole run), and per signal ``s``: ``s_outcome`` -- ``"converged"``,
        ``"stopped"`` (the run ended before the horizon: lost synchronism, resonance, singular
        law or failure), ``"diverging"`` (outside its band at the horizon and growing over the
        last window), ``"still moving"`` (outside its band, not growing; or inside, not at rest)
        -- ``s_t_in`` (s or ``None``), ``s_rest`` and ``s_final`` (the signal's unit), ``s_band``.
    """
    crit = crit or {}
    horizon = float(crit.get("LONG_HORIZON", K.LONG_HORIZON))
    scale = float(crit.get("CONVERGENCE_BAND", K.CONVERGENCE_BAND["delta"])) / K.CONVERGENCE_BAND["delta"]
    rest_frac = float(crit.get("REST_FRACTION", K.REST_FRACTION))
    t = np.asarray(result.t, float)
    w = t <= horizon + 1e-9
    t = t[w]
    reached = bool(result.t_stop >= horizon - 1e-9) and result.status in ("ok", "settled")
    out = {"status": result.status, "message": result.message, "t_stop": float(min(result.t_stop, horizon)),
           "horizon": horizon, "reached": reached}
    dw = np.asarray(result.delta, float)[w]
    out["delta_max"], out["delta_min"] = float(np.max(dw)), float(np.min(dw))
    last = t >= t[-1] - K.REST_WINDOW
    prev = (t >= t[-1] - 2 * K.REST_WINDOW) & ~last
    eq = result.equilibrium
    for name, (get, ref) in SIGNALS.items():
        band = K.CONVERGENCE_BAND[name] * scale
        y = np.asarray(get(result), float)[w]
        dev = np.abs(y - (0.0 if ref is None else float(eq[ref])))
        fin = bool(np.all(np.isfinite(dev)))
        out[f"{name}_band"] = band
        out[f"{name}_final"] = float(dev[-1]) if fin else math.inf
        out[f"{name}_rest"] = float(dev[last].max()) if fin else math.inf
        t_in = None
        if fin:
            outside = np.nonzero(dev > band)[0]
            if outside.size == 0:
                t_in = float(t[0])
            elif outside[-1] < dev.size - 1:
                i = outside[-1]
                d0, d1 = dev[i], dev[i + 1]
                t_in = float(t[i] + (t[i + 1] - t[i]) * (d0 - band) / (d0 - d1)) if d0 != d1 else float(t[i + 1])
        out[f"{name}_t_in"] = t_in
        if not reached:
            o = "stopped"
        elif t_in is None:
            grow = fin and prev.any() and dev[last].max() > dev[prev].max()
            o = "diverging" if grow or not fin else "still moving"
        elif out[f"{name}_rest"] > rest_frac * band:
            o = "still moving"
        else:
            o = CONVERGED
        out[f"{name}_outcome"] = o
    return out


#: criterion parameters read by :func:`window_metrics` / :func:`similarity` and by :func:`convergence`
WINDOW_PARAMETERS = ("FIGURE_HORIZON", "SETTLE_BAND", "TOL_FINAL", "UNSETTLED_TAIL")
ASYMPTOTIC_PARAMETERS = ("LONG_HORIZON", "CONVERGENCE_BAND", "REST_FRACTION")


def reread(ev: dict, sims: dict, long_sims: dict | None, crit: dict, controllers=None,
           pair=("backstepping_like", "immersion_invariance"), scale_with=("backstepping",)) -> dict:
    """``ev`` with the criterion parameters ``crit``: the parts they change re-read off the stored runs.

    No simulation: the window metrics and similarities are recomputed from ``sims`` when ``crit``
    has a :data:`WINDOW_PARAMETERS` entry, the convergence from ``long_sims`` when it has an
    :data:`ASYMPTOTIC_PARAMETERS` entry; the rest of ``ev`` is shared.  ``controllers`` limits the
    re-read window metrics to those laws (default: every one).
    """
    out = dict(ev)
    out["criteria"] = dict(crit)
    if any(k in WINDOW_PARAMETERS for k in crit):
        horizon = float(crit.get("FIGURE_HORIZON", ev.get("horizon", K.FIGURE_HORIZON)))
        out["horizon"] = horizon
        out["cases"] = {case: {n: window_metrics(r, horizon, crit) for n, r in by.items()
                               if controllers is None or n in controllers} for case, by in sims.items()}
        out["similarity"] = {case: similarity(by[pair[0]], by[pair[1]], horizon,
                                              [by[n] for n in scale_with if n in by])
                             for case, by in sims.items() if pair[0] in by and pair[1] in by}
    if long_sims is not None and any(k in ASYMPTOTIC_PARAMETERS for k in crit):
        out["asymptotic"] = {case: {n: convergence(r, crit) for n, r in by.items()} for case, by in long_sims.items()}
    return out


def linear_summary(modal) -> dict:
    """``{"max_real": largest Re λ (1/s), "min_damping": least ζ (-)}`` of a :class:`ModalResult`."""
    lam = np.asarray(modal.eigenvalues)
    return {"max_real": float(np.max(lam.real)), "min_damping": float(np.min(modal.zeta))}


def complexity_proxies(controller) -> dict:
    """The :data:`PROXIES` of ``controller``'s law (``controller.law()``, both components)."""
    import sympy as sp

    from .. import symbols as S

    law = list(controller.law())
    reps, reduced = sp.cse(law)
    used = set().union(*(e.free_symbols for e in law))
    return {"operations": int(sum(sp.count_ops(e) for e in law)),
            "terms": int(sum(len(a.args) for e in law for a in sp.preorder_traversal(e) if a.is_Add)),
            "operations_cse": int(sum(sp.count_ops(r) for _, r in reps) + sum(sp.count_ops(r) for r in reduced)),
            "design_constants": len(controller.gains.values()),
            "full_state_model": int(set(S.X) <= used)}


def law_complexity(controller) -> int:
    """Number of SymPy operations (``count_ops``) of ``controller.law()`` (both components)."""
    import sympy as sp

    return int(sum(sp.count_ops(e) for e in controller.law()))


def variant_evidence(sims: dict, horizon: float, linear: dict, lyapunov: dict | None, complexity: dict | None,
                     pair=("backstepping_like", "immersion_invariance"), long_sims: dict | None = None,
                     crit: dict | None = None, scale_with=("backstepping",)) -> dict:
    """The evidence dict of one variant (see :mod:`smib_analysis.claims.ledger`).

    Parameters
    ----------
    sims : dict
        ``{case: {controller: SimulationResult}}`` of this variant.
    horizon : float
        The figures' horizon (s) up to which the time-domain claims are judged.
    linear : dict
        ``{controller: linear_summary}`` of this variant's closed loops at ``x_e``.
    lyapunov, complexity : dict or None
        The symbolic evidence, for variants of the model it was derived on (``None``: absent).
    long_sims : dict, optional
        ``{case: {controller: SimulationResult}}`` of the runs continued to the long horizon
        (:data:`~.criteria.LONG_HORIZON`): the asymptotic claims' evidence ``"asymptotic"``
        (:func:`convergence`); absent: those claims are not evaluated.
    crit : dict, optional
        Criterion parameters other than their defaults (:data:`~.criteria.PARAMETERS`): the
        sensitivity sweep; a ``FIGURE_HORIZON`` there replaces ``horizon``.
    scale_with : tuple of str
        The other laws whose responses set the scale of :func:`similarity`.
    """
    crit = dict(crit or {})
    horizon = float(crit.get("FIGURE_HORIZON", horizon))
    cases, sim, eq = {}, {}, None
    for case, by in sims.items():
        cases[case] = {n: window_metrics(r, horizon, crit) for n, r in by.items()}
        if pair[0] in by and pair[1] in by:
            sim[case] = similarity(by[pair[0]], by[pair[1]], horizon, [by[n] for n in scale_with if n in by])
        for r in by.values():
            eq = eq or dict(r.equilibrium)
    out = {"cases": cases, "similarity": sim, "linear": linear, "horizon": float(horizon),
           "equilibrium": eq or {}, "criteria": crit}
    if long_sims is not None:
        out["asymptotic"] = {case: {n: convergence(r, crit) for n, r in by.items()} for case, by in long_sims.items()}
    if lyapunov is not None:
        out["lyapunov"] = lyapunov
    if complexity is not None:
        out["complexity"] = complexity
    return out
