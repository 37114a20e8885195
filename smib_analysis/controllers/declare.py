"""Declare your own controller: one class with a symbolic law, checked before anything runs.

A user's controller is a subclass of :class:`UserController` that sets a few class
attributes and writes its law with SymPy (see ``docs/user_controllers.md`` for a worked
example, and ``smib-analysis new-controller NAME`` for a template that runs as is)::

    class MyLaw(UserController):
        name = "my_law"                         # identifier, not a registry name
        label = "My law"                        # legend and table label
        provenance = "where the law comes from"
        states = "paper"                        # or "physical"
        gains = {"k1": 2.0, "k2": 5.0}          # default values (positive), 1/s unless stated

        def feedback(self, d):                  # d: the Design (states, gains, parameters, f, g, ...)
            x1, x2, x3, x4 = d.x
            return [d.v_e[0] - d.k.k1 * x2, d.v_e[1] - d.k.k2 * x4]

        def lyapunov_candidate(self, d):        # optional: V(x), None for none
            ...

The law is the **absolute** input, never a deviation from the equilibrium input:

``states = "paper"``
    ``[u_f/T'_0, u_r/T_r]`` (pu/s) as expressions of the paper states ``x1 .. x4``
    (rad, rad/s, pu, pu), like every law of the registry;
``states = "physical"``
    ``[u_f, u_r]`` (pu) as expressions of ``delta`` (rad), ``omega`` (rad/s), ``E``, ``B_L``
    (pu); the package divides by ``T'_0``, ``T_r`` and writes the states in ``x`` with the
    inverse of the change of variables (2) (:func:`smib_analysis.model.inverse_map`, of the
    model's SVC convention).

A Lyapunov candidate (optional) and a claimed rate ``dV/dt`` (optional, :meth:`UserController.rate_claim`)
are written in the same states.

What is checked when the controller is made (every failure one
:class:`~smib_analysis.errors.SmibInputError` naming the controller and what is wrong):

* the class attributes (name, label, provenance, states, gains);
* the law's shape (two components) and its free symbols: only the declared states, the
  plant parameters (:data:`smib_analysis.symbols.PARAMETER_SYMBOLS` and the aggregates) and
  the declared gains, no undefined function, nothing complex or infinite;
* the equilibrium: ``f(x_e) + g(x_e) u(x_e) = 0`` (rows 3, 4 of (3); rows 1, 2 hold for any
  law), exactly for every parameter value when SymPy decides it, otherwise numerically at the
  paper's parameters under both ``T_r`` readings, relative residual at most
  :data:`smib_analysis.controllers.declcheck.EQUILIBRIUM_TOL`;
* the candidate ``V`` (if any): positive definite near ``x_e`` in the sense of
  :func:`smib_analysis.controllers.declcheck.definiteness` (``V(x_e) = 0``, ``grad V(x_e) = 0`` and a
  positive definite Hessian at ``x_e``).

A law of the two-area system instead sets ``system = "two-area"`` (the default ``"smib"`` leaves every
declaration above unchanged): gains per machine with their ``gain_units``, ``svc_input``, and a law of the
network's states and signals, checked when it is made for the system
(:mod:`smib_analysis.controllers.declare_network`, :mod:`smib_analysis.systems.two_area_user`); it is
refused, one line, wherever an SMIB law is expected (:meth:`UserController.check_system`), and an SMIB law
is refused on the two-area system.

The repr names the class, the gains and a digest of the declaration (the law, the candidate
and the claimed rate as SymPy trees): it is deterministic across processes, and a changed
law in the same file gives another repr, so compiled code cached under the old one is never
reused (:func:`smib_analysis.kernel.controller_key`).
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
import hashlib
import math
import re
import sys

from ..choices import DEFAULT_CONVENTION, DEFAULT_LAG, SYSTEM_MACHINES as _SYSTEMS
from .. import model
from .. import symbols as S
from ..errors import SmibInputError
from ..optional import LazyMapping, LazyModule
from .base import Controller, Gains, design_model
from .declcheck import check_equilibrium, check_expressions, definiteness
from . import declare_network as _net

__all__ = ["UserController", "Design", "Names", "STATE_SETS", "NAME_RE", "X_E", "paper_equilibrium_values",
           "check_style", "STYLE_KEYS", "register_loaded", "loaded_spec"]

sp = LazyModule("sympy")

#: the state sets a law may be written in: name -> the four state symbols
STATE_SETS = LazyMapping(("paper", "physical"), lambda: (S.X, S.PHYS))
#: what a user controller's name may be (it names files of the report: lower case, digits, underscores)
NAME_RE = re.compile(r"[a-z][a-z0-9_]{0,39}\Z")
#: the keys a declared ``style`` may set (matplotlib line properties)
STYLE_KEYS = ("linestyle", "color", "linewidth")
_HEX = re.compile(r"#[0-9a-fA-F]{6}\Z")


def _x_e() -> dict:
    """The equilibrium in the paper states: x1 = x2 = x4 = 0, x3 = P_m (a new dict)."""
    return {S.x1: sp.Integer(0), S.x2: sp.Integer(0), S.x3: S.P_m, S.x4: sp.Integer(0)}


def __getattr__(name):
    """``X_E``: the equilibrium in the paper states, ``{x1: 0, x2: 0, x3: P_m, x4: 0}`` (made on use)."""
    if name == "X_E":
        return _x_e()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@lru_cache(maxsize=None)
def _reserved() -> frozenset:
    """The names a declaration may not use: every symbol of the package's model."""
    names = {str(s) for s in (*S.X, *S.PHYS, *S.PARAM_ORDER, *S.DEFINITIONS, S.M, S.omega_s, S.t, S.u_f, S.u_r,
                              S.v1, S.v2)}
    return frozenset(names | set(S.PARAMETER_SYMBOLS) | {"F3", "F4", "G31", "G41", "G42"})

