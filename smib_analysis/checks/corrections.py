"""The correction grammar: the smallest edit that makes a printed expression equal the derived one.

:func:`candidate_edits` enumerates edits of a printed expression in order of size
(constant or parameter factors, symbol replacements, dropped terms; then two-edit
combinations), :func:`search_correction` returns the first one after which the
engine's zero test (:func:`smib_analysis.checks.engine.compare`) says "equal", and
:func:`judge` turns a printed item and its derived counterpart into a
:class:`~smib_analysis.checks.record.CheckRecord` (``consistent``, or ``misprint`` with
the minimal correction, or ``inconsistent``).  Symbols missing from the default
environment (e.g. gains) need ``env=sample_env(extra={sym: (lo, hi)})``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .. import symbols as S
from .engine import TOLERANCE, Comparison, compare, resolve_expr, symbolic_zero
from .numeric import as_basic, default_env, numeric_eval, numeric_residual
from .record import CONSISTENT, INCONSISTENT, MISPRINT, CheckRecord

__all__ = ["CONSTANT_FACTORS", "DEFAULT_FACTOR_SYMBOLS", "SYMBOL_KINDS", "Correction",
           "candidate_edits", "search_correction", "judge"]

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
    env = default_env() if env is None else env
    screen = {k: (v[:24] if isinstance(v, np.ndarray) else v) for k, v in env.items()}
    memo_s, memo_f = {}, {}
    screen, resolved_in_env = _with_references(screen, resolve, memo_s)
    found, best = [], None
    for size, desc, cand in candidate_edits(printed, derived, factor_symbols, max_size):
        if best is not None and size > best:
            break
        try:
            rc = None if resolved_in_env else resolve_expr(cand, resolve)  # substituted once, when needed
            if numeric_residual(cand if rc is None else rc, derived, screen, memo_s) >= TOLERANCE:
                continue
            rc = resolve_expr(cand, resolve) if rc is None else rc
            res = numeric_residual(rc, derived, env, memo_f)
        except (TypeError, KeyError):
            continue
        if res >= TOLERANCE:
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


def _with_references(env, resolve, memo):
    """``(env, True)`` with the value of every cross reference of ``resolve`` added to ``env``, so that a
    candidate is screened without substituting them (the values of the substituted trees, evaluated once);
    ``(env, False)`` when a reference is not a symbol, is a symbol of ``env`` itself, or cannot be evaluated."""
    if not resolve:
        return env, True
    if any(not isinstance(k, sp.Symbol) or k in env for k in resolve):
        return env, False
    out = dict(env)
    try:
        for k, v in resolve.items():
            out[k] = numeric_eval(resolve_expr(v, resolve), env, memo)
    except (TypeError, KeyError):
        return env, False
    return out, True


def judge(item, derived, resolve=None, env=None, note: str = "", max_size: int = 2,
          factor_symbols=DEFAULT_FACTOR_SYMBOLS, printed=None, details=None):
    """Compare a :class:`~smib_analysis.transcription.PrintedItem` with ``derived``: a CheckRecord.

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
    pexpr = item.expr if printed is None else printed
    cmp = compare(pexpr, derived, resolve, env)
    parts = [note] if note else []
    if cmp.equal:
        parts.append(f"printed = derived ({cmp.opinions()})")
        return CheckRecord(item.equation, item.label, pexpr, derived, CONSISTENT, None,
                           ". ".join(parts), cmp.residual, dict(details or {}))
    parts.append(f"printed != derived ({cmp.opinions()})")
    corr = search_correction(pexpr, derived, resolve, env, max_size, factor_symbols)
    if corr is None:
        parts.append(f"no edit of size <= {max_size} in the correction grammar repairs it")
        return CheckRecord(item.equation, item.label, pexpr, derived, INCONSISTENT, None,
                           ". ".join(parts), cmp.residual, dict(details or {}))
    parts.append(f"minimal correction (size {corr.size}): {corr.description}; "
                 f"then {corr.comparison.opinions()}")
    d = dict(details or {})
    d["correction_size"] = corr.size
    d["correction_edit"] = corr.description
    return CheckRecord(item.equation, item.label, pexpr, derived, MISPRINT, corr.expr,
                       ". ".join(parts), cmp.residual, d)
