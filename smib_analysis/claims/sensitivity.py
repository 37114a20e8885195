"""Criterion sensitivity: each verdict re-judged over the range of every criterion parameter it reads.

Every parameter of :data:`~.criteria.PARAMETERS` has a documented default and range.  For a
claim and one parameter ``p`` of :attr:`~.verdicts.Claim.parameters`, the verdict (over every
variant) is recomputed at a grid of values across the range (geometric when the range spans a
factor of 10 or more, else linear; the default included); where the verdict at a grid value
differs from the one at the default, the change point between them is located by bisection:
the **flip point**, the value at which the verdict changes.  A verdict unchanged over the
range of every parameter it reads is *robust*; otherwise it *depends on criterion <p>*, and
the flip point nearest the default on each side is given.

Nothing is simulated: a threshold is re-compared, a horizon or band is re-read off the stored
runs (:func:`~.evidence.reread`).  The sweep is one-at-a-time: the other parameters stay at
their defaults.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from . import criteria as K
from .verdicts import evaluate_claims

__all__ = ["Flip", "sweep", "grid", "apply", "flip_text"]


@dataclass(frozen=True)
class Flip:
    """One change of a claim's verdict along one parameter.

    Attributes
    ----------
    parameter : str
    default : float
        The parameter's default (its unit).
    at : float
        The flip point (its unit): the verdict is ``verdict`` beyond it (on ``side``), the default's
        verdict between the default and it.
    side : str
        ``"above"`` or ``"below"`` the default.
    verdict : str
        The verdict beyond the flip point.
    """

    parameter: str
    default: float
    at: float
    side: str
    verdict: str


def grid(lo: float, hi: float, default: float, n: int = 7) -> list:
    """``n`` values across ``[lo, hi]`` (geometric when ``hi / lo >= 10``) plus the default, sorted."""
    if lo > 0 and hi / lo >= 10:
        g = np.geomspace(lo, hi, n)
    else:
        g = np.linspace(lo, hi, n)
    return sorted({float(x) for x in g} | {float(default)})


def _bisect(f, inside: float, outside: float, v_in: str, steps: int) -> float:
    """The change point of ``f`` between ``inside`` (verdict ``v_in``) and ``outside`` (another one)."""
    a, b = inside, outside
    geometric = a > 0 and b > 0 and max(a, b) / min(a, b) >= 10
    for _ in range(steps):
        m = math.sqrt(a * b) if geometric else 0.5 * (a + b)
        if f(m) == v_in:
            a = m
        else:
            b = m
    return b


def sweep(claims, evidence: dict, readings: dict, default_variant: str, build, base=None, ranges=None,
          defaults=None, n: int = 7, steps: int = 12) -> dict:
    """``{claim key: [Flip, ...]}`` for every claim of ``claims`` (see the module docstring).

    Parameters
    ----------
    claims : sequence of Claim
    evidence : dict
        ``{variant: evidence}`` at the defaults.
    readings : dict
        ``{variant: Reading}`` (as for :func:`~.verdicts.evaluate_claims`).
    default_variant : str
    build : callable
        ``build(crit) -> {variant: evidence}`` with the criterion parameters ``crit`` (re-reading the
        stored runs; no simulation).
    base : dict, optional
        ``{claim key: verdict}`` at the defaults (default: computed).
    ranges : dict, optional
        ``{parameter: (lo, hi)}`` replacing the documented range (e.g. a horizon capped at the
        simulations' ``t_end``).
    defaults : dict, optional
        ``{parameter: value}`` the ``evidence`` was computed with, where not the documented default
        (e.g. the configured ``figure_horizon``); the range is widened to contain it.
    n, steps : int
        Grid size; bisection steps (the flip point to ``range / 2**steps``).
    """
    ranges, defaults = ranges or {}, defaults or {}
    claims = list(claims)
    if base is None:
        base = {r.key: r.verdict for r in evaluate_claims(evidence, readings, claims=claims,
                                                          default=default_variant)}
    memo = {}

    def ev_at(p, x):
        if (p, x) not in memo:
            memo[(p, x)] = build({p: x}) if K.PARAMETERS[p].rereads else \
                {v: dict(e, criteria={p: x}) for v, e in evidence.items()}
        return memo[(p, x)]

    def verdicts(p, x, cls):
        return {r.key: r.verdict for r in evaluate_claims(ev_at(p, x), readings, claims=cls,
                                                          default=default_variant)}

    out = {c.key: [] for c in claims}
    params = dict.fromkeys(p for c in claims for p in c.parameters)
    for p in params:
        par = K.PARAMETERS[p]
        d0 = float(defaults.get(p, par.default))
        lo, hi = ranges.get(p, (par.lo, par.hi))
        lo, hi = min(lo, d0), max(hi, d0)
        cls = [c for c in claims if p in c.parameters]
        g = grid(lo, hi, d0, n)
        at = {x: (verdicts(p, x, cls) if x != d0 else {c.key: base[c.key] for c in cls}) for x in g}
        i0 = g.index(d0)
        for c in cls:
            v0 = base[c.key]
            for side, idx in (("above", range(i0 + 1, len(g))), ("below", range(i0 - 1, -1, -1))):
                prev = g[i0]
                for i in idx:
                    if at[g[i]][c.key] != v0:
                        def f(x, c=c):
                            return verdicts(p, x, [c])[c.key]
                        flip = _bisect(f, prev, g[i], v0, steps)
                        out[c.key].append(Flip(p, d0, flip, side, at[g[i]][c.key]))
                        break
                    prev = g[i]
    return out


def _num(x: float) -> str:
    return f"{x:.3g}"


def flip_text(f: Flip) -> str:
    """``"QUICK: 'supported' for QUICK ≥ 3.62 s (default 3 s)"``."""
    unit = K.PARAMETERS[f.parameter].unit
    unit = "" if unit == "-" else f" {unit}"
    op = "≥" if f.side == "above" else "≤"
    return f"{f.parameter}: '{f.verdict}' for {f.parameter} {op} {_num(f.at)}{unit} (default {_num(f.default)}{unit})"


def apply(results, flips: dict, ranges=None) -> list:
    """``results`` (ClaimResult) with :attr:`sensitivity` and :attr:`robust` set from ``flips``."""
    ranges = ranges or {}
    out = []
    for r, cl in results:
        fl = flips.get(r.key)
        if fl is None:
            out.append(r)
            continue
        if not fl:
            rng = ", ".join(f"{p} {_num(ranges.get(p, (K.PARAMETERS[p].lo, K.PARAMETERS[p].hi))[0])}–"
                            f"{_num(ranges.get(p, (K.PARAMETERS[p].lo, K.PARAMETERS[p].hi))[1])}"
                            for p in cl.parameters)
            text = (f"robust: the same verdict over the range of every criterion parameter it reads ({rng})",)
            out.append(replace(r, sensitivity=text if cl.parameters else ("robust: no criterion parameter",),
                               robust=True))
        else:
            names = ", ".join(dict.fromkeys(f.parameter for f in fl))
            out.append(replace(r, sensitivity=(f"depends on criterion {names}",) + tuple(flip_text(f) for f in fl),
                               robust=False))
    return out
