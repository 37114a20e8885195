"""The exact zero test of a symbolic difference, below the laws (a user's declaration is checked with it).

:func:`exact_test` decides ``diff == 0`` exactly (True, False or None: undecided): trigonometry of
``theta = x1 + delta_e`` and ``theta = delta`` becomes polynomials in ``s, c`` (:func:`reduce_trig`), the
aggregates are replaced by their definitions, the difference is cancelled as a rational function
(:func:`exact_difference`) and its numerator reduced modulo ``s^2 + c^2 - 1``.  It is the exact opinion
of the verification engine (:mod:`smib_analysis.checks.engine`, which adds the numeric one and
documents :data:`TOLERANCE`); it lives on the plant's floor so that the controllers' declaration
checks (:mod:`smib_analysis.controllers.declcheck`) use it without importing the checks.
"""

from __future__ import annotations

from functools import lru_cache

from . import symbols as S
from .optional import LazyModule

sp = LazyModule("sympy")

__all__ = ["TOLERANCE", "as_basic", "reduce_trig", "exact_difference", "exact_test", "symbolic_zero"]

#: the one tolerance of every numeric opinion: relative to the sample-wide scale (dimensionless;
#: the policy is in :mod:`smib_analysis.checks.engine`)
TOLERANCE = 1e-9



@lru_cache(maxsize=None)
def _angles() -> tuple:
    """``((theta, s, c), ...)``: the angles the exact test reduces, with their sine and cosine symbols."""
    s1, c1 = sp.symbols("s_th c_th", real=True)        # sin, cos of x1 + delta_e
    s0, c0 = sp.symbols("s_delta c_delta", real=True)   # sin, cos of delta
    return ((S.x1 + S.delta_e, s1, c1), (S.delta, s0, c0))


# ------------------------------------------------------------ exact test
def _trig_rule(func):
    def rule(arg):
        for theta, s, c in _angles():
            for k in (1, 2):
                if sp.expand(arg - k * theta) == 0:
                    sv, cv = (s, c) if k == 1 else (2 * s * c, c**2 - s**2)
                    return {sp.sin: sv, sp.cos: cv, sp.tan: sv / cv, sp.cot: cv / sv}[func]
        return func(arg)
    return rule


def reduce_trig(expr, definitions: bool = True):
    """``sin/cos/tan/cot`` of ``theta`` or ``2 theta`` -> ``s, c`` (aggregates -> definitions first).

    ``theta`` is ``x1 + delta_e`` (symbols ``s_th, c_th``) or ``delta``
    (``s_delta, c_delta``).  Other trigonometric arguments are left alone.  With
    ``definitions=False`` the aggregates stay symbols.
    """
    e = as_basic(expr)
    if definitions:
        e = S.expand_definitions(e)
    for func in (sp.sin, sp.cos, sp.tan, sp.cot):
        if e.has(func):
            e = e.replace(func, _trig_rule(func))
    return e


def exact_difference(diff) -> sp.Expr:
    """``diff`` with trigonometry reduced (:func:`reduce_trig`) and cancelled as a rational function.

    0 if ``diff`` is identically zero as a rational function of ``x``, the parameters and
    ``s, c``; otherwise a readable difference (:func:`symbolic_zero` further applies
    ``s^2 + c^2 = 1`` and the declared radicals).
    """
    e = reduce_trig(diff)
    return e if e == 0 else sp.cancel(sp.together(e))


def _reduce_algebraic(num, algebraic):
    """Reduce the polynomial ``num`` with ``r^2 = q`` for each ``{r: q}`` of ``algebraic``."""
    for r, q in (algebraic or {}).items():
        if not num.has(r):
            continue
        q = sp.cancel(reduce_trig(q))
        poly = sp.Poly(num, r)
        even = sum(c * q ** (k // 2) for (k,), c in poly.terms() if k % 2 == 0)
        odd = sum(c * q ** (k // 2) for (k,), c in poly.terms() if k % 2 == 1)
        num = sp.numer(sp.together(sp.cancel(even) + r * sp.cancel(odd)))
    return num


def exact_test(diff, algebraic: dict | None = None) -> tuple[bool | None, sp.Expr]:
    """The exact opinion on ``diff == 0`` and the difference it reduced: ``(verdict, difference)``.

    Parameters
    ----------
    diff : sympy expression
    algebraic : dict, optional
        ``{r: q}``: symbols ``r`` standing for ``sqrt(q)`` (reduced with ``r^2 = q``).

    Returns
    -------
    verdict : bool or None
        True (identically zero), False, or None (undecided: radicals or other functions left).
    difference : sympy expression
        :func:`exact_difference` of ``diff`` (0 when it cancels without further reduction).

    Steps: :func:`exact_difference`, then its numerator expanded, reduced by
    ``algebraic`` and modulo ``s^2 + c^2 - 1`` for each angle (remainder in ``c`` of
    degree <= 1, which vanishes on the circle only if it is identically zero).  Results are
    memoised per process (the same difference recurs across checks).
    """
    return _exact_test(as_basic(diff), tuple(sorted((algebraic or {}).items(), key=str)))


@lru_cache(maxsize=512)
def _exact_test(diff, algebraic: tuple) -> tuple[bool | None, sp.Expr]:
    r = exact_difference(diff)
    if r == 0:
        return True, r
    num = sp.expand(sp.numer(r))
    num = sp.expand(_reduce_algebraic(num, dict(algebraic)))
    for _theta, s, c in _angles():
        if num.has(c) or num.has(s):
            num = sp.expand(sp.rem(num, c**2 + s**2 - 1, c))
    if num == 0:
        return True, r
    if num.atoms(sp.Function) or any(not p.exp.is_Integer for p in num.atoms(sp.Pow)):
        return None, r
    return False, r


def symbolic_zero(diff, algebraic: dict | None = None) -> bool | None:
    """Exact test of ``diff == 0``: True, False, or None (the verdict of :func:`exact_test`)."""
    return exact_test(diff, algebraic)[0]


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
