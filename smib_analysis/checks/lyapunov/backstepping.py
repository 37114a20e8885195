"""Lyapunov claims of the Appendix: law (19) as printed and its consistent repair, V3 of (25), (24), (27).

Every identity is tested on :func:`~smib_analysis.controllers.base.generic_model` (opaque
``f3, f4, g31, g41, g42``), so it holds (or fails) for every plant of the form (6).
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from ... import symbols as S
from ...controllers import backstepping as bs
from ...controllers import get_controller
from ...controllers.base import closed_loop_rate, generic_model
from ...transcription import PRINTED
from ...transcription.appendix import C as C_PRINTED
from ...transcription.appendix import E as E_PRINTED
from .common import EVIDENCE_DEFINITE, EVIDENCE_RATE, fact, gains, identity

__all__ = ["checks_backstepping", "printed_27"]

_VARIANTS = (("backstepping", "printed"), ("backstepping_consistent", "consistent"))


def printed_27(e) -> list:
    """(27) as printed, with its ``e_i`` replaced by the error coordinates ``e`` (and its ``c_i`` by the gains)."""
    sub = {**dict(zip(E_PRINTED, e)), **dict(zip(C_PRINTED, gains("backstepping")))}
    return [PRINTED[f"(27) de{i}/dt"].expr.xreplace(sub) for i in range(1, 5)]


def _actual_minus_27(variant) -> str:
    """``actual - (27)`` in the error variables (rows of the closed-loop error dynamics minus (27))."""
    c1, c2, c3, c4 = gains("backstepping")
    es = E_PRINTED
    k2 = c2 / S.M if variant == "printed" else c2
    act = (es[1] - c1 * es[0], -es[0] - k2 * es[1] - (es[2] + es[3]) / S.M,
           es[1] / S.M - c3 * es[2], es[1] / S.M - c4 * es[3])
    return "actual - (27) = " + str([sp.factor(a - b) for a, b in zip(act, printed_27(es))])


def checks_backstepping() -> list:
    """Records of (19) and its repair: the law's derivation, the actual and the claimed dV3/dt, (24), (27), V3."""
    out = []
    fg, gg = generic_model()
    c1, c2, c3, c4 = gains("backstepping")
    nu = sp.Matrix([S.v1, S.v2])
    for name, variant in _VARIANTS:
        ctl = get_controller(name)
        V, u = ctl.lyapunov(), ctl.law_from(fg, gg)
        rate = closed_loop_rate(V, fg, gg, u)
        e = bs.errors(variant)
        if variant == "printed":
            out.append(identity(name, "(19)", "(19) as printed is the law derived from V3 of (25) with the printed "
                                              "x3*, x4* (de3 = e2/M - c3e3, de4 = e2/M - c4e4)",
                                sp.Matrix(u), bs.derive_law("printed", fg, gg)))
            out.append(identity(name, "(26)", "actual dV3/dt = -c1e1^2 - (c2/M)e2^2 - c3e3^2 - c4e4^2",
                                rate, bs.actual_rate("printed")))
            rate_any = closed_loop_rate(V, fg, gg, nu)
            on = {S.x3: S.x3 - e[2], S.x4: S.x4 - e[3]}   # x3 = x3*, x4 = x4*
            out.append(identity(name, "(26)", "with the printed x3*, x4* no law achieves -sum c_i e_i^2: on "
                                              "e3 = e4 = 0, dV3/dt = -c1e1^2 - (c2/M)e2^2 for every input",
                                rate_any.subs(on), (-c1 * e[0] ** 2 - c2 / S.M * e[1] ** 2).subs(on)))
        out.append(identity(name, "(26)", "claimed dV3/dt = -sum_i c_i e_i^2 (after (26))", rate,
                            ctl.lyapunov_rate_claim(), evidence=EVIDENCE_RATE))
        v2 = closed_loop_rate(sum(ei ** 2 for ei in e[:2]) / 2, fg, gg, u)
        out.append(identity(name, "(24)", "(24) as printed: dV2/dt = -c1e1^2 - c2e2^2 - e2(e3+e4)/M",
                            v2, -c1 * e[0] ** 2 - c2 * e[1] ** 2 - e[1] * (e[2] + e[3]) / S.M))
        edot = [closed_loop_rate(ei, fg, gg, u) for ei in e]
        k = "c2/M" if variant == "printed" else "c2"
        out.append(identity(name, "(27)", "closed-loop error dynamics: de1 = e2 - c1e1, de2 = -e1 - k e2 - "
                                          f"(e3+e4)/M, de3 = e2/M - c3e3, de4 = e2/M - c4e4 (k = {k})",
                            edot, bs.actual_error_dynamics(variant)))
        r = identity(name, "(27)", "(27) as printed is the closed-loop error dynamics", edot, printed_27(e))
        if not r.holds:   # state the difference in the error variables (actual - printed)
            r = dataclasses.replace(r, note=f"{r.note}; {_actual_minus_27(variant)}")
        out.append(r)
        jac = sp.Matrix(e).jacobian(sp.Matrix(S.X)).det()
        at_xe = [sp.simplify(ei.subs({S.x1: 0, S.x2: 0, S.x3: S.P_m, S.x4: 0})) for ei in e]
        out.append(fact(name, "(25)", "V3 of (25) is positive definite about x_e (e affine in x, det de/dx = 1, "
                                      "e(x_e) = 0)",
                        bool(sp.simplify(jac - 1) == 0 and all(a == 0 for a in at_xe)),
                        f"det = {sp.simplify(jac)}; e(x_e) = {at_xe}", evidence=EVIDENCE_DEFINITE))
    return out
