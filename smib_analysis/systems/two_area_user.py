"""A user's own controller on the two-area system: its design, the checks of its law, and its numeric form.

A :class:`~smib_analysis.controllers.declare.UserController` with ``system = "two-area"``
(:mod:`smib_analysis.controllers.declare_network`: gains per machine with their units, ``svc_input``) writes
its law in ``feedback(self, d)`` with ``d`` a :class:`NetworkDesign`, returning the **absolute** inputs
``[u_f1, ..., u_fn, u_r]`` (pu; without ``u_r`` when ``svc_input = False``, which then stays at its
equilibrium 0) as SymPy expressions of

* the states ``d.delta`` (rad), ``d.omega`` (rad/s), ``d.E`` (pu) (tuples, one per machine), ``d.B_L`` (pu);
* the law's parameters ``d.p`` (per machine tuples ``d.p.M`` (s^2/rad), ``d.p.D`` (pu/(rad/s)),
  ``d.p.T0`` (s), ``d.p.X_d``, ``d.p.X_dp``, ``d.p.r_a`` (pu); ``d.p.omega_s`` (rad/s), ``d.p.B_C``,
  ``d.p.B_L0`` (pu), ``d.p.T_r`` (s));
* the per-machine gains ``d.k.NAME`` (a tuple of ``n`` positive symbols);
* the measured signals ``d.P_E``, ``d.I_d``, ``d.V_t`` (pu, per machine: electrical power, d-axis current,
  terminal-voltage magnitude) and ``d.V_s`` (pu, the SVC bus's -- or the plain bus 8's -- voltage magnitude);
* the law's own model of the network, ``d.model_P_E``, ``d.model_I_d`` (tuples of expressions of the states
  and the law's parameters: the Kron-reduced network of :func:`.two_area_model.network_equations`, with
  ``d.network_G``, ``d.network_B``, its admittance symbols, for local models);
* the equilibrium ``d.delta_e``, ``d.E_e``, ``d.u_fe``, ``d.V_te``, ``d.P_m`` (per machine; rad, pu),
  ``d.V_se`` (pu, ``|V_s|``) and ``d.p.B_L0`` (the equilibrium ``B_L``), values from the system's power flow.

The **measurement models** (:data:`smib_analysis.choices.MEASUREMENTS`) mean here what they mean for the
decentralised law (16) (:mod:`.two_area_control`): ``"measured"`` (default) the signals from the actual
network stage, ``d.p`` and ``d.model_*`` the nominal pre-fault data; ``"nominal"`` the signals too rebuilt
from the nominal network; ``"oracle"`` everything on the actual stage.

**Checks** (:func:`design_law`, run when :class:`UserNetworkLaw` is made -- before any run; each failure one
:class:`~smib_analysis.errors.SmibInputError` line): an SVC input on the system without an SVC; the count of the
returned inputs (``n + 1`` or ``n``); every entry a real, finite SymPy expression without undefined functions,
of the symbols above only; the gains' count per machine; and that the law holds the equilibrium,
``u(x_e) = u_e`` within :data:`~smib_analysis.controllers.declcheck.EQUILIBRIUM_TOL` (relative) at the system's
power flow.  The provenance is the class's (``name``, ``label``, ``provenance``), printed by the commands.
"""

from __future__ import annotations

import dataclasses
from functools import cached_property, lru_cache

import numpy as np
import sympy as sp

from .. import choices as C
from .. import symbols as S
from ..controllers.declare import Names, UserController
from ..controllers.declcheck import EQUILIBRIUM_TOL
from ..controllers.usercode import describe_class, user_call
from ..errors import SmibInputError, check_choice
from . import two_area_model as TM
from .two_area_control import StaticNetworkLaw

__all__ = ["NetworkDesign", "design_symbols", "network_design", "design_law", "UserNetworkLaw"]

SYSTEM = "two-area"
_CODEGEN_FORMAT = 1


