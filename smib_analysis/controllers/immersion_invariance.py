"""I&I reconstruction (the law of [15] is not given in the paper).

The paper compares law (16) with an immersion-and-invariance (I&I) controller
of its reference [15] but prints neither that law nor its gains.  This module
is *our* Astolfi-Ortega I&I design for the plant (6); every plot and table
labels it "I&I reconstruction (the law of [15] is not given in the paper)".

Design
------
Target system (the desired (x1, x2) behaviour): the linear oscillator
``dxi1/dt = xi2``, ``dxi2/dt = -k1 xi1 - k2 xi2`` with ``k1, k2 > 0`` (globally
exponentially stable; a linear target keeps the closed loop analysable and
makes its spectrum directly comparable with (16), whose closed loop is linear
in its own coordinates).  Immersion map ``pi(xi) = (xi1, xi2, pi3, pi4)`` with
``pi3 + pi4 = pi(xi1, xi2) = P_m - D xi2 + M (k1 xi1 + k2 xi2)`` (pu): on
``x3 + x4 = pi`` row 2 of (6) is exactly the target's second row.  The second
manifold condition fixes the split between ``x3`` and ``x4`` by voltage
regulation, ``V_t(x) = V_t0`` with ``V_t(x) = (1 + x4/x3) Delta(x1, x3)/X'_dSigma``
(Section 2, checked against :func:`smib_analysis.model.svc_bus_voltage` in
:mod:`smib_analysis.checks.lyapunov`) and ``V_t0 = V_t(x_e)``.

Off-manifold coordinates (pu)::

    z1 = x3 + x4 - pi(x1, x2),   z2 = V_t(x) - V_t0

and the law makes ``dz/dt = -Lambda z``, ``Lambda = diag(lambda1, lambda2)``.
Triangular solution: with ``s = x3 + x4``, ``ds/dt = dpi/dt - lambda1 z1``;
``V_t`` depends on ``(x1, x3, s)``, so ``dx3/dt`` follows from
``dz2/dt = -lambda2 z2``, then ``v1 = (dx3/dt - f3)/g31`` and
``v2 = (ds/dt - f3 - f4 - (g31 + g41) v1)/g42``.  It needs ``g31 != 0``,
``g42 != 0`` and ``dV_t/dx3|_s != 0``; the last one equals
``-s V^2 X1 sin (V^2 X1 sin + X2 X'_dSigma x3 cos)/(R V^2 sin^2 x3^2 X'_dSigma)``
(``R = Delta``), nonzero for ``s > 0``, ``x3 > 0`` and ``0 < x1 + delta_e < pi/2``.
(Equivalently, the decoupling matrix of ``(z1, z2)`` has determinant
``g31 g42 (dV_t/dx4 - dV_t/dx3)``.)

Closed loop, in ``zeta = (x1, x2, z1, z2)`` (globally, wherever the coordinates
are defined)::

    dx1 = x2,  dx2 = -k1 x1 - k2 x2 - z1/M,  dz1 = -lambda1 z1,  dz2 = -lambda2 z2

a linear cascade ``dzeta/dt = A zeta``: the manifold ``z = 0`` is invariant and
attractive and the restricted dynamics are the target.  Lyapunov function
``V = zeta^T P zeta`` with ``A^T P + P A = -I`` (solved symbolically), so
``dV/dt = -|zeta|^2``.

Default gains
-------------
Law (16) with ``c1 = c2 = c3 = 10`` has, in its coordinates
``(x1, c1 x1 + x2, P, Q)``, the linear closed loop ``A16 = [[-c1, 1, 0, 0],
[-1, -1, 1, 1], [0, -1, -c2, 0], [0, -1, 0, -c3]]`` with characteristic
polynomial ``(s + 10)^2 (s^2 + 11 s + 13)``: eigenvalues ``-10, -10`` and
``-1.3467, -9.6533``.  We pick ``k1 = 13``, ``k2 = 11`` (the target's
polynomial ``s^2 + k2 s + k1`` equals that quadratic) and
``lambda1 = lambda2 = 10``, so that the two designs have *identical*
small-signal poles and any difference in the simulations is nonlinear
(tests check this equality from the linearised closed loops).
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

from .. import symbols as S
from ..optional import LazyModule
from .base import Controller, Gains, design_model

sp = LazyModule("sympy")

__all__ = ["IIGains", "ImmersionInvariance", "LABEL", "terminal_voltage", "terminal_voltage_eq",
           "off_manifold", "cascade_matrix", "lyapunov_matrix", "law_parts", "ROOT"]

#: the label used everywhere for this design
LABEL = "I&I reconstruction (the law of [15] is not given in the paper)"

def _root():
    return sp.Symbol("R_Delta", positive=True)


def __getattr__(name):
    """``ROOT``: the placeholder for ``Delta(x1, x3)`` (pu^2) in the exact-arithmetic form of the law."""
    if name == "ROOT":
        return _root()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@dataclasses.dataclass(frozen=True)
class IIGains(Gains):
    """Gains of the I&I reconstruction: target ``k1`` (1/s^2), ``k2`` (1/s), ``lambda1, lambda2`` (1/s).

    Defaults match the small-signal poles of law (16) with ``c = 10`` (module docstring).
    """

    k1: float = 13.0
    k2: float = 11.0
    lambda1: float = 10.0
    lambda2: float = 10.0


def _gain_symbols():
    return IIGains.symbols()


def _delta_sq():
    """``Delta(x1, x3)^2`` of Section 2 (pu^2), in the aggregates ``X'_dSigma, X_1, X_2``."""
    sn, cs = sp.sin(S.x1 + S.delta_e), sp.cos(S.x1 + S.delta_e)
    return ((S.x3 * S.X_dSp * S.X2 / (S.V * sn)) ** 2 + (S.V * S.X1) ** 2
            + 2 * S.X1 * S.X2 * S.X_dSp * S.x3 * cs / sn)


