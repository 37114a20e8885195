r"""Section 3 as printed: (7)-(17).

Verbatim from our text copy, misprints included: the ``c`` (for ``c1``) in the
last line of (10), the ``(c1 + 1) x2/3`` of (13), and the first line of (13)
without the cross term.  ``P, Q, P~, Q~`` and their time derivatives are the
placeholder symbols :data:`CAL`; ``dx_i/dt`` are :data:`~smib_analysis.transcription.REFS`
``xdot1..4``; ``u_f/T'_0`` and ``u_r/T_r`` are :data:`smib_analysis.symbols.v1`, ``v2``.
(13) is printed as one chain ``= ... = ...``; the lost ``=`` between its first two
members is an extraction artefact, each member is an item.  (18) is a statement
about limits and is recorded as text only in the checks.
"""

from __future__ import annotations

import sympy as sp

from .. import symbols as S
from . import REFS, PrintedItem

__all__ = ["printed_items", "C", "C_PRINTED", "CAL", "V1", "V2", "V3"]

#: design constants c1..c3 (same symbols as the controllers' gains)
C = tuple(sp.Symbol(f"c{i}", real=True, positive=True) for i in range(1, 4))
#: the bare "c" printed in the last line of (10)
C_PRINTED = sp.Symbol("c", real=True, positive=True)
#: placeholders P, Q (12), P~, Q~ (14) and dP/dt, dQ/dt
CAL = {k: sp.Symbol(k, real=True) for k in ("P", "Q", "Ptilde", "Qtilde", "Pdot", "Qdot")}
V1, V2, V3 = sp.symbols("V_1 V_2 V_3", real=True)


def _d(name):
    return sp.Symbol(name, real=True)