_CHECKED: dict = {}
_LOADED: dict = {}
#: ``{(class, gains): {"laws": {...}, "designs": {...}, "ids": {...}}}``: what a declaration derives, shared by
#: every instance of one class with one gain set (a law is a function of its class and gains only), so that
#: the many loops a report builds derive it once per process instead of once per instance
_SHARED: dict = {}


class Names:
    """Read-only symbols by name (``d.k.c1``, ``d.p.M``); an unknown name is a clear error."""

    def __init__(self, what: str, table: dict):
        object.__setattr__(self, "_what", what)
        object.__setattr__(self, "_table", dict(table))

    def __getattr__(self, name):
        table = object.__getattribute__(self, "_table")
        if name in table:
            return table[name]
        if name.startswith("__"):
            raise AttributeError(name)
        raise SmibInputError(object.__getattribute__(self, "_what"), name,
                             "one of " + ", ".join(sorted(table)) if table else "none (nothing is declared)")

    def __setattr__(self, name, value):
        raise AttributeError(f"{self._what} are read-only")

    def __iter__(self):
        return iter(self._table.values())

    def __repr__(self):
        return f"Names({self._what}: {', '.join(self._table)})"


@dataclasses.dataclass(frozen=True)
class Design:
    """What :meth:`UserController.feedback` receives: the symbols and the model pieces of one design.

    Attributes
    ----------
    states : str
        ``"paper"`` or ``"physical"``.
    x : tuple of Symbol
        The four states the law is written in: ``(x1, x2, x3, x4)`` (rad, rad/s, pu, pu) or
        ``(delta, omega, E, B_L)`` (rad, rad/s, pu, pu).
    k : Names
        The declared gains, as positive symbols (``d.k.c1``).
    p : Names
        The plant parameters by :class:`~smib_analysis.parameters.PlantParameters` field name
        (``d.p.M`` (s^2/rad), ``d.p.D``, ``d.p.P_m``, ``d.p.T_d0``, ``d.p.T_r``, ``d.p.V_inf``, ...,
        ``d.p.omega_s``), the values the controller is evaluated with.
    f, g : sympy.ImmutableMatrix
        ``f(x)`` (4x1) and ``g(x)`` (4x2) of (3) in the **paper** states, for the model the law is
        designed on (``dx/dt = f + g [u_f/T'_0, u_r/T_r]``).
    x_e : dict
        The equilibrium of the states ``x`` (symbol -> expression in the parameters).
    v_e : sympy.ImmutableMatrix
        ``[u_f0/T'_0, u_r0/T_r]`` (pu/s) holding ``x_e`` (solved from rows 3, 4 of (3)).
    u_e : sympy.ImmutableMatrix
        ``[u_f0, u_r0]`` (pu).
    V_t, P_E : sympy expressions
        SVC-bus voltage (pu) and electrical power (pu) as functions of the states ``x``.
    """

    states: str
    x: tuple
    k: Names
    p: Names
    f: sp.ImmutableMatrix
    g: sp.ImmutableMatrix
    x_e: dict
    v_e: sp.ImmutableMatrix
    u_e: sp.ImmutableMatrix
    V_t: sp.Expr
    P_E: sp.Expr


