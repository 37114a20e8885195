"""The checks of the paper's claims: pure functions ``check(evidence) -> (text, holds)`` on one variant's evidence.

Each reads the evidence dict of :func:`smib_analysis.claims.evidence.variant_evidence`
and the constants of :mod:`.criteria`; the text quotes the measured numbers.  A check
raises :class:`~.verdicts.MissingEvidence` when what it needs is absent, and returns
``NOT_MEASURABLE`` when its proxies do not agree clearly.  The claims themselves (source,
quote, criterion) are in :mod:`.ledger`.
"""

from __future__ import annotations

import math

from . import criteria as K
from .verdicts import NOT_MEASURABLE, MissingEvidence, all_parts

__all__ = ["PROPOSED", "II", "BS", "converges", "ran", "returns", "regulates", "beats", "smaller_peak", "similar",
           "stable_linear", "lyapunov_holds", "simpler", "settle", "peak", "fmt", "join", "vt_bands", "joined",
           "need_cases", "damping_better"]

PROPOSED, II, BS = "backstepping_like", "immersion_invariance", "backstepping"
_RETURN_SIGNALS = ("delta", "omega", "E", "B_L")
_UNITS = {"delta": "rad", "omega": "rad/s", "E": "pu", "B_L": "pu", "P_E": "pu", "V_t": "pu"}
_SHOWN = {"delta": "δ", "omega": "ω−ω_s", "E": "E", "B_L": "B_L", "P_E": "P_E", "V_t": "V_t"}


# ------------------------------------------------------------------ evidence access
def _m(ev, case, ctrl):
    try:
        return ev["cases"][case][ctrl]
    except (KeyError, TypeError):
        raise MissingEvidence(f"case {case} / {ctrl}") from None


def _v(ev, case, ctrl, key):
    m = _m(ev, case, ctrl)
    if key not in m:
        raise MissingEvidence(f"{key} of case {case} / {ctrl}")
    return m[key]


def _num(x):
    return math.nan if x is None else float(x)


def fmt(x, unit=""):
    """``'1.234 s'``, ``'not settled'`` for ``inf``, ``'nan'``."""
    x = _num(x)
    if math.isinf(x):
        return "not settled"
    s = "nan" if math.isnan(x) else f"{x:.4g}"
    return f"{s} {unit}".strip() if math.isfinite(x) else s


def need_cases(ev, wanted):
    """``wanted`` if every case is in the evidence, else :class:`MissingEvidence`."""
    have = (ev.get("cases") or {}).keys()
    for c in wanted:
        if c not in have:
            raise MissingEvidence(f"case {c}")
    return wanted


def settle(ev, case, ctrl, sig="delta"):
    """Settling time (s) of ``sig``; ``inf`` = not settled within the horizon."""
    return _num(_v(ev, case, ctrl, f"{sig}_settle"))


def peak(ev, case, ctrl, sig="delta"):
    """``|peak deviation|`` of ``sig`` (its unit)."""
    return abs(_num(_v(ev, case, ctrl, f"{sig}_peak")))


def _horizon(ev):
    return ev.get("horizon", K.FIGURE_HORIZON)


# ------------------------------------------------------------------ criteria
def _conv(ev, case, ctrl):
    try:
        return ev["asymptotic"][case][ctrl]
    except (KeyError, TypeError):
        raise MissingEvidence(f"the run of case {case} / {ctrl} continued to the long horizon") from None


def converges(ev, case, ctrl, signals=_RETURN_SIGNALS, region=True):
    """(text, ok): the asymptotic criterion (:func:`~.evidence.convergence`) for ``signals``.

    Holds when every signal has converged (inside its absolute band about ``x_e`` from ``t_c`` to
    the long horizon and at rest there) and, with ``region``, the power angle stayed in the
    region of operation ``0 < δ < π/2`` for the whole run.  The text gives the convergence time
    ``t_c`` (s, the latest signal's) and its certificate, or what the run did instead.
    """
    c = _conv(ev, case, ctrl)
    head = f"case {case} {ctrl}"
    if not c["reached"]:
        why = f"{c['status']}: {c['message']}" if c["message"] else c["status"]
        return f"{head}: not determined, the run stopped at {c['t_stop']:.4g} s ({why})", False
    bad = [(s, c[f"{s}_outcome"]) for s in signals if c[f"{s}_outcome"] != "converged"]
    parts = []
    if bad:
        parts.append((f"{head}: not converged by {c['horizon']:g} s: " + ", ".join(
            f"{_SHOWN[s]} {o} (|Δ| = {fmt(c[f'{s}_final'])} {_UNITS[s]} at {c['horizon']:g} s, band "
            f"{c[f'{s}_band']:.3g}, residual motion {fmt(c[f'{s}_rest'])})" for s, o in bad), False))
    else:
        tc = max(c[f"{s}_t_in"] for s in signals)
        worst = max(c[f"{s}_rest"] / c[f"{s}_band"] for s in signals)
        parts.append((f"{head}: " + ", ".join(_SHOWN[s] for s in signals)
                      + f" within {c[signals[0] + '_band']:.3g} of x_e from {tc:.4g} s on, certified by the long "
                        f"horizon ({c['horizon']:g} s: inside the bands to its end and at rest, residual ≤ "
                        f"{worst:.2g} × band over the last {K.REST_WINDOW:g} s)", True))
    if region:
        lo, hi = c["delta_min"], c["delta_max"]
        ok = K.REGION[0] < lo and hi < K.REGION[1]
        parts.append((f"δ in [{lo:.4g}, {hi:.4g}] rad ({'inside' if ok else 'outside'} 0 < δ < π/2)", ok))
    return join(parts)


