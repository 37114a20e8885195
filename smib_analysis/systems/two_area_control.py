"""The decentralised extension of law (16) to every machine of the two-area system (Remark 1), declared with SymPy.

Law (16) is written on the SMIB's model (6) in ``x = [delta - delta_e, omega - omega_s, P_e, P_svc]``.
On a network there is no infinite bus; machine ``i`` gets its own copy of (6), the **local model**: the
machine against the rest of the network frozen at the equilibrium, seen from an angle reference.

* **angle reference** (:data:`REFERENCES`): ``"coi"`` (default) ``theta_i = delta_i - delta_COI``,
  ``delta_COI = sum M_j delta_j / sum M_j`` (rad); or ``"machine"``: ``theta_i = delta_i - delta_r``.
  The COI is the default because it is the one reference that no single machine's swing moves by itself
  and that is symmetric in the machines; it plays the infinite bus's role (the common-angle direction is
  not a physical state: with ``D = 0`` the network has a zero eigenvalue along it, and a law in
  ``theta_i`` leaves it neutral).  A reference machine is an option (one remote angle instead of all);
  with an infinite bus as the reference it is exactly the SMIB (tested).
* **local model** of machine ``i``: ``P_i(theta_i, E_i, B_L)`` and ``I_di(theta_i, E_i, B_L)`` (pu), the
  reduced network's ``P_Ei``, ``I_di`` (:func:`.two_area_model.network_equations`) with every other
  machine at its equilibrium ``theta_je``, ``E_je``.  As in (2): ``x1 = theta_i - theta_ie`` (rad),
  ``x2 = omega_i - omega_s`` (rad/s), ``x3 = P_i`` at ``B_sh = 0`` (the power without the SVC's shunt,
  pu), ``x4 = P_Ei - x3`` (pu); ``f3, g31, f4, g41, g42`` of (4) are the chain rule on the local model
  (``d theta_i/dt = x2``, ``dE_i/dt = (-E_i - (X_di - X'_di) I_di)/T'_0i + u_fi/T'_0i``,
  ``dB_L/dt = s (B_L - B_L0)/T_r + u_r/T_r``).
* **the law**: machine ``i``'s field voltage is the first row of (16) on its local model, with its own
  gains ``c1_i, c2_i, c3_i`` (1/s; default the paper's 10); the SVC's input is the second row of (16) on
  the local model of the **SVC's machine** ``k`` (default: the machine with the largest reduced-network
  admittance ``|Y_ks|`` to the SVC bus), using the SVC bus's ``B_L`` and machine ``k``'s signals.
  (On the SMIB too the SVC's row of (16) uses the machine's ``x1, x2``: the law is coordinated.)
* **signals** (:data:`SIGNALS`): ``"network"`` (default): ``P_Ei`` (hence ``x4``, ``dx2/dt``) and ``I_di``
  are machine ``i``'s values from the network's equations (every machine's angle and EMF); ``"local"``:
  every quantity from the local model (only ``theta_i, omega_i, E_i, B_L`` measured).  Both agree at the
  equilibrium.
* **measurement models** (:data:`MEASUREMENTS`, the package's :data:`smib_analysis.choices.MEASUREMENTS`),
  read as on the SMIB (:mod:`smib_analysis.kernel`: who computes ``x``, whether the law sees the stage).
  The law has its own copy of every plant parameter (:func:`controller_parameters`, values in
  :attr:`DecentralisedLaw16.extra`: the nominal, pre-fault network and machine data) besides the plant's
  (the stage's, the argument ``p``):

  - ``"measured"``: the signals ``P_Ei``, ``I_di`` come from the actual network stage (``p``); the local
    models, the COI weights and every other parameter of the law are the nominal ones;
  - ``"nominal"``: the signals too are rebuilt from the measured ``delta, E, B_L`` with the law's nominal
    pre-fault network (during a fault the law does not see it);
  - ``"oracle"``: the signals from the actual stage and the law's local models on the actual stage as well
    (it is told of the fault and of the trip).

  All three agree on the intact network (the linear study is the same for each).

The laws are the **total** inputs ``u_fi`` (pu) and ``u_r`` (pu); at the open-loop equilibrium they
equal its ``u_fe``, ``0`` (so the closed-loop equilibrium is ``x_e``: :func:`equilibrium_residual`).
Numeric code comes from :func:`smib_analysis.codegen.compiled_module` (cached).
"""