def printed_items():
    """Every printed item of (7)-(17)."""
    c1, c2, c3 = C
    x1, x2 = S.x1, S.x2
    xd1, xd2, xd3, xd4 = (REFS[f"xdot{i}"] for i in range(1, 5))
    P, Q, Pt, Qt, Pd, Qd = (CAL[k] for k in ("P", "Q", "Ptilde", "Qtilde", "Pdot", "Qdot"))
    f3, f4, g31, g41, g42 = (REFS[k] for k in ("f3", "f4", "g31", "g41", "g42"))
    z = c1 * x1 + x2
    k = c1 + 1 - S.D / S.M
    head = -c1 * x1 ** 2 - z ** 2
    it = []
    add = it.append
    add(PrintedItem("(7) V1", "(7)", r"V_1 = \frac{1}{2}x_1^2", x1 ** 2 / 2, V1))
    add(PrintedItem("(8) dV1/dt", "(8)", r"\dot{V}_1 = x_1 x_2", x1 * x2, _d("dV1/dt")))
    add(PrintedItem("(8) dV1/dt (split)", "(8)", r"= -c_1 x_1^2 + x_1 (c_1 x_1 + x_2)", -c1 * x1 ** 2 + x1 * z,
                    _d("dV1/dt")))
    add(PrintedItem("(9) V2", "(9)", r"V_2 = \frac{1}{2}x_1^2 + \frac{1}{2}(c_1x_1 + x_2)^2",
                    x1 ** 2 / 2 + z ** 2 / 2, V2))
    add(PrintedItem("(10) line 1", "(10)",
                    r"\dot{V}_{2} = -c_{1}x_{1}^{2} + x_{1}(c_{1}x_{1} + x_{2}) + (c_{1}x_{1} + x_{2})(c_{1}"
                    r"\dot{x}_{1} + \dot{x}_{2})", -c1 * x1 ** 2 + x1 * z + z * (c1 * xd1 + xd2), _d("dV2/dt")))
    add(PrintedItem("(10) line 2", "(10)",
                    r"= -c_{1}x_{1}^{2} + (c_{1}x_{1} + x_{2})(x_{1} + c_{1}x_{2} + \dot{x}_{2})",
                    -c1 * x1 ** 2 + z * (x1 + c1 * x2 + xd2), _d("dV2/dt")))
    add(PrintedItem("(10) line 3", "(10)",
                    r"= -c_{1}x_{1}^{2} - (c_{1}x_{1} + x_{2})^{2} + (c_{1}x_{1} + x_{2}) \times \left[ (c+1)"
                    r"(x_{1} + x_{2}) + \dot{x}_{2} \right]",
                    head + z * ((C_PRINTED + 1) * (x1 + x2) + xd2), _d("dV2/dt"), "'c' as printed"))
    add(PrintedItem("(11) V3", "(11)",
                    r"V_3 = \frac{1}{2}x_1^2 + \frac{1}{2}(c_1x_1 + x_2)^2 + \frac{1}{2}\mathcal{P}^2 + "
                    r"\frac{1}{2}\mathcal{Q}^2", x1 ** 2 / 2 + z ** 2 / 2 + P ** 2 / 2 + Q ** 2 / 2, V3))
    add(PrintedItem("(12) P", "(12)",
                    r"\mathcal{P} = (c_1+1)\frac{x_1}{2} + (c_1+1-\frac{D}{M})\frac{x_2}{2} + \frac{(P_m-x_3)}{M},",
                    (c1 + 1) * x1 / 2 + k * x2 / 2 + (S.P_m - S.x3) / S.M, P))
    add(PrintedItem("(12) Q", "(12)",
                    r"\mathcal{Q} = (c_1+1)\frac{x_1}{2} + (c_1+1-\frac{D}{M})\frac{x_2}{2} - \frac{x_4}{M}.",
                    (c1 + 1) * x1 / 2 + k * x2 / 2 - S.x4 / S.M, Q))
    add(PrintedItem("(13) line 1", "(13)",
                    r"\dot{V}_{3} = -c_{1}x_{1}^{2} - (c_{1}x_{1} + x_{2})^{2} + \mathcal{P}\dot{\mathcal{P}} + "
                    r"\mathcal{Q}\dot{\mathcal{Q}}", head + P * Pd + Q * Qd, _d("dV3/dt")))
    add(PrintedItem("(13) line 2", "(13)",
                    r"-c_{1}x_{1}^{2} - (c_{1}x_{1} + x_{2})^{2} + \mathcal{P}\left[c_{1}x_{1} + x_{2} + (c_{1} + 1)"
                    r"\frac{x_{2}}{3} + \left(c_{1} + 1 - \frac{D}{M}\right)\frac{\dot{x}_{2}}{2} - \frac{\dot{x}_{3}}"
                    r"{M}\right] + \mathcal{Q}\left[c_{1}x_{1} + x_{2} + (c_{1} + 1)\frac{x_{2}}{3} + (c_{1} + 1 - "
                    r"\frac{D}{M})\frac{\dot{x}_{2}}{2} - \frac{\dot{x}_{4}}{M}\right]",
                    head + P * (z + (c1 + 1) * x2 / 3 + k * xd2 / 2 - xd3 / S.M)
                    + Q * (z + (c1 + 1) * x2 / 3 + k * xd2 / 2 - xd4 / S.M), _d("dV3/dt"),
                    "'x_2/3' as printed; the '=' before this member is lost in our text copy"))
    add(PrintedItem("(13) line 3", "(13)",
                    r"= -c_{1}x_{1}^{2} - (c_{1}x_{1} + x_{2})^{2} - c_{2}\mathcal{P}^{2} - c_{3}\mathcal{Q}^{2} + "
                    r"\mathcal{P}\left[\tilde{\mathcal{P}} - \frac{\dot{x}_{3}}{M}\right] + \mathcal{Q}\left["
                    r"\tilde{\mathcal{Q}} - \frac{\dot{x}_{4}}{M}\right]",
                    head - c2 * P ** 2 - c3 * Q ** 2 + P * (Pt - xd3 / S.M) + Q * (Qt - xd4 / S.M), _d("dV3/dt")))
    add(PrintedItem("(14) P~", "(14)",
                    r"\tilde{\mathcal{P}} = c_2 \mathcal{P} + c_1 x_1 + (c_1 + 3) \frac{x_2}{2} + \left(c_1 + 1 - "
                    r"\frac{D}{M}\right) \frac{\dot{x}_2}{2}", c2 * P + c1 * x1 + (c1 + 3) * x2 / 2 + k * xd2 / 2, Pt))
    add(PrintedItem("(14) Q~", "(14)",
                    r"\tilde{\mathcal{Q}} = c_3 \mathcal{Q} + c_1 x_1 + (c_1 + 3) \frac{x_2}{2} + \left(c_1 + 1 - "
                    r"\frac{D}{M}\right) \frac{\dot{x}_2}{2}", c3 * Q + c1 * x1 + (c1 + 3) * x2 / 2 + k * xd2 / 2, Qt))
    add(PrintedItem("(15) dV3/dt", "(15)",
                    r"\dot{V}_{3} = -c_{1}x_{1}^{2} - (c_{1}x_{1} + x_{2})^{2} - c_{2}\mathcal{P}^{2} - c_{3}"
                    r"\mathcal{Q}^{2} + \mathcal{P}\left[\tilde{\mathcal{P}} - \frac{1}{M}\left(f_{3}(x) + g_{31}(x)"
                    r"\frac{u_{f}}{T_{0}'}\right)\right] + \mathcal{Q}\left[\tilde{\mathcal{Q}} - \frac{1}{M}\left("
                    r"f_{4}(x) + g_{41}(x)\frac{u_{f}}{T_{0}'} + g_{42}(x)\frac{u_{r}}{T_{r}}\right)\right]",
                    head - c2 * P ** 2 - c3 * Q ** 2 + P * (Pt - (f3 + g31 * S.v1) / S.M)
                    + Q * (Qt - (f4 + g41 * S.v1 + g42 * S.v2) / S.M), _d("dV3/dt")))
    add(PrintedItem("(16) u_f/T'_0", "(16)",
                    r"\frac{u_f}{T'_0} = \frac{1}{g_{31}(x)} \left[ -f_3(x) + M\tilde{\mathcal{P}} \right]",
                    (-f3 + S.M * Pt) / g31, S.v1))
    add(PrintedItem("(16) u_r/T_r", "(16)",
                    r"\frac{u_r}{T_r} = \frac{1}{g_{42}(x)} \left[ -f_4(x) - g_{41}(x) \frac{u_f}{T'_0} + "
                    r"M\tilde{\mathcal{Q}} \right]", (-f4 - g41 * S.v1 + S.M * Qt) / g42, S.v2))
    add(PrintedItem("(17) dV3/dt", "(17)",
                    r"\dot{V}_3 = -c_1 x_1^2 - (c_1 x_1 + x_2)^2 - c_2 \mathcal{P}^2 - c_3 \mathcal{Q}^2 \le 0",
                    head - c2 * P ** 2 - c3 * Q ** 2, _d("dV3/dt")))
    return it
