r"""Section 2 and Section 4 of the paper as printed: (1), P_E, (2), (4), (5), (6), V_t, D, x_e, parameters.

Transcribed verbatim from our text copy of the paper, misprints included (e.g.
f3's ``b V sin 2(x1+delta_e)/X'_dSigma``, f4 without ``1/T_r``, the ``+`` sign of
``B_L - B_L0`` in the B_L equation of (1), ``D = {0 < x1 < pi/2}``).  SymPy's
automatic simplification may reorder terms, but no coefficient, sign or symbol is
changed.  The aggregates (``X'_dSigma``, ``X_dSigma``, ``X_1``, ``X_2``, ``a``,
``b``) stay symbols, as printed; their printed definitions are items too.
Cross references use :data:`smib_analysis.transcription.REFS`.
"""

from __future__ import annotations

import sympy as sp

from .. import symbols as S
from . import REFS, PrintedItem

__all__ = ["printed_items"]

_th = S.x1 + S.delta_e           # x1 + delta_e (rad)
_X1p = S.X_dp + S.X_T            # "(X'_d + X_T)" written out in (1), (2), (5)
_den = S.X_dSp - _X1p * S.X_L * (S.B_L - S.B_C)   # printed denominator of P_E
_R = sp.Rational                 # printed decimals as exact rationals
_f = sp.Symbol("f", positive=True)   # system frequency (Hz)

# verbatim text blocks (for notes)
_EQ1 = (r"\begin{cases} \dot{\delta} &= \omega - \omega_s, \\ \dot{\omega} &= \frac{1}{M} \left( P_m - P_E"
        r" - D(\omega - \omega_s) \right), \\ \dot{E} &= -\frac{X_{d\Sigma}}{X'_{d\Sigma}T'_0} E + "
        r"\frac{X_d - X'_d}{X'_{d\Sigma}T'_0} V_\infty \cos \delta + \frac{u_f}{T'_0}, \\ \dot{B}_L &= "
        r"\frac{1}{T_r} (B_L - B_{L0} + u_r), \end{cases}")
_G_EXPLICIT = (r"g(x) &= \begin{bmatrix} 0 & 0 \\ 0 & 0 \\ g_{31}(x) & 0 \\ g_{41}(x) & g_{42}(x) \end{bmatrix}"
               r" = \begin{bmatrix} 0 & 0 \\ \frac{V_{\infty} \sin(x_1 + \delta_e)}{X'_{d\Sigma}} & 0 \\ "
               r"\tilde{M}(x_1, x_3, x_4)g_{31}(x) - \tilde{N}(x_1, x_3, x_4) \end{bmatrix},")


def _d(name):
    return sp.Symbol(name, real=True)