@dataclasses.dataclass(frozen=True)
class NetworkDesign:
    """What ``feedback(self, d)`` of a two-area declaration receives (see the module docstring for units)."""

    n: int
    delta: tuple
    omega: tuple
    E: tuple
    B_L: sp.Symbol
    x: tuple
    k: Names
    p: Names
    P_E: tuple
    I_d: tuple
    V_t: tuple
    V_s: sp.Symbol
    model_P_E: tuple
    model_I_d: tuple
    network_G: tuple
    network_B: tuple
    delta_e: tuple
    E_e: tuple
    u_fe: tuple
    V_te: tuple
    V_se: sp.Symbol
    P_m: tuple


class _Symbols:
    """The symbols of a two-area design of ``n`` machines beyond the model's (signals, equilibrium, r_a)."""

    def __init__(self, n: int):
        from .two_area_baseline import terminal_voltage
        y = TM.symbols_for(n)
        r = dict(real=True)
        self.P_E = sp.symbols(f"meas_P_E1:{n + 1}", **r)
        self.I_d = sp.symbols(f"meas_I_d1:{n + 1}", **r)
        self.V_t = sp.symbols(f"meas_V_t1:{n + 1}", real=True, positive=True)
        self.V_s = sp.Symbol("meas_V_s", real=True, positive=True)
        self.signals = self.P_E + self.I_d + self.V_t + (self.V_s,)
        self.delta_e = sp.symbols(f"delta_eq1:{n + 1}", **r)
        self.E_e = sp.symbols(f"E_eq1:{n + 1}", real=True, positive=True)
        self.u_fe = sp.symbols(f"u_f_eq1:{n + 1}", **r)
        self.V_te = sp.symbols(f"V_t_eq1:{n + 1}", real=True, positive=True)
        self.V_se = sp.Symbol("V_s_eq", real=True, positive=True)
        self.r_a = terminal_voltage(n)[1]
        self.equilibrium = tuple(y.P_m) + self.delta_e + self.E_e + self.u_fe + self.V_te + (self.V_se,)

    def signal_values(self, n: int, convention: str) -> tuple:
        """The signals as the network's expressions (plant parameters): ``P_E``, ``I_d``, ``|V_t|``, ``|V_s|``."""
        from .two_area_baseline import terminal_voltage
        net = TM.network_equations(n, convention)
        return tuple(net["P_E"]) + tuple(net["I_d"]) + tuple(terminal_voltage(n, convention)[0]) + (net["V_s_mag"],)


@lru_cache(maxsize=None)
def design_symbols(n: int) -> _Symbols:
    return _Symbols(n)


def _ctrl_parameters(n: int) -> tuple:
    from .two_area_control import controller_parameters
    return controller_parameters(n)


def network_design(ctrl: UserController, n: int, convention: str = C.DEFAULT_CONVENTION) -> NetworkDesign:
    """The :class:`NetworkDesign` of ``ctrl`` on ``n`` machines (the law's parameters as the plant's symbols)."""
    y, z = TM.symbols_for(n), design_symbols(n)
    net = TM.network_equations(n, convention)
    names = [f.name for f in dataclasses.fields(ctrl.gains_type)]
    syms = ctrl.gain_symbols
    gains = {g: tuple(syms[names.index(f"{g}_{i}")] for i in range(1, n + 1)) for g in type(ctrl).gains}
    params = {"M": y.M, "D": y.D, "T0": y.T0, "X_d": y.X_d, "X_dp": y.X_dp, "r_a": z.r_a, "omega_s": S.omega_s,
              "B_C": S.B_C, "B_L0": S.B_L0, "T_r": S.T_r}
    return NetworkDesign(n, y.delta, y.omega, y.E, S.B_L, y.states,
                         Names(f"controller {ctrl.name}: gain d.k", gains),
                         Names(f"controller {ctrl.name}: parameter d.p", params),
                         z.P_E, z.I_d, z.V_t, z.V_s, tuple(net["P_E"]), tuple(net["I_d"]), y.G, y.B,
                         z.delta_e, z.E_e, z.u_fe, z.V_te, z.V_se, tuple(y.P_m))


