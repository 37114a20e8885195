"""Law (16) in the coordinates ``z = (x1, c1 x1 + x2, P, Q)``: an exactly linear closed loop.

With ``P``, ``Q`` of (12) and the law (16) on the derived model, the closed
loop is ``dz/dt = A_z z`` with

    A_z = [[-c1,  1,   0,   0],
           [ -1, -1,   1,   1],
           [  0, -1, -c2,   0],
           [  0, -1,   0, -c3]]

(the rows follow from ``dx1/dt = x2``, row 2 of (6), and ``dx3/dt = M P~``,
``dx4/dt = M Q~`` that (16) enforces).  ``A_z`` contains no plant parameter, so
the closed-loop eigenvalues -- which do not depend on coordinates -- are the
same at every operating point (``P_m``, ``delta_e``) and for every ``M``, ``D``,
``X_L``, ... as long as the map ``x -> z`` and (2) are invertible
(``sin(delta) != 0``, ``P_E != 0``).  Units: ``z1`` rad, ``z2`` rad/s, ``z3``,
``z4`` rad/s^2 (``P``, ``Q`` of (12)); ``A_z`` in 1/s.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .choices import DEFAULT_CONVENTION, DEFAULT_LAG
from . import symbols as S

__all__ = ["z_coordinates", "z_matrix", "z_matrix_derived", "characteristic_polynomial",
           "z_residual", "s"]

#: Laplace variable of the characteristic polynomial (1/s)
s = sp.Symbol("s")


def _gains():
    from .controllers.backstepping_like import BacksteppingLikeGains

    return BacksteppingLikeGains.symbols()


def z_coordinates() -> sp.ImmutableMatrix:
    """``z(x) = [x1, c1 x1 + x2, P, Q]`` with ``P``, ``Q`` of (12)."""
    from .controllers.backstepping_like import pq

    c1 = _gains()[0]
    P, Q = pq()
    return sp.ImmutableMatrix([S.x1, c1 * S.x1 + S.x2, P, Q])


def z_matrix() -> sp.ImmutableMatrix:
    """The hand-derived ``A_z`` (1/s), symbolic in ``c1, c2, c3``."""
    c1, c2, c3 = _gains()
    return sp.ImmutableMatrix([[-c1, 1, 0, 0], [-1, -1, 1, 1], [0, -1, -c2, 0], [0, -1, 0, -c3]])


@lru_cache(maxsize=None)
def _closed_loop_z(lag: str, convention: str):
    """``dz/dt`` of the closed loop as a function of ``x`` (simplified where possible)."""
    from .controllers.backstepping_like import BacksteppingLike
    from .model import derived_fg

    f, g = derived_fg(lag, convention)
    v = BacksteppingLike().law(lag, convention)
    xdot = sp.Matrix(f) + sp.Matrix(g) * sp.Matrix(v)
    # the law makes rows 3, 4 exactly M P~ and M Q~; prove it by cancellation
    rows = [sp.cancel(sp.together(S.expand_definitions(e))) for e in xdot]
    z = z_coordinates()
    zdot = z.jacobian(sp.Matrix(S.X)) * sp.Matrix(rows)
    return sp.ImmutableMatrix([sp.cancel(sp.expand(e)) for e in zdot])


def z_residual(lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION) -> sp.ImmutableMatrix:
    """``dz/dt - A_z z`` of the closed loop (16) as a function of ``x``; simplifies to zero.

    Computed symbolically from the derived ``f``, ``g`` and the registered law
    (16); zero means the closed loop is exactly ``dz/dt = A_z z``.
    """
    r = _closed_loop_z(lag, convention) - z_matrix() * z_coordinates()
    return sp.ImmutableMatrix([sp.simplify(sp.cancel(sp.expand(e))) for e in r])


def z_matrix_derived(lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION) -> sp.ImmutableMatrix:
    """``A_z`` computed (not typed in): the Jacobian of ``dz/dt`` w.r.t. ``z`` via ``dz/dx``.

    ``dz/dt(x)`` is linear in ``x`` after cancellation, so
    ``A_z = d(dz/dt)/dx (dz/dx)^-1`` exactly.
    """
    zd = _closed_loop_z(lag, convention)
    Tz = z_coordinates().jacobian(sp.Matrix(S.X))
    A = sp.Matrix(zd).jacobian(sp.Matrix(S.X)) * Tz.inv()
    return sp.ImmutableMatrix(sp.simplify(A))


def characteristic_polynomial(expand: bool = True) -> sp.Expr:
    """``det(s I - A_z)``, a quartic in ``s`` with coefficients in ``c1, c2, c3`` only."""
    p = (s * sp.eye(4) - z_matrix()).det()
    return sp.expand(p) if expand else sp.factor(p)
