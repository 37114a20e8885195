"""Lyapunov claims of law (16): the rate (17) of V3 (11), the linear z-dynamics, definiteness, singular sets.

The "printed model" of the (16) check is the controller's internal model as printed:
``f3`` with the factor-2 term of (4), ``f4 = M~ f3 + N~ (B_L - B_L0)`` of (4) without
``1/T_r``, ``g`` of (4), ``M~, N~, B_L(x)`` of (5) (:func:`~.common.printed_fg`); the plant
is the derived, corrected model.  A second variant keeps the law on the corrected
model and puts it on the plant with the printed (unstable) lag.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ... import model
from ... import symbols as S
from ...controllers import get_controller
from ...controllers.backstepping_like import pq
from ...controllers.base import closed_loop_rate, generic_model
from ..engine import exact_difference
from .common import EVIDENCE_DEFINITE, EVIDENCE_RATE, THETA, fact, gains, identity, printed_fg

__all__ = ["checks_16", "singular_set"]

NAME = "backstepping_like"


def checks_16() -> list:
    """Records of law (16): (17) on the generic, derived, printed and printed-lag models; z; V3 > 0."""
    ctl = get_controller(NAME)
    c1, c2, c3 = gains(NAME)
    V, claim = ctl.lyapunov(), ctl.lyapunov_rate_claim()
    fg, gg = generic_model()
    f, g = model.derived_fg()
    fp, gp = printed_fg()
    fl, gl = model.derived_fg(lag="printed")
    d3 = sp.factor(exact_difference(fp[2] - f[2]))
    out = [
        identity(NAME, "(17)", "(17): dV3/dt = -c1 x1^2 - (c1x1+x2)^2 - c2 P^2 - c3 Q^2 for every plant of "
                               "form (6) (generic f3, f4, g31, g41, g42)",
                 closed_loop_rate(V, fg, gg, ctl.law_from(fg, gg)), claim),
        identity(NAME, "(17)", "(17) holds on the derived, corrected model",
                 closed_loop_rate(V, f, g, ctl.law_from(f, g)), claim, evidence=EVIDENCE_RATE),
        identity(NAME, "(17)", "(17) holds when the law uses the printed f, g of (4) (f3 factor 2, f4 without "
                               "1/T_r) on the derived plant",
                 closed_loop_rate(V, f, g, ctl.law_from(fp, gp)), claim, exact=False,
                 note=f"f3_printed - f3_derived = {d3}"),
        identity(NAME, "(17)", "(17) holds on the plant with the printed (unstable) lag of (1), law on the "
                               "corrected model", closed_loop_rate(V, fl, gl, ctl.law_from(f, g)), claim, exact=False),
    ]
    # linear z-dynamics
    P, Q = pq()
    z = sp.Matrix([S.x1, c1 * S.x1 + S.x2, P, Q])
    A = sp.Matrix([[-c1, 1, 0, 0], [-1, -1, 1, 1], [0, -1, -c2, 0], [0, -1, 0, -c3]])
    u = ctl.law_from(fg, gg)
    zdot = sp.Matrix([closed_loop_rate(zi, fg, gg, u) for zi in z])
    out.append(identity(NAME, "(17)", "closed loop in z = (x1, c1x1+x2, P, Q) is linear: dz/dt = A z, "
                                      "A = [[-c1,1,0,0],[-1,-1,1,1],[0,-1,-c2,0],[0,-1,0,-c3]]",
                        zdot, A * z))
    # definiteness
    jac = z.jacobian(sp.Matrix(S.X))
    det = sp.simplify(jac.det())
    at_xe = [sp.simplify(zi.subs({S.x1: 0, S.x2: 0, S.x3: S.P_m, S.x4: 0})) for zi in z]
    ok = sp.simplify(det - 1 / S.M ** 2) == 0 and all(e == 0 for e in at_xe)
    out.append(fact(NAME, "(11)", "V3 of (11) is positive definite about x_e and radially unbounded "
                                  "(V3 = |z|^2/2, z affine in x, det dz/dx = 1/M^2, z(x_e) = 0)",
                    bool(ok), f"det = {det}; z(x_e) = {at_xe}", evidence=EVIDENCE_DEFINITE))
    out.extend(singular_set(NAME, g))
    return out


def singular_set(name, g) -> list:
    """Where law (16) (and (19)) are undefined: g31 = 0 or g42 = 0 (and x3 = 0, where x -> E fails)."""
    from ...parameters import PlantParameters
    from ...transcription import PRINTED
    g31_form = S.V * sp.sin(THETA) / S.X_dSp
    g42_form = S.X1 * S.X2 * (S.x3 + S.x4) ** 2 / (S.X_dSp * S.x3)
    out = [identity(name, "(4)", "singular set: g31 = V sin(x1+delta_e)/X'_dSigma, zero iff sin(x1+delta_e) = 0",
                    g[2, 0], g31_form),
           identity(name, "(4)", "singular set: derived g42 = X1 X2 (x3+x4)^2/(X'_dSigma x3), zero iff x3 + x4 = 0 "
                                 "(pole at x3 = 0)", g[3, 1], g42_form)]
    de = PlantParameters().delta_e
    d_printed = PRINTED["Sec. 2 D"].expr
    out.append(fact(name, "Sec. 2 D", "x_e (x1 = 0) lies in the printed region D = {0 < x1 < pi/2}",
                    bool(d_printed.subs(S.x1, 0)),
                    f"{d_printed} at x1 = 0: x1 = 0 is on the boundary of the open interval"))
    lo, hi = de, np.pi / 2 + de   # range of x1 + delta_e on the printed D
    out.append(fact(name, "Sec. 2 D", "g31 != 0 on the printed D (x1 + delta_e in (delta_e, pi/2 + delta_e)"
                                      " within (0, pi))",
                    bool(0 <= lo and hi <= np.pi), f"x1 + delta_e in ({lo:.4f}, {hi:.4f})"))
    xs = {S.x1: 0.1, S.x2: 0.0, S.x3: 0.5, S.x4: -0.5}
    vals = S.parameter_values(PlantParameters())
    g42v = float(S.expand_definitions(g42_form).subs(vals).subs(xs))
    out.append(fact(name, "Sec. 2 D", "the printed D excludes the g42 = 0 set (x3 + x4 = P_E = 0)",
                    bool(abs(g42v) > 0), f"g42({tuple(xs.values())}) = {g42v:.3g}; D only restricts x1"))
    out.append(fact(name, "Sec. 2 D", "x_e lies in the corrected region 0 < x1 + delta_e < pi/2, where g31 != 0",
                    bool(0 < de < np.pi / 2), f"delta_e = {de}"))
    return out