from __future__ import annotations

import dataclasses
from functools import cached_property, lru_cache

import numpy as np
import sympy as sp

from .. import choices as C
from .. import model as smib_model
from .. import symbols as S
from ..controllers.backstepping_like import BacksteppingLike, BacksteppingLikeGains
from ..errors import SmibInputError, check_choice
from . import two_area_model as TM

__all__ = ["REFERENCES", "MEASUREMENTS", "SIGNALS", "SPEEDS", "LawSymbols", "law_symbols", "controller_parameters",
           "StaticNetworkLaw",
           "reference_angles", "local_speeds",
           "local_model", "local_fg",
           "decentralised_law", "DecentralisedLaw16"]

#: angle references of the local model (see the module docstring)
REFERENCES = ("coi", "machine")
#: measurement models of the decentralised law: the package's registry (module docstring)
MEASUREMENTS = tuple(C.MEASUREMENTS)
#: the default measurement model (the package's)
MEASURED = C.DEFAULT_MEASUREMENT
#: where the law's signals ``P_Ei``, ``I_di`` come from (module docstring); the first is the default
SIGNALS = ("network", "local")
#: the default of :data:`SIGNALS`
NETWORK = SIGNALS[0]
#: the speed ``x2_i`` of the local model: ``"absolute"`` ``omega_i - omega_s`` (rad/s, the paper's x2, a local
#: measurement); ``"reference"`` ``omega_i - omega_ref`` (the reference's speed: ``d x1/dt = x2`` exactly)
SPEEDS = ("absolute", "reference")
_CODEGEN_FORMAT = 2


class LawSymbols:
    """Extra symbols of the decentralised law of ``n`` machines.

    Attributes
    ----------
    theta_e, E_e : tuple
        Equilibrium angles relative to the reference (rad) and EMFs (pu) of the machines.
    gains : tuple
        ``c1_1, c2_1, c3_1, c1_2, ...`` (1/s).
    ctrl : tuple
        The law's copy of :attr:`TwoAreaSymbols.params` (:func:`controller_parameters`).
    extra : tuple
        ``P_m`` (pu), ``theta_e``, ``E_e``, ``gains``, ``ctrl``: the law's arguments beyond the model's.
    """

    def __init__(self, n: int):
        y = TM.symbols_for(n)
        self.theta_e = sp.symbols(f"theta_e1:{n + 1}", real=True)
        self.E_e = sp.symbols(f"E_e1:{n + 1}", real=True, positive=True)
        self.gains = tuple(sp.Symbol(f"{c}_{i}", real=True, positive=True)
                           for i in range(1, n + 1) for c in ("c1", "c2", "c3"))
        self.ctrl = controller_parameters(n)
        self.extra = tuple(y.P_m) + self.theta_e + self.E_e + self.gains + self.ctrl


@lru_cache(maxsize=None)
def law_symbols(n: int) -> LawSymbols:
    return LawSymbols(n)


@lru_cache(maxsize=None)
def controller_parameters(n: int) -> tuple:
    """The law's own copy of every symbol of :attr:`TwoAreaSymbols.params` (``ctrl_<name>``, same assumptions):
    the values the law was designed with (nominal), apart from the plant's (the actual stage)."""
    y = TM.symbols_for(n)
    return tuple(sp.Symbol("ctrl_" + s.name, **{k: v for k, v in s.assumptions0.items() if k in
                                               ("real", "positive", "nonnegative")}) for s in y.params)