def convergence_time(ev, case, ctrl, signals=_RETURN_SIGNALS):
    """The convergence time (s) of ``signals`` (:func:`converges`), ``inf`` when they do not converge."""
    c = _conv(ev, case, ctrl)
    if not c["reached"] or any(c[f"{s}_outcome"] != "converged" for s in signals):
        return math.inf
    return max(c[f"{s}_t_in"] for s in signals)


def ran(ev, case, ctrl):
    """(text, ok): the run reached its ``t_end`` with status ``ok`` (synchronism kept, no stop)."""
    st = _v(ev, case, ctrl, "status")
    text = f"case {case} {ctrl}: status {st}"
    if st != "ok":
        text += f" at {_num(_v(ev, case, ctrl, 't_stop')):.4g} s"
    return text, st == "ok" and _v(ev, case, ctrl, "completed") is True


def _in_region(ev, case, ctrl):
    lo, hi = _num(_v(ev, case, ctrl, "delta_min")), _num(_v(ev, case, ctrl, "delta_max"))
    ok = K.REGION[0] < lo and hi < K.REGION[1]
    return f"δ in [{lo:.4g}, {hi:.4g}] rad ({'inside' if ok else 'outside'} 0 < δ < π/2)", ok


def vt_bands(ev, case, ctrl):
    """``[(text, ok)]`` of the V_t bands (open line, other post-event stages but the fault)."""
    parts = []
    op, other = _v(ev, case, ctrl, "vt_dev_open"), _v(ev, case, ctrl, "vt_dev_other")
    b_open, b_other = K.value(ev, "VT_BAND_OPEN"), K.value(ev, "VT_BAND")
    if op is not None:
        parts.append((f"max |ΔV_t| line open {_num(op):.3g} pu (limit {b_open:g})", _num(op) <= b_open))
    if other is not None:
        parts.append((f"max |ΔV_t| other stages {_num(other):.3g} pu (limit {b_other:g})", _num(other) <= b_other))
    return parts


def returns(ev, case, ctrl, signals=_RETURN_SIGNALS, transient=True):
    """(text, ok): completed, and each signal settled (band about its pre-event value) by the horizon.

    The band (:mod:`.criteria`) is ``max(SETTLE_BAND A, SETTLE_FLOOR)``, so a settled signal is
    within it of its pre-event value at the horizon; the offset there is quoted.  With
    ``transient``, the power angle also stays in the region of operation.
    """
    text, ok = ran(ev, case, ctrl)
    parts = [(text, ok)]
    for s in signals:
        ts, off = settle(ev, case, ctrl, s), abs(_num(_v(ev, case, ctrl, f"{s}_final")))
        when = "not settled" if math.isinf(ts) else f"settles at {ts:.4g} s"
        parts.append((f"{_SHOWN[s]} {when} (|Δ{_SHOWN[s]}({_horizon(ev):g} s)| = {fmt(off)} {_UNITS[s]})",
                      math.isfinite(ts)))
    if transient:
        parts.append(_in_region(ev, case, ctrl))
    return join(parts)


def regulates(ev, case, ctrl=PROPOSED):
    """(text, ok): δ, ω and V_t return (:func:`returns`), and V_t stays in its bands."""
    text, ok = returns(ev, case, ctrl, ("delta", "omega", "V_t"))
    bands = vt_bands(ev, case, ctrl)
    return join([(text, ok), *bands])


def join(parts):
    """(texts joined by commas, all hold) of ``[(text, ok), ...]``."""
    return ", ".join(t for t, _ in parts), all(h for _, h in parts)


def beats(ev, case, a, b, sig="delta", factor=1.0):
    """(text, ok): ``a`` settles ``sig`` faster than ``factor`` x ``b``'s, beyond the tie tolerance."""
    ta, tb = settle(ev, case, a, sig), settle(ev, case, b, sig)
    tol = K.value(ev, "TIE_REL")
    ok = K.better(ta, factor * tb, tol)
    rel = " (tie)" if K.tie(ta, factor * tb, tol) else ""
    return (f"case {case} settling {_SHOWN[sig]}: {a} {fmt(ta, 's')} vs "
            f"{'' if factor == 1 else f'{factor:g} × '}{b} {fmt(tb, 's')}{rel}", ok)


