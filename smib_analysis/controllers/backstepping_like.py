"""The paper's proposed backstepping-like coordinated law (16), with V3 of (11).

Section 3: ``P`` and ``Q`` of (12), ``P~`` and ``Q~`` of (14) (with the
``x2`` coefficient ``(c1 + 3)/2`` that follows from (13) once its misprinted
``x2/3`` is read as ``x2/2``), the law (16) and the Lyapunov function
``V3 = x1^2/2 + (c1 x1 + x2)^2/2 + P^2/2 + Q^2/2`` of (11), whose claimed rate is (17).
"""

from __future__ import annotations

import dataclasses

from .. import symbols as S
from ..optional import LazyModule
from .base import Controller, Gains, x2_dot

sp = LazyModule("sympy")

__all__ = ["BacksteppingLikeGains", "BacksteppingLike", "pq", "pq_tilde"]


@dataclasses.dataclass(frozen=True)
class BacksteppingLikeGains(Gains):
    """Gains of law (16) (1/s); the paper uses ``c1 = c2 = c3 = 10``."""

    c1: float = 10.0
    c2: float = 10.0
    c3: float = 10.0


def _gain_symbols():
    return BacksteppingLikeGains.symbols()


def pq():
    """``(P, Q)`` of (12) (rad/s^2)."""
    _c1, _c2, _c3 = _gain_symbols()
    common = (_c1 + 1) * S.x1 / 2 + (_c1 + 1 - S.D / S.M) * S.x2 / 2
    return common + (S.P_m - S.x3) / S.M, common - S.x4 / S.M


def pq_tilde():
    """``(P~, Q~)`` of (14) (rad/s^3)."""
    _c1, _c2, _c3 = _gain_symbols()
    P, Q = pq()
    common = _c1 * S.x1 + (_c1 + 3) * S.x2 / 2 + (_c1 + 1 - S.D / S.M) * x2_dot() / 2
    return _c2 * P + common, _c3 * Q + common


class BacksteppingLike(Controller):
    """Backstepping-like coordinated excitation and SVC law (16) of the paper."""

    name = "backstepping_like"
    label = "Backstepping-like (16)"
    provenance = "paper, Section 3: law (16) with (12), (14); V3 of (11); claimed rate (17)"
    gains_type = BacksteppingLikeGains

    def law_from(self, f, g):
        Pt, Qt = pq_tilde()
        v1 = (-f[2] + S.M * Pt) / g[2, 0]
        v2 = (-f[3] - g[3, 0] * v1 + S.M * Qt) / g[3, 1]
        return sp.ImmutableMatrix([v1, v2])

    def lyapunov(self):
        _c1, _c2, _c3 = _gain_symbols()
        P, Q = pq()
        return (S.x1 ** 2 + (_c1 * S.x1 + S.x2) ** 2 + P ** 2 + Q ** 2) / 2

    def lyapunov_rate_claim(self):
        _c1, _c2, _c3 = _gain_symbols()
        P, Q = pq()
        return -_c1 * S.x1 ** 2 - (_c1 * S.x1 + S.x2) ** 2 - _c2 * P ** 2 - _c3 * Q ** 2