def _check_entries(ctrl, value, n: int, allowed: set) -> list:
    from sympy.core.function import AppliedUndef
    where = f"controller {ctrl.name}: law"
    count = n + 1 if ctrl.svc_input else n
    shape = (f"{count} expressions [u_f1, ..., u_f{n}" + (", u_r]" if ctrl.svc_input else "]") + " (pu, absolute)"
             + ("" if ctrl.svc_input else "; svc_input = False"))
    items = list(value) if isinstance(value, (list, tuple, sp.MatrixBase)) else None
    if items is None or len(items) != count:
        got = len(items) if items is not None else type(value).__name__
        raise SmibInputError(f"{where}: shape", got, shape)
    out = []
    for i, e in enumerate(items):
        at = f"{where}[{i}]"
        if isinstance(e, str):
            raise SmibInputError(at, e, "a SymPy expression (a string is never parsed)")
        if isinstance(e, bool) or not isinstance(e, (int, float, sp.Expr)):
            raise SmibInputError(at, type(e).__name__, "a SymPy expression or a number")
        e = sp.Integer(e) if isinstance(e, int) else (sp.Float(e) if isinstance(e, float) else e)
        bad = e.atoms(AppliedUndef, sp.Derivative, sp.Integral, sp.Subs)
        if bad:
            raise SmibInputError(at, ", ".join(sorted(map(str, bad)))[:120],
                                 "expressions without undefined functions, derivatives or integrals")
        if e.has(sp.zoo, sp.oo, -sp.oo, sp.nan, sp.I):
            raise SmibInputError(at, str(e)[:120], "a real, finite expression (no I, oo, zoo, nan)")
        stray = e.free_symbols - allowed
        if stray:
            raise SmibInputError(f"{at}: free symbols", ", ".join(sorted(map(str, stray)))[:160],
                                 "only the states d.delta, d.omega, d.E, d.B_L, the parameters d.p.*, the gains d.k.*, "
                                 "the signals d.P_E, d.I_d, d.V_t, d.V_s, the model d.model_*, d.network_*, and the "
                                 "equilibrium d.delta_e, d.E_e, d.u_fe, d.V_te, d.V_se, d.P_m (a Symbol of your own is "
                                 "another symbol)")
        out.append(e)
    if not ctrl.svc_input:
        out.append(sp.Integer(0))  # u_r at its equilibrium
    return out


@lru_cache(maxsize=64)
def _declared(cls, gains, n: int, convention: str) -> sp.ImmutableMatrix:
    ctrl = cls(gains)
    d = network_design(ctrl, n, convention)
    value = user_call(describe_class(cls), "feedback", ctrl.feedback, d)
    y, z = TM.symbols_for(n), design_symbols(n)
    allowed = set(y.states) | set(y.params) | set(z.signals) | set(z.equilibrium) | set(z.r_a) | set(ctrl.gain_symbols)
    return sp.ImmutableMatrix(_check_entries(ctrl, value, n, allowed))


