"""The named choices a user makes, each registry written once with its descriptions (standard library only).

Every registry key the package accepts from a user -- which printed ``T_r``, what the
controller measures, which integrator, where the tasks run, which paper case, which
actuator limits -- is defined here, once, beside what it means.  The modules that act on a
choice take their keys from here (:data:`smib_analysis.parameters.TR_READINGS`,
:data:`smib_analysis.closedloop.MEASUREMENTS`, :data:`smib_analysis.engines.METHODS`,
:data:`smib_analysis.executor.EXECUTORS`, :data:`smib_analysis.scenarios.CASES`,
:data:`smib_analysis.spec.LIMITS_READINGS` re-export or are keyed by these), and the command
line's choices and help texts are generated from them (:mod:`smib_analysis.commands.options`).
The module imports nothing, so ``smib-analysis --help`` builds its parser without loading
NumPy, SymPy or the plant.

A registry is a ``dict`` from key to a record or a description; its first entry is not
necessarily the default -- each has its ``DEFAULT_*`` beside it.

Two catalogues name what heavy modules define, so that the command line can list them without
importing SymPy: :data:`CONTROLLERS` (the keys of :data:`smib_analysis.controllers.REGISTRY`, which
is built from it) and :data:`PLANT_PARAMETERS` (the fields of
:class:`smib_analysis.parameters.PlantParameters`).  Each heavy module checks its names against its
catalogue with :func:`check_catalogue` when it is imported, so the two cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["TR_READINGS", "DEFAULT_TR_READING", "MeasurementModel", "MEASUREMENTS",
           "DEFAULT_MEASUREMENT", "METHODS", "DEFAULT_METHOD", "SCIPY_METHODS", "COMPILED_METHODS", "EXECUTORS",
           "DEFAULT_EXECUTOR", "IN_PROCESS_EXECUTOR", "CASES", "DEFAULT_CASE", "LIMITS_READINGS", "DEFAULT_LIMITS", "MODEL_OPTIONS",
           "MODEL_DEFAULTS", "DEFAULT_LAG", "DEFAULT_CONVENTION", "DEFAULT_E_DYNAMICS", "described",
           "OPEN_LOOP", "CONTROLLERS", "PLANT_PARAMETERS", "check_catalogue"]

#: The two values of the SVC time constant ``T_r`` (s) printed in Section 4.
#: ``"first"`` is the value printed on the second line of the list (0.2 s),
#: ``"second"`` the value printed on the fourth line (0.02 s).
TR_READINGS: dict[str, float] = {"first": 0.2, "second": 0.02}
#: the default reading (see :data:`smib_analysis.parameters.DEFAULT_TR_READING` for why)
DEFAULT_TR_READING = "second"


@dataclass(frozen=True)
class MeasurementModel:
    """What the controller receives.

    Attributes
    ----------
    name : str
    x_from : {"plant", "controller"}
        Whose network formulas give ``x3``, ``x4``: the actual plant stage, or the
        controller's nominal pre-fault network.
    law_sees_stage : bool
        Whether the law's parameter vector follows the actual stage (``X_th``, ``V_th``)
        and the actual ``P_m``.
    description : str
    """

    name: str
    x_from: str
    law_sees_stage: bool
    description: str


#: the one registry of measurement models (a new combination of the two flags is one entry)
MEASUREMENTS: dict[str, MeasurementModel] = {
    "measured": MeasurementModel("measured", "plant", False,
                                 "actual P_e, P_svc of the actual network stage; nominal law parameters and P_m"),
    "nominal": MeasurementModel("nominal", "controller", False,
                                "x rebuilt from (delta, E, B_L) with the controller's pre-fault network formulas"),
    "oracle": MeasurementModel("oracle", "plant", True,
                               "actual P_e, P_svc, and the law knows the actual stage (X_th, V_th) and P_m"),
}
DEFAULT_MEASUREMENT = "measured"

#: integrator method -> description (the SciPy methods of the event-located engine, then the compiled lane)
METHODS: dict[str, str] = {
    "LSODA": "SciPy LSODA (stiff/non-stiff switching)",
    "DOP853": "SciPy Dormand-Prince 8(5,3)",
    "RK45": "SciPy Dormand-Prince 5(4)",
    "Radau": "SciPy implicit Radau IIA (order 5)",
    "BDF": "SciPy backward differentiation formulas",
    "DOPRI5": "the compiled Dormand-Prince 5(4) lane, about 1 ms a case",
}
DEFAULT_METHOD = "LSODA"
#: the methods of the compiled lane; the others are SciPy's :func:`scipy.integrate.solve_ivp` methods
COMPILED_METHODS = ("DOPRI5",)
SCIPY_METHODS = tuple(m for m in METHODS if m not in COMPILED_METHODS)

#: executor backend -> description (:mod:`smib_analysis.executor`)
EXECUTORS: dict[str, str] = {
    "serial": "in this process",
    "processes": "local processes",
    "dask": "a Dask cluster (the [dask] extra)",
}
DEFAULT_EXECUTOR = "processes"
#: the executor that runs every task in the calling process
IN_PROCESS_EXECUTOR = "serial"

#: paper case -> description (:mod:`smib_analysis.scenarios`)
CASES: dict[str, str] = {
    "1": "temporary fault",
    "2": "P_m +20 %",
}
DEFAULT_CASE = "1"

#: named actuator limits -> description (a :class:`~smib_analysis.saturation.Limits` gives custom bounds)
LIMITS_READINGS: dict[str, str] = {
    "off": "no actuator limits, as in the paper",
    "default": "the documented bounds Limits.default of the plant: u_f in [0, 5 u_f0], B_L in [0, 2 B_C]",
}
DEFAULT_LIMITS = "off"


#: model option -> {value: description} (:mod:`smib_analysis.model` implements each value)
MODEL_OPTIONS: dict[str, dict[str, str]] = {
    "lag": {"corrected": "dB_L/dt = (-(B_L - B_L0) + u_r)/T_r, a stable lag",
            "printed": "the sign printed in (1), dB_L/dt = (B_L - B_L0 + u_r)/T_r (pole at +1/T_r)"},
    "convention": {"printed": "B_sh = B_L - B_C, the reading under which the printed P_E holds",
                   "tcr_magnitudes": "B_sh = B_C - B_L (both magnitudes, TCR inductive)"},
    "e_dynamics": {"paper": "dE/dt of (1), whose d-axis current ignores the SVC",
                   "network": "the d-axis current from the network with the SVC"},
}
#: model option -> its default value (the options the controllers are derived on)
MODEL_DEFAULTS: dict[str, str] = {"lag": "corrected", "convention": "printed", "e_dynamics": "paper"}
DEFAULT_LAG = MODEL_DEFAULTS["lag"]
DEFAULT_CONVENTION = MODEL_DEFAULTS["convention"]
DEFAULT_E_DYNAMICS = MODEL_DEFAULTS["e_dynamics"]

#: the baseline every command accepts beside the controllers: no controller, the constant inputs of x_e
OPEN_LOOP = "open_loop"
#: the built-in controllers, in the order of :data:`smib_analysis.controllers.REGISTRY` (its keys: each
#: class's ``name``, checked when the registry is built)
CONTROLLERS: tuple[str, ...] = ("backstepping_like", "backstepping", "backstepping_consistent",
                                "immersion_invariance", "linearised_backstepping_like", "lqr", "conventional")
#: the plant parameters: the fields of :class:`smib_analysis.parameters.PlantParameters`, in order (checked
#: when the class is defined)
PLANT_PARAMETERS: tuple[str, ...] = ("f", "D", "H", "T_d0", "T_r", "V_inf", "X_d", "X_d_prime", "X_T", "X_L",
                                     "delta_e", "P_m", "B_L0", "B_C")

#: the systems a user controller may be declared for (``UserController.system``) and their machines: the order
#: and names of :data:`smib_analysis.systems.SYSTEMS` (checked there), the two-area case's 4 machines (checked
#: against the case in tests/systems/test_two_area_user.py)
SYSTEM_MACHINES: dict[str, int] = {"smib": 1, "two-area": 4}


def check_catalogue(what: str, names, catalogue) -> None:
    """Raise ``RuntimeError`` unless ``names`` (what a heavy module defines, in order) equal ``catalogue``.

    Called at the import of the module that defines them (a programming error, never a user's).
    """
    names = tuple(names)
    if names != tuple(catalogue):
        raise RuntimeError(f"{what}: {names} differ from their catalogue in smib_analysis.choices: "
                           f"{tuple(catalogue)}")


def described(registry: dict, default=None, text=None) -> str:
    """``"key (what it means), ..."`` of ``registry``, the default marked; for help texts.

    ``text`` maps a record to its description (default: the value itself, or its ``description``).
    """
    def what(v):
        return text(v) if text is not None else getattr(v, "description", v)
    return ", ".join(f"{k} ({what(v)}{'; default' if k == default else ''})" for k, v in registry.items())
