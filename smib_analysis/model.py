"""The SMIB + SVC model: network (P_E, V_t, I_d), physical model (1), state change (2), f and g of (3)-(6).

Everything is derived here from first principles with SymPy:

* the network (generator EMF ``E/delta`` behind ``X_1 = X'_d + X_T``, the SVC as a
  shunt susceptance at the bus between ``X_1`` and ``X_2 = X_L``, the infinite bus
  ``V_inf/0``) is solved by nodal analysis for the electrical power ``P_E``, the
  SVC-bus voltage ``V_t`` and the d-axis current ``I_d``;
* the physical model (1) (states delta in rad, omega in rad/s, E and B_L in pu);
* the change of variables (2), ``x = [delta - delta_e, omega - omega_s, P_e, P_svc]``,
  its inverse (``B_L(x)`` of (5)), and ``f(x)``, ``g(x)`` of (3)-(6) by the chain
  rule.  Nothing is typed in from (4)-(5).

Named options (each a registry, not an if-chain):

``lag`` (:data:`LAG_VARIANTS`)
    ``"corrected"`` (default): ``dB_L/dt = (-(B_L - B_L0) + u_r)/T_r``, a stable lag;
    ``"printed"``: the sign printed in (1), ``(B_L - B_L0 + u_r)/T_r`` (pole at +1/T_r).
``convention`` (:data:`SVC_CONVENTIONS`)
    which combination of ``B_L``, ``B_C`` is the SVC's net capacitive susceptance
    ``B_sh`` (shunt admittance ``j B_sh``): ``"printed"`` (default) ``B_sh = B_L - B_C``,
    the reading under which the printed ``P_E`` holds; ``"tcr_magnitudes"``
    ``B_sh = B_C - B_L`` (both magnitudes, TCR inductive).
``e_dynamics`` (:data:`E_DYNAMICS`)
    ``"paper"`` (default): ``dE/dt`` of (1), whose d-axis current
    ``(E - V cos delta)/X'_dSigma`` ignores the SVC; ``"network"``: ``I_d`` from the
    network with the SVC (identical when ``B_sh = 0``).
"""

from __future__ import annotations

from functools import lru_cache

from .choices import DEFAULT_CONVENTION, DEFAULT_E_DYNAMICS, DEFAULT_LAG
from . import symbols as S
from .cache import persistent
from .errors import check_choice
from .optional import LazyMapping, LazyModule

sp = LazyModule("sympy")  # no SymPy at import: the expressions are built on first use

__all__ = [
    "LAG_VARIANTS", "SVC_CONVENTIONS", "E_DYNAMICS",
    "network_solution", "transfer_reactance", "electrical_power", "svc_bus_voltage",
    "physical_rhs", "state_map", "inverse_map", "derived_fg", "x_dynamics",
]

#: sign of (B_L - B_L0) in dB_L/dt
LAG_VARIANTS = {"corrected": -1, "printed": +1}


#: net capacitive SVC susceptance B_sh as a function of B_L, B_C
SVC_CONVENTIONS = LazyMapping(("printed", "tcr_magnitudes"), lambda: (S.B_L - S.B_C, S.B_C - S.B_L))
E_DYNAMICS = ("paper", "network")


def _X1():
    return S.X_dp + S.X_T  # X_1


def _XdSp():
    return S.X_dp + S.X_T + S.X_L  # X'_dSigma


def network_solution(B_sh=None, X_1=None, X_2=None, V_inf=None):
    """Solve the network by nodal analysis at the SVC bus.

    Parameters
    ----------
    B_sh : sympy expression
        Net capacitive susceptance of the SVC (pu); shunt admittance ``j B_sh``; default
        ``B_L - B_C``.
    X_1, X_2 : sympy expressions
        Reactances (pu) EMF -> SVC bus and SVC bus -> infinite bus; default ``X'_d + X_T``, ``X_L``.
    V_inf : sympy expression
        Infinite-bus voltage (pu) at angle 0; default ``V_inf``.

    Returns
    -------
    dict
        ``"P_E"`` electrical power (pu), ``"V_t2"`` squared SVC-bus voltage
        magnitude (pu^2), ``"I_d"`` d-axis generator current (pu), functions of
        ``delta`` (rad) and ``E`` (pu).
    """
    B_sh = S.B_L - S.B_C if B_sh is None else B_sh
    X_1 = _X1() if X_1 is None else X_1
    X_2 = S.X_L if X_2 is None else X_2
    V_inf = S.V if V_inf is None else V_inf
    return _network_solution(B_sh, X_1, X_2, V_inf)


