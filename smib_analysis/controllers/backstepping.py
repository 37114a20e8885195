"""The Appendix's backstepping comparator: law (19) as printed, and the consistent repair.

Error coordinates (Appendix, Step 1-2; the main-text states, ``x3 = P_e``, are
used, because the printed ``x3*`` contains ``P_m``; the Appendix's own
definition "x3 = P_e - P_ee" would contradict it)::

    e1 = x1,  e2 = x2 + c1 x1,  e3 = x3 - x3*,  e4 = x4 - x4*,
    x3* = M e1 + c2 e2/2 + P_m - D x2,   x4* = c1 M x2 + c2 e2/2        (printed)

``V3 = (e1^2 + e2^2 + e3^2 + e4^2)/2`` of (25) (units: rad^2, (rad/s)^2 and pu^2
mixed, as in the paper).

``backstepping`` (:class:`Backstepping`)
    law (19) typed in exactly as printed.  It is the law that gives
    ``de3/dt = e2/M - c3 e3`` and ``de4/dt = e2/M - c4 e4``; with the printed
    ``x3*, x4*`` the closed loop then has
    ``dV3/dt = -c1 e1^2 - (c2/M) e2^2 - c3 e3^2 - c4 e4^2``, not the printed
    ``-sum c_i e_i^2``, and error dynamics ``de1 = e2 - c1 e1``,
    ``de2 = -e1 - (c2/M) e2 - (e3 + e4)/M`` (not (27)).

``backstepping_consistent`` (:class:`BacksteppingConsistent`)
    the law that makes the printed ``dV3/dt = -sum c_i e_i^2`` true.  With the
    printed ``x3*, x4*`` that identity is impossible: the inputs enter
    ``dV3/dt`` only through ``e3 de3/dt + e4 de4/dt``, so on ``e3 = e4 = 0``
    every law gives ``dV3/dt = -c1 e1^2 - (c2/M) e2^2``, which differs from
    ``-c1 e1^2 - c2 e2^2`` unless ``M = 1``.  The virtual controls must change;
    the minimal repair multiplies the ``c2 e2/2`` terms of ``x3*, x4*`` by ``M``::

        x3* = M e1 + M c2 e2/2 + P_m - D x2,   x4* = c1 M x2 + M c2 e2/2

    which makes the printed (24), ``dV2/dt = -c1 e1^2 - c2 e2^2 - e2 (e3 + e4)/M``,
    true.  The law is then *derived* symbolically (:func:`derive_law`) from
    (25) by asking ``de3/dt = e2/M - c3 e3`` (cancels the cross term
    ``-e2 e3/M`` and leaves ``-c3 e3^2``) and ``de4/dt = e2/M - c4 e4``; its rate
    is ``-sum c_i e_i^2`` (checked in :mod:`smib_analysis.checks.lyapunov`).

Gains: ``c1 = c3 = c4 = 20``, ``c2 = 2`` (Appendix, after (19)).
"""

from __future__ import annotations

import dataclasses

from .. import symbols as S
from ..optional import LazyModule
from .base import Controller, Gains, x2_dot

sp = LazyModule("sympy")

__all__ = ["BacksteppingGains", "Backstepping", "BacksteppingConsistent",
           "VIRTUAL_CONTROLS", "errors", "derive_law", "law_19", "actual_rate", "actual_error_dynamics"]


@dataclasses.dataclass(frozen=True)
class BacksteppingGains(Gains):
    """Gains of the Appendix's backstepping law (19) (1/s; ``c2`` as printed)."""

    c1: float = 20.0
    c2: float = 2.0
    c3: float = 20.0
    c4: float = 20.0


def _gain_symbols():
    return BacksteppingGains.symbols()


def _virtual(scale):
    _c1, _c2, _c3, _c4 = _gain_symbols()
    e1, e2 = S.x1, S.x2 + _c1 * S.x1
    return (S.M * e1 + scale * _c2 * e2 / 2 + S.P_m - S.D * S.x2,
            _c1 * S.M * S.x2 + scale * _c2 * e2 / 2)


#: variant -> (x3*, x4*) (pu): "printed" as in the Appendix, "consistent" with c2 e2/2 -> M c2 e2/2
VIRTUAL_CONTROLS = {"printed": lambda: _virtual(1), "consistent": lambda: _virtual(S.M)}


def errors(variant: str = "printed") -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """``(e1, e2, e3, e4)`` as functions of ``x`` (rad, rad/s, pu, pu)."""
    _c1, _c2, _c3, _c4 = _gain_symbols()
    x3s, x4s = VIRTUAL_CONTROLS[variant]()
    return S.x1, S.x2 + _c1 * S.x1, S.x3 - x3s, S.x4 - x4s