def design_law(ctrl: UserController, n: int, measurement: str = C.DEFAULT_MEASUREMENT,
               convention: str = C.DEFAULT_CONVENTION) -> sp.ImmutableMatrix:
    """The declared law ``[u_f1..n, u_r]`` (pu) with the measurement model applied (module docstring).

    In the states and parameters of :func:`.two_area_model.symbols_for` (the plant's: the actual stage), the
    law's own parameters (:func:`.two_area_control.controller_parameters`), the equilibrium and ``r_a``
    symbols and the gain symbols; the shape and symbols are checked (:class:`SmibInputError`).
    """
    check_choice("measurement", measurement, C.MEASUREMENTS)
    law = _declared(type(ctrl), ctrl.gains, n, convention)
    y, z = TM.symbols_for(n), design_symbols(n)
    signal = dict(zip(z.signals, z.signal_values(n, convention)))
    mm = C.MEASUREMENTS[measurement]
    to_ctrl = dict(zip(y.params, _ctrl_parameters(n)))
    if mm.law_sees_stage:
        return sp.ImmutableMatrix(law.xreplace(signal))
    law = law.xreplace(to_ctrl)
    if mm.x_from == "plant":
        return sp.ImmutableMatrix(law.xreplace(signal))
    return sp.ImmutableMatrix(law.xreplace({k: v.xreplace(to_ctrl) for k, v in signal.items()}))


def _gains_of(cls, gains):
    """``gains`` as ``cls.gains_type``: ``None`` (the declared defaults), an instance, or ``{name: value or n values}``."""
    gt = cls.gains_type
    if gains is None or isinstance(gains, gt):
        return gains
    if not isinstance(gains, dict):
        raise SmibInputError("gains", gains, f"a {gt.__name__} or a dict {{gain: value, or one value per machine}}")
    n = C.SYSTEM_MACHINES[SYSTEM]
    fields = [f.name for f in dataclasses.fields(gt)]
    out = {}
    for name, value in gains.items():
        if name in fields:
            out[name] = value
            continue
        if name not in cls.gains:
            raise SmibInputError("gains", name, "one of " + ", ".join(list(cls.gains) + fields))
        values = value if isinstance(value, (tuple, list)) else (value,) * n
        if len(values) != n:
            raise SmibInputError(f"gains[{name!r}]", f"{len(values)} values", f"one per machine: {n}")
        out.update({f"{name}_{i}": v for i, v in enumerate(values, 1)})
    return gt(**out)


