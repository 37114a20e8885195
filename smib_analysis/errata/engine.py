"""The comparison engine: printed vs derived, exact zero test, numeric second opinion, correction search.

Public API (stable; other check modules build on it)
----------------------------------------------------
:func:`sample_env`
    Random points of the operating region (every state, physical variable,
    input and parameter symbol -> a numpy array of ``n`` values).
:func:`numeric_eval`
    Evaluate a SymPy expression on such an environment (a small tree
    interpreter: ``Add, Mul, Pow, sin, cos, tan, cot, ...``; no code generation).
:func:`reduce_trig`, :func:`symbolic_zero`
    Exact zero test: aggregates replaced by their definitions, ``sin(theta) -> s``,
    ``cos(theta) -> c`` (``sin 2theta -> 2sc``, ``cot -> c/s`` ...), ``cancel``, then the
    numerator reduced modulo ``s^2 + c^2 - 1``.
:func:`compare`
    Both opinions for ``printed - derived``: a :class:`Comparison`.
:func:`judge`
    One :class:`~smib_analysis.errata.ErratumRecord` for a printed item vs a derived
    expression (``consistent``, or ``misprint`` with the minimal correction, or
    ``inconsistent``).  Symbols missing from the default environment (e.g. gains)
    need ``env=sample_env(extra={sym: (lo, hi)})``.
:func:`search_correction`
    The smallest edit of the printed expression (from a small grammar, see
    :func:`candidate_edits`) that makes it equal to the derived one.

Angles ``theta`` recognised by :func:`reduce_trig`: ``x1 + delta_e`` (paper states)
and ``delta`` (physical).  ``resolve`` arguments are substitution dicts applied
to the printed expression *after* an edit (cross references such as ``f_3`` or
``P_E`` -> their expressions); aggregates (``X'_dSigma``, ``a``, ``b`` ...) are
always replaced by :data:`smib_analysis.symbols.DEFINITIONS`.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from .. import symbols as S

__all__ = [
    "NUMERIC_TOL", "CONSTANT_FACTORS", "DEFAULT_FACTOR_SYMBOLS", "SYMBOL_KINDS",
    "Comparison", "Correction",
    "sample_env", "numeric_eval", "as_basic", "numeric_residual",
    "reduce_trig", "symbolic_zero", "compare",
    "candidate_edits", "search_correction", "resolve_expr", "judge",
]

#: relative residual below which two expressions agree numerically
NUMERIC_TOL = 1e-9
#: constant factors of the correction grammar, tried in this order
CONSTANT_FACTORS = (sp.Integer(-1), sp.Integer(2), sp.Rational(1, 2), sp.Rational(3, 2),
                    sp.Rational(2, 3), sp.Integer(3), sp.Rational(1, 3))
#: parameter symbols ``p`` tried as factors ``p`` and ``1/p`` (after the constants)
DEFAULT_FACTOR_SYMBOLS = (S.T_r, S.T0, S.M, S.D, S.V, S.X_dSp, S.omega_s)
#: groups of interchangeable symbols for "replace one symbol by another of the same kind"
SYMBOL_KINDS: dict[str, tuple[sp.Symbol, ...]] = {
    "state": S.X,
    "physical": S.PHYS,
    "input": (S.u_f, S.u_r, S.v1, S.v2),
    "parameter": S.PARAM_ORDER + (S.X_dSp, S.X_dS, S.X1, S.X2, S.a, S.b),
}

_S1, _C1 = sp.symbols("s_theta c_theta", real=True)   # sin, cos of x1 + delta_e
_S0, _C0 = sp.symbols("s_delta c_delta", real=True)   # sin, cos of delta
_ANGLES = ((S.x1 + S.delta_e, _S1, _C1), (S.delta, _S0, _C0))


# ---------------------------------------------------------------- samplers
def _nominal():
    from ..parameters import PlantParameters
    return S.parameter_values(PlantParameters())


def sample_env(n: int = 200, seed: int = 0, spread: float = 0.2, extra=None) -> dict:
    """Random points of the operating region, consistent across all variable sets.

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
    return env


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


def as_basic(value):
    """A SymPy object for ``value`` (SymPy objects pass; Python numbers become exact/float numbers)."""
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, bool):
        return sp.true if value else sp.false
    if isinstance(value, int):
        return sp.Integer(value)
    if isinstance(value, float):
        return sp.Float(value)
    raise TypeError(f"not a SymPy expression or number: {value!r}")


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