def reference_angles(n: int, reference: str, ref_machine: int, what: str = "delta") -> tuple:
    """``theta_i = delta_i - delta_ref`` (rad), symbolic; ``ref_machine`` 0-based (for ``"machine"``);
    ``what="omega"``: the speeds ``omega_i - omega_ref`` (rad/s)."""
    y = TM.symbols_for(n)
    v = y.delta if what == "delta" else y.omega
    if reference == "coi":
        ref = sp.Add(*[m * d for m, d in zip(y.M, v)]) / sp.Add(*y.M)
    else:
        ref = v[ref_machine]
    return tuple(d - ref for d in v)


def local_speeds(n: int, reference: str, ref_machine: int, speed: str) -> tuple:
    """``x2_i`` (rad/s) of :data:`SPEEDS`."""
    check_choice("speed", speed, SPEEDS)
    y = TM.symbols_for(n)
    if speed == "absolute":
        return tuple(w - S.omega_s for w in y.omega)
    return reference_angles(n, reference, ref_machine, "omega")


@lru_cache(maxsize=None)
def local_model(n: int, i: int, convention: str = C.DEFAULT_CONVENTION) -> dict:
    """Machine ``i``'s (0-based) local model: the network with the other machines frozen at equilibrium.

    Returns
    -------
    dict
        ``"theta"``: the local angle symbol (rad); ``"P"``, ``"I_d"``: ``P_i``, ``I_di`` (pu) in
        ``theta``, ``E_i``, ``B_L`` and the parameters; ``"P3"``: ``P_i`` at ``B_sh = 0`` (pu).
    """
    y, ls = TM.symbols_for(n), law_symbols(n)
    net = TM.network_equations(n, convention)
    theta = sp.Symbol(f"theta_{i + 1}", real=True)
    sub = {y.delta[j]: (theta if j == i else ls.theta_e[j]) for j in range(n)}
    sub.update({y.E[j]: ls.E_e[j] for j in range(n) if j != i})
    P = net["P_E"][i].xreplace(sub)
    I_d = net["I_d"][i].xreplace(sub)
    b_zero = sp.solve(smib_model.SVC_CONVENTIONS[convention], S.B_L)[0]
    return {"theta": theta, "P": P, "I_d": I_d, "P3": P.xreplace({S.B_L: b_zero})}


def local_fg(n: int, i: int, lag: str = C.DEFAULT_LAG, convention: str = C.DEFAULT_CONVENTION, measured_I_d=None):
    """``(f3, g31, f4, g41, g42)`` of (4) on machine ``i``'s local model (pu/s; ``g`` dimensionless).

    ``x2`` enters as :data:`smib_analysis.symbols.x2`; ``measured_I_d`` (an expression, pu) replaces the
    local model's ``I_di`` in ``dE_i/dt`` when given.
    """
    y = TM.symbols_for(n)
    lm = local_model(n, i, convention)
    th, E = lm["theta"], y.E[i]
    P3 = lm["P3"]
    P4 = lm["P"] - P3
    i_d = lm["I_d"] if measured_I_d is None else measured_I_d
    e_dot0 = (-E - (y.X_d[i] - y.X_dp[i]) * i_d) / y.T0[i]
    b_dot0 = smib_model.LAG_VARIANTS[lag] * (S.B_L - S.B_L0) / S.T_r
    f3 = sp.diff(P3, th) * S.x2 + sp.diff(P3, E) * e_dot0
    g31 = sp.diff(P3, E)
    f4 = sp.diff(P4, th) * S.x2 + sp.diff(P4, E) * e_dot0 + sp.diff(P4, S.B_L) * b_dot0
    return f3, g31, f4, sp.diff(P4, E), sp.diff(P4, S.B_L)