@lru_cache(maxsize=None)
@persistent("model")
def _network_solution(B_sh, X_1, X_2, V_inf):
    """:func:`network_solution` with every argument given (one entry per network, in memory and on disk)."""
    j = sp.I
    # work with real symbols c = cos(delta), s = sin(delta) so that every step is rational
    c, s = sp.symbols("_c _s", real=True)
    e = S.E * (c + j * s)
    vm = sp.Symbol("V_m")
    # KCL at the SVC bus: (E - Vm)/(jX1) + (V - Vm)/(jX2) = j B_sh Vm
    vm_sol = sp.solve(sp.Eq((e - vm) / (j * X_1) + (V_inf - vm) / (j * X_2), j * B_sh * vm), vm)[0]
    current = (e - vm_sol) / (j * X_1)

    def _real(z):
        """Rational real expression in c, s, reduced with s^2 + c^2 = 1, back in delta."""
        num, den = sp.fraction(sp.cancel(sp.expand_complex(z)))
        num = sp.expand(sp.expand(num).subs(s ** 2, 1 - c ** 2))
        out = sp.factor(sp.cancel(num / den))
        return out.subs({c: sp.cos(S.delta), s: sp.sin(S.delta)})

    p_e = _real(sp.re(sp.expand_complex(e * sp.conjugate(current))))
    i_d = _real(-sp.im(sp.expand_complex(current * (c - j * s))))
    v2 = _real(sp.expand_complex(vm_sol * sp.conjugate(vm_sol)))
    return {"P_E": p_e, "V_t2": v2, "I_d": i_d}


def transfer_reactance(convention: str = DEFAULT_CONVENTION):
    """Transfer reactance EMF -> infinite bus (pu): ``X_1 + X_2 - X_1 X_2 B_sh``."""
    check_choice("convention", convention, SVC_CONVENTIONS)
    x1 = _X1()
    return x1 + S.X_L - x1 * S.X_L * SVC_CONVENTIONS[convention]


def electrical_power(convention: str = DEFAULT_CONVENTION):
    """``P_E(delta, E, B_L)`` (pu) from the network solution."""
    check_choice("convention", convention, SVC_CONVENTIONS)
    return network_solution(SVC_CONVENTIONS[convention])["P_E"]


def svc_bus_voltage(convention: str = DEFAULT_CONVENTION):
    """``V_t(delta, E, B_L)`` (pu), the SVC-bus voltage magnitude."""
    check_choice("convention", convention, SVC_CONVENTIONS)
    return sp.sqrt(network_solution(SVC_CONVENTIONS[convention])["V_t2"])


@lru_cache(maxsize=None)
@persistent("model")
def physical_rhs(lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION, e_dynamics: str = DEFAULT_E_DYNAMICS):
    """Right-hand side of the physical model (1).

    Returns
    -------
    sympy.ImmutableMatrix
        ``[d delta/dt (rad/s), d omega/dt (rad/s^2), dE/dt (pu/s), dB_L/dt (pu/s)]``
        in ``delta, omega, E, B_L, u_f, u_r`` and the parameters.
    """
    check_choice("lag", lag, LAG_VARIANTS)
    check_choice("convention", convention, SVC_CONVENTIONS)
    check_choice("e_dynamics", e_dynamics, E_DYNAMICS)
    p_e = electrical_power(convention)
    if e_dynamics == "paper":
        i_d = (S.E - S.V * sp.cos(S.delta)) / _XdSp()
    else:
        i_d = network_solution(SVC_CONVENTIONS[convention])["I_d"]
    rhs = [
        S.omega - S.omega_s,
        (S.P_m - p_e - S.D * (S.omega - S.omega_s)) / S.M,
        (-S.E - (S.X_d - S.X_dp) * i_d + S.u_f) / S.T0,
        (LAG_VARIANTS[lag] * (S.B_L - S.B_L0) + S.u_r) / S.T_r,
    ]
    return sp.ImmutableMatrix(rhs)


