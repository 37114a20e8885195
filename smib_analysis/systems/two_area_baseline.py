"""The baseline engineers install on the two-area system: per-machine static exciter AVR + lead-lag PSS (linear).

Per machine ``i`` (Kundur, *Power System Stability and Control*, 1994, Example 12.6 / Section 12.8, the
two-area study with thyristor exciters and a speed-input PSS):

* **AVR** (static exciter): ``u_fi = u_fie + K_A/(1 + s T_R) (V_ref,i - |V_ti| + v_si)`` (pu), with
  ``K_A = 200``, ``T_R = 0.01`` s; ``V_ref,i`` is the equilibrium's ``|V_ti|`` (so ``x_e`` is kept);
* **PSS**: ``v_si = K_STAB (s T_w/(1 + s T_w)) ((1 + s T1)/(1 + s T2)) ((1 + s T3)/(1 + s T4)) dw_i`` (pu),
  ``dw_i = (omega_i - omega_s)/omega_s`` (pu), ``K_STAB = 20``, ``T_w = 10`` s, ``T1 = 0.05`` s,
  ``T2 = 0.02`` s, ``T3 = 3`` s, ``T4 = 5.4`` s (Kundur's values: ``T1/T2`` lead, ``T3/T4`` a lag
  that keeps the low-frequency (inter-area) phase right).

``|V_ti|`` (pu) is derived with SymPy from the model's ``P_Ei``, ``I_di``: in machine ``i``'s frame
``V_t e^{-j delta} = E - (r_a + j x'_d)(I_q - j I_d)``, ``I_q = P_E/E``; its exact Jacobian is compiled
by :func:`smib_analysis.codegen.compiled_module`.  The closed loop is a python-control interconnection
(:func:`avr_pss_closed_loop`) of the open loop's linearisation with the controllers.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np
import sympy as sp

from .. import choices as C
from .. import symbols as S
from ..errors import check_real
from . import two_area_model as TM

__all__ = ["AvrPssGains", "KUNDUR_AVR_PSS", "terminal_voltage", "terminal_voltage_function", "terminal_voltage_jacobian",
           "avr_pss_closed_loop", "AVR_PSS_STATES", "avr_pss_dynamics", "AvrPssLaw"]
_CODEGEN_FORMAT = 1


@dataclasses.dataclass(frozen=True)
class AvrPssGains:
    """AVR + PSS settings (the same for every machine): ``K_A`` (pu/pu), ``T_R`` (s), ``K_STAB`` (pu/pu),
    ``T_w``, ``T1``..``T4`` (s).  ``K_STAB = 0`` is the AVR alone."""

    K_A: float = 200.0
    T_R: float = 0.01
    K_STAB: float = 20.0
    T_w: float = 10.0
    T1: float = 0.05
    T2: float = 0.02
    T3: float = 3.0
    T4: float = 5.4

    def __post_init__(self):
        for f in dataclasses.fields(self):
            lo_open = f.name != "K_STAB"
            object.__setattr__(self, f.name, check_real(f"AvrPssGains.{f.name}", getattr(self, f.name), lo=0.0,
                                                        lo_open=lo_open))


#: Kundur's Example 12.6 settings
KUNDUR_AVR_PSS = AvrPssGains()


@lru_cache(maxsize=None)
def terminal_voltage(n: int, convention: str = C.DEFAULT_CONVENTION) -> tuple:
    """``(|V_t1|, ..., |V_tn|)`` (pu), symbolic, and the armature resistance symbols ``r_a1..n`` (pu)."""
    y = TM.symbols_for(n)
    net = TM.network_equations(n, convention)
    ra = sp.symbols(f"r_a1:{n + 1}", real=True, nonnegative=True)
    out = []
    for i in range(n):
        i_q, i_d = net["P_E"][i] / y.E[i], net["I_d"][i]
        re = y.E[i] - ra[i] * i_q - y.X_dp[i] * i_d
        im = ra[i] * i_d - y.X_dp[i] * i_q
        out.append(sp.sqrt(re ** 2 + im ** 2))
    return tuple(out), ra


def _kernel(system):
    from ..codegen import compiled_module
    n, y = system.n, system.symbols

    def build():
        vt, ra = terminal_voltage(n, system.convention)
        groups = (y.states, y.params, ra)
        m = sp.ImmutableMatrix(vt)
        return {"vt": (m, groups), "vt_jac": (m.jacobian(sp.Matrix(y.states)), groups)}, {}
    return compiled_module({"system": "two-area", "what": "terminal voltage", "n": n,
                            "convention": system.convention, "format": _CODEGEN_FORMAT}, build, "math")


def terminal_voltage_function(system):
    """``vt(x, p) -> ndarray (n,)``: every machine's ``|V_ti|`` (pu) at the states ``x`` on the network of the
    parameter vector ``p`` (:meth:`TwoAreaSystem.parameter_vector` of a stage), compiled."""
    k, ra = _kernel(system), system.case.gen["ra"]

    def vt(x, p):
        return np.asarray(k.vt(x, p, ra), float)
    return vt


def terminal_voltage_jacobian(system, x=None):
    """``(|V_t|, d|V_t|/dx)`` (pu, pu per state unit) at ``x`` (default the equilibrium)."""
    x = system.equilibrium["x"] if x is None else x
    k = _kernel(system)
    p, ra = system.parameter_vector(), system.case.gen["ra"]
    n, ns = system.n, len(x)
    return (np.asarray(k.vt(x, p, ra), float), np.asarray(k.vt_jac(x, p, ra), float).reshape(n, ns))


def _controller(gains: AvrPssGains, omega_s: float, i: int) -> list:
    """Machine ``i``'s AVR + PSS as python-control blocks: the PSS (input ``w_i``, rad/s; output ``vs_i``,
    pu), the error sum ``e_i = vs_i - Vt_i`` (pu) and the exciter (input ``e_i``, output ``du_f{i}``, pu)."""
    import control
    s = control.tf("s")
    g = gains
    pss = g.K_STAB * (s * g.T_w / (1 + s * g.T_w)) * (1 + s * g.T1) / (1 + s * g.T2) * (1 + s * g.T3) / (1 + s * g.T4)
    avr = g.K_A / (1 + s * g.T_R)
    return [control.ss(pss / omega_s, inputs=[f"w_{i}"], outputs=[f"vs_{i}"], name=f"pss_{i}"),
            control.summing_junction(inputs=[f"vs_{i}", f"-Vt_{i}"], output=f"e_{i}", name=f"sum_{i}"),
            control.ss(avr, inputs=[f"e_{i}"], outputs=[f"du_f{i}"], name=f"avr_{i}")]


def avr_pss_closed_loop(system, gains: AvrPssGains = KUNDUR_AVR_PSS):
    """The linearised two-area system with an AVR + PSS on every machine (``control.StateSpace``).

    States: the open loop's, then the controllers'.  Inputs: ``P_m1..n``, ``u_r`` (pu; none without an SVC); outputs
    ``omega_dev_i`` (rad/s).
    """
    import control
    from .two_area_linear import open_loop_statespace
    n = system.n
    ol = open_loop_statespace(system)
    _, dvt = terminal_voltage_jacobian(system)
    C = np.vstack([dvt[:, :ol.nstates], ol.C[n:2 * n]])  # without an SVC the open loop has no B_L state
    plant = control.ss(ol.A, ol.B, C, np.zeros((2 * n, ol.B.shape[1])), states=list(ol.state_labels),
                       inputs=list(ol.input_labels),
                       outputs=[f"Vt_{i}" for i in range(1, n + 1)] + [f"w_{i}" for i in range(1, n + 1)],
                       name="plant")
    ctls = [b for i in range(1, n + 1) for b in _controller(gains, system.omega_s, i)]
    conns = []
    for i in range(1, n + 1):
        conns += [[f"plant.u_f{i}", f"avr_{i}.du_f{i}"], [f"sum_{i}.Vt_{i}", f"plant.Vt_{i}"],
                  [f"pss_{i}.w_{i}", f"plant.w_{i}"], [f"sum_{i}.vs_{i}", f"pss_{i}.vs_{i}"],
                  [f"avr_{i}.e_{i}", f"sum_{i}.e_{i}"]]
    inplist = [f"plant.P_m{i}" for i in range(1, n + 1)] + (["plant.u_r"] if system.has_svc else [])
    outlist = [f"plant.w_{i}" for i in range(1, n + 1)]
    return control.interconnect([plant] + ctls, connections=conns, inplist=inplist, outlist=outlist,
                                name="two-area AVR+PSS")


# ------------------------------------------------------------------ the nonlinear AVR + PSS for the engines
#: states of one machine's nonlinear AVR + PSS (:func:`avr_pss_dynamics`): washout, two lead-lags, exciter
AVR_PSS_STATES = 4


@lru_cache(maxsize=None)
def avr_pss_dynamics(n: int, convention: str = C.DEFAULT_CONVENTION) -> tuple:
    """Every machine's AVR + PSS of the module docstring, nonlinear (the measured ``|V_ti|``), symbolic.

    Per machine ``i`` (a realisation of the same transfer functions): with ``u_i = K_STAB dw_i``,
    ``dw_i = (omega_i - omega_s)/omega_s`` (pu),

    * washout ``dq_w/dt = (u_i - q_w)/T_w``, output ``o_1 = u_i - q_w`` (``s T_w/(1 + s T_w)``);
    * lead-lag ``dq_1/dt = (o_1 - q_1)/T2``, ``o_2 = (T1/T2) o_1 + (1 - T1/T2) q_1`` (``(1 + s T1)/(1 + s T2)``);
    * lead-lag ``dq_2/dt = (o_2 - q_2)/T4``, ``v_si = (T3/T4) o_2 + (1 - T3/T4) q_2`` (pu);
    * exciter ``dz_f/dt = (K_A (V_ref,i - |V_ti| + v_si) - z_f)/T_R`` (pu/s); ``u_fi = u_fie + z_f``.

    Returns
    -------
    tuple
        ``(states, derivatives, du_f, k)``: the ``4 n`` controller states (machine by machine: ``q_w``, ``q_1``,
        ``q_2``, ``z_f``), their derivatives, the ``n`` field-voltage additions ``z_f`` (pu) and the symbols
        of the settings ``(K_A, T_R, K_STAB, T_w, T1, T2, T3, T4, V_ref,1..n, r_a1..n)`` (values:
        :attr:`AvrPssLaw.extra`).
    """
    y = TM.symbols_for(n)
    vt, ra = terminal_voltage(n, convention)
    ka, tr, ks, tw, t1, t2, t3, t4 = sp.symbols("avr_K_A avr_T_R pss_K_STAB pss_T_w pss_T1 pss_T2 pss_T3 pss_T4",
                                                real=True, positive=True)
    vref = sp.symbols(f"avr_V_ref1:{n + 1}", real=True, positive=True)
    states, dz, du = [], [], []
    for i in range(n):
        qw, q1, q2, zf = sp.symbols(f"pss_qw_{i + 1} pss_q1_{i + 1} pss_q2_{i + 1} avr_zf_{i + 1}", real=True)
        u = ks * (y.omega[i] - S.omega_s) / S.omega_s
        o1 = u - qw
        o2 = t1 / t2 * o1 + (1 - t1 / t2) * q1
        vs = t3 / t4 * o2 + (1 - t3 / t4) * q2
        states += [qw, q1, q2, zf]
        dz += [(u - qw) / tw, (o1 - q1) / t2, (o2 - q2) / t4, (ka * (vref[i] - vt[i] + vs) - zf) / tr]
        du.append(zf)
    return tuple(states), tuple(dz), tuple(du), (ka, tr, ks, tw, t1, t2, t3, t4) + vref + tuple(ra)


@dataclasses.dataclass(frozen=True)
class AvrPssLaw:
    """The nonlinear AVR + PSS of every machine (:func:`avr_pss_dynamics`) as the controller of a
    :class:`~.two_area_loop.TwoAreaLoop` (the compiled lanes integrate its ``4 n`` states with the plant's).

    Parameters
    ----------
    system : TwoAreaSystem
    gains : AvrPssGains
        Default :data:`KUNDUR_AVR_PSS`; ``V_ref,i`` is the equilibrium's ``|V_ti|`` (pu), so ``x_e`` is kept.
    """

    system: object
    gains: AvrPssGains = KUNDUR_AVR_PSS

    name = "avr-pss"
    label = "AVR + PSS"

    @property
    def n_states(self) -> int:
        """The controller's states (``4 n``), integrated after the plant's."""
        return AVR_PSS_STATES * self.system.n

    def codegen_key(self) -> dict:
        """What the generated kernel depends on besides the system (the settings are run-time values)."""
        return {"avr-pss": AVR_PSS_STATES}

    @property
    def extra(self) -> np.ndarray:
        """Values of the settings' symbols of :func:`avr_pss_dynamics` (s, pu)."""
        s, g = self.system, self.gains
        vref = terminal_voltage_function(s)(s.equilibrium["x"], s.parameter_vector())
        return np.concatenate([[g.K_A, g.T_R, g.K_STAB, g.T_w, g.T1, g.T2, g.T3, g.T4], vref,
                               np.asarray(s.case.gen["ra"], float)])