def printed_items():
    """Every printed item of Sections 2 and 4 (see the module docstring)."""
    R = REFS
    it = []
    add = it.append
    # ---------------------------------------------------------------- (1)
    add(PrintedItem("(1) ddelta/dt", "(1)", r"\dot{\delta} &= \omega - \omega_s,",
                    S.omega - S.omega_s, _d("ddelta/dt"), "row 1 of (1); block: " + _EQ1))
    add(PrintedItem("(1) domega/dt", "(1)",
                    r"\dot{\omega} &= \frac{1}{M} \left( P_m - P_E - D(\omega - \omega_s) \right),",
                    (S.P_m - R["P_E"] - S.D * (S.omega - S.omega_s)) / S.M, _d("domega/dt"),
                    "row 2 of (1); P_E is the printed formula after (1)"))
    add(PrintedItem("(1) dE/dt", "(1)",
                    r"\dot{E} &= -\frac{X_{d\Sigma}}{X'_{d\Sigma}T'_0} E + \frac{X_d - X'_d}{X'_{d\Sigma}T'_0}"
                    r" V_\infty \cos \delta + \frac{u_f}{T'_0},",
                    -S.X_dS / (S.X_dSp * S.T0) * S.E
                    + (S.X_d - S.X_dp) / (S.X_dSp * S.T0) * S.V * sp.cos(S.delta) + S.u_f / S.T0,
                    _d("dE/dt"), "row 3 of (1)"))
    add(PrintedItem("(1) dB_L/dt", "(1)", r"\dot{B}_L &= \frac{1}{T_r} (B_L - B_{L0} + u_r),",
                    (S.B_L - S.B_L0 + S.u_r) / S.T_r, _d("dB_L/dt"),
                    "row 4 of (1), sign of B_L - B_L0 as printed"))
    add(PrintedItem("(1) P_E", "(1)",
                    r"P_E = \frac{EV_{\infty}\sin\delta}{X'_{d\Sigma} - (X'_d + X_T)X_L(B_L - B_C)}",
                    S.E * S.V * sp.sin(S.delta) / _den, R["P_E"], "the formula printed after (1)"))
    # ---------------------------------------------------- Sec. 2 definitions
    add(PrintedItem("Sec. 2 X'_dSigma", "Sec. 2", r"X'_{d\Sigma} = X'_d + X_T + X_L",
                    S.X_dp + S.X_T + S.X_L, S.X_dSp))
    add(PrintedItem("Sec. 2 X_dSigma", "Sec. 2", r"X_{d\Sigma} = X_d + X_T + X_L",
                    S.X_d + S.X_T + S.X_L, S.X_dS))
    add(PrintedItem("Sec. 2 X_1", "Sec. 2", r"X_1 = X'_d + X_T", S.X_dp + S.X_T, S.X1))
    add(PrintedItem("Sec. 2 X_2", "Sec. 2", r"X_2 = X_L", S.X_L, S.X2))
    add(PrintedItem("Sec. 2 M", "Sec. 2", r"M = 2H/\omega_s", 2 * S.H / S.omega_s, S.M))
    add(PrintedItem("Sec. 2 omega_s", "Sec. 2", r"\omega_s = 2\pi f", 2 * sp.pi * _f, S.omega_s))
    # ---------------------------------------------------------------- (2)
    add(PrintedItem("(2) P_E", "(2)", r"P_E = P_e + P_{svc},", R["P_e"] + R["P_svc"], R["P_E"]))
    add(PrintedItem("(2) P_e", "(2)", r"P_e = \frac{EV_{\infty}\sin\delta}{X'_{d\Sigma}},",
                    S.E * S.V * sp.sin(S.delta) / S.X_dSp, R["P_e"]))
    add(PrintedItem("(2) P_svc", "(2)",
                    r"P_{svc} = \frac{(X'_d + X_T)X_L(B_L - B_C)}{X'_{d\Sigma} - (X'_d + X_T)X_L(B_L - B_C)}"
                    r" \frac{EV_{\infty}\sin\delta}{X'_{d\Sigma}},",
                    _X1p * S.X_L * (S.B_L - S.B_C) / _den * S.E * S.V * sp.sin(S.delta) / S.X_dSp,
                    R["P_svc"]))
    add(PrintedItem("(2) P_svc (in P_e)", "(2)",
                    r"= \frac{(X'_d + X_T)X_L(B_L - B_C)}{X'_{d\Sigma} - (X'_d + X_T)X_L(B_L - B_C)} P_e.",
                    _X1p * S.X_L * (S.B_L - S.B_C) / _den * R["P_e"], R["P_svc"],
                    "second line of P_svc in (2)"))
    # ---------------------------------------------------------------- (4)
    add(PrintedItem("(4) f1", "(4)", r"x_2", S.x2, R["f1"]))
    add(PrintedItem("(4) f2", "(4)", r"\frac{1}{M} (P_m - Dx_2 - x_3 - x_4)",
                    (S.P_m - S.D * S.x2 - S.x3 - S.x4) / S.M, R["f2"]))
    add(PrintedItem("(4) f3", "(4)",
                    r"(-a + x_2 \cot(x_1 + \delta_e))x_3 + \frac{bV_{\infty} \sin 2(x_1 + \delta_e)}{X'_{d\Sigma}}",
                    (-S.a + S.x2 * sp.cot(_th)) * S.x3 + S.b * S.V * sp.sin(2 * _th) / S.X_dSp, R["f3"],
                    "'sin 2(x1 + delta_e)' read as sin(2(x1 + delta_e))"))
    add(PrintedItem("(4) f4", "(4)",
                    r"\tilde{M}(x_1, x_3, x_4)f_3(x) + \tilde{N}(x_1, x_3, x_4) (B_L - B_{L0})",
                    R["Mt"] * R["f3"] + R["Nt"] * (S.B_L - S.B_L0), R["f4"],
                    "M~, N~ and B_L(x) are those of (5)"))
    add(PrintedItem("(4) g", "(4)", _G_EXPLICIT,
                    ((0, 0), (S.V * sp.sin(_th) / S.X_dSp, 0), (R["Mt"] * R["g31"] - R["Nt"],)),
                    _d("g"),
                    "the explicit matrix has only 3 rows in our text copy and its last row one entry "
                    "'M~ g31 - N~' (no '&'); stored as printed (a ragged tuple of rows). Probably an "
                    "extraction artefact: a '0 & 0' row and the '&' between M~ g31 and -N~ lost"))
    add(PrintedItem("(4) g31", "(4)", r"\frac{V_{\infty} \sin(x_1 + \delta_e)}{X'_{d\Sigma}}",
                    S.V * sp.sin(_th) / S.X_dSp, R["g31"], "entry (2,1) of the explicit g, labelled "
                    "g_31 by the symbolic g"))
    add(PrintedItem("(4) g41", "(4)", r"\tilde{M}(x_1, x_3, x_4)g_{31}(x)", R["Mt"] * R["g31"], R["g41"],
                    "first part of the last explicit row, read as the (4,1) entry"))
    add(PrintedItem("(4) g42", "(4)", r"- \tilde{N}(x_1, x_3, x_4)", -R["Nt"], R["g42"],
                    "second part of the last explicit row, read as the (4,2) entry"))
    add(PrintedItem("(4) u", "(4)", r"u(x) = \begin{bmatrix} \frac{u_f}{T_0'} \\ \frac{u_r}{T_r} \end{bmatrix}",
                    (S.u_f / S.T0, S.u_r / S.T_r), _d("u")))
    # ---------------------------------------------------------------- (5)
    add(PrintedItem("(5) M~", "(5)",
                    r"\tilde{M}(x_1, x_3, x_4) &= \left(\frac{X'_{d\Sigma}}{X'_{d\Sigma} - (X'_d + X_T) X_L "
                    r"(B_L - B_C)} - 1\right)", S.X_dSp / _den - 1, R["Mt"]))
    add(PrintedItem("(5) B_L", "(5)",
                    r"B_L = \frac{1}{(X'_d + X_T) X_L} \left(X'_{d\Sigma} - \frac{x_3 X'_{d\Sigma}}{x_3 + x_4}"
                    r"\right) + B_C,",
                    (S.X_dSp - S.x3 * S.X_dSp / (S.x3 + S.x4)) / (_X1p * S.X_L) + S.B_C, S.B_L))
    add(PrintedItem("(5) N~", "(5)",
                    r"\tilde{N}(x_1, x_3, x_4) &= -\frac{x_3 (X'_d + X_T) X_L X'_{d\Sigma}}{(X'_{d\Sigma} - "
                    r"(X'_d + X_T) X_L (B_L - B_C))^2},",
                    -S.x3 * _X1p * S.X_L * S.X_dSp / _den**2, R["Nt"]))
    add(PrintedItem("(5) a", "(5)", r"a = \frac{X_{d\Sigma}}{X'_{d\Sigma} T'_0},",
                    S.X_dS / (S.X_dSp * S.T0), S.a))
    add(PrintedItem("(5) b", "(5)", r"b = \frac{X_{d\Sigma} - X'_{d\Sigma}}{X'_{d\Sigma} T'_0} V_{\infty}.",
                    (S.X_dS - S.X_dSp) / (S.X_dSp * S.T0) * S.V, S.b))
    # ---------------------------------------------------------------- (6)
    add(PrintedItem("(6) dx1/dt", "(6)", r"\dot{x}_1 = x_2", S.x2, R["xdot1"]))
    add(PrintedItem("(6) dx2/dt", "(6)", r"\dot{x}_2 = \frac{1}{M} (P_m - Dx_2 - x_3 - x_4)",
                    (S.P_m - S.D * S.x2 - S.x3 - S.x4) / S.M, R["xdot2"]))
    add(PrintedItem("(6) dx3/dt", "(6)", r"\dot{x}_3 = f_3(x) + g_{31}(x) \frac{u_f}{T'_0}",
                    R["f3"] + R["g31"] * S.u_f / S.T0, R["xdot3"]))
    add(PrintedItem("(6) dx4/dt", "(6)",
                    r"\dot{x}_4 = f_4(x) + g_{41}(x) \frac{u_f}{T'_0} + g_{42}(x) \frac{u_r}{T_r}",
                    R["f4"] + R["g41"] * S.u_f / S.T0 + R["g42"] * S.u_r / S.T_r, R["xdot4"]))
    # ------------------------------------------------------ Sec. 2 V_t, D, x_e
    add(PrintedItem("Sec. 2 V_t", "Sec. 2 V_t",
                    r"V_t = \left(1 + \frac{x_4}{x_3}\right) \cdot \frac{\Delta(x_1, x_3)}{X'_{d\Sigma}}",
                    (1 + S.x4 / S.x3) * R["Delta"] / S.X_dSp, R["V_t"]))
    add(PrintedItem("Sec. 2 Delta", "Sec. 2 V_t",
                    r"\Delta(x_1, x_3) = \left[\left(\frac{x_3 X'_{d\Sigma} X_2}{V_{\infty} \sin(x_1 + "
                    r"\delta_e)}\right)^2 + (V_{\infty} X_1)^2 + 2X_1 X_2 X'_{d\Sigma} x_3 \cot(x_1 + "
                    r"\delta_e)\right]^{1/2}",
                    ((S.x3 * S.X_dSp * S.X2 / (S.V * sp.sin(_th)))**2 + (S.V * S.X1)**2
                     + 2 * S.X1 * S.X2 * S.X_dSp * S.x3 * sp.cot(_th))**sp.Rational(1, 2), R["Delta"]))
    add(PrintedItem("Sec. 2 D", "Sec. 2 D",
                    r"\mathcal{D} = \{x \in \mathcal{S} \times \mathbb{R} \times \mathbb{R} \times \mathbb{R}"
                    r" \mid 0 < x_1 < \frac{\pi}{2}\}",
                    sp.And(sp.Lt(0, S.x1), sp.Lt(S.x1, sp.pi / 2)), _d("D"),
                    "the membership condition; x2, x3, x4 unrestricted, S the circle"))
    add(PrintedItem("Sec. 2 x_e", "Sec. 2 x_e",
                    r"x_e = [x_{1e}, x_{2e}, x_{3e}, x_{4e}]^T = [0, 0, P_m, 0]^T",
                    (sp.Integer(0), sp.Integer(0), S.P_m, sp.Integer(0)), _d("x_e")))
    # ------------------------------------------------------ Sec. 4 parameters
    sec4 = "Sec. 4"
    params = [
        ("omega_s", r"\omega_s = 2\pi f \text{ rad/s}", 2 * sp.pi * _f, S.omega_s, ""),
        ("D", r"D = 0.2", _R("0.2"), S.D, ""),
        ("H", r"H = 5", sp.Integer(5), S.H, ""),
        ("f", r"f = 60 \text{ Hz}", sp.Integer(60), _f, ""),
        ("T'_0", r"T'_0 = 4", sp.Integer(4), S.T0, ""),
        ("T_r (first)", r"T_r = 0.2;", _R("0.2"), S.T_r, "first of two printed values of T_r (line 2)"),
        ("V_inf", r"V_\infty = 1 \angle 0^\circ", sp.Integer(1), S.V, "magnitude; angle 0"),
        ("omega", r"\omega = \omega_s", S.omega_s, S.omega, "initial condition"),
        ("X_d", r"X_d = 1.1", _R("1.1"), S.X_d, ""),
        ("X'_d", r"X'_d = 0.2", _R("0.2"), S.X_dp, ""),
        ("X_T", r"X_T = 0.1", _R("0.1"), S.X_T, ""),
        ("X_L", r"X_L = 0.2", _R("0.2"), S.X_L, ""),
        ("T_r (second)", r"T_r = 0.02", _R("0.02"), S.T_r, "second of two printed values of T_r (line 4)"),
        ("delta_e", r"\delta_e = 0.4964 \text{ rad}", _R("0.4964"), S.delta_e, ""),
        ("P_ee = P_m", r"P_{ee} = P_m = 1.0 \text{ pu}", sp.Integer(1), S.P_m, "P_ee = P_m = 1.0"),
        ("B_L0 = B_C", r"B_{L0} = B_C = 0.3", _R("0.3"), S.B_L0, "B_L0 = B_C = 0.3"),
    ]
    for name, tex, val, lhs, note in params:
        add(PrintedItem(f"{sec4} {name}", sec4, tex, val, lhs, note))
    add(PrintedItem("Sec. 4 V_t", sec4, r"the terminal voltage  $V_t$ is 0.9897 pu", _R("0.9897"), R["V_t"],
                    "operating point: the generator delivers 1.0 pu"))
    add(PrintedItem("Sec. 4 P_E", sec4, r"SG delivers 1.0 per unit (pu.) power", sp.Integer(1), R["P_E"]))
    return it
