"""Kundur's two-area system with flux-decay machines and the paper's SVC: network reduction, equilibrium, kernel.

:class:`TwoAreaSystem` takes the case (:mod:`.kundur_data`), its Newton power flow (:mod:`.powerflow`)
and the symbolic model (:mod:`.two_area_model`) and makes them numeric:

* **loads as constant impedances** at the power-flow voltage, ``Y_load = (P - jQ)/|V|^2`` (pu), as ANDES
  converts ``PQ`` loads in time-domain and eigenvalue runs (``PQ.config.p2z = q2z = 1``);
* **machines** as ``E'_q e^{j delta}`` behind ``r_a + j x'_d`` (system base), ``x_q = x'_d``;
* **Kron reduction** of the network (10 buses + 4 internal nodes) to the internal nodes and the SVC bus:
  ``Y_red = Y_kk - Y_ke Y_ee^{-1} Y_ek`` (pu);
* **the SVC** at ``svc_bus`` (default 8, Kundur's bus 13: the receiving end of the three 7-8 tie circuits,
  area 2's 1575 MW load bus, the lowest voltage of the power flow, 0.954 pu: where shunt compensation
  supports the transfer most; bus 7, the sending end, is the other tie-corridor choice), with
  ``B_L0 = B_C`` so that its net susceptance is zero at the equilibrium and the power flow is the case's;
* **no SVC** (``svc_bus="none"``, :data:`NO_SVC`): bus 8 is a plain bus (the node kept by the reduction,
  :attr:`TwoAreaSystem.node_bus`, nothing connected to it), ``B_C = B_L0 = 0``, and the state ``B_L`` stays
  identically 0 (its row ``dB_L/dt = -B_L/T_r`` with ``u_r = 0`` decouples: no shunt ``B_sh = 0`` at any time,
  under either SVC convention), so the state vector keeps its layout; :attr:`TwoAreaSystem.has_svc` is False
  and a law with an SVC input is refused on it (:func:`check_svc_input`);
* **the equilibrium** from the power flow: ``I = conj(S_g/V_t)``, ``E = V_t + (r_a + j x'_d) I``,
  ``delta = arg E``, ``E'_q = |E|``, ``u_f = E'_q + (x_d - x'_d) I_d``, ``P_m = Re(E conj I)``,
  ``omega = omega_s``, ``B_L = B_L0 = B_C``, ``u_r = 0``;
* **numeric code** of the right-hand side and its exact Jacobians from :func:`smib_analysis.codegen.compiled_module`
  (the package's one code-generation site, cached on disk).

Units: angles rad, speeds rad/s (``omega_s = 2 pi 60``), ``M_i = 2 H_i/omega_s`` (s^2/rad), ``D_i`` in
pu power per rad/s (the case's ``D = 0``), everything else pu on 100 MVA.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .. import choices as C
from ..errors import SmibInputError, check_choice, check_real
from . import kundur_data, powerflow
from . import two_area_model as TM

__all__ = ["DEFAULT_SVC_BUS", "NO_SVC", "TwoAreaSystem", "two_area_system", "check_svc_input"]

#: the SVC's bus (ANDES idx; Kundur's bus 13), see the module docstring
DEFAULT_SVC_BUS = 8
#: ``svc_bus`` of the variant without an SVC (bus :data:`DEFAULT_SVC_BUS` a plain bus; module docstring)
NO_SVC = "none"
_CODEGEN_FORMAT = 1


def _svc_defaults():
    from ..parameters import PlantParameters
    p = PlantParameters()
    return p.B_C, p.T_r


class TwoAreaSystem:
    """The two-area system, numeric.

    Parameters
    ----------
    svc_bus : int or "none"
        ANDES bus idx of the SVC (any bus of the case but the slack bus; default 8), or :data:`NO_SVC`
        (no SVC: the module docstring).
    B_C : float, optional
        SVC capacitor susceptance (pu on 100 MVA); default the paper's ``B_C`` (0.3 pu).
        ``B_L0 = B_C``.  Without an SVC it is 0 (another value is refused).
    T_r : float, optional
        SVC time constant (s); default the package's reading of the paper (0.02 s).
    lag, convention : str
        :data:`smib_analysis.model.LAG_VARIANTS`, :data:`smib_analysis.model.SVC_CONVENTIONS`.
    case : CaseData, optional
        Default :func:`smib_analysis.systems.kundur_data.load_case` of ``case_source``.
    case_source : {"package", "andes", "auto"}
        :data:`~smib_analysis.systems.kundur_data.CASE_SOURCES` (default the transcription).
    """

    def __init__(self, svc_bus: int = DEFAULT_SVC_BUS, B_C: float | None = None, T_r: float | None = None,
                 lag: str = C.DEFAULT_LAG, convention: str = C.DEFAULT_CONVENTION, case=None, case_source: str = "package"):
        from .. import model as smib_model
        check_choice("case_source", case_source, kundur_data.CASE_SOURCES)
        self.case = kundur_data.load_case(case_source) if case is None else case
        self.has_svc = not (isinstance(svc_bus, str) and svc_bus == NO_SVC)
        if not self.has_svc:
            if B_C not in (None, 0, 0.0):
                raise SmibInputError("B_C", B_C, f"none (or 0) with svc_bus={NO_SVC!r}: there is no SVC")
            B_C = 0.0
        node = DEFAULT_SVC_BUS if not self.has_svc else svc_bus
        self.case.bus_index(node, "svc_bus")
        if int(node) == self.case.slack_bus:
            raise SmibInputError("svc_bus", svc_bus, "a bus of the case other than the slack bus "
                                 f"{self.case.slack_bus}: one of "
                                 f"{[b for b in self.case.bus_ids if b != self.case.slack_bus]}")
        check_choice("lag", lag, smib_model.LAG_VARIANTS)
        check_choice("convention", convention, smib_model.SVC_CONVENTIONS)
        b_c, t_r = _svc_defaults()
        #: the SVC's bus (int), or :data:`NO_SVC`
        self.svc_bus = int(svc_bus) if self.has_svc else NO_SVC
        #: the bus kept by the reduction besides the internal nodes: the SVC's, or a plain bus 8 without one
        self.node_bus = int(node)
        self.B_C = check_real("B_C", b_c if B_C is None else B_C, lo=0.0, lo_open=False)
        self.T_r = check_real("T_r", t_r if T_r is None else T_r, lo=0.0)
        self.lag, self.convention = lag, convention
        self.n = len(self.case.gen_bus)
        self.symbols = TM.symbols_for(self.n)
        self.omega_s = 2.0 * np.pi * float(self.case.gen["fn"][0])

    # ------------------------------------------------------------------ network
    @cached_property
    def power_flow(self) -> powerflow.PowerFlowResult:
        """The case's Newton power flow (:func:`~smib_analysis.systems.powerflow.newton_power_flow`)."""
        return powerflow.newton_power_flow(self.case)

    @cached_property
    def load_admittance(self) -> np.ndarray:
        """Constant-impedance loads ``(P - jQ)/|V|^2`` (pu) per bus, from the power-flow voltages."""
        y = np.zeros(len(self.case.bus_ids), complex)
        v = self.power_flow.v
        for b, p, q in zip(self.case.load_bus, self.case.load_p, self.case.load_q):
            i = self.case.bus_index(b)
            y[i] += (p - 1j * q) / v[i] ** 2
        return y

    def reduced_admittance(self, out_of_service=(), shunts=None) -> np.ndarray:
        """The Kron-reduced admittance (pu) between the internal nodes ``1..n`` and the SVC bus (last).

        Parameters
        ----------
        out_of_service : iterable of str
            Lines tripped (ANDES ``Line`` idx).
        shunts : dict, optional
            ``{bus idx: admittance (pu, complex)}`` added at buses (a fault: ``1/(r_f + j x_f)``).
        """
        c = self.case
        n = self.n
        Y = self._extended_admittance(out_of_service, shunts)
        keep = list(range(n)) + [n + c.bus_index(self.node_bus)]
        elim = [k for k in range(Y.shape[0]) if k not in keep]
        Ykk, Yke = Y[np.ix_(keep, keep)], Y[np.ix_(keep, elim)]
        Yek, Yee = Y[np.ix_(elim, keep)], Y[np.ix_(elim, elim)]
        return Ykk - Yke @ np.linalg.solve(Yee, Yek)

    def _extended_admittance(self, out_of_service=(), shunts=None) -> np.ndarray:
        """Admittance (pu) of the internal nodes ``1..n`` followed by the buses, loads and shunts included."""
        c = self.case
        nb, n = len(c.bus_ids), self.n
        ybus = powerflow.bus_admittance(c, out_of_service) + np.diag(self.load_admittance)
        for bus, y in (shunts or {}).items():
            i = c.bus_index(bus, "fault bus")
            ybus[i, i] += y
        ym = 1.0 / (c.gen["ra"] + 1j * c.gen["xd1"])
        Y = np.zeros((n + nb, n + nb), complex)
        Y[n:, n:] = ybus
        for i, b in enumerate(c.gen_bus):
            k = n + c.bus_index(b)
            Y[i, i] += ym[i]
            Y[k, k] += ym[i]
            Y[i, k] -= ym[i]
            Y[k, i] -= ym[i]
        return Y

    def bus_voltages(self, x, out_of_service=(), shunts=None) -> np.ndarray:
        """Complex bus voltages (pu, bus order ``case.bus_ids``) at the states ``x`` (rows: samples, or one state).

        The network of the stage (:meth:`reduced_admittance` arguments) with the SVC's ``j B_sh`` at its bus,
        solved for the buses given the machines' ``E_i e^{j delta_i}``.
        """
        from .. import model as smib_model
        from .. import symbols as S
        x = np.atleast_2d(np.asarray(x, float))
        n, c = self.n, self.case
        Y = self._extended_admittance(out_of_service, shunts)
        b_sh = smib_model.SVC_CONVENTIONS[self.convention]  # linear in B_L: B_sh = b0 + slope B_L
        b0 = float(b_sh.subs({S.B_L: 0.0, S.B_C: self.B_C}))
        slope = float(b_sh.subs({S.B_L: 1.0, S.B_C: self.B_C})) - b0
        k = n + c.bus_index(self.node_bus) - n
        nb = len(c.bus_ids)
        # every sample's network at once (a stack of matrices; one LAPACK solve each)
        Yb = np.broadcast_to(Y[n:, n:], (x.shape[0], nb, nb)).copy()
        Yb[:, k, k] += 1j * (b0 + slope * x[:, -1])
        e = x[:, 2 * n:3 * n] * np.exp(1j * x[:, :n])
        rhs = -np.einsum("bj,rj->rb", Y[n:, :n], e)
        return np.linalg.solve(Yb, rhs[:, :, None])[:, :, 0]

    def parameter_vector(self, out_of_service=(), shunts=None) -> np.ndarray:
        """Numeric values of :attr:`TwoAreaSymbols.params` (units there) for a network stage
        (:meth:`reduced_admittance` arguments)."""
        g = self.case.gen
        yr = self.reduced_admittance(out_of_service, shunts)
        return np.concatenate([g["M"] / self.omega_s, g["D"] / self.omega_s, g["Td10"], g["xd"], g["xd1"],
                               yr.real.ravel(), yr.imag.ravel(),
                               [self.omega_s, self.B_C, self.B_C, self.T_r]])

    # ------------------------------------------------------------------ equilibrium
    @cached_property
    def equilibrium(self) -> dict:
        """The dynamic equilibrium from the power flow.

        Returns
        -------
        dict
            ``"x"``: states (``delta_i`` rad, ``omega_i`` rad/s, ``E_i`` pu, ``B_L`` pu), ``"u"``: inputs
            (``u_fi``, ``P_mi`` pu, ``u_r`` pu), ``"I_d"``, ``"I_q"`` (pu), ``"Q_g"`` (pu).
        """
        c, pf = self.case, self.power_flow
        gi = [c.bus_index(b) for b in c.gen_bus]
        vt = pf.phasors[gi]
        cur = np.conj((pf.p_gen + 1j * pf.q_gen) / vt)
        e = vt + (c.gen["ra"] + 1j * c.gen["xd1"]) * cur
        delta = np.angle(e)
        idq = cur * np.exp(-1j * delta)
        i_d, i_q = -idq.imag, idq.real
        eq = np.abs(e)
        u_f = eq + (c.gen["xd"] - c.gen["xd1"]) * i_d
        p_m = (e * np.conj(cur)).real
        x = np.concatenate([delta, np.full(self.n, self.omega_s), eq, [self.B_C]])
        u = np.concatenate([u_f, p_m, [0.0]])
        return {"x": x, "u": u, "I_d": i_d, "I_q": i_q, "Q_g": pf.q_gen.copy()}

    # ------------------------------------------------------------------ kernel
    @cached_property
    def kernel(self):
        """The generated module: ``rhs(x, u, p)`` (list), ``jac_x(x, u, p)``, ``jac_u(x, u, p)`` (row-major lists),
        ``v_svc(x, u, p)`` (``[|V_s|]`` pu)."""
        from ..codegen import compiled_module
        y, n = self.symbols, self.n
        lag, conv = self.lag, self.convention

        def build():
            import sympy as sp
            f = TM.rhs(n, lag, conv)
            groups = (y.states, y.inputs, y.params)
            vmag = TM.network_equations(n, conv)["V_s_mag"]
            return ({"rhs": (f, groups), "jac_x": (f.jacobian(sp.Matrix(y.states)), groups),
                     "jac_u": (f.jacobian(sp.Matrix(y.inputs)), groups), "v_svc": ([vmag], groups)}, {})
        return compiled_module({"system": "two-area", "n": n, "lag": lag, "convention": conv,
                                "format": _CODEGEN_FORMAT}, build, "math")

    def rhs(self, x, u=None, p=None) -> np.ndarray:
        """``dx/dt`` (units of :attr:`TwoAreaSymbols.states` per s); ``u``, ``p`` default to the equilibrium's."""
        u = self.equilibrium["u"] if u is None else u
        p = self._p if p is None else p
        return np.asarray(self.kernel.rhs(x, u, p), float)

    def jacobians(self, x=None, u=None, p=None) -> tuple:
        """``(df/dx, df/du)`` (exact, symbolic derivatives compiled) at ``x``, ``u`` (default the equilibrium)."""
        x = self.equilibrium["x"] if x is None else x
        u = self.equilibrium["u"] if u is None else u
        p = self._p if p is None else p
        ns, ni = len(self.symbols.states), len(self.symbols.inputs)
        return (np.asarray(self.kernel.jac_x(x, u, p), float).reshape(ns, ns),
                np.asarray(self.kernel.jac_u(x, u, p), float).reshape(ns, ni))

    def svc_voltage(self, x=None, u=None, p=None) -> float:
        """``|V_s|`` (pu), the SVC-bus voltage from the reduced network."""
        x = self.equilibrium["x"] if x is None else x
        u = self.equilibrium["u"] if u is None else u
        return float(self.kernel.v_svc(x, u, self._p if p is None else p)[0])

    @cached_property
    def _p(self):
        return self.parameter_vector()


def two_area_system(**options) -> TwoAreaSystem:
    """A :class:`TwoAreaSystem` (``options``: its parameters)."""
    return TwoAreaSystem(**options)


def check_svc_input(system, controller: str, uses_svc: bool) -> None:
    """Refuse (one :class:`SmibInputError` line) a law with an SVC input on a system without an SVC."""
    if uses_svc and not system.has_svc:
        raise SmibInputError("controller", controller, f"a law without an SVC input with svc_bus={NO_SVC!r} (this "
                             "law sets the SVC's u_r; the system has no SVC)")
