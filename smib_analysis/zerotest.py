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

__all__ = ["TOLERANCE", "as_basic", "reduce_trig", "exact_difference", "exact_test", "exact_verdict", "symbolic_zero"]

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
    if e == 0:
        return e
    # ``doit`` evaluates what SymPy's ``cancel`` can leave unevaluated: it returns ``9/49 - 9/49`` as an
    # unevaluated sum for ``(x - 3/7)**2 - x**2 + 6*x/7 - 9/49`` (SymPy 1.14), which is not ``== 0``
    return sp.cancel(sp.together(e)).doit()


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
    """Exact test of ``diff == 0``: True, False, or None (:func:`exact_verdict`, the verdict of :func:`exact_test`)."""
    return exact_verdict(diff, algebraic)


def exact_verdict(diff, algebraic: dict | None = None) -> bool | None:
    """The verdict of :func:`exact_test` on ``diff == 0`` (True, False or None), without the readable difference.

    The same decision, by the same reduction (trigonometry to ``s, c``, aggregates to their definitions,
    ``s^2 + c^2 = 1``), computed faster where it can be: a difference that is a rational function with
    rational coefficients of its symbols and the ``s, c`` of :func:`reduce_trig` (no declared radicals, no
    floats, no other function) is brought over one common denominator in FLINT's sparse multivariate
    polynomials (python-flint, exact rational arithmetic in C), and its numerator is reduced modulo
    ``s^2 + c^2 - 1`` for each angle (lexicographic order with ``c`` leading, so the remainder has degree
    <= 1 in each ``c``, zero exactly when the numerator vanishes on the circles).  Anything else -- and any
    machine without python-flint -- takes the path of :func:`exact_test` (SymPy's ``cancel``), which is
    also the reference the tests compare this one with.  Memoised per process.
    """
    return _exact_verdict(as_basic(diff), tuple(sorted((algebraic or {}).items(), key=str)))


@lru_cache(maxsize=512)
def _exact_verdict(diff, algebraic: tuple) -> bool | None:
    if not algebraic:
        fast = _flint_verdict(reduce_trig(diff))
        if fast is not None:
            return fast
    return _exact_test(diff, algebraic)[0]


class _Unsupported(Exception):
    """The expression is not a rational function with rational coefficients (the SymPy path decides)."""


def _flint_verdict(e) -> bool | None:
    """``e == 0`` on the circles ``s^2 + c^2 = 1`` by FLINT arithmetic, or None when ``e`` is not supported."""
    try:
        import flint
    except ImportError:
        return None
    if not hasattr(flint, "fmpq_mpoly_ctx"):  # python-flint before 0.7 has no multivariate polynomials
        return None
    if e == 0:
        return True
    symbols = sorted(e.free_symbols, key=lambda x: (x.name, str(x.assumptions0)))
    circles = [(s, c) for _theta, s, c in _angles() if s in e.free_symbols or c in e.free_symbols]
    lead = [c for _s, c in circles]
    order = lead + [x for x in symbols if x not in lead] + [s for s, _c in circles if s not in symbols]
    if not order:
        return None  # a number SymPy did not reduce to 0: let SymPy decide
    ctx = flint.fmpq_mpoly_ctx.get(tuple(f"v{i}" for i in range(len(order))), "lex")
    gens = dict(zip(order, ctx.gens()))
    one = ctx.from_dict({(0,) * len(order): 1})
    try:
        num, den = _to_fraction(e, gens, one, {})
    except _Unsupported:
        return None
    mods = [gens[c] ** 2 + gens[s] ** 2 - 1 for s, c in circles]
    for g in mods:
        num = num % g
        den = den % g
    if den == 0:
        return None  # the denominator vanishes on the circle: not a function there, SymPy decides
    return num == 0


def _to_fraction(e, gens, one, memo):
    """``(numerator, denominator)`` of ``e`` as FLINT polynomials (no cancellation: a zero test needs none)."""
    got = memo.get(e)
    if got is not None:
        return got
    if e.is_Symbol:
        out = (gens[e], one)
    elif e.is_Rational:
        out = (one * int(e.p), one * int(e.q))
    elif e.is_Add:
        groups: dict = {}
        for a in e.args:
            n, d = _to_fraction(a, gens, one, memo)
            key = d.repr()
            if key in groups:
                groups[key][0] += n
            else:
                groups[key] = [n, d]
        parts = list(groups.values())
        num, den = parts[0]
        for n, d in parts[1:]:
            num, den = num * d + n * den, den * d
        out = (num, den)
    elif e.is_Mul:
        num, den = one, one
        for a in e.args:
            n, d = _to_fraction(a, gens, one, memo)
            num, den = num * n, den * d
        out = (num, den)
    elif e.is_Pow and e.exp.is_Integer:
        n, d = _to_fraction(e.base, gens, one, memo)
        k = int(e.exp)
        out = (n ** k, d ** k) if k >= 0 else (d ** -k, n ** -k)
        if out[1] == 0:
            raise _Unsupported(e)
    else:
        raise _Unsupported(e)  # floats, radicals, functions, infinities
    memo[e] = out
    return out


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