def smaller_peak(ev, case, sig, a=PROPOSED, b=BS):
    """(text, ok): a smaller peak ``|Δsig|`` under ``a`` than ``b`` beyond the tie tolerance."""
    pa, pb = peak(ev, case, a, sig), peak(ev, case, b, sig)
    tol = K.value(ev, "TIE_REL")
    return (f"case {case} peak |Δ{_SHOWN[sig]}|: {a} {fmt(pa, _UNITS[sig])} vs {b} {fmt(pb, _UNITS[sig])}"
            + (" (tie)" if K.tie(pa, pb, tol) else ""), K.better(pa, pb, tol))


def similar(ev, case, thr):
    """(text, ok): relative distance proposed vs I&I at most ``thr`` for every signal (up to the horizon).

    ``thr`` is a threshold or the name of a criterion parameter (``"SLIGHTLY_DIFFER"``, ...).
    """
    if isinstance(thr, str):
        thr = K.value(ev, thr)
    try:
        s = ev["similarity"][case]
    except (KeyError, TypeError):
        raise MissingEvidence(f"similarity of case {case}") from None
    sig = ", ".join(f"{_SHOWN.get(k, k)} {v:.3g}" for k, v in s["signals"].items())
    return f"case {case}: relative distance {PROPOSED} vs {II}: {sig} (max {s['max']:.3g} vs ≤ {thr})", \
        s["max"] <= thr


def _linear(ev, ctrl, key):
    try:
        return float(ev["linear"][ctrl][key])
    except (KeyError, TypeError):
        raise MissingEvidence(f"linear {key} of {ctrl}") from None


def stable_linear(ev, ctrl):
    """(text, ok): every eigenvalue of the exact linearisation at ``x_e`` has ``Re < 0``."""
    r = _linear(ev, ctrl, "max_real")
    return f"{ctrl}: max Re λ = {r:.4g} 1/s", r < 0


def damping_better(ev, a=PROPOSED, b=BS):
    """(text, ok): larger least damping ratio at ``x_e`` beyond the tie tolerance."""
    za, zb = _linear(ev, a, "min_damping"), _linear(ev, b, "min_damping")
    return f"least damping ratio: {a} {za:.3g} vs {b} {zb:.3g}", K.better(-za, -zb, K.value(ev, "TIE_REL"))


def lyapunov_holds(ev, ctrl, key="rate_claim_holds"):
    """The symbolic Lyapunov check ``key`` of ``ctrl`` (bool)."""
    try:
        v = ev["lyapunov"][ctrl][key]
    except (KeyError, TypeError):
        raise MissingEvidence(f"Lyapunov check {key} of {ctrl} (derived on the default model options)") from None
    if v is None:
        raise MissingEvidence(f"Lyapunov check {key} of {ctrl}")
    return bool(v)


def _compare_proxies(mine: dict, other: dict, margin: float = K.SIMPLER_MARGIN):
    """'simpler', 'more complex' or 'no clear difference', and the per-proxy words."""
    words = {}
    for k in mine:
        a, b = mine[k], other[k]
        words[k] = "fewer" if K.clearly_fewer(a, b, margin) else ("more" if K.clearly_fewer(b, a, margin) else "tie")
    n, fewer, more = len(words), sum(w == "fewer" for w in words.values()), sum(w == "more" for w in words.values())
    if more == 0 and fewer > n / 2:
        return "simpler", words
    if fewer == 0 and more > n / 2:
        return "more complex", words
    return "no clear difference", words


def simpler(ev):
    """(text, holds): law (16) simpler than both others on a clear majority of proxies, none against.

    Returns ``NOT_MEASURABLE`` when against some other law the proxies do not agree clearly.
    """
    try:
        px = {c: dict(ev["complexity"][c]) for c in (PROPOSED, II, BS)}
    except (KeyError, TypeError):
        raise MissingEvidence("complexity proxies of the three controllers (derived on the default model)") from None
    results, texts = [], []
    for other in (II, BS):
        res, words = _compare_proxies(px[PROPOSED], px[other], K.value(ev, "SIMPLER_MARGIN"))
        results.append(res)
        texts.append(f"vs {other}: {res} (" + ", ".join(f"{k} {px[PROPOSED][k]} vs {px[other][k]}: {w}"
                                                         for k, w in words.items()) + ")")
    text = "; ".join(texts)
    if all(r == "simpler" for r in results):
        return text, True
    if any(r == "more complex" for r in results):
        return text, False
    return text, NOT_MEASURABLE


def joined(parts):
    """:func:`~.verdicts.all_parts`, for the checks of :mod:`.ledger`."""
    return all_parts(parts)
