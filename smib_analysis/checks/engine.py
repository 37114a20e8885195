"""The one verification engine: is ``lhs - rhs`` zero?  Exact test first, numeric second opinion.

Every check of the package (errata of the printed equations, Lyapunov identities)
asks this one question through :func:`compare`, under one tolerance
(:data:`TOLERANCE`), and reports in one record type
(:class:`~smib_analysis.checks.record.CheckRecord`).

The zero test (:func:`compare`)
-------------------------------
1. **Exact** (:func:`symbolic_zero`): ``sin/cos/tan/cot`` of ``theta`` or
   ``2 theta`` become polynomials in ``s = sin theta``, ``c = cos theta``
   (``theta = x1 + delta_e`` and ``theta = delta``, :func:`reduce_trig`), the
   aggregates ``X'_dSigma, X_1, X_2, a, b ...`` are replaced by their definitions, and
   the difference is cancelled as a rational function (:func:`exact_difference`).
   The numerator is then reduced with ``r^2 = q`` for every declared algebraic
   symbol ``r`` (e.g. the I&I ``Delta``) and modulo ``s^2 + c^2 - 1`` for each angle.
   Result: True, False, or None (undecided: functions or radicals left).
   A rational difference without radicals is decided in FLINT's exact polynomial arithmetic
   (:func:`exact_verdict`: one common denominator, the numerator reduced modulo the circles; the
   same verdict, hundreds of times faster on the largest items), everything else by SymPy; the
   readable cancelled difference (:attr:`Comparison.difference`) is computed only when read.
2. **Numeric** (:func:`~smib_analysis.checks.numeric.numeric_residual`): the relative
   residual at random points of the valid region
   (:func:`~smib_analysis.checks.numeric.sample_env`), evaluated by a small tree
   interpreter (:func:`~smib_analysis.checks.numeric.numeric_eval`; no code generation).

``equal`` means: the numeric residual is below :data:`TOLERANCE` and the exact test does
not say "nonzero" (an undecided exact test defers to the numeric one).

Tolerance policy (:data:`TOLERANCE`)
------------------------------------
Two expressions ``a, b`` agree numerically on a sample of ``n`` points when::

    max_k |a_k - b_k|  <  TOLERANCE * max(max_k |a_k|, max_k |b_k|)      (both zero: agree)

* **Relative**, because the compared quantities have every unit of the paper
  (rad/s, pu/s, pu^2/s, mixed in ``V3``) and sample-wide magnitudes from 0.3 to 1e7
  (measured; the largest are closed-loop ``dV/dt`` with gains up to 30): an absolute
  threshold would depend on the units and be meaningless at one end of that range.
* **Against the sample-wide scale**, not point by point: near a common zero of
  ``a`` and ``b`` the pointwise ratio is round-off over round-off, O(1), a false
  alarm; the sample-wide scale measures the difference against the size the two
  expressions actually take.  The measure does not grow with ``n`` (max norms).
* **1e-9**: double-precision evaluation of two equal forms of these expressions
  differs by at most about 1e-13 of the scale (measured with ``smib-analysis verify
  --json``: 1.0e-13 for the corrected (24), a cancelling 13-term numerator; 2.8e-14 for
  the Lyapunov equation of the I&I cascade at gains up to 30; 2e-15 or less for every
  other consistent item), while the smallest genuine discrepancy is 3.2e-2 ((4) f3, a
  factor 2 on one term); 1e-9 sits four decades above round-off and seven below the
  smallest real difference, so neither a larger rounding error nor a smaller misprint
  flips a verdict.  A discrepancy supported on a set of measure zero is invisible to
  any sample: that is why the exact test comes first.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

from ..zerotest import TOLERANCE, as_basic, exact_difference, exact_test, exact_verdict, reduce_trig, symbolic_zero
from .numeric import components, default_env, numeric_residual

__all__ = ["TOLERANCE", "Comparison", "reduce_trig", "exact_difference", "exact_test", "exact_verdict", "symbolic_zero",
           "compare", "resolve_expr"]


@dataclass(frozen=True)
class Comparison:
    """Both opinions on ``lhs - rhs``.

    Attributes
    ----------
    symbolic : bool or None
        Exact zero test (:func:`exact_verdict`, the verdict of :func:`exact_test`; all components for
        vectors); None = undecided or not run.
    residual : float
        Relative numeric residual (:func:`numeric_residual`, dimensionless).
    components : tuple or None
        The differences ``printed - derived`` of each component as given (None when the exact test did
        not run); :attr:`difference` reduces them.
    """

    symbolic: bool | None
    residual: float
    components: tuple | None = field(default=None, repr=False)

    @property
    def difference(self) -> tuple | None:
        """The exact difference of each component (:func:`exact_difference`), or None when the exact test did
        not run; cancelled on first access (the verdict does not need it; memoised per process)."""
        if self.components is None:
            return None
        return tuple(_difference(c) for c in self.components)

    @property
    def numeric(self) -> bool:
        """True when the numeric residual is below :data:`TOLERANCE`."""
        return self.residual < TOLERANCE

    @property
    def equal(self) -> bool:
        """Equal by both opinions (an undecided exact test defers to the numeric one)."""
        return self.numeric and self.symbolic is not False

    @property
    def agree(self) -> bool:
        """The two opinions do not contradict each other."""
        return self.symbolic is None or self.symbolic == self.numeric

    def opinions(self) -> str:
        """The two opinions in words, e.g. for a record's note."""
        sym = {True: "exact difference 0", False: "exact difference nonzero",
               None: "exact test undecided"}[self.symbolic]
        return f"{sym}; numeric relative residual {self.residual:.2e} on the sample points"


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


def compare(printed, derived, resolve=None, env=None, exact: bool = True, algebraic=None) -> Comparison:
    """The zero test: both opinions on ``printed - derived`` (module docstring).

    Parameters
    ----------
    printed, derived : sympy expressions or numbers, or equal-length vectors of them
        In any of the symbols of ``env`` (mixing states and physical variables is fine:
        the environment is consistent).  Vectors (matrices, lists, tuples) are compared
        component by component, against one scale (:func:`numeric_residual`).
    resolve : dict, optional
        Cross references substituted into ``printed`` first (see :func:`resolve_expr`).
    env : dict, optional
        Sample environment (default: :func:`default_env`, 200 points, seed 0).
    exact : bool
        Run the exact test too (False: numeric only, ``symbolic=None``).
    algebraic : dict, optional
        ``{r: q}`` radical symbols for the exact test (:func:`exact_test`); ``env`` must
        give ``r`` its value ``sqrt(q)``.
    """
    env = default_env() if env is None else env
    p = tuple(resolve_expr(e, resolve) for e in components(printed))
    d = components(derived)
    res = numeric_residual(p, d, env)
    if not exact:
        return Comparison(None, res)
    diffs = tuple(as_basic(a - b) for a, b in zip(p, d))
    verdicts = [exact_verdict(x, algebraic) for x in diffs]
    sym = False if False in verdicts else (None if None in verdicts else True)
    return Comparison(sym, res, diffs)


@lru_cache(maxsize=256)
def _difference(diff):
    return exact_difference(diff)