def _vt_root():
    """``V_t`` with ``Delta`` kept as the symbol :data:`ROOT` (pu)."""
    return (1 + S.x4 / S.x3) * _root() / S.X_dSp


def terminal_voltage() -> sp.Expr:
    """``V_t(x) = (1 + x4/x3) Delta(x1, x3)/X'_dSigma`` (pu), Section 2."""
    return _vt_root().xreplace({_root(): sp.sqrt(_delta_sq())})


def terminal_voltage_eq() -> sp.Expr:
    """``V_t0 = V_t(x_e)`` (pu), ``x_e = (0, 0, P_m, 0)``."""
    return terminal_voltage().subs({S.x1: 0, S.x3: S.P_m, S.x4: 0})


def _d(expr, xi):
    """Total partial derivative in ``xi`` of an expression in ``x`` and :data:`ROOT`."""
    return sp.diff(expr, xi) + sp.diff(expr, _root()) * sp.diff(_delta_sq(), xi) / (2 * _root())


def _pi():
    """``pi(x1, x2) = P_m - D x2 + M (k1 x1 + k2 x2)`` (pu)."""
    _k1, _k2, _l1, _l2 = _gain_symbols()
    return S.P_m - S.D * S.x2 + S.M * (_k1 * S.x1 + _k2 * S.x2)


def off_manifold(root: bool = False) -> tuple[sp.Expr, sp.Expr]:
    """``(z1, z2) = (x3 + x4 - pi, V_t - V_t0)`` (pu); with ``root=True`` ``Delta`` stays :data:`ROOT`."""
    vt = _vt_root() if root else terminal_voltage()
    return S.x3 + S.x4 - _pi(), vt - terminal_voltage_eq()