@lru_cache(maxsize=None)
def decentralised_law(n: int, svc_machine: int, reference: str = "coi", ref_machine: int = 0,
                      measurement: str = MEASURED, lag: str = C.DEFAULT_LAG,
                      convention: str = C.DEFAULT_CONVENTION, speed: str = "absolute",
                      signals: str = NETWORK) -> sp.ImmutableMatrix:
    """The decentralised law (16): ``[u_f1, ..., u_fn, u_r]`` (pu), symbolic.

    Parameters
    ----------
    n : int
        Machines.
    svc_machine : int
        0-based index of the machine whose local model carries the SVC row of (16).
    reference : {"coi", "machine"}
        :data:`REFERENCES`; ``ref_machine`` (0-based) for ``"machine"``.
    measurement : {"measured", "nominal", "oracle"}
        :data:`MEASUREMENTS` (module docstring).
    speed : {"absolute", "reference"}
        :data:`SPEEDS`.
    lag, convention : str
        As :func:`.two_area_model.rhs` (the law is designed on the same reading as the plant).
    signals : {"network", "local"}
        :data:`SIGNALS`.

    Returns
    -------
    sympy.ImmutableMatrix
        In the states and parameters of :func:`.two_area_model.symbols_for` and
        :attr:`LawSymbols.extra`.
    """
    check_choice("reference", reference, REFERENCES)
    check_choice("measurement", measurement, MEASUREMENTS)
    check_choice("signals", signals, SIGNALS)
    law, held = _law_with_held_signals(n, svc_machine, reference, ref_machine, lag, convention, speed, signals)
    mm = C.MEASUREMENTS[measurement]
    y, ls = TM.symbols_for(n), law_symbols(n)
    to_ctrl = dict(zip(y.params, ls.ctrl))
    net = TM.network_equations(n, convention)
    signal = dict(zip(held, (*net["P_E"], *net["I_d"])))
    if mm.law_sees_stage:  # the local models on the actual stage, the signals from it too
        return sp.ImmutableMatrix(law.xreplace(signal))
    law = law.xreplace(to_ctrl)  # the law's own, nominal parameters ...
    if mm.x_from == "plant":  # ... and the signals measured on the actual stage
        return sp.ImmutableMatrix(law.xreplace(signal))
    return sp.ImmutableMatrix(law.xreplace({k: v.xreplace(to_ctrl) for k, v in signal.items()}))


@lru_cache(maxsize=None)
def _law_with_held_signals(n, svc_machine, reference, ref_machine, lag, convention, speed, signals):
    """``(law, held)``: the decentralised law in the plant's parameters with the network signals ``P_E1..n``,
    ``I_d1..n`` held as the symbols ``held`` (none are used with ``signals="local"``)."""
    y, ls = TM.symbols_for(n), law_symbols(n)
    held = tuple(sp.Symbol(f"{w}_{i + 1}", real=True) for w in ("held_P_E", "held_I_d") for i in range(n))
    net = {"P_E": held[:n], "I_d": held[n:]}
    thetas = reference_angles(n, reference, ref_machine)
    speeds = local_speeds(n, reference, ref_machine, speed)
    ctl = BacksteppingLike()
    c_sym = BacksteppingLikeGains.symbols()
    u_f, u_r = [], None
    for i in range(n):
        lm = local_model(n, i, convention)
        th = lm["theta"]
        meas = signals == NETWORK
        f3, g31, f4, g41, g42 = local_fg(n, i, lag, convention, net["I_d"][i] if meas else None)
        P_E = net["P_E"][i] if meas else lm["P"].xreplace({th: thetas[i]})
        f = sp.ImmutableMatrix([S.x2, 0, f3, f4])
        g = sp.ImmutableMatrix([[0, 0], [0, 0], [g31, 0], [g41, g42]])
        v = ctl.law_from(f, g)
        x3 = lm["P3"]
        sub = {S.x1: th - ls.theta_e[i], S.x2: speeds[i], S.x3: x3, S.x4: P_E - x3,
               S.M: y.M[i], S.D: y.D[i], S.P_m: y.P_m[i], S.T0: y.T0[i],
               **dict(zip(c_sym, ls.gains[3 * i:3 * i + 3]))}
        at = {th: thetas[i]}
        u_f.append((y.T0[i] * v[0]).xreplace(sub).xreplace(at))
        if i == svc_machine:
            u_r = (S.T_r * v[1]).xreplace(sub).xreplace(at)
    return sp.ImmutableMatrix(u_f + [u_r]), held