def numeric_residual(printed, derived, env: dict, memo: dict | None = None) -> float:
    """``max|printed - derived| / max(max|printed|, max|derived|)`` over ``env`` (0 if both vanish).

    ``inf`` when an expression is not finite at some point where the other is.
    """
    memo = {} if memo is None else memo
    with np.errstate(all="ignore"):
        p = np.broadcast_to(np.asarray(numeric_eval(printed, env, memo), dtype=complex), (_n(env),))
        d = np.broadcast_to(np.asarray(numeric_eval(derived, env, memo), dtype=complex), (_n(env),))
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


# ------------------------------------------------------------ exact test
def _trig_rule(func):
    def rule(arg):
        for theta, s, c in _ANGLES:
            for k in (1, 2):
                if sp.expand(arg - k * theta) == 0:
                    sv, cv = (s, c) if k == 1 else (2 * s * c, c**2 - s**2)
                    return {sp.sin: sv, sp.cos: cv, sp.tan: sv / cv, sp.cot: cv / sv}[func]
        return func(arg)
    return rule


def reduce_trig(expr):
    """Aggregates -> definitions, then ``sin/cos/tan/cot`` of ``theta`` or ``2 theta`` -> ``s, c``.

    ``theta`` is ``x1 + delta_e`` (symbols ``s_theta, c_theta``) or ``delta``
    (``s_delta, c_delta``).  Other trigonometric arguments are left alone.
    """
    e = S.expand_definitions(as_basic(expr))
    for func in (sp.sin, sp.cos, sp.tan, sp.cot):
        e = e.replace(func, _trig_rule(func))
    return e


def symbolic_zero(diff) -> bool | None:
    """Exact test of ``diff == 0``: True, False, or None (undecided: radicals or other functions left).

    Steps: :func:`reduce_trig`, ``together``/``cancel``, expand the numerator and
    reduce it modulo ``s^2 + c^2 - 1`` for each angle (remainder in ``c`` of degree
    <= 1, which vanishes on the circle only if it is identically zero).
    """
    e = reduce_trig(diff)
    if e == 0:
        return True
    num, _den = sp.fraction(sp.cancel(sp.together(e)))
    num = sp.expand(num)
    for _theta, s, c in _ANGLES:
        if num.has(c) or num.has(s):
            num = sp.expand(sp.rem(num, c**2 + s**2 - 1, c))
    if num == 0:
        return True
    if num.atoms(sp.Function) or any(not p.exp.is_Integer for p in num.atoms(sp.Pow)):
        return None
    return False


@dataclass(frozen=True)
class Comparison:
    """Both opinions on ``printed - derived``.

    Attributes
    ----------
    symbolic : bool or None
        Exact zero test (:func:`symbolic_zero`); None = undecided.
    residual : float
        Relative numeric residual (:func:`numeric_residual`).
    """

    symbolic: bool | None
    residual: float

    @property
    def numeric(self) -> bool:
        """True when the numeric residual is below :data:`NUMERIC_TOL`."""
        return self.residual < NUMERIC_TOL

    @property
    def equal(self) -> bool:
        """Equal by both opinions (an undecided exact test defers to the numeric one)."""
        return self.numeric and self.symbolic is not False

    @property
    def agree(self) -> bool:
        """The two opinions do not contradict each other."""
        return self.symbolic is None or self.symbolic == self.numeric


def resolve_expr(expr, resolve=None):
    """Apply the cross-reference substitution ``resolve`` repeatedly (until no change, at most 5 times)."""
    if not resolve:
        return expr
    for _ in range(5):
        new = expr.xreplace(resolve)
        if new == expr:
            break
        expr = new
    return expr


@lru_cache(maxsize=8)
def _default_env(n, seed):
    return sample_env(n, seed)


def compare(printed, derived, resolve=None, env=None, exact: bool = True) -> Comparison:
    """Compare a printed expression with a derived one.

    Parameters
    ----------
    printed, derived : sympy expressions
        In any of the symbols of :func:`sample_env` (mixing states and physical
        variables is fine: the environment is consistent).
    resolve : dict, optional
        Cross references substituted into ``printed`` first (see :func:`resolve_expr`).
    env : dict, optional
        Sample environment (default: 200 points, seed 0).
    exact : bool
        Run the exact test too (False: numeric only, ``symbolic=None``).
    """
    env = _default_env(200, 0) if env is None else env
    p = resolve_expr(as_basic(printed), resolve)
    res = numeric_residual(p, derived, env)
    sym = symbolic_zero(p - derived) if exact else None
    return Comparison(sym, res)


