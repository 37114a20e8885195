r"""The Appendix as printed: state definitions, x_i*, law (19), gains, (20)-(27).

Verbatim from our text copy, misprints included: the state definition
``x3 = P_e - P_ee`` (which contradicts the ``P_m`` inside the printed ``x3*``),
(24) with ``-c2 e2^2``, (26) with ``f_42`` (for ``g_42``) and ``T_0^0`` (for
``T'_0``), the claim ``dV3/dt = -sum c_i e_i^2`` after (26), and (27).  The
error variables ``e1..e4`` are the symbols :data:`E`; the items that define them
(``x_i*``) are in ``x``.  ``dx2/dt`` is :data:`~smib_analysis.transcription.REFS`
``xdot2``; ``u_f/T'_0``, ``u_r/T_r`` are :data:`smib_analysis.symbols.v1`, ``v2``.
Symbols that only exist as misprints: :data:`F42` (``f_42``) and :data:`T00` (``T_0^0``).

Wording items (``"App. 'adaptive' ..."``): the sentences that call a law "adaptive", verbatim
in ``latex``; ``expr`` is the tuple of the verbatim phrases that say so (text, not SymPy).
"""

from __future__ import annotations

import sympy as sp

from .. import symbols as S
from . import REFS, PrintedItem

__all__ = ["printed_items", "E", "C", "F42", "T00", "P_ee", "P_svce", "V1", "V2", "V3", "TIME"]

#: error variables e1..e4 of the Appendix (rad, rad/s, pu, pu)
E = sp.symbols("e1:5", real=True)
#: design constants c1..c4 (same symbols as the controllers' gains)
C = tuple(sp.Symbol(f"c{i}", real=True, positive=True) for i in range(1, 5))
#: the misprinted ``f_42`` of (26) and ``T_0^0`` of (26)
F42 = sp.Symbol("f_42", real=True)
T00 = sp.Symbol("T_0^0", positive=True)
#: equilibrium values P_ee, P_svce of the Appendix's state definition (pu)
P_ee, P_svce = sp.symbols("P_ee P_svce", real=True)
#: Lyapunov functions as left-hand sides
V1, V2, V3 = sp.symbols("V_1 V_2 V_3", real=True)
#: time (s), the variable of the unevaluated derivatives ``d e_i/dt`` on the left of (27)
TIME = sp.Symbol("t", real=True)


def _d(name):
    return sp.Symbol(name, real=True)