class StaticNetworkLaw:
    """The numeric closed loop of a static law of the two-area system (no states of its own): its inputs, its
    right-hand side and its exact Jacobian from the law's generated ``kernel.law`` / ``kernel.law_jac``.

    A subclass provides ``system`` (a :class:`~.two_area.TwoAreaSystem`), ``kernel``, ``params`` (the plant's
    parameter vector) and ``extra`` (the law's further arguments): :class:`DecentralisedLaw16` and
    :class:`~.two_area_user.UserNetworkLaw`.
    """

    def inputs(self, x, p=None) -> np.ndarray:
        """The plant's input vector ``[u_f1..n, P_m1..n, u_r]`` (pu) under the law at states ``x``."""
        s, n = self.system, self.system.n
        law = np.asarray(self.kernel.law(x, self.params if p is None else p, self.extra), float)
        u = np.array(s.equilibrium["u"], float)
        u[:n], u[-1] = law[:n], law[n]
        return u

    def rhs(self, x, p=None) -> np.ndarray:
        """Closed-loop ``dx/dt`` (units of the states per s)."""
        p = self.params if p is None else p
        return self.system.rhs(x, self.inputs(x, p), p)

    def jacobian(self, x=None, p=None) -> np.ndarray:
        """Closed-loop Jacobian ``df/dx + df/du du/dx`` (exact: compiled symbolic derivatives)."""
        s, n = self.system, self.system.n
        x = s.equilibrium["x"] if x is None else np.asarray(x, float)
        p = self.params if p is None else p
        A, B = s.jacobians(x, self.inputs(x, p), p)
        K = np.asarray(self.kernel.law_jac(x, p, self.extra), float).reshape(n + 1, len(x))
        return A + B[:, list(range(n)) + [B.shape[1] - 1]] @ K