# ----------------------------------------------------- correction grammar
@dataclass(frozen=True)
class Correction:
    """A minimal edit that makes the printed expression equal the derived one.

    Attributes
    ----------
    description : str
        Human-readable edit, e.g. ``"multiply term b*V_inf*sin(...)/X'_dSigma by 1/2"``.
    expr : sympy expression
        The corrected printed expression (before cross references are resolved).
    size : int
        Number of elementary edits (1, or 2 for a two-term sub-sum).
    comparison : Comparison
        The check of the corrected expression.
    """

    description: str
    expr: sp.Expr
    size: int
    comparison: Comparison


def _nodes(expr, path=()):
    """Pre-order (node, path, parent) triples; path = tuple of argument indices."""
    out = [(expr, path, None)]
    stack = [(expr, path)]
    while stack:
        node, p = stack.pop(0)
        for i, arg in enumerate(node.args):
            out.append((arg, p + (i,), node))
            stack.append((arg, p + (i,)))
    return out


def _replace_at(expr, path, new):
    if not path:
        return new
    args = list(expr.args)
    args[path[0]] = _replace_at(args[path[0]], path[1:], new)
    return expr.func(*args)


def _factor_pool(printed, derived, factor_symbols):
    pool = list(CONSTANT_FACTORS)
    for p in factor_symbols:
        pool += [p, 1 / p]
    return pool


def _symbol_pool(sym, printed, derived):
    extra = sorted(derived.free_symbols - printed.free_symbols, key=str)
    mates = [s for kind in SYMBOL_KINDS.values() if sym in kind for s in kind]
    return [s for s in dict.fromkeys(mates + extra) if s != sym]


def candidate_edits(printed, derived=None, factor_symbols=DEFAULT_FACTOR_SYMBOLS, max_size: int = 2):
    """The correction grammar, in order of size: yields ``(size, description, edited_expr)``.

    Size 1, in this order: multiply one node (the whole expression, an additive
    term or a factor, shallow nodes first) by a constant of
    :data:`CONSTANT_FACTORS`; by a parameter ``p`` or ``1/p`` of ``factor_symbols``;
    replace one symbol by another of the same kind (:data:`SYMBOL_KINDS`, or a
    symbol that occurs only in ``derived``, e.g. ``c -> c1``); drop one additive term.
    Size 2: multiply one node by a constant times a parameter factor (e.g. ``-1/T_r``);
    multiply two terms of the same sum (a parenthesised sub-sum such as
    ``B_L - B_L0``, which SymPy flattens) by the same factor.
    Relational expressions are not edited.
    """
    printed = as_basic(printed)
    derived = as_basic(derived) if derived is not None else sp.Integer(0)
    nodes = [(n, p, par) for n, p, par in _nodes(printed)
             if par is None or par.is_Add or par.is_Mul]
    factors = _factor_pool(printed, derived, factor_symbols)
    seen = set()

    def emit(size, desc, new):
        if new != printed and new not in seen:
            seen.add(new)
            return (size, desc, new)
        return None

    for k in factors:
        for node, path, par in nodes:
            kind = "expression" if par is None else ("term" if par.is_Add else "factor")
            r = emit(1, f"multiply {kind} {node} by {k}", _replace_at(printed, path, k * node))
            if r:
                yield r
    for node, path, _par in _nodes(printed):
        if node.is_Symbol:
            for other in _symbol_pool(node, printed, derived):
                r = emit(1, f"replace {node} by {other} in {node if not path else 'one place'}",
                         _replace_at(printed, path, other))
                if r:
                    yield r
    for node, path, par in nodes:
        if par is not None and par.is_Add:
            r = emit(1, f"drop term {node}", _replace_at(printed, path, sp.Integer(0)))
            if r:
                yield r
    if max_size < 2:
        return
    for k in CONSTANT_FACTORS:
        for q in factors[len(CONSTANT_FACTORS):]:
            for node, path, par in nodes:
                kind = "expression" if par is None else ("term" if par.is_Add else "factor")
                r = emit(2, f"multiply {kind} {node} by {k * q}", _replace_at(printed, path, k * q * node))
                if r:
                    yield r
    for node, path, _par in _nodes(printed):
        if node.is_Add and len(node.args) > 2:
            for i, j in itertools.combinations(range(len(node.args)), 2):
                for k in factors:
                    args = list(node.args)
                    args[i], args[j] = k * args[i], k * args[j]
                    sub = sp.Add(*[node.args[i], node.args[j]])
                    r = emit(2, f"multiply the sub-sum ({sub}) by {k}",
                             _replace_at(printed, path, sp.Add(*args)))
                    if r:
                        yield r


