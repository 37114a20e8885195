"""The n-machine flux-decay model with the paper's SVC on a Kron-reduced network, derived with SymPy.

Per machine ``i`` (the paper's model (1), with the infinite bus replaced by the network):

* ``d delta_i/dt = omega_i - omega_s`` (rad/s),
* ``d omega_i/dt = (P_mi - P_Ei - D_i (omega_i - omega_s))/M_i`` (rad/s^2), ``M_i = 2 H_i/omega_s``,
* ``dE_i/dt = (-E_i - (X_di - X'_di) I_di + u_fi)/T'_0i`` (pu/s), ``E_i = E'_qi``,

the machine a voltage ``E_i e^{j delta_i}`` behind ``j X'_di`` (``x_q = x'_d``, as the paper's machine),
``I_di = -Im(I_i e^{-j delta_i})`` its d-axis current, ``P_Ei = Re(E_i e^{j delta_i} conj(I_i))``.
The SVC (model (1), last row) is the shunt ``j B_sh`` at the one network node kept besides the
internal machine nodes, ``B_sh`` from :data:`smib_analysis.model.SVC_CONVENTIONS` (default
``B_L - B_C``), and ``dB_L/dt = (s (B_L - B_L0) + u_r)/T_r`` with ``s`` of
:data:`smib_analysis.model.LAG_VARIANTS` (default ``"corrected"``, ``s = -1``).

The network enters only through the reduced admittance matrix (pu) between the ``n`` internal nodes
and the SVC node ``s``: ``[I_g; 0] = [[Y_gg, Y_gs], [Y_sg, Y_ss + j B_sh]] [E_g; V_s]``, whose entries
``G_ij + j B_ij`` are symbols (their values come from :mod:`smib_analysis.systems.two_area`).  SymPy
solves the SVC node's KCL for ``V_s`` and forms ``I_i``, ``P_Ei``, ``I_di``; nothing is typed in.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .. import choices as C
from .. import model as _smib_model
from .. import symbols as S

__all__ = ["TwoAreaSymbols", "symbols_for", "network_equations", "rhs"]


class TwoAreaSymbols:
    """The symbols of an ``n``-machine model (``n`` from 1 to 9).

    Attributes
    ----------
    states : tuple
        ``delta_1..n`` (rad), ``omega_1..n`` (rad/s), ``E_1..n`` (pu), ``B_L`` (pu).
    inputs : tuple
        ``u_f1..n`` (field voltage, pu), ``P_m1..n`` (mechanical power, pu), ``u_r`` (SVC input, pu).
    params : tuple
        ``M_i`` (s^2/rad), ``D_i`` (pu/(rad/s)), ``T'_0i`` (s), ``X_di``, ``X'_di`` (pu), then the
        reduced network ``G_ij``, ``B_ij`` (pu) for ``i, j`` in ``1..n, s`` (row-major), then
        ``omega_s`` (rad/s), ``B_C``, ``B_L0`` (pu), ``T_r`` (s).
    """

    def __init__(self, n: int):
        if not 1 <= n <= 9:
            raise ValueError(f"n = {n} machines is invalid: allowed 1 to 9")
        self.n = n
        r = dict(real=True)
        self.delta = sp.symbols(f"delta_1:{n + 1}", **r)
        self.omega = sp.symbols(f"omega_1:{n + 1}", **r)
        self.E = sp.symbols(f"E_1:{n + 1}", **r)
        self.u_f = sp.symbols(f"u_f1:{n + 1}", **r)
        self.P_m = sp.symbols(f"P_m1:{n + 1}", **r)
        pos = dict(real=True, positive=True)
        self.M = sp.symbols(f"M_1:{n + 1}", **pos)
        self.D = sp.symbols(f"D_1:{n + 1}", real=True, nonnegative=True)
        self.T0 = sp.symbols(f"T'_01:{n + 1}", **pos)
        self.X_d = sp.symbols(f"X_d1:{n + 1}", **pos)
        self.X_dp = sp.symbols(f"X'_d1:{n + 1}", **pos)
        nodes = [str(i) for i in range(1, n + 1)] + ["s"]
        self.nodes = tuple(nodes)
        self.G = tuple(tuple(sp.Symbol(f"G_{a}{b}", real=True) for b in nodes) for a in nodes)
        self.B = tuple(tuple(sp.Symbol(f"B_{a}{b}", real=True) for b in nodes) for a in nodes)
        self.states = self.delta + self.omega + self.E + (S.B_L,)
        self.inputs = self.u_f + self.P_m + (S.u_r,)
        net = tuple(s for row in self.G for s in row) + tuple(s for row in self.B for s in row)
        self.params = (self.M + self.D + self.T0 + self.X_d + self.X_dp + net
                       + (S.omega_s, S.B_C, S.B_L0, S.T_r))

    @property
    def state_names(self) -> tuple:
        """``("delta_1", ..., "omega_1", ..., "E_1", ..., "B_L")``."""
        return tuple(str(s) for s in self.states)

    @property
    def input_names(self) -> tuple:
        return tuple(str(s) for s in self.inputs)


@lru_cache(maxsize=None)
def symbols_for(n: int) -> TwoAreaSymbols:
    """The (cached) :class:`TwoAreaSymbols` of ``n`` machines."""
    return TwoAreaSymbols(n)


@lru_cache(maxsize=None)
def network_equations(n: int, convention: str = C.DEFAULT_CONVENTION) -> dict:
    """The reduced network solved for the SVC-node voltage.

    Returns
    -------
    dict
        ``"V_s"``: ``(Re, Im)`` of the SVC-node voltage (pu); ``"P_E"``: tuple of ``P_Ei`` (pu);
        ``"I_d"``: tuple of ``I_di`` (pu); ``"V_s_mag"``: ``|V_s|`` (pu); ``"kcl"``: the SVC node's
        current balance ``(Re, Im)`` (pu) at that ``V_s``, identically zero; in the states and parameters
        of :func:`symbols_for`.
    """
    from ..errors import check_choice
    check_choice("convention", convention, _smib_model.SVC_CONVENTIONS)
    y = symbols_for(n)
    # complex numbers as (re, im) pairs of real SymPy expressions: exact, and no expansion
    def mul(a, b):
        return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])

    def add(*zs):
        return (sp.Add(*[z[0] for z in zs]), sp.Add(*[z[1] for z in zs]))
    c = [sp.cos(d) for d in y.delta]
    s = [sp.sin(d) for d in y.delta]
    e = [(y.E[i] * c[i], y.E[i] * s[i]) for i in range(n)]
    Y = [[(y.G[a][b], y.B[a][b]) for b in range(n + 1)] for a in range(n + 1)]
    b_sh = _smib_model.SVC_CONVENTIONS[convention]
    # KCL at the SVC node: N + W V_s = 0 with N = sum_k Y_sk E_k, W = Y_ss + j B_sh, so
    # V_s = -N conj(W)/|W|^2 (kept factored: no expansion; network_kcl_residual checks it)
    N = add(*[mul(Y[n][k], e[k]) for k in range(n)])
    W = (Y[n][n][0], Y[n][n][1] + b_sh)
    den = W[0] ** 2 + W[1] ** 2
    num = mul(N, (W[0], -W[1]))
    v_s = (-num[0] / den, -num[1] / den)
    p_e, i_d = [], []
    for i in range(n):
        cur_r, cur_i = add(*[mul(Y[i][k], e[k]) for k in range(n)], mul(Y[i][n], v_s))
        # P = Re(E e^{j delta} conj(I)); I_d = -Im(I e^{-j delta})
        p_e.append(y.E[i] * (c[i] * cur_r + s[i] * cur_i))
        i_d.append(-(cur_i * c[i] - cur_r * s[i]))
    kcl = add(N, mul(W, v_s))
    return {"V_s": v_s, "P_E": tuple(p_e), "I_d": tuple(i_d), "V_s_mag": sp.sqrt(v_s[0] ** 2 + v_s[1] ** 2),
            "kcl": kcl}


@lru_cache(maxsize=None)
def rhs(n: int, lag: str = C.DEFAULT_LAG, convention: str = C.DEFAULT_CONVENTION) -> sp.ImmutableMatrix:
    """Right-hand side ``dx/dt`` of the states of :func:`symbols_for` (units in the module docstring).

    Parameters
    ----------
    n : int
        Number of machines.
    lag : {"corrected", "printed"}
        :data:`smib_analysis.model.LAG_VARIANTS`.
    convention : {"printed", "tcr_magnitudes"}
        :data:`smib_analysis.model.SVC_CONVENTIONS`.
    """
    from ..errors import check_choice
    check_choice("lag", lag, _smib_model.LAG_VARIANTS)
    y = symbols_for(n)
    net = network_equations(n, convention)
    rows = [y.omega[i] - S.omega_s for i in range(n)]
    rows += [(y.P_m[i] - net["P_E"][i] - y.D[i] * (y.omega[i] - S.omega_s)) / y.M[i] for i in range(n)]
    rows += [(-y.E[i] - (y.X_d[i] - y.X_dp[i]) * net["I_d"][i] + y.u_f[i]) / y.T0[i] for i in range(n)]
    rows.append((_smib_model.LAG_VARIANTS[lag] * (S.B_L - S.B_L0) + S.u_r) / S.T_r)
    return sp.ImmutableMatrix(rows)
