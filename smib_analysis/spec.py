"""The loop spec: every choice that defines one closed loop, as one frozen value.

A :class:`LoopSpec` names a closed loop without building it: the system, the controller
reference and its gains, the ``T_r`` reading, the measurement model, the actuator limits, the
model options and (where a study moves the operating point) the design and plant parameters.
It is frozen, hashable and picklable, so a pipeline job, a study task or a cache key can carry
it to a worker process.  :meth:`LoopSpec.build` is the one place where these choices are
interpreted -- the controller resolved (:func:`smib_analysis.controllers.lookup`), the ``T_r``
reading read (:meth:`PlantParameters.paper`), the limits turned into bounds
(:meth:`Limits.default` of the plant) -- and the one place outside the tests that constructs a
:class:`~smib_analysis.closedloop.ClosedLoop`.

>>> from smib_analysis.spec import LoopSpec
>>> loop = LoopSpec("backstepping_like", tr_reading="first", limits="default").build()
>>> loop.plant_params.T_r, loop.limits is not None
(0.2, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .choices import DEFAULT_LIMITS, LIMITS_READINGS
from .closedloop import DEFAULT_MEASUREMENT, MEASUREMENTS, OPEN_LOOP, ClosedLoop, resolve_controller
from .errors import SmibInputError, check_choice, renamed
from .kernel import ModelOptions
from .parameters import DEFAULT_TR_READING, TR_READINGS, PlantParameters
from .saturation import Limits
from .systems import SYSTEMS as _SYSTEM_INFO

__all__ = ["LoopSpec", "SYSTEMS", "DEFAULT_SYSTEM", "LIMITS_READINGS", "DEFAULT_LIMITS"]

#: system -> description (:data:`smib_analysis.systems.SYSTEMS`, whose first entry, the SMIB, is the default)
SYSTEMS: dict[str, str] = {k: v.description for k, v in _SYSTEM_INFO.items()}
DEFAULT_SYSTEM = next(iter(SYSTEMS))
#: the options of a system's network a spec may carry (``system_options``), per non-default system
SYSTEM_OPTIONS: dict[str, tuple] = {name: ("svc_bus", "case_source", "B_C") for name in SYSTEMS if name != DEFAULT_SYSTEM}


def _limits_value(limits):
    """``"off"``, ``"default"`` or a :class:`Limits` from the accepted spellings (``None``/``False``/``True``/dict)."""
    if limits is None or limits is False:
        return "off"
    if limits is True:
        return "default"
    if isinstance(limits, dict):
        return Limits(**limits)
    if isinstance(limits, Limits) or (isinstance(limits, str) and limits in LIMITS_READINGS):
        return limits
    raise SmibInputError("limits", limits, "None, False, True or a Limits (or " + ", ".join(map(repr, LIMITS_READINGS))
                         + " or a table of its fields)")


def _old_names(cls):
    """Class decorator: ``LoopSpec(..., plant=P)``, the deprecated name of ``plant_params`` (a DeprecationWarning,
    the same value), is accepted by the dataclass's ``__init__``."""
    import functools
    init = cls.__init__

    @functools.wraps(init)
    def __init__(self, *args, plant=None, **kwargs):
        if plant is not None:
            kwargs["plant_params"] = renamed("plant", "plant_params", plant, kwargs.get("plant_params"),
                                             where="LoopSpec")
        init(self, *args, **kwargs)
    cls.__init__ = __init__
    return cls