def search_correction(printed, derived, resolve=None, env=None, max_size: int = 2,
                      factor_symbols=DEFAULT_FACTOR_SYMBOLS, all_solutions: bool = False):
    """The first edit of :func:`candidate_edits` after which ``printed`` equals ``derived``.

    Candidates are screened numerically on 24 points, then confirmed on the full
    environment and by the exact test (:func:`compare`).

    Returns
    -------
    Correction or None
        (a list of every size-minimal correction when ``all_solutions``).
    """
    env = _default_env(200, 0) if env is None else env
    screen = {k: (v[:24] if isinstance(v, np.ndarray) else v) for k, v in env.items()}
    memo_s, memo_f = {}, {}
    found, best = [], None
    for size, desc, cand in candidate_edits(printed, derived, factor_symbols, max_size):
        if best is not None and size > best:
            break
        rc = resolve_expr(cand, resolve)
        try:
            if numeric_residual(rc, derived, screen, memo_s) >= NUMERIC_TOL:
                continue
            res = numeric_residual(rc, derived, env, memo_f)
        except (TypeError, KeyError):
            continue
        if res >= NUMERIC_TOL:
            continue
        sym = symbolic_zero(rc - derived)
        if sym is False:
            continue
        corr = Correction(desc, cand, size, Comparison(sym, res))
        if not all_solutions:
            return corr
        found.append(corr)
        best = size
    return found if all_solutions else None


def _opinions(cmp: Comparison) -> str:
    sym = {True: "exact difference 0", False: "exact difference nonzero",
           None: "exact test undecided"}[cmp.symbolic]
    return f"{sym}; numeric relative residual {cmp.residual:.2e} on the sample points"


def judge(item, derived, resolve=None, env=None, note: str = "", max_size: int = 2,
          factor_symbols=DEFAULT_FACTOR_SYMBOLS, printed=None, details=None):
    """Compare a :class:`~smib_analysis.transcription.PrintedItem` with ``derived``: an ErratumRecord.

    Verdict ``consistent`` when both opinions say equal; otherwise the correction
    search runs and the verdict is ``misprint`` (with the corrected expression in
    ``correction`` and the edit in ``note``) or ``inconsistent``.

    Parameters
    ----------
    item : PrintedItem
    derived : sympy expression
    resolve : dict, optional
        Cross references for the printed expression (see :func:`resolve_expr`).
    printed : sympy expression, optional
        Use this instead of ``item.expr`` (e.g. a squared form); say so in ``note``.
    note : str
        Text prepended to the generated note.
    """
    from . import CONSISTENT, INCONSISTENT, MISPRINT, ErratumRecord
    pexpr = item.expr if printed is None else printed
    cmp = compare(pexpr, derived, resolve, env)
    parts = [note] if note else []
    if cmp.equal:
        parts.append(f"printed = derived ({_opinions(cmp)})")
        return ErratumRecord(item.equation, item.label, pexpr, derived, CONSISTENT, None,
                             ". ".join(parts), cmp.residual, dict(details or {}))
    parts.append(f"printed != derived ({_opinions(cmp)})")
    corr = search_correction(pexpr, derived, resolve, env, max_size, factor_symbols)
    if corr is None:
        parts.append(f"no edit of size <= {max_size} in the correction grammar repairs it")
        return ErratumRecord(item.equation, item.label, pexpr, derived, INCONSISTENT, None,
                             ". ".join(parts), cmp.residual, dict(details or {}))
    parts.append(f"minimal correction (size {corr.size}): {corr.description}; "
                 f"then {_opinions(corr.comparison)}")
    d = dict(details or {})
    d["correction_size"] = corr.size
    d["correction_edit"] = corr.description
    return ErratumRecord(item.equation, item.label, pexpr, derived, MISPRINT, corr.expr,
                         ". ".join(parts), cmp.residual, d)
