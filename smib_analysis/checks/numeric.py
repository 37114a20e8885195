"""The numeric opinion of the verification engine: random points of the valid region, a tree interpreter.

:func:`sample_env` draws points of the operating region (every state, physical
variable, input and parameter symbol -> an array of values, consistent across the
variable sets); :func:`numeric_eval` evaluates a SymPy expression on them (a small
tree interpreter over numpy arrays: ``Add, Mul, Pow, sin, cos, tan, cot, ...``; no code
generation); :func:`numeric_residual` is the measure of
:data:`smib_analysis.checks.engine.TOLERANCE`.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from .. import symbols as S
from ..zerotest import as_basic

__all__ = ["sample_env", "default_env", "numeric_eval", "as_basic", "components", "numeric_residual"]


# ---------------------------------------------------------------- samplers
def _nominal():
    from ..parameters import PlantParameters
    return S.parameter_values(PlantParameters())


def sample_env(n: int = 200, seed: int = 0, spread: float = 0.2, extra=None, derived=None) -> dict:
    """Random points of the valid operating region, consistent across all variable sets.

    Parameters
    ----------
    n : int
        Number of points.
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    spread : float
        Every base parameter is its nominal (paper) value times ``U(1-spread, 1+spread)``.
    extra : dict, optional
        ``{symbol: (lo, hi)}`` further symbols drawn uniformly (e.g. controller gains).
    derived : dict, optional
        ``{symbol: expression}`` evaluated on the finished environment, in order (e.g. the
        I&I ``Delta`` symbol: its square root expression in ``x`` and the parameters).

    Returns
    -------
    dict
        ``{symbol: ndarray(n)}`` for the parameters (base and aggregates, defined
        consistently), the states ``x1`` (rad, with ``0 < x1 + delta_e < pi/2``),
        ``x2`` in (-5, 5) rad/s, ``x3`` in (0.3, 2) pu, ``x4`` in (-0.3, 0.3) pu
        (points with ``x3 + x4 < 0.15`` are redrawn), the physical
        ``delta, omega, E, B_L`` of those states (inverse of (2), "printed"
        SVC convention), and the inputs ``u_f, u_r`` (pu) with ``v1 = u_f/T'_0``,
        ``v2 = u_r/T_r``.
    """
    rng = np.random.default_rng(seed)
    env = {}
    for sym, val in _nominal().items():
        if sym in S.PARAM_ORDER:
            env[sym] = val * rng.uniform(1 - spread, 1 + spread, n)
    for sym, defn in S.DEFINITIONS.items():
        env[sym] = numeric_eval(defn, env)
    de = env[S.delta_e]
    env[S.x1] = rng.uniform(-de + 0.05, np.pi / 2 - de - 0.05)
    env[S.x2] = rng.uniform(-5, 5, n)
    x3 = rng.uniform(0.3, 2.0, n)
    x4 = rng.uniform(-0.3, 0.3, n)
    bad = x3 + x4 < 0.15
    while bad.any():
        x4[bad] = rng.uniform(-0.3, 0.3, bad.sum())
        bad = x3 + x4 < 0.15
    env[S.x3], env[S.x4] = x3, x4
    from ..model import inverse_map
    for sym, expr in inverse_map("printed").items():
        env[sym] = numeric_eval(expr, env)
    env[S.u_f] = rng.uniform(0.5, 3.0, n)
    env[S.u_r] = rng.uniform(-0.2, 0.2, n)
    env[S.v1] = env[S.u_f] / env[S.T0]
    env[S.v2] = env[S.u_r] / env[S.T_r]
    for sym, (lo, hi) in (extra or {}).items():
        env[sym] = rng.uniform(lo, hi, n)
    for sym, expr in (derived or {}).items():
        env[sym] = numeric_eval(expr, env)
    return env


@lru_cache(maxsize=8)
def default_env(n: int = 200, seed: int = 0) -> dict:
    """The default sample environment of :func:`compare` (cached; do not mutate it)."""
    return sample_env(n, seed)


# ------------------------------------------------------- numeric evaluation
_FUNCS = {sp.sin: np.sin, sp.cos: np.cos, sp.tan: np.tan, sp.cot: lambda z: 1 / np.tan(z),
          sp.exp: np.exp, sp.log: np.log, sp.Abs: np.abs, sp.sign: np.sign,
          sp.re: np.real, sp.im: np.imag, sp.sqrt: np.sqrt}
_RELS = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal,
         "==": np.equal, "!=": np.not_equal}


def numeric_eval(expr, env: dict, memo: dict | None = None):
    """Value of ``expr`` on ``env`` (see :func:`sample_env`), as a float or ndarray.

    ``memo`` (a dict) caches sub-expression values between calls on the same ``env``.
    Relationals and ``And``/``Or`` evaluate to boolean arrays.
    Raises ``KeyError`` naming a symbol missing from ``env``.
    """
    if memo is None:
        memo = {}
    return _ev(as_basic(expr), env, memo)


def _ev(e, env, memo):
    hit = memo.get(e)
    if hit is not None:
        return hit
    if e.is_Symbol:
        if e not in env:
            raise KeyError(f"symbol {e} has no value in the sample environment")
        val = env[e]
    elif e.is_Number or e.is_NumberSymbol:
        val = float(e) if e.is_real else complex(e)
    elif e is sp.I:
        val = 1j
    elif e.is_Add:
        val = sum(_ev(a, env, memo) for a in e.args)
    elif e.is_Mul:
        val = 1.0
        for a in e.args:
            val = val * _ev(a, env, memo)
    elif e.is_Pow:
        base, ex = e.args
        bv = _ev(base, env, memo)
        if ex.is_Integer:
            val = bv ** int(ex) if int(ex) >= 0 else 1.0 / bv ** (-int(ex))
        else:
            val = bv ** _ev(ex, env, memo)
    elif e.is_Relational:
        lv, rv = _ev(e.lhs, env, memo), _ev(e.rhs, env, memo)
        val = _RELS[e.rel_op](lv, rv)
    elif isinstance(e, (sp.And, sp.Or)):
        vals = [_ev(a, env, memo) for a in e.args]
        val = np.logical_and.reduce(vals) if isinstance(e, sp.And) else np.logical_or.reduce(vals)
    elif e.func in _FUNCS:
        val = _FUNCS[e.func](*[_ev(a, env, memo) for a in e.args])
    else:
        raise TypeError(f"numeric_eval cannot evaluate {e.func.__name__} in {e}")
    memo[e] = val
    return val


def components(value) -> tuple:
    """``value`` as a flat tuple of SymPy objects (a matrix, list or tuple row-major; a scalar alone)."""
    if isinstance(value, sp.MatrixBase):
        return tuple(as_basic(v) for v in value)
    if isinstance(value, (list, tuple)):
        return tuple(as_basic(v) for v in value)
    return (as_basic(value),)


def numeric_residual(printed, derived, env: dict, memo: dict | None = None) -> float:
    """``max|printed - derived| / max(max|printed|, max|derived|)`` over ``env`` (0 if both vanish).

    The measure of :data:`smib_analysis.checks.engine.TOLERANCE` (dimensionless).  For vectors (matrices, lists)
    the maxima run over every component and point together, so that a component that
    vanishes on both sides is judged against the scale of the others.  ``inf`` when an
    expression is not finite at some point where the other is.
    """
    memo = {} if memo is None else memo
    pc, dc = components(printed), components(derived)
    if len(pc) != len(dc):
        raise ValueError(f"cannot compare {len(pc)} components with {len(dc)}")
    n = _n(env)
    with np.errstate(all="ignore"):
        p = np.concatenate([np.broadcast_to(np.asarray(numeric_eval(e, env, memo), dtype=complex), (n,))
                            for e in pc])
        d = np.concatenate([np.broadcast_to(np.asarray(numeric_eval(e, env, memo), dtype=complex), (n,))
                            for e in dc])
    ok = np.isfinite(p) & np.isfinite(d)
    if not ok.all():
        if (np.isfinite(p) != np.isfinite(d)).any():
            return float("inf")
        p, d = p[ok], d[ok]
    scale = max(np.max(np.abs(p), initial=0.0), np.max(np.abs(d), initial=0.0))
    if scale == 0.0:
        return 0.0
    return float(np.max(np.abs(p - d)) / scale)


def _n(env):
    return max((np.size(v) for v in env.values() if v is not None), default=1)