def printed_items():
    """Every printed item of the Appendix (see the module docstring)."""
    e1, e2, e3, e4 = E
    c1, c2, c3, c4 = C
    xd2 = REFS["xdot2"]
    f3, f4, g31, g41, g42 = (REFS[k] for k in ("f3", "f4", "g31", "g41", "g42"))
    it = []
    add = it.append
    A = "Appendix"
    add(PrintedItem("App. x3 definition", A, r"x_3 = P_e - P_{ee}", REFS["P_e"] - P_ee, S.x3,
                    "state definition of the Appendix; the main text has x3 = P_e"))
    add(PrintedItem("App. x4 definition", A, r"x_4 = P_{svc} - P_{svce}", REFS["P_svc"] - P_svce, S.x4))
    add(PrintedItem("App. x1*", A, r"x_1^* = 0", sp.Integer(0), _d("x1*")))
    add(PrintedItem("App. x2*", A, r"x_2^* = -c_1x_1", -c1 * S.x1, _d("x2*")))
    add(PrintedItem("App. x3*", A, r"x_3^* = Me_1 + \frac{c_2e_2}{2} + P_m - Dx_2",
                    S.M * e1 + c2 * e2 / 2 + S.P_m - S.D * S.x2, _d("x3*"),
                    "also printed in Step 2 as Me_1 + P_m - Dx_2 + c_2e_2/2 (same expression)"))
    add(PrintedItem("App. x4*", A, r"x_4^* = c_1Mx_2 + \frac{c_2e_2}{2}", c1 * S.M * S.x2 + c2 * e2 / 2, _d("x4*")))
    add(PrintedItem("App. e2", A, r"e_2 = x_2 - x_2^*", S.x2 + c1 * S.x1, e2, "with x2* = -c1 x1 (Step 1)"))
    add(PrintedItem("(19) u_f/T'_0", "(19)",
                    r"\frac{u_f(x)}{T'_0} = \frac{1}{g_{31}(x)} \left[ \frac{e_2}{M} - f_3(x) + (M + "
                    r"\frac{c_1 c_2}{2}) x_2 + (\frac{c_2}{2} - D) \dot{x}_2 - c_3 e_3 \right]",
                    (e2 / S.M - f3 + (S.M + c1 * c2 / 2) * S.x2 + (c2 / 2 - S.D) * xd2 - c3 * e3) / g31, S.v1))
    add(PrintedItem("(19) u_r/T_r", "(19)",
                    r"\frac{u_r(x)}{T_r} = \frac{1}{g_{42}(x)} \left[ \frac{e_2}{M} - f_4(x) - g_{41}(x) "
                    r"\frac{u_f}{T'_0} + (\frac{c_2}{2} + c_1 M) \dot{x}_2 + \frac{c_1 c_2 x_2}{2} - c_4 e_4 \right]",
                    (e2 / S.M - f4 - g41 * S.v1 + (c2 / 2 + c1 * S.M) * xd2 + c1 * c2 * S.x2 / 2 - c4 * e4) / g42,
                    S.v2))
    for name, val in (("c1", 20), ("c3", 20), ("c4", 20), ("c2", 2)):
        add(PrintedItem(f"App. gain {name}", A, r"c_1 = c_3 = c_4 = 20, c_2 = 2", sp.Integer(val),
                        sp.Symbol(name, real=True, positive=True)))
    add(PrintedItem("(20) de1/dt", "(20)", r"\dot{e}_1 = e_2 - c_1 e_1", e2 - c1 * e1, _d("de1/dt")))
    add(PrintedItem("App. V1", A, r"V_1 = \frac{1}{2}e_1^2", e1 ** 2 / 2, V1))
    add(PrintedItem("(21) dV1/dt", "(21)", r"\dot{V}_1 = e_1(e_2 - c_1e_1)", e1 * (e2 - c1 * e1), _d("dV1/dt")))
    add(PrintedItem("(21) dV1/dt (expanded)", "(21)", r"= -c_1e_1^2 + e_1e_2.", -c1 * e1 ** 2 + e1 * e2,
                    _d("dV1/dt")))
    add(PrintedItem("App. V2", A, r"V_2 = V_1 + \frac{1}{2}e_2^2", V1 + e2 ** 2 / 2, V2))
    add(PrintedItem("(22) de2/dt", "(22)",
                    r"\dot{e}_2 = \dot{x}_2 - \dot{x}_2^* = \frac{1}{M} (P_m - Dx_2 - x_3 - x_4) + c_1 x_2",
                    (S.P_m - S.D * S.x2 - S.x3 - S.x4) / S.M + c1 * S.x2, _d("de2/dt")))
    add(PrintedItem("(23) dV2/dt", "(23)",
                    r"\dot{V}_{2} = \dot{V}_{1} + e_{2}\dot{e}_{2} = -c_{1}e_{1}^{2} + e_{2}\left[e_{1} + "
                    r"\frac{1}{M}(P_m - Dx_{2} - x_{3} - x_{4}) + c_{1}x_{2}\right]",
                    -c1 * e1 ** 2 + e2 * (e1 + (S.P_m - S.D * S.x2 - S.x3 - S.x4) / S.M + c1 * S.x2),
                    _d("dV2/dt")))
    add(PrintedItem("(24) dV2/dt", "(24)", r"\dot{V}_2 = -c_1 e_1^2 - c_2 e_2^2 - \frac{e_2}{M} (e_3 + e_4)",
                    -c1 * e1 ** 2 - c2 * e2 ** 2 - e2 / S.M * (e3 + e4), _d("dV2/dt")))
    add(PrintedItem("(25) V3", "(25)", r"V_3 = V_2 + \frac{1}{2}(e_3^2 + e_4^2)", V2 + (e3 ** 2 + e4 ** 2) / 2, V3))
    add(PrintedItem("(26) dV3/dt", "(26)",
                    r"= -c_{1}e_{1}^{2} - c_{2}e_{2}^{2} +e_{3}\left[-\frac{e_{2}}{M} + f_{3}(x) + g_{31}(x)"
                    r"\frac{u_{f}}{T_{0}'} -(M + \frac{c_{1}c_{2}}{2})x_{2} - \left(\frac{c_{2}}{2} - D\right)"
                    r"\dot{x}_{2}\right] +e_{4}\left[-\frac{e_{2}}{M} + f_{4}(x) + g_{41}(x)\frac{u_{f}}{T_{0}^{0}}"
                    r" +f_{42}(x)\frac{u_{r}}{T_{r}} - \left(\frac{c_{2}}{2} + c_{1}M\right)\dot{x}_{2} - "
                    r"\frac{c_{1}c_{2}x_{2}}{2}\right].",
                    -c1 * e1 ** 2 - c2 * e2 ** 2
                    + e3 * (-e2 / S.M + f3 + g31 * S.u_f / S.T0 - (S.M + c1 * c2 / 2) * S.x2 - (c2 / 2 - S.D) * xd2)
                    + e4 * (-e2 / S.M + f4 + g41 * S.u_f / T00 + F42 * S.u_r / S.T_r
                            - (c2 / 2 + c1 * S.M) * xd2 - c1 * c2 * S.x2 / 2),
                    _d("dV3/dt"), "left-hand side printed as 'V_3' (dot lost); f_42 and T_0^0 as printed"))
    add(PrintedItem("App. dV3/dt claim", A, r"\dot{V}_3 = -\sum_{i=1}^4 c_i e_i^2 \leq 0",
                    -sum(c * e ** 2 for c, e in zip(C, E)), _d("dV3/dt"), "claim after (26), under law (19)"))
    add(PrintedItem("App. 'adaptive' (19)", A,
                    "In order to design a nonlinear adaptive controller based on backstepping scheme used to "
                    "compare with the proposed adaptive controller, [...] | Theorem 4 Consider the system (6), "
                    "the adaptive backstepping control law is as follows: | Thus, under the feedback control "
                    "law (19), the error system representation of the resulting closed-loop adaptive system:",
                    ("nonlinear adaptive controller based on backstepping scheme",
                     "adaptive backstepping control law", "closed-loop adaptive system"), None,
                    "three sentences of the Appendix ('|' separates them) call law (19) adaptive"))
    add(PrintedItem("App. 'adaptive' (16)", A,
                    "In order to design a nonlinear adaptive controller based on backstepping scheme used to "
                    "compare with the proposed adaptive controller,",
                    ("proposed adaptive controller",), None,
                    "the proposed controller is law (16) of Section 3"))
    rows = [(r"\dot{e}_1 = e_2 - c_1 e_1,", e2 - c1 * e1), (r"\dot{e}_2 = -c_2 e_2 - e_3 - e_4,", -c2 * e2 - e3 - e4),
            (r"\dot{e}_3 = -c_3 e_3", -c3 * e3), (r"\dot{e}_4 = -c_4 e_4", -c4 * e4)]
    for i, (tex, expr) in enumerate(rows, 1):
        add(PrintedItem(f"(27) de{i}/dt", "(27)", tex, expr, sp.Derivative(E[i - 1], TIME),
                        f"row {i} of (27); lhs the unevaluated d e_{i}/dt (its state is lhs.expr)"))
    return it