@dataclasses.dataclass(frozen=True)
class UserNetworkLaw(StaticNetworkLaw):
    """A user's two-area law, numeric: the interface of :class:`.two_area_control.DecentralisedLaw16`.

    Parameters
    ----------
    system : TwoAreaSystem
    controller : UserController subclass or instance
        Declared with ``system = "two-area"``.
    gains : Gains, dict, optional
        ``controller.gains_type`` or ``{gain: value or one value per machine}``; default the declared ones
        (or the instance's).
    measurement : {"measured", "nominal", "oracle"}
        :data:`smib_analysis.choices.MEASUREMENTS` (module docstring).
    """

    system: object
    controller: object
    gains: object = None
    measurement: str = C.DEFAULT_MEASUREMENT

    def __post_init__(self):
        from .two_area import TwoAreaSystem, check_svc_input
        cls = self.controller if isinstance(self.controller, type) else type(self.controller)
        if not (isinstance(cls, type) and issubclass(cls, UserController)):
            raise SmibInputError("controller", self.controller, "a UserController declared for system 'two-area'")
        if not isinstance(self.system, TwoAreaSystem):
            raise SmibInputError("system", type(self.system).__name__, "a TwoAreaSystem")
        gains = _gains_of(cls, self.gains)
        if gains is None and not isinstance(self.controller, type):
            gains = self.controller.gains
        ctrl = user_call(describe_class(cls), "declaration", cls, gains)
        ctrl.check_system(SYSTEM)
        check_choice("measurement", self.measurement, C.MEASUREMENTS)
        check_svc_input(self.system, ctrl.name, ctrl.svc_input)
        if self.system.n != C.SYSTEM_MACHINES[SYSTEM]:
            raise SmibInputError("system", f"{self.system.n} machines", f"{C.SYSTEM_MACHINES[SYSTEM]} (the declaration's "
                                 "gains are per machine of the two-area case)")
        object.__setattr__(self, "controller", ctrl)
        object.__setattr__(self, "gains", ctrl.gains)
        self.symbolic_law()  # the shape and the symbols, checked before any number
        res = self.equilibrium_residual()
        if not res <= EQUILIBRIUM_TOL:
            raise SmibInputError(f"controller {ctrl.name}: equilibrium", f"max |u(x_e) - u_e| {res:.3g} pu",
                                 f"a law that holds the plant at x_e: at most {EQUILIBRIUM_TOL:g} (relative; the "
                                 "law is the absolute input: add d.u_fe for u_f)")

    @property
    def name(self) -> str:
        return self.controller.name

    @property
    def label(self) -> str:
        return self.controller.label

    @property
    def provenance(self) -> str:
        return self.controller.provenance

    def symbolic_law(self) -> sp.ImmutableMatrix:
        """``[u_f1..n, u_r]`` (pu), symbolic (:func:`design_law`)."""
        s = self.system
        return design_law(self.controller, s.n, self.measurement, s.convention)

    @cached_property
    def extra_symbols(self) -> tuple:
        """The law's arguments beyond the model's: equilibrium, gains, its own parameters, ``r_a``."""
        n = self.system.n
        z = design_symbols(n)
        return z.equilibrium + tuple(self.controller.gain_symbols) + _ctrl_parameters(n) + z.r_a

    @cached_property
    def law_digest(self) -> str:
        """16 hex digits of sha256 over the declared law's SymPy tree (a changed law is another digest, so code
        generated for the old one is never reused) and the declaration's identity."""
        import hashlib
        s = self.system
        law = _declared(type(self.controller), self.controller.gains, s.n, s.convention)
        text = "\0".join([self.controller.digest, sp.srepr(law)])
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]

    def lane_key(self) -> dict:
        """What identifies the law's generated code (the declared law's digest and the options)."""
        return {"user": type(self.controller).__qualname__, "digest": self.law_digest, "measurement": self.measurement}

    @cached_property
    def kernel(self):
        """Generated module: ``law(x, p, e)`` (``[u_f1..n, u_r]``) and ``law_jac(x, p, e)`` (row-major)."""
        from ..codegen import compiled_module
        s = self.system
        y = s.symbols
        key = {"system": SYSTEM, "law": "user", **self.lane_key(), "lag": s.lag, "convention": s.convention,
               "format": _CODEGEN_FORMAT}

        def build():
            law = self.symbolic_law()
            groups = (y.states, y.params, self.extra_symbols)
            return {"law": (law, groups), "law_jac": (law.jacobian(sp.Matrix(y.states)), groups)}, {}
        return compiled_module(key, build, "math")

    @cached_property
    def params(self) -> np.ndarray:
        """The plant's parameter vector (intact network)."""
        return self.system.parameter_vector()

    @cached_property
    def extra(self) -> np.ndarray:
        """Values of :attr:`extra_symbols`: ``P_m`` (pu), ``delta_e`` (rad), ``E_e``, ``u_fe``, ``V_te``, ``V_se`` (pu),
        the gains, the law's own (nominal) parameters and ``r_a`` (pu)."""
        from .two_area_baseline import terminal_voltage_function
        s, n = self.system, self.system.n
        eq = s.equilibrium
        x = eq["x"]
        vte = terminal_voltage_function(s)(x, self.params)
        return np.concatenate([eq["u"][n:2 * n], x[:n], x[2 * n:3 * n], eq["u"][:n], vte, [s.svc_voltage()],
                               self.controller.gains.values(), self.params, s.case.gen["ra"]])

    def equilibrium_residual(self) -> float:
        """``max |u(x_e) - u_e| / max(1, |u_e|)`` (relative, pu) at the system's equilibrium (NaN: not finite)."""
        s = self.system
        u = self.inputs(s.equilibrium["x"])
        ue = np.asarray(s.equilibrium["u"], float)
        if not np.all(np.isfinite(u)):
            return float("nan")
        return float(np.max(np.abs(u - ue) / np.maximum(1.0, np.abs(ue))))