@lru_cache(maxsize=None)
@persistent("model")
def state_map(convention: str = DEFAULT_CONVENTION):
    """The change of variables (2): ``x(delta, omega, E, B_L)``.

    ``x1 = delta - delta_e`` (rad), ``x2 = omega - omega_s`` (rad/s),
    ``x3 = P_e = E V sin(delta)/X'_dSigma`` (pu), ``x4 = P_svc = P_E - P_e`` (pu).
    """
    p_e = S.E * S.V * sp.sin(S.delta) / _XdSp()
    return sp.ImmutableMatrix([S.delta - S.delta_e, S.omega - S.omega_s, p_e,
                               electrical_power(convention) - p_e])


@lru_cache(maxsize=None)
@persistent("model")
def inverse_map(convention: str = DEFAULT_CONVENTION):
    """Inverse of (2): ``{delta, omega, E, B_L}`` as functions of ``x`` (valid for sin(delta) != 0, x3 + x4 != 0)."""
    xm = state_map(convention)
    sol = sp.solve([sp.Eq(S.x3, xm[2]), sp.Eq(S.x3 + S.x4, xm[2] + xm[3])], [S.E, S.B_L], dict=True)
    if len(sol) != 1:  # pragma: no cover - the map is affine in B_L and linear in E
        raise RuntimeError(f"inverse map is not unique: {sol}")
    sol = sol[0]
    d = S.x1 + S.delta_e
    return {S.delta: d, S.omega: S.x2 + S.omega_s,
            S.E: sp.factor(sp.cancel(sol[S.E].subs(S.delta, d))),
            S.B_L: sp.factor(sp.cancel(sol[S.B_L].subs(S.delta, d)))}


@lru_cache(maxsize=None)
@persistent("model")
def x_dynamics(lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION, e_dynamics: str = DEFAULT_E_DYNAMICS):
    """``dx/dt`` by the chain rule, as a function of ``x``, ``u_f``, ``u_r`` (units as in (2), per s)."""
    xm = state_map(convention)
    jac = xm.jacobian(sp.Matrix(S.PHYS))
    xdot = jac * sp.Matrix(physical_rhs(lag, convention, e_dynamics))
    inv = inverse_map(convention)
    rows = [sp.together(e.subs(inv)) for e in xdot]
    rows[1] = sp.cancel(rows[1])  # rational: (P_m - D x2 - x3 - x4)/M
    return sp.ImmutableMatrix(rows)


@lru_cache(maxsize=None)
@persistent("model")
def derived_fg(lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION, e_dynamics: str = DEFAULT_E_DYNAMICS):
    """``f(x)`` and ``g(x)`` of (3) with ``u = [u_f/T'_0, u_r/T_r]``.

    Returns
    -------
    f : sympy.ImmutableMatrix, shape (4, 1)
    g : sympy.ImmutableMatrix, shape (4, 2)
        ``dx/dt = f(x) + g(x) [u_f/T'_0, u_r/T_r]^T``.
    """
    xd = x_dynamics(lag, convention, e_dynamics)
    sub = {S.u_f: S.v1 * S.T0, S.u_r: S.v2 * S.T_r}
    xd = [e.subs(sub) for e in xd]
    # dx/dt is affine in (v1, v2): g is the exact derivative, f the value at v = 0
    g = [[sp.cancel(sp.diff(e, S.v1)), sp.cancel(sp.diff(e, S.v2))] for e in xd]
    f = [sp.together(e.subs({S.v1: 0, S.v2: 0})) for e in xd]
    return sp.ImmutableMatrix(f), sp.ImmutableMatrix(g)