def law_parts(f, g) -> dict:
    """The law in exact-arithmetic form (``Delta`` = :data:`ROOT`), with its pieces.

    Returns
    -------
    dict
        ``"v1"``, ``"v2"`` (pu/s), ``"sdot"`` (desired ``d(x3 + x4)/dt``),
        ``"x3dot"`` (desired ``dx3/dt``), ``"dvt"`` (``dV_t/dx1, dV_t/dx3, dV_t/dx4``),
        ``"dvt_x3_at_s"`` (``dV_t/dx3`` at fixed ``x3 + x4``), all in ``x``, :data:`ROOT`,
        parameters, gains.
    """
    _k1, _k2, _l1, _l2 = _gain_symbols()
    z1, z2 = off_manifold(root=True)
    vt = _vt_root()
    dvt = tuple(_d(vt, xi) for xi in (S.x1, S.x3, S.x4))
    pi = _pi()
    sdot = sp.diff(pi, S.x1) * f[0] + sp.diff(pi, S.x2) * f[1] - _l1 * z1
    dvt_x3_s = dvt[1] - dvt[2]
    x3dot = (-_l2 * z2 - dvt[0] * f[0] - dvt[2] * sdot) / dvt_x3_s
    v1 = (x3dot - f[2]) / g[2, 0]
    v2 = (sdot - f[2] - f[3] - (g[2, 0] + g[3, 0]) * v1) / g[3, 1]
    return {"v1": v1, "v2": v2, "sdot": sdot, "x3dot": x3dot, "dvt": dvt, "dvt_x3_at_s": dvt_x3_s}


def cascade_matrix() -> sp.ImmutableMatrix:
    """``A`` of the closed loop ``dzeta/dt = A zeta``, ``zeta = (x1, x2, z1, z2)``."""
    _k1, _k2, _l1, _l2 = _gain_symbols()
    return sp.ImmutableMatrix([[0, 1, 0, 0], [-_k1, -_k2, -1 / S.M, 0],
                               [0, 0, -_l1, 0], [0, 0, 0, -_l2]])


@lru_cache(maxsize=None)
def lyapunov_matrix() -> sp.ImmutableMatrix:
    """Symmetric ``P`` with ``A^T P + P A = -I`` (exact, in ``k1, k2, lambda1, lambda2, M``)."""
    A = sp.Matrix(cascade_matrix())
    n = A.shape[0]
    p = sp.symbols(f"p0:{n * (n + 1) // 2}")
    P = sp.zeros(n, n)
    it = iter(p)
    for i in range(n):
        for j in range(i, n):
            P[i, j] = P[j, i] = next(it)
    eqs = list(A.T * P + P * A + sp.eye(n))
    sol = sp.solve(eqs, p, dict=True)[0]
    return sp.ImmutableMatrix(P.subs(sol).applyfunc(sp.factor))


class ImmersionInvariance(Controller):
    """I&I reconstruction (the law of [15] is not given in the paper); see the module docstring."""

    name = "immersion_invariance"
    label = LABEL
    provenance = ("reconstruction (Astolfi-Ortega I&I): linear target for (x1, x2), manifold "
                  "x3 + x4 = pi(x1, x2) and V_t = V_t0, dz/dt = -Lambda z; " + LABEL)
    gains_type = IIGains

    def law_from(self, f, g):
        parts = law_parts(f, g)
        back = {_root(): sp.sqrt(_delta_sq())}
        return sp.ImmutableMatrix([S.expand_definitions(parts[k].xreplace(back)) for k in ("v1", "v2")])

    def singular_denominators(self):
        """``dV_t/dx3`` at fixed ``x3 + x4`` (pu/pu), the divisor of the desired ``dx3/dt``.

        It tends to zero as ``x3 -> inf`` at fixed ``x3 + x4`` (a finite escape of ``x``
        while ``zeta`` stays bounded), which is where this law breaks down.
        """
        d = law_parts(*design_model())["dvt_x3_at_s"].xreplace({_root(): sp.sqrt(_delta_sq())})
        return (("dV_t/dx3 at fixed x3 + x4", S.expand_definitions(d)),)

    def lyapunov(self):
        z1, z2 = off_manifold()
        zeta = sp.Matrix([S.x1, S.x2, z1, z2])
        return S.expand_definitions((zeta.T * sp.Matrix(lyapunov_matrix()) * zeta)[0, 0])

    def lyapunov_rate_claim(self):
        z1, z2 = off_manifold()
        return S.expand_definitions(-(S.x1 ** 2 + S.x2 ** 2 + z1 ** 2 + z2 ** 2))
