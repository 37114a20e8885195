"""The exact zero test: the FLINT verdict against identities worked by hand and against SymPy's own path.

:func:`smib_analysis.zerotest.exact_verdict` decides a rational difference with FLINT's polynomial
arithmetic and leaves everything else to :func:`~smib_analysis.zerotest.exact_test` (SymPy's
``cancel``).  Each case below says by hand whether the difference is identically zero; the two paths
must both say so (the SymPy path is a second, independent implementation of the same reduction).
"""

import sys

import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from smib_analysis import symbols as S
from smib_analysis import zerotest as Z

th = S.x1 + S.delta_e
x, y = S.x2, S.x3

#: (difference, identically zero?) -- the truth worked out by hand
CASES = [
    ((x + y) ** 2 - x ** 2 - 2 * x * y - y ** 2, True),
    ((x + y) ** 2 - x ** 2 - y ** 2, False),                      # 2xy left
    (1 / (x + 1) + 1 / (x - 1) - 2 * x / (x ** 2 - 1), True),      # partial fractions
    (1 / (x + 1) + 1 / (x - 1) - x / (x ** 2 - 1), False),         # a factor 2 dropped: x/(x^2-1) left
    (sp.sin(th) ** 2 + sp.cos(th) ** 2 - 1, True),                 # the circle of theta = x1 + delta_e
    (sp.sin(S.delta) ** 2 + sp.cos(S.delta) ** 2 - 1, True),       # the circle of delta
    (sp.sin(2 * S.delta) - 2 * sp.sin(S.delta) * sp.cos(S.delta), True),
    (sp.cos(2 * th) - 1 + 2 * sp.sin(th) ** 2, True),
    (sp.tan(th) * sp.cos(th) - sp.sin(th), True),
    (sp.sin(th) ** 2 - sp.cos(th) ** 2 + 1, False),                # = 2 sin^2 on the circle
    ((sp.sin(th) ** 2 + sp.cos(th) ** 2) * sp.sin(S.delta) ** 2 + sp.cos(S.delta) ** 2 - 1, True),  # both circles
    (S.E * sp.sin(th) / (S.X_L + S.X_T) - S.E * sp.sin(th) * (S.X_L - S.X_T) / (S.X_L ** 2 - S.X_T ** 2), True),
    (S.x1 ** 2, False),                                            # zero only at one point
    (sp.Rational(1, 3) * x - x / 3, True),
    (sp.Rational(1, 3) * x - sp.Rational(333, 1000) * x, False),   # 1/3 is not 0.333
]


@pytest.mark.parametrize("diff, zero", CASES)
def test_verdict_is_the_hand_worked_one_by_both_paths(diff, zero):
    Z._exact_verdict.cache_clear()
    assert Z.exact_verdict(diff) is zero
    assert Z.exact_test(diff)[0] is zero                          # SymPy's cancel path
    assert Z._flint_verdict(Z.reduce_trig(diff)) is zero          # and the FLINT path itself decided it


def test_a_supported_difference_never_reaches_sympys_cancel(monkeypatch):
    Z._exact_verdict.cache_clear()

    def refuse(*a):
        raise AssertionError("the SymPy path ran")
    monkeypatch.setattr(Z, "_exact_test", refuse)
    assert Z.exact_verdict(sp.sin(th) ** 2 + sp.cos(th) ** 2 - 1 + x / (y + 1) - x / (y + 1)) is True
    assert Z.exact_verdict(x / (y + 1) - x / (y + 2)) is False


@pytest.mark.parametrize("diff", [
    sp.sqrt(x) ** 2 - x,                       # a radical: SymPy evaluates it to 0 itself
    sp.sqrt(x + 1) - sp.sqrt(x + 1) * 1,       # idem
    sp.Float(0.5) * x - x / 2,                 # a float coefficient
    sp.exp(x) - sp.exp(x) * (1 + y - y),       # another function
    sp.sqrt(x + y) - x,                        # a radical left: undecided
])
def test_what_flint_does_not_take_is_decided_by_sympy(diff):
    Z._exact_verdict.cache_clear()
    e = Z.reduce_trig(diff)
    if e != 0:
        assert Z._flint_verdict(e) is None
    assert Z.exact_verdict(diff) is Z.exact_test(diff)[0]


def test_declared_radicals_go_to_sympy():
    r = sp.Symbol("r", positive=True)
    Z._exact_verdict.cache_clear()
    assert Z.exact_verdict(r ** 2 - x - 1, {r: x + 1}) is True     # r^2 = x + 1 by declaration
    assert Z.exact_verdict(r ** 2 - x, {r: x + 1}) is False


def test_a_denominator_vanishing_on_the_circle_is_left_to_sympy():
    e = 1 / (sp.sin(th) ** 2 + sp.cos(th) ** 2 - 1)                 # not a function on the circle
    assert Z._flint_verdict(Z.reduce_trig(e)) is None


def test_without_python_flint_the_verdicts_are_the_same(monkeypatch):
    monkeypatch.setitem(sys.modules, "flint", None)                 # `import flint` raises ImportError
    for diff, zero in CASES:
        Z._exact_verdict.cache_clear()
        assert Z._flint_verdict(Z.reduce_trig(diff)) is None
        assert Z.exact_verdict(diff) is zero
    Z._exact_verdict.cache_clear()


_atoms = st.sampled_from([S.x1, S.x2, S.x3, S.E, S.X_L, sp.sin(th), sp.cos(th), sp.sin(S.delta),
                          sp.Integer(2), sp.Rational(-3, 7)])


@st.composite
def _rational(draw, depth=3):
    if depth == 0 or draw(st.booleans()):
        return draw(_atoms)
    a, b = draw(_rational(depth=depth - 1)), draw(_rational(depth=depth - 1))
    op = draw(st.sampled_from(["+", "-", "*", "/", "^"]))
    if op == "/":
        return a / (b + 5)          # + 5 keeps the denominator off zero on the sample's range
    if op == "^":
        return a ** draw(st.integers(-2, 3))
    return {"+": a + b, "-": a - b, "*": a * b}[op]


@settings(max_examples=40, deadline=None)
@given(_rational(), _rational())
def test_random_rational_differences_agree_with_sympy(a, b):
    for diff in (a - b, a * (sp.sin(th) ** 2 + sp.cos(th) ** 2) - a, (a + b) ** 2 - a ** 2 - 2 * a * b - b ** 2):
        Z._exact_verdict.cache_clear()
        try:
            ref = Z.exact_test(diff)[0]
        except ZeroDivisionError:
            continue
        if diff.has(sp.zoo, sp.nan):
            continue
        assert Z.exact_verdict(diff) is ref


def test_sympys_path_sees_a_cancelled_constant_as_zero():
    # SymPy's cancel returns `9/49 - 9/49` unevaluated for this one (found by the property test above):
    # the reference path must still call it zero
    d = (S.x1 - sp.Rational(3, 7)) ** 2 - S.x1 ** 2 + 6 * S.x1 / 7 - sp.Rational(9, 49)
    assert sp.expand(d) == 0
    Z._exact_test.cache_clear()
    assert Z.exact_test(d)[0] is True and Z.exact_difference(d) == 0