@dataclasses.dataclass(frozen=True)
class DecentralisedLaw16(StaticNetworkLaw):
    """The decentralised law (16) on a :class:`~smib_analysis.systems.two_area.TwoAreaSystem`, numeric.

    Parameters
    ----------
    system : TwoAreaSystem
    gains : tuple of BacksteppingLikeGains, optional
        One per machine (1/s); default the paper's ``c1 = c2 = c3 = 10`` for every machine.
    reference : {"coi", "machine"}
    ref_machine : int
        1-based reference machine for ``reference="machine"`` (default 1).
    svc_machine : int, optional
        1-based machine whose local model carries the SVC row (default: largest ``|Y_ks|``).
    measurement : {"measured", "nominal", "oracle"}
        :data:`MEASUREMENTS` (default ``"measured"``; module docstring).
    speed : {"absolute", "reference"}
        :data:`SPEEDS` (default ``"absolute"``, the paper's ``x2 = omega - omega_s``).
    signals : {"network", "local"}
        :data:`SIGNALS` (default ``"network"``).
    """

    system: object
    gains: tuple | None = None
    reference: str = "coi"
    ref_machine: int = 1
    svc_machine: int | None = None
    measurement: str = MEASURED
    speed: str = "absolute"
    signals: str = NETWORK

    name = "decentralised_16"
    label = "Decentralised (16)"
    provenance = ("paper, law (16) with (12), (14), written per machine on its local model (the network with "
                  "the other machines frozen at the equilibrium); Remark 1 extension, this package's design")

    def __post_init__(self):
        from .two_area import TwoAreaSystem
        if not isinstance(self.system, TwoAreaSystem):
            raise SmibInputError("system", type(self.system).__name__, "a TwoAreaSystem: the decentralised law (16) "
                                 "is declared for the two-area system (the SMIB has law (16) itself)")
        from .two_area import check_svc_input
        check_svc_input(self.system, "decentralised-16 (its SVC row of (16))", True)
        n = self.system.n
        check_choice("reference", self.reference, REFERENCES)
        check_choice("measurement", self.measurement, MEASUREMENTS)
        check_choice("signals", self.signals, SIGNALS)
        check_choice("speed", self.speed, SPEEDS)
        gains = self.gains
        if gains is None:
            gains = tuple(BacksteppingLikeGains() for _ in range(n))
        if isinstance(gains, BacksteppingLikeGains):
            gains = (gains,) * n
        gains = tuple(gains)
        if len(gains) != n or not all(isinstance(g, BacksteppingLikeGains) for g in gains):
            raise SmibInputError("gains", self.gains, f"{n} BacksteppingLikeGains, one per machine")
        object.__setattr__(self, "gains", gains)
        for name in ("ref_machine",) + (("svc_machine",) if self.svc_machine is not None else ()):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not 1 <= v <= n:
                raise SmibInputError(name, v, f"a machine number 1 to {n}")
        if self.svc_machine is None:
            y = self.system.reduced_admittance()
            object.__setattr__(self, "svc_machine", int(np.argmax(np.abs(y[:n, n]))) + 1)

    def symbolic_law(self) -> sp.ImmutableMatrix:
        """``[u_f1..n, u_r]`` (pu), symbolic (:func:`decentralised_law` of this law's options)."""
        s = self.system
        return decentralised_law(s.n, self.svc_machine - 1, self.reference, self.ref_machine - 1, self.measurement,
                                 s.lag, s.convention, self.speed, self.signals)

    @property
    def extra_symbols(self) -> tuple:
        """The symbols of :attr:`extra` (:attr:`LawSymbols.extra`)."""
        return law_symbols(self.system.n).extra

    def lane_key(self) -> dict:
        """What identifies the law's generated code in a loop's kernel (:mod:`.two_area_loop`)."""
        return {"svc": self.svc_machine, "reference": self.reference, "ref": self.ref_machine,
                "measurement": self.measurement, "speed": self.speed, "signals": self.signals}

    @cached_property
    def kernel(self):
        """Generated module: ``law(x, p, e)`` (``[u_f1..n, u_r]``) and ``law_jac(x, p, e)`` (row-major)."""
        from ..codegen import compiled_module
        s = self.system
        n, y, ls = s.n, s.symbols, law_symbols(s.n)
        key = {"system": "two-area", "law": "decentralised_16", "n": n, "svc": self.svc_machine,
               "reference": self.reference, "ref": self.ref_machine, "measurement": self.measurement,
               "signals": self.signals, "speed": self.speed, "lag": s.lag, "convention": s.convention, "format": _CODEGEN_FORMAT}

        def build():
            law = decentralised_law(n, self.svc_machine - 1, self.reference, self.ref_machine - 1,
                                    self.measurement, s.lag, s.convention, self.speed, self.signals)
            groups = (y.states, y.params, ls.extra)
            return {"law": (law, groups), "law_jac": (law.jacobian(sp.Matrix(y.states)), groups)}, {}
        return compiled_module(key, build, "math")

    @cached_property
    def params(self) -> np.ndarray:
        """The plant's parameter vector (:meth:`TwoAreaSystem.parameter_vector`, intact network)."""
        return self.system.parameter_vector()

    @cached_property
    def extra(self) -> np.ndarray:
        """Values of :attr:`LawSymbols.extra`: ``P_m`` (pu), ``theta_e`` (rad), ``E_e`` (pu), gains (1/s), and the
        law's own parameters (the nominal :meth:`TwoAreaSystem.parameter_vector`, intact network)."""
        s, n = self.system, self.system.n
        eq = s.equilibrium
        delta = eq["x"][:n]
        if self.reference == "coi":
            m = s.case.gen["M"]
            ref = float(np.dot(m, delta) / m.sum())
        else:
            ref = delta[self.ref_machine - 1]
        gains = [v for g in self.gains for v in g.values()]
        return np.concatenate([eq["u"][n:2 * n], delta - ref, eq["x"][2 * n:3 * n], gains, self.params])

    def equilibrium_residual(self) -> float:
        """``max |dx/dt|`` of the closed loop at the open-loop ``x_e`` and ``max |u - u_e|`` (pu): both ~0."""
        s = self.system
        x = s.equilibrium["x"]
        return float(max(np.max(np.abs(self.rhs(x))), np.max(np.abs(self.inputs(x) - s.equilibrium["u"]))))