def derive_law(variant, f, g) -> sp.ImmutableMatrix:
    """Derive the law from (25): solve ``de3/dt = e2/M - c3 e3``, ``de4/dt = e2/M - c4 e4``.

    ``de_i/dt = grad(e_i) . (f + g u)`` is affine in ``u = [v1, v2]``; ``e3``
    depends on ``x3`` only through ``x3`` itself, so ``v1`` comes first and
    ``v2`` second, exactly as in (19).  Returns ``[u_f/T'_0, u_r/T_r]`` (pu/s).
    """
    _c1, _c2, _c3, _c4 = _gain_symbols()
    e1, e2, e3, e4 = errors(variant)
    v = sp.Matrix([S.v1, S.v2])
    xdot = sp.Matrix(f) + sp.Matrix(g) * v
    rate = [sum(sp.diff(e, xi) * xdot[i] for i, xi in enumerate(S.X)) for e in (e3, e4)]
    v1 = _solve_affine(rate[0], e2 / S.M - _c3 * e3, S.v1)
    v2 = _solve_affine(rate[1].subs(S.v1, v1), e2 / S.M - _c4 * e4, S.v2)
    return sp.ImmutableMatrix([v1, v2])


def _solve_affine(lhs, rhs, v):
    """Solve ``lhs(v) = rhs`` for ``v`` where ``lhs`` is affine in ``v`` (no simplification)."""
    lhs = sp.expand(lhs, deep=False, mul=True, multinomial=False, power_exp=False, power_base=False, log=False)
    coeff = sp.diff(lhs, v)
    if coeff.has(v) or coeff == 0:  # pragma: no cover - structure of (6)
        raise RuntimeError(f"rate is not affine in {v}")
    return (rhs - lhs.subs(v, 0)) / coeff


def law_19(f, g) -> sp.ImmutableMatrix:
    """Law (19) exactly as printed, on the model functions ``f, g`` (pu/s)."""
    _c1, _c2, _c3, _c4 = _gain_symbols()
    e1, e2, e3, e4 = errors("printed")
    x2d = x2_dot()
    v1 = (e2 / S.M - f[2] + (S.M + _c1 * _c2 / 2) * S.x2 + (_c2 / 2 - S.D) * x2d - _c3 * e3) / g[2, 0]
    v2 = (e2 / S.M - f[3] - g[3, 0] * v1 + (_c2 / 2 + _c1 * S.M) * x2d + _c1 * _c2 * S.x2 / 2
          - _c4 * e4) / g[3, 1]
    return sp.ImmutableMatrix([v1, v2])


def actual_rate(variant: str = "printed") -> sp.Expr:
    """Hand-derived closed-loop ``dV3/dt`` under the law of ``variant``.

    ``printed``: ``-c1 e1^2 - (c2/M) e2^2 - c3 e3^2 - c4 e4^2``;
    ``consistent``: ``-c1 e1^2 - c2 e2^2 - c3 e3^2 - c4 e4^2``.
    """
    _c1, _c2, _c3, _c4 = _gain_symbols()
    e1, e2, e3, e4 = errors(variant)
    k2 = _c2 / S.M if variant == "printed" else _c2
    return -_c1 * e1 ** 2 - k2 * e2 ** 2 - _c3 * e3 ** 2 - _c4 * e4 ** 2


def actual_error_dynamics(variant: str = "printed") -> tuple[sp.Expr, ...]:
    """Hand-derived closed-loop error dynamics ``de/dt`` (compare (27)).

    ``de1 = e2 - c1 e1``, ``de2 = -e1 - k e2 - (e3 + e4)/M`` (``k = c2/M`` printed,
    ``c2`` consistent), ``de3 = e2/M - c3 e3``, ``de4 = e2/M - c4 e4``.
    """
    _c1, _c2, _c3, _c4 = _gain_symbols()
    e1, e2, e3, e4 = errors(variant)
    k2 = _c2 / S.M if variant == "printed" else _c2
    return (e2 - _c1 * e1, -e1 - k2 * e2 - (e3 + e4) / S.M, e2 / S.M - _c3 * e3, e2 / S.M - _c4 * e4)


class _BacksteppingBase(Controller):
    gains_type = BacksteppingGains
    variant = "printed"

    def lyapunov(self):
        return sum(e ** 2 for e in errors(self.variant)) / 2

    def lyapunov_rate_claim(self):
        """The rate printed after (26): ``-sum_i c_i e_i^2``."""
        _c1, _c2, _c3, _c4 = _gain_symbols()
        e = errors(self.variant)
        return -sum(c * ei ** 2 for c, ei in zip((_c1, _c2, _c3, _c4), e))


class Backstepping(_BacksteppingBase):
    """Appendix law (19), as printed (gains ``c1 = c3 = c4 = 20``, ``c2 = 2``)."""

    name = "backstepping"
    label = "Backstepping (19)"
    provenance = ("paper, Appendix: law (19) as printed, x3*, x4* as printed, V3 of (25); "
                  "its claimed rate -sum c_i e_i^2 is false (actual: c2 e2^2 -> (c2/M) e2^2)")
    variant = "printed"

    def law_from(self, f, g):
        return law_19(f, g)


class BacksteppingConsistent(_BacksteppingBase):
    """The repaired Appendix design whose rate is the printed ``-sum c_i e_i^2`` (derived law)."""

    name = "backstepping_consistent"
    label = "Backstepping (consistent)"
    provenance = ("reconstruction: Appendix design with the c2 e2/2 terms of x3*, x4* scaled by M, "
                  "law derived from V3 of (25) so that dV3/dt = -sum c_i e_i^2")
    variant = "consistent"

    def law_from(self, f, g):
        return derive_law("consistent", f, g)