def forget_class(cls) -> None:
    """Drop what the instances of ``cls`` derived (:data:`_SHARED`): :func:`.plugins.unregister_controller`."""
    for key in [k for k in _SHARED if k[0] is cls]:
        del _SHARED[key]


def paper_equilibrium_values(convention: str = DEFAULT_CONVENTION) -> dict:
    """``{delta, omega, E, B_L: value at x_e}`` in the parameters (the inverse of (2) at ``x_e``)."""
    inv = model.inverse_map(convention)
    return {s: sp.cancel(inv[s].xreplace(_x_e())) for s in S.PHYS}


def _check_gain_name(where, name) -> None:
    if not isinstance(name, str) or not name.isidentifier() or name.startswith("_") or name.startswith("ctrl_"):
        raise SmibInputError(where, name, "gain names that are Python identifiers (not starting with _ or ctrl_)")
    if name in _reserved():
        raise SmibInputError(where, name, "a name that is not a state, input or parameter symbol")


def _gains_type(cls) -> type:
    """The frozen :class:`Gains` dataclass of ``cls.gains`` ({name: default value}; per machine on a network)."""
    if getattr(cls, "system", _net.DEFAULT_SYSTEM) != _net.DEFAULT_SYSTEM and cls.system in _SYSTEMS:
        return _net.network_gains_type(cls, Gains, _check_gain_name)
    table = getattr(cls, "gains", {}) or {}
    where = f"controller class {cls.__qualname__}: gains"
    if not isinstance(table, dict):
        raise SmibInputError(where, table, "a dict {name: positive default value}, e.g. {'k1': 2.0}")
    fields = []
    for name, value in table.items():
        _check_gain_name(where, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise SmibInputError(f"{where}[{name!r}]", value, "a positive finite number")
        fields.append((name, float, dataclasses.field(default=float(value))))
    gt = dataclasses.make_dataclass(f"{cls.__name__}Gains", fields, bases=(Gains,), frozen=True)
    gt.__module__, gt.__qualname__ = cls.__module__, f"{cls.__name__}Gains"
    gt.__doc__ = f"Gains of {cls.__qualname__} (positive; defaults " + (
        ", ".join(f"{n} = {v:g}" for n, v in table.items()) or "none") + ")."
    return gt


def _rebuild(cls, values):
    """Unpickle a user controller of an importable class from its gain values."""
    return cls(cls.gains_type(*values))


class UserController(Controller):
    """Base class of a user's controller (see the module docstring and ``docs/user_controllers.md``).

    Parameters
    ----------
    gains : Gains, optional
        An instance of :attr:`gains_type` (``MyLaw.gains_type(k1=3.0)``); default the declared values.

    Raises
    ------
    SmibInputError
        When the declaration is not valid (the message names the controller and what is wrong).
    """

    #: ``"paper"`` (``x1 .. x4``, law ``[u_f/T'_0, u_r/T_r]`` in pu/s) or ``"physical"``
    #: (``delta, omega, E, B_L``, law ``[u_f, u_r]`` in pu)
    states: str = "paper"
    #: ``{gain name: default value}`` (positive); becomes :attr:`gains_type`
    gains: dict = {}
    #: optional line style for the figures (matplotlib properties: linestyle, color, linewidth)
    style: dict | None = None
    #: the system the law is declared for: ``"smib"`` (default) or ``"two-area"`` (:mod:`.declare_network`)
    system: str = _net.DEFAULT_SYSTEM
    #: ``{gain name: unit}`` (required on a network system, e.g. ``{"K_A": "pu/pu"}``)
    gain_units: dict | None = None
    #: network systems: the law sets the SVC's ``u_r`` too (``[u_f1..n, u_r]``), or not (``[u_f1..n]``)
    svc_input: bool = True

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if "gains" in cls.__dict__ or "system" in cls.__dict__ or not hasattr(cls, "gains_type") or cls.gains_type is Gains:
            cls.gains_type = _gains_type(cls)

    def __init__(self, gains: Gains | None = None):
        if type(self) is UserController:
            raise SmibInputError("controller", "UserController", "a subclass that declares a law")
        _check_class(type(self))
        super().__init__(gains)
        shared = _SHARED.setdefault((type(self), self.gains), {"laws": {}, "designs": {}, "ids": {}})
        self._laws: dict = shared["laws"]
        self._designs: dict = shared["designs"]
        self._ids: dict = shared["ids"]
        key = (type(self).__module__, type(self).__qualname__, self.gains)
        if key not in _CHECKED and self.system == _net.DEFAULT_SYSTEM:  # a network law: checked on its system
            self.validate()
            _CHECKED[key] = True

    # ------------------------------------------------------------------ what the user writes
    def feedback(self, d: Design):
        """The law in the declared states: ``[u_f/T'_0, u_r/T_r]`` (pu/s, paper) or ``[u_f, u_r]`` (pu, physical)."""
        raise SmibInputError(f"controller {self.name}: feedback", None, "a method feedback(self, d) returning "
                                                                         "two SymPy expressions")

    def lyapunov_candidate(self, d: Design):
        """``V`` in the declared states, or ``None`` (no candidate; the default)."""
        return None

    def rate_claim(self, d: Design):
        """The ``dV/dt`` the design claims along the closed loop, in the declared states, or ``None``."""
        return None

    # ------------------------------------------------------------------ the Controller protocol
    def design(self, f=None, g=None, convention: str = DEFAULT_CONVENTION) -> Design:
        """The :class:`Design` on ``f, g`` (default: the derived, corrected model) for an SVC ``convention``."""
        if f is None or g is None:
            f, g = design_model("corrected", convention)
        f, g = sp.ImmutableMatrix(f), sp.ImmutableMatrix(g)
        memo = (f, g, convention)
        if memo not in self._designs:
            self._designs[memo] = self._design_on(f, g, convention)
        return self._designs[memo]

    def _design_on(self, f, g, convention: str) -> Design:
        phys = self.states == "physical"
        ve1 = (-f[2] / g[2, 0]).xreplace(_x_e())
        ve2 = ((-f[3] - g[3, 0] * ve1) / g[3, 1]).xreplace(_x_e())
        v_e = sp.ImmutableMatrix([sp.cancel(ve1), sp.cancel(ve2)])
        if phys:
            x_e = paper_equilibrium_values(convention)
            vt, pe = model.svc_bus_voltage(convention), model.electrical_power(convention)
        else:
            from .linear import terminal_voltage_x
            x_e, vt, pe = dict(_x_e()), terminal_voltage_x(), S.x3 + S.x4
        params = dict(S.PARAMETER_SYMBOLS)
        return Design(self.states, STATE_SETS[self.states],
                      Names(f"controller {self.name}: gain d.k", zip(self._gain_names(), self.gain_symbols)),
                      Names(f"controller {self.name}: plant parameter d.p", params), f, g, x_e, v_e,
                      sp.ImmutableMatrix([S.T0 * v_e[0], S.T_r * v_e[1]]), vt, pe)

    @property
    def state_symbols(self) -> tuple:
        """The four symbols of the declared states (:data:`STATE_SETS`)."""
        return STATE_SETS[self.states]

    def _gain_names(self):
        return [fl.name for fl in dataclasses.fields(self.gains_type)]

    def _to_x(self, expr, convention):
        """``expr`` of the declared states written in the paper states ``x``."""
        if self.states == "paper":
            return expr
        return expr.xreplace(model.inverse_map(convention))

    def _law_on(self, f, g, convention) -> sp.ImmutableMatrix:
        from .usercode import describe_class, user_call
        d = self.design(f, g, convention)
        raw = check_expressions(self, "law", user_call(describe_class(type(self)), "feedback", self.feedback, d), 2)
        law = [self._to_x(e, convention) for e in raw]
        if self.states == "physical":
            law = [law[0] / S.T0, law[1] / S.T_r]
        return sp.ImmutableMatrix(law)

    def law(self, lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION) -> sp.ImmutableMatrix:
        """The law ``[u_f/T'_0, u_r/T_r]`` (pu/s) in ``x`` on the derived model (cached per options)."""
        self.check_system(_net.DEFAULT_SYSTEM)
        key = (lag, convention)
        if key not in self._laws:
            f, g = design_model(lag, convention)
            self._laws[key] = self._law_on(f, g, convention)
        return self._laws[key]

    def law_from(self, f, g) -> sp.ImmutableMatrix:
        """The law on given model functions ``f, g`` (a physical-state law uses the printed SVC convention)."""
        self.check_system(_net.DEFAULT_SYSTEM)
        return self._law_on(f, g, "printed")

    def check_system(self, system: str) -> None:
        """Refuse (one :class:`SmibInputError` line) to use the law on another system than it is declared for."""
        if self.system != system:
            raise SmibInputError(f"controller {self.name}", f"declared for system {self.system!r}",
                                 f"a controller declared for system {system!r} (class attribute system = "
                                 f"{system!r}); run it with --system {self.system}")

    def _scalar(self, what, fn):
        from .usercode import describe_class, user_call
        value = user_call(describe_class(type(self)), fn.__name__, fn, self.design())
        if value is None:
            return None
        return self._to_x(check_expressions(self, what, value, 1)[0], "printed")

    def lyapunov(self):
        """The candidate ``V(x)`` in the paper states, or ``None`` when none is declared."""
        if self.system != _net.DEFAULT_SYSTEM:
            return None
        return self._scalar("Lyapunov candidate", self.lyapunov_candidate)

    def lyapunov_rate_claim(self):
        """The claimed ``dV/dt`` in the paper states, or ``None``."""
        if self.system != _net.DEFAULT_SYSTEM:
            return None
        return self._scalar("claimed rate", self.rate_claim)

    def lyapunov_rate(self, lag: str = DEFAULT_LAG, convention: str = DEFAULT_CONVENTION):
        """``dV/dt`` along the closed loop on the derived model (``None`` without a candidate)."""
        return None if self.lyapunov() is None else super().lyapunov_rate(lag, convention)

    # ------------------------------------------------------------------ checks and identity
    def validate(self) -> None:
        """Check the declaration (module docstring); raises :class:`SmibInputError` naming what is wrong.

        A network law (``system = "two-area"``) is checked when it is made for its system
        (:class:`smib_analysis.systems.two_area_user.UserNetworkLaw`); here only its class attributes are."""
        if self.system != _net.DEFAULT_SYSTEM:
            return
        law = self.law()
        check_equilibrium(self, law)
        V = self.lyapunov()
        self.lyapunov_rate_claim()
        if V is not None:
            res = definiteness(V, self.gains.substitution(), sign=+1)
            if res.holds is not True:
                raise SmibInputError(f"controller {self.name}: Lyapunov candidate", str(V)[:120],
                                     f"a V positive definite near x_e ({res.note})")

    @property
    def digest(self) -> str:
        """16 hex digits of sha256 over the declaration's SymPy trees (law, candidate, claimed rate, states, gains)."""
        if "digest" not in self._ids and self.system != _net.DEFAULT_SYSTEM:  # the law is made on the network
            src = getattr(sys.modules.get(type(self).__module__), "__smib_source_sha256__", type(self).__qualname__)
            parts = [self.system, ",".join(self._gain_names()), str(self.svc_input), src]
            self._ids["digest"] = hashlib.sha256("\0".join(parts).encode("utf-8")).hexdigest()[:16]
        if "digest" not in self._ids:
            parts = [self.states, ",".join(self._gain_names()), sp.srepr(self.law()),
                     sp.srepr(self.lyapunov()), sp.srepr(self.lyapunov_rate_claim())]
            self._ids["digest"] = hashlib.sha256("\0".join(parts).encode("utf-8")).hexdigest()[:16]
        return self._ids["digest"]

    def law_identity(self) -> str:
        """What names the generated code of this law (:func:`smib_analysis.kernel.controller_key`): 16 hex
        digits of sha256 over what that code is made of -- the states, the gain names, the law (at the default
        model options) and its declared divisors as SymPy trees, the gains as symbols.  A law that folds a
        gain's value into its expressions has another identity per value; one that keeps its gains symbolic
        shares its code across gain values (the values are the code's arguments), even when its Lyapunov
        candidate, which the code does not contain, is built from the values.  A law of another system: the
        declaration's :attr:`digest`."""
        if self.system != _net.DEFAULT_SYSTEM:
            return f"declaration=sha256:{self.digest}"
        if "law" not in self._ids:
            parts = [self.states, ",".join(self._gain_names()), sp.srepr(self.law()),
                     sp.srepr(tuple(self.singular_denominators()))]
            self._ids["law"] = hashlib.sha256("\0".join(parts).encode("utf-8")).hexdigest()[:16]
        return f"law=sha256:{self._ids['law']}"

    def __repr__(self):
        return f"{type(self).__qualname__}(gains={self.gains!r}, declaration=sha256:{self.digest})"

    def __reduce__(self):
        loaded = _LOADED.get(type(self))
        if loaded is None:  # a class of an importable module or a script: pickled by reference
            return (_rebuild, (type(self), self.gains.values()))
        spec, rebuild = loaded  # loaded from a spec: re-imported from it in the receiving process
        return (rebuild, (spec, self.gains.values()))


def register_loaded(cls, spec: str, rebuild) -> None:
    """Record that ``cls`` was loaded from ``spec`` (by :mod:`.plugins`): it pickles as ``rebuild(spec, gains)``."""
    _LOADED[cls] = (spec, rebuild)


def loaded_spec(cls) -> str | None:
    """The spec ``cls`` was loaded from, or ``None``."""
    loaded = _LOADED.get(cls)
    return None if loaded is None else loaded[0]


def _check_class(cls) -> None:
    """The class attributes: name, label, provenance, states (raises :class:`SmibInputError`)."""
    from . import REGISTRY
    where = f"controller class {cls.__qualname__}"
    name = getattr(cls, "name", "")
    if not isinstance(name, str) or not NAME_RE.match(name):
        raise SmibInputError(f"{where}: name", name, "a name of lower-case letters, digits and _ (starting with a "
                                                     "letter, at most 40 characters)")
    if name in REGISTRY or name == "open_loop":
        raise SmibInputError(f"{where}: name", name, "a name that is not a registry controller or 'open_loop'")
    for attr, limit in (("label", 80), ("provenance", 400)):
        value = getattr(cls, attr, "")
        if not isinstance(value, str) or not value.strip() or len(value) > limit or "\n" in value:
            raise SmibInputError(f"{where}: {attr}", value, f"a non-empty one-line text of at most {limit} characters")
    if cls.states not in STATE_SETS:
        raise SmibInputError(f"{where}: states", cls.states, "'paper' (x1..x4) or 'physical' (delta, omega, E, B_L)")
    if cls.style is not None:
        check_style(f"{where}: style", cls.style)
    if not isinstance(cls.system, str) or cls.system not in _SYSTEMS:
        raise SmibInputError(f"{where}: system", cls.system, "one of " + ", ".join(map(repr, _SYSTEMS)))
    if cls.system != _net.DEFAULT_SYSTEM:
        _net.check_network_class(cls, UserController)
    else:
        _net.check_gain_units(cls, required=False)


def check_style(field: str, value) -> dict:
    """A declared line style: a dict of :data:`STYLE_KEYS` (``color`` "#rrggbb", ``linewidth`` in (0, 10] pt)."""
    if not isinstance(value, dict) or not value or any(k not in STYLE_KEYS for k in value):
        raise SmibInputError(field, value, "a dict with keys among " + ", ".join(STYLE_KEYS))
    if "color" in value and not (isinstance(value["color"], str) and _HEX.match(value["color"])):
        raise SmibInputError(f"{field}: color", value["color"], "a colour '#rrggbb' such as '#e67e22'")
    lw = value.get("linewidth", 1.0)
    if isinstance(lw, bool) or not isinstance(lw, (int, float)) or not 0 < lw <= 10:
        raise SmibInputError(f"{field}: linewidth", lw, "a number in (0, 10] (points)")
    ls = value.get("linestyle", "-")
    dash = (isinstance(ls, tuple) and len(ls) == 2 and isinstance(ls[1], tuple) and len(ls[1]) % 2 == 0
            and ls[1] and all(isinstance(v, (int, float)) and v > 0 for v in ls[1]))
    if not (ls in ("-", "--", "-.", ":") or dash):
        raise SmibInputError(f"{field}: linestyle", ls, "'-', '--', '-.', ':' or a dash tuple (offset, (on, off, ...))")
    return dict(value)