@_old_names
@dataclass(frozen=True)
class LoopSpec:
    """Everything that defines one closed loop (see the module docstring); :meth:`build` makes it.

    Parameters
    ----------
    controller : str, Controller or None
        A registry name, ``"open_loop"`` / ``None`` (constant inputs), a user controller's name,
        spec (``path/file.py:Class``, ``module:Class``) or plug-in name, or a Controller instance.
    gains : Gains, optional
        The gains when ``controller`` is a name (default: the controller's paper gains).
    tr_reading : str
        Which printed ``T_r`` (:data:`~smib_analysis.parameters.TR_READINGS`); used when ``params``
        is not given.
    measurement : str
        The measurement model (:data:`~smib_analysis.closedloop.MEASUREMENTS`).
    limits : str or Limits
        ``"off"``, ``"default"`` (:meth:`Limits.default` of the plant) or custom bounds (pu);
        ``None``/``False``/``True`` and a table of :class:`Limits` fields are accepted and normalised.
    options : ModelOptions
        ``lag``, ``convention``, ``e_dynamics`` of :mod:`smib_analysis.model`.
    params : PlantParameters, optional
        The controller's design parameters; default ``PlantParameters.paper(tr_reading)``.
    plant_params : PlantParameters, optional
        The simulated plant; default the design parameters.  (``plant``, its old name, is deprecated:
        a :class:`DeprecationWarning`, the same value; so is the attribute ``spec.plant``.)
    u0 : (float, float), optional
        Open loop only: the constant ``(u_f, u_r)`` (pu); default the design's equilibrium inputs.
    system : str
        :data:`SYSTEMS`: ``"smib"`` (the default) or ``"two-area"`` (Kundur's network; :meth:`build` makes a
        :class:`~smib_analysis.systems.two_area_loop.TwoAreaLoop`: ``controller`` one of its
        :data:`~smib_analysis.systems.two_area_loop.CONTROLLERS` or ``None`` for the open loop, ``gains``
        a ``BacksteppingLikeGains`` or one per machine, ``tr_reading`` the SVC's ``T_r``; the default
        measurement, no limits, default model options, no ``params``/``plant``/``u0``).
    system_options : tuple or dict
        The network of a non-default system, :data:`SYSTEM_OPTIONS` (``svc_bus``, ``case_source``,
        ``B_C`` of :class:`~smib_analysis.systems.two_area.TwoAreaSystem`); normalised to sorted pairs.
    """

    controller: object = None
    gains: object = None
    tr_reading: str = DEFAULT_TR_READING
    measurement: str = DEFAULT_MEASUREMENT
    limits: object = DEFAULT_LIMITS
    options: ModelOptions = field(default_factory=ModelOptions)
    params: PlantParameters | None = None
    plant_params: PlantParameters | None = None
    u0: tuple | None = None
    system: str = DEFAULT_SYSTEM
    system_options: tuple = ()

    def __post_init__(self):
        check_choice("system", self.system, SYSTEMS)
        opts = self.system_options
        opts = tuple(sorted((dict(opts) if not isinstance(opts, dict) else opts).items()))
        allowed = SYSTEM_OPTIONS.get(self.system, ())
        for key, _ in opts:
            if key not in allowed:
                raise SmibInputError("system_options", key, (f"one of {', '.join(allowed)} for system {self.system!r}"
                                                             if allowed else f"none for system {self.system!r}"))
        object.__setattr__(self, "system_options", opts)
        check_choice("tr_reading", self.tr_reading, TR_READINGS)
        check_choice("measurement", self.measurement, MEASUREMENTS)
        for name in ("params", "plant_params"):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), PlantParameters):
                raise SmibInputError(name, getattr(self, name), "a PlantParameters")
        if not isinstance(self.options, ModelOptions):
            raise SmibInputError("options", self.options, "a ModelOptions")
        object.__setattr__(self, "limits", _limits_value(self.limits))
        if self.controller == OPEN_LOOP:
            object.__setattr__(self, "controller", None)
        if self.u0 is not None:
            object.__setattr__(self, "u0", tuple(self.u0))

    # ------------------------------------------------------------------ the choices, read
    def design_parameters(self) -> PlantParameters:
        """The controller's design parameters: ``params``, else the paper's at ``tr_reading``."""
        return PlantParameters.paper(self.tr_reading) if self.params is None else self.params

    def plant_parameters(self) -> PlantParameters:
        """The simulated plant: ``plant_params``, else the design parameters."""
        return self.design_parameters() if self.plant_params is None else self.plant_params

    @property
    def plant(self) -> PlantParameters | None:
        """Deprecated name of :attr:`plant_params` (a :class:`DeprecationWarning`)."""
        import warnings
        warnings.warn("LoopSpec.plant is deprecated, use LoopSpec.plant_params (the same value)", DeprecationWarning,
                      stacklevel=2)
        return self.plant_params

    def limits_for(self, plant: PlantParameters):
        """The :class:`Limits` of ``plant`` under this spec, or ``None`` for ``"off"``."""
        if self.limits == "off":
            return None
        return Limits.default(plant) if self.limits == "default" else self.limits

    @property
    def name(self) -> str:
        """The controller's name (a registry or user name), or ``"open_loop"``."""
        if self.controller is None:
            return OPEN_LOOP
        return self.controller if isinstance(self.controller, str) else self.controller.name

    def resolved_controller(self):
        """The controller instance of this spec (``None`` for the open loop): :func:`controllers.lookup
        <smib_analysis.controllers.lookup>` of the reference, with the gains, designed at the design
        parameters when the design is numeric."""
        return resolve_controller(self.controller, self.gains, self.design_parameters())

    # ------------------------------------------------------------------ the one construction
    def build(self) -> ClosedLoop:
        """The :class:`~smib_analysis.closedloop.ClosedLoop` of this spec (compiled code shared per law).

        A numerically designed controller named here (LQR, ...) is designed at the design
        parameters.  Raises :class:`~smib_analysis.errors.SmibInputError` for a bad choice
        (unknown controller, gains for the open loop, limits not containing the equilibrium, ...).
        """
        if self.system != DEFAULT_SYSTEM:
            return self._build_network_loop()
        design = self.design_parameters()
        plant = design if self.plant_params is None else self.plant_params
        controller = resolve_controller(self.controller, self.gains, design)
        o = self.options
        return ClosedLoop(controller, self.measurement, design, plant, self.limits_for(plant), lag=o.lag,
                          convention=o.convention, e_dynamics=o.e_dynamics, u0=self.u0)

    def _build_network_loop(self):
        """The :class:`~smib_analysis.systems.two_area_loop.TwoAreaLoop` of a two-area spec (see ``system``)."""
        from .choices import DEFAULT_MEASUREMENT as _MEAS
        from .controllers.backstepping_like import BacksteppingLikeGains
        from .systems.two_area import TwoAreaSystem
        from .systems.two_area_loop import CONTROLLERS, TwoAreaLoop
        name = "open-loop" if self.controller is None else self.controller
        user = None if isinstance(name, str) and name in CONTROLLERS else self._network_user_controller(CONTROLLERS)
        for field_name, ok in (("measurement", self.measurement == _MEAS), ("limits", self.limits == "off"),
                               ("options", self.options == ModelOptions()), ("params", self.params is None),
                               ("plant_params", self.plant_params is None), ("u0", self.u0 is None)):
            if not ok:
                raise SmibInputError(field_name, getattr(self, field_name),
                                     f"the default with system {self.system!r} (an SMIB choice)")
        system = TwoAreaSystem(T_r=TR_READINGS[self.tr_reading], **dict(self.system_options))
        law = None
        if user is not None:  # checked now, before any run: the system, the SVC, the gains, the law, x_e
            from .systems.two_area_user import UserNetworkLaw
            law = UserNetworkLaw(system, user, self.gains)
            return TwoAreaLoop(system, law, law.name)
        if CONTROLLERS[name] is not None:
            from .systems.two_area_control import DecentralisedLaw16
            gains = self.gains
            if gains is not None and not isinstance(gains, (BacksteppingLikeGains, tuple, list)):
                raise SmibInputError("gains", gains, "a BacksteppingLikeGains or one per machine")
            law = DecentralisedLaw16(system, gains=gains, **CONTROLLERS[name])
        elif self.gains is not None:
            raise SmibInputError("gains", self.gains, "none for the open loop")
        return TwoAreaLoop(system, law, name)

    def _network_user_controller(self, builtin):
        """The user controller (class or instance) this spec names for a network system, or SmibInputError."""
        from .controllers import REGISTRY, lookup
        from .controllers.declare import UserController
        ref = self.controller
        allowed = f"with system {self.system!r} one of " + ", ".join(builtin) + (
            " or a user controller declared with system = " + repr(self.system) + " (path/file.py:Class)")
        if isinstance(ref, str) and (ref in REGISTRY or ref == OPEN_LOOP):
            raise SmibInputError("controller", ref, allowed + f"; {ref!r} is an SMIB law")
        cls = lookup(ref) if isinstance(ref, (str, UserController)) else None
        if cls is None or not issubclass(cls, UserController):
            raise SmibInputError("controller", ref, allowed)
        if cls.system != self.system:
            raise SmibInputError("controller", getattr(cls, "name", ref), f"{allowed}; it is declared for system "
                                 f"{cls.system!r} (class attribute system)")
        return ref if isinstance(ref, UserController) else cls
