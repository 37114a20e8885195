"""The one definition of a closed loop: plant (1) + measurement model + controller law, compiled once.

A :class:`ClosedLoop` fixes everything that makes a closed loop: the controller
(a registry law, or ``None`` for the open loop with constant inputs), what the
controller measures (:data:`MEASUREMENTS`), the controller's nominal parameters,
the simulated plant's parameters, the model options of :mod:`smib_analysis.model`
and the actuator limits.  Every numeric path of the package -- the
event-located and the batched engines (:mod:`smib_analysis.engines`), the
linearisation (:mod:`smib_analysis.linear`), the studies -- takes a ClosedLoop;
nothing else interprets a measurement string or retypes a stop threshold.

Coordinates and arguments
-------------------------
The integrated state is ``y = (delta (rad), omega - omega_s (rad/s), E (pu),
B_L (pu))``: the speed is integrated as a deviation (with the absolute
``omega ~ 377`` rad/s a relative tolerance alone would allow ``rtol * omega_s``
of error).  The generated functions (:class:`~smib_analysis.kernel.Kernel`) take
``(y, pp, pc, k)``:

``pp``
    the plant's parameter vector in the current network stage
    (:data:`~smib_analysis.symbols.PARAM_ORDER` values with ``X_L -> X_th``,
    ``V_inf -> V_th`` and the segment's ``P_m``, :meth:`ClosedLoop.plant_vector`);
``pc``
    the parameter vector inside the controller's formulas (:meth:`ClosedLoop.law_vector`);
``k``
    the gains, or ``(u_f0, u_r0)`` (pu) for the open loop.

Measurement models (:data:`MEASUREMENTS`)
-----------------------------------------
``measured`` (default)
    ``x3 = P_e``, ``x4 = P_svc`` are the actual values in the actual network stage;
    the law keeps its nominal pre-fault parameters and the nominal ``P_m``.
``nominal``
    the controller rebuilds ``x3``, ``x4`` from ``(delta, E, B_L)`` with the
    pre-fault network formulas (2) of its nominal parameters.
``oracle``
    ``x`` as in ``measured``, and the law's parameter vector has the actual stage's
    ``X_th``, ``V_th`` and the actual ``P_m``.

``x1 = delta - delta_e`` and ``x2 = omega - omega_s`` always use the controller's
``delta_e``, ``omega_s``.  The inputs applied are ``u_f = T'_0 v1``,
``u_r = T_r v2`` with the controller's ``T'_0``, ``T_r``.

Stop tests (:meth:`ClosedLoop.guards`)
--------------------------------------
``lost_synchronism``
    ``delta`` leaves ``(DELTA_MARGIN, pi - DELTA_MARGIN)``;
``resonance``
    the plant's transfer reactance falls below ``XEQ_RATIO (X_1 + X_th)``;
``singular``
    closed loop only: ``|x3|`` or ``|x3 + x4|`` below ``POWER_EPS`` (the
    divisors ``g31 ~ x3``, ``g42 ~ (x3 + x4)^2/x3`` of the laws), or a
    divisor the law declares (:meth:`Controller.singular_denominators`)
    below ``LAW_SINGULAR_RATIO`` of its value at ``x_e``;
``failed``
    a non-finite state or derivative (and the engines' budgets).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .choices import DEFAULT_CONVENTION, DEFAULT_E_DYNAMICS, DEFAULT_LAG
from . import network
from . import symbols as S
from .choices import DEFAULT_MEASUREMENT, MEASUREMENTS, MeasurementModel  # the registry, re-exported here
from .controllers import OPEN_LOOP
from .errors import SmibInputError, check_choice, renamed
from .kernel import ModelOptions, kernel_for
from .parameters import PlantParameters
from .saturation import Limits

__all__ = [
    "ClosedLoop", "MeasurementModel", "MEASUREMENTS", "DEFAULT_MEASUREMENT", "OPEN_LOOP", "Guard",
    "DELTA_MARGIN", "POWER_EPS", "XEQ_RATIO", "LAW_SINGULAR_RATIO", "EQ_TOL", "STATUSES", "resolve_controller",
    "ModelOptions",
]

#: loss-of-synchronism margin (rad): delta must stay in (DELTA_MARGIN, pi - DELTA_MARGIN)
DELTA_MARGIN = 1e-3
#: singular-set threshold on |x3| and |x3 + x4| (pu)
POWER_EPS = 1e-6
#: a law's declared divisors must keep at least this fraction of their magnitude at x_e
LAW_SINGULAR_RATIO = 1e-2
#: network-resonance threshold: stop when X_1 + X_th - X_1 X_th B_sh < XEQ_RATIO (X_1 + X_th)
#: (P_E 100 times its value without the SVC)
XEQ_RATIO = 1e-2
#: residual tolerance of an equilibrium (max |dy/dt|, in the derivatives' units)
EQ_TOL = 1e-9

#: status -> meaning (every engine reports one of these per lane)
STATUSES = {
    "ok": "reached t_end",
    "settled": "entered the requested band about the target after the last event (stopped there)",
    "lost_synchronism": "delta left (eps, pi - eps): pole slip (the laws' g31 ~ sin(delta) also vanishes there)",
    "resonance": "the transfer reactance X_1 + X_th - X_1 X_th (B_L - B_C) reached ~0 (SVC-network resonance; "
                 "P_E, V_t unbounded)",
    "singular": "the controller reached its singular set (x3, x3 + x4 or a declared divisor near 0) or returned "
                "a non-finite value",
    "failed": "the integrator failed, the state became non-finite, or a budget was exhausted",
}


@dataclass(frozen=True)
class Guard:
    """One stop test: ``margin(y, diag) > 0`` inside the valid region, ``<= 0`` stops with ``status``.

    ``y`` is the integrated state (arrays broadcast: a lane axis last works), ``diag``
    the kernel's diagnostics at ``y``.
    """

    status: str
    margin: object
    describe: object


def _newton(f, jac, y0, steps: int = 12):
    """Newton's method with backtracking; the root, or ``None`` when it does not converge in ``steps``."""
    y = np.array(y0, float)
    r = f(y)
    nr = float(np.max(np.abs(r)))
    with np.errstate(all="ignore"):
        for _ in range(steps):
            if nr < 1e-2 * EQ_TOL:
                return y
            try:
                dy = np.linalg.solve(jac(y), -r)
            except np.linalg.LinAlgError:
                return None
            lam = 1.0
            while lam > 1e-3:
                yn = y + lam * dy
                rn = f(yn)
                nn = float(np.max(np.abs(rn)))
                if nn < nr:
                    break
                lam *= 0.5
            else:
                return None
            y, r, nr = yn, rn, nn
    return y if nr < EQ_TOL else None


def resolve_controller(controller, gains=None, design_params=None, *, design_parameters=None):
    """A controller instance, or ``None`` for the open loop, from a name, an instance or ``None``.

    A name of a numerically designed controller (:attr:`Controller.numeric_design`) is designed at
    ``design_params``; an instance keeps its own design.  (``design_parameters``: the deprecated old name.)
    """
    design_params = renamed("design_parameters", "design_params", design_parameters, design_params,
                            where="resolve_controller")
    if controller is None or controller == OPEN_LOOP:
        if gains is not None:
            raise SmibInputError("gains", gains, "none for the open loop")
        return None
    from .controllers import Controller, get_controller, known_controllers
    if isinstance(controller, str):  # a registry name or a user controller registered in this process
        check_choice("controller", controller, (OPEN_LOOP, *known_controllers()))
        return _smib_law(get_controller(controller, gains, design_params))
    if not isinstance(controller, Controller):
        raise SmibInputError("controller", controller, "a registered name, 'open_loop', None or a Controller")
    if gains is not None:
        raise SmibInputError("gains", gains, "none when the controller is an instance (it has its gains)")
    return _smib_law(controller)


def _smib_law(controller):
    """``controller``, refused (one line) when it is a user law declared for another system than the SMIB."""
    check = getattr(controller, "check_system", None)
    if check is not None:
        from .controllers.declare_network import DEFAULT_SYSTEM
        check(DEFAULT_SYSTEM)
    return controller


class ClosedLoop:
    """Plant (1) under a controller and a measurement model (see the module docstring).

    Parameters
    ----------
    controller : str, Controller or None
        A registry name, an instance, or ``None`` / ``"open_loop"`` (constant inputs ``u0``).  A name of
        a numerically designed controller (LQR, ...) is designed at ``design_params``.
    measurement : {"measured", "nominal", "oracle"}
        :data:`MEASUREMENTS`.
    design_params : PlantParameters, optional
        The controller's nominal (design) parameters; default the paper's.  (``ctrl_params``, the old
        name, is deprecated: a :class:`DeprecationWarning`, the same value.)
    plant_params : PlantParameters, optional
        The plant; default ``design_params``.
    limits : None, bool or Limits
        Actuator limits; ``True`` = :meth:`Limits.default` of the plant, ``None``/``False`` = off.
    lag, convention, e_dynamics : str
        Model options of :mod:`smib_analysis.model` (the law is designed on the same ``lag``, ``convention``).
    gains : Gains, optional
        Gains when ``controller`` is a name.
    u0 : (float, float), optional
        Open loop only: the constant ``(u_f, u_r)`` (pu); default the equilibrium inputs of
        ``design_params`` (the exciter and SVC set points are design quantities).
    """

    def __init__(self, controller=None, measurement: str = DEFAULT_MEASUREMENT, design_params=None,
                 plant_params=None, limits=None, *, lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION,
                 e_dynamics=DEFAULT_E_DYNAMICS, gains=None, u0=None, ctrl_params=None):
        design_params = renamed("ctrl_params", "design_params", ctrl_params, design_params, where="ClosedLoop")
        check_choice("measurement", measurement, MEASUREMENTS)
        self.measurement = MEASUREMENTS[measurement]
        self.design_params = PlantParameters() if design_params is None else design_params
        self.plant_params = self.design_params if plant_params is None else plant_params
        for name, p in (("design_params", self.design_params), ("plant_params", self.plant_params)):
            if not isinstance(p, PlantParameters):
                raise SmibInputError(name, p, "a PlantParameters")
        self.controller = resolve_controller(controller, gains, self.design_params)
        self.options = ModelOptions(lag, convention, e_dynamics)
        self.limits = self._limits(limits)
        if self.controller is None:
            eq = self.design_params.equilibrium()
            self.k = (eq.u_f, eq.u_r) if u0 is None else tuple(float(v) for v in u0)
            if len(self.k) != 2 or not all(map(math.isfinite, self.k)):
                raise SmibInputError("u0", u0, "two finite numbers (u_f, u_r) in pu")
        else:
            if u0 is not None:
                raise SmibInputError("u0", u0, "none for a closed loop (the law gives the inputs)")
            self.k = tuple(self.controller.gains.values())
        self.kernel = kernel_for(self.controller, self.measurement.x_from, self.options)
        self._scale = None

    # ------------------------------------------------------------------ identity
    @property
    def name(self) -> str:
        """The controller's registry key, or ``"open_loop"``."""
        return OPEN_LOOP if self.controller is None else self.controller.name

    @property
    def label(self) -> str:
        """Human-readable name for plots and tables."""
        return "Open loop" if self.controller is None else (self.controller.label or self.controller.name)

    @property
    def ctrl_params(self) -> PlantParameters:
        """Deprecated name of :attr:`design_params` (a :class:`DeprecationWarning`)."""
        import warnings
        warnings.warn("ClosedLoop.ctrl_params is deprecated, use ClosedLoop.design_params (the same value)",
                      DeprecationWarning, stacklevel=2)
        return self.design_params

    @property
    def closed(self) -> bool:
        """``True`` with a controller (the singular-set tests apply)."""
        return self.controller is not None

    def __repr__(self):
        return (f"ClosedLoop({self.name!r}, measurement={self.measurement.name!r}, "
                f"limits={'on' if self.limits else 'off'}, {self.options})")

    def __getstate__(self):  # compiled code does not pickle: the receiving process rebuilds it
        d = dict(self.__dict__)
        d["kernel"] = None
        return d

    def __setstate__(self, d):
        if "ctrl_params" in d:  # pickled under the old name
            d = dict(d, design_params=d["ctrl_params"])
            del d["ctrl_params"]
        self.__dict__.update(d)
        self.kernel = kernel_for(self.controller, self.measurement.x_from, self.options)

    def with_plant(self, plant_params) -> "ClosedLoop":
        """The same loop on another plant (shares the compiled code)."""
        new = object.__new__(ClosedLoop)
        new.__dict__.update(self.__dict__)
        if not isinstance(plant_params, PlantParameters):
            raise SmibInputError("plant_params", plant_params, "a PlantParameters")
        new.plant_params = plant_params
        return new

    def describe(self) -> dict:
        """Plain-data description (JSON-ready): controller, gains, measurement, limits, options, parameters."""
        from dataclasses import asdict
        return {"controller": self.name, "label": self.label,
                "gains": {} if self.controller is None else asdict(self.controller.gains),
                "u0": list(self.k) if self.controller is None else None,
                "measurement": self.measurement.name, "limits": None if self.limits is None else asdict(self.limits),
                "lag": self.options.lag, "convention": self.options.convention,
                "e_dynamics": self.options.e_dynamics, "omega_s": self.plant_params.omega_s,
                "params": self.design_params.as_dict(), "plant_params": self.plant_params.as_dict()}

    def _limits(self, limits):
        if limits is None or limits is False:
            return None
        lim = Limits.default(self.plant_params) if limits is True else limits
        if not isinstance(lim, Limits):
            raise SmibInputError("limits", limits, "None, False, True or a Limits")
        eq = self.plant_params.equilibrium()
        if not (lim.uf_min <= eq.u_f <= lim.uf_max and lim.bl_min <= eq.B_L <= lim.bl_max):
            from dataclasses import asdict
            raise SmibInputError("limits", asdict(lim),
                                 f"bounds containing the equilibrium u_f0 = {eq.u_f!r}, B_L0 = {eq.B_L!r}")
        return lim

    # ------------------------------------------------------------ parameter vectors
    def plant_vector(self, stage=None, P_m=None, plant=None) -> tuple:
        """``pp``: the plant's :data:`~smib_analysis.symbols.PARAM_ORDER` values in ``stage`` (default pre-fault)."""
        p = self.plant_params if plant is None else plant
        st = network.prefault(p) if stage is None else stage
        return network.stage_parameter_vector(p, st, P_m=P_m)

    def law_vector(self, stage=None, P_m=None, plant=None) -> tuple:
        """``pc``: the law's parameter vector (the measurement model decides whether it follows the stage)."""
        c = self.design_params
        if self.measurement.law_sees_stage:
            p = self.plant_params if plant is None else plant
            st = network.prefault(p) if stage is None else stage
            return network.stage_parameter_vector(c, st, P_m=p.P_m if P_m is None else P_m)
        return network.stage_parameter_vector(c, network.prefault(c))

    def segments(self, scenario, plant=None) -> list:
        """``[(segment, pp, pc)]`` of ``scenario`` on the plant (each a constant network and ``P_m``)."""
        p = self.plant_params if plant is None else plant
        out = []
        for seg in scenario.segments(p):
            pm = seg.pm_factor * p.P_m
            out.append((seg, self.plant_vector(seg.stage, pm, p), self.law_vector(seg.stage, pm, p)))
        return out

    # ------------------------------------------------------------------ evaluation
    def functions(self, backend: str = "math"):
        """The compiled :class:`~smib_analysis.kernel.Compiled` functions for ``backend`` ("math" or "numpy")."""
        return self.kernel.compiled(backend)

    def rhs(self, y, pp=None, pc=None):
        """``dy/dt`` (rad/s, rad/s^2, pu/s, pu/s) at ``y`` (default: pre-fault vectors), without limits."""
        pp = self.plant_vector() if pp is None else pp
        pc = self.law_vector() if pc is None else pc
        return np.array(self.functions().rhs(y, pp, pc, self.k), float)

    def outputs(self, y, pp=None, pc=None) -> dict:
        """``{name: value}`` of :data:`~smib_analysis.kernel.OUTPUT_NAMES` at ``y`` (no limits)."""
        from .kernel import OUTPUT_NAMES
        pp = self.plant_vector() if pp is None else pp
        pc = self.law_vector() if pc is None else pc
        return dict(zip(OUTPUT_NAMES, self.functions().outputs(y, pp, pc, self.k)))

    def jacobian(self, y, pp=None, pc=None) -> np.ndarray:
        """Exact ``d(dy/dt)/dy`` (4x4, 1/s) by the chain rule of compiled symbolic derivatives (no limits)."""
        pp = self.plant_vector() if pp is None else pp
        pc = self.law_vector() if pc is None else pc
        return self.kernel.jacobian(y, pp, pc, self.k)

    def pm_derivative(self, y, pp=None, pc=None) -> np.ndarray:
        """``d(dy/dt)/dP_m`` (4,) for a step of the mechanical power (the law sees it only under ``oracle``)."""
        pp = self.plant_vector() if pp is None else pp
        pc = self.law_vector() if pc is None else pc
        return self.kernel.pm_derivative(y, pp, pc, self.k, law_sees=self.measurement.law_sees_stage)

    # ------------------------------------------------------------------ equilibrium
    def find_equilibrium(self, stage=None, P_m=None, guess=None):
        """Equilibrium ``y`` (rad, 0 rad/s, pu, pu) in ``stage`` nearest ``guess``, or ``None``.

        Newton's method with the exact Jacobian from ``guess`` (default: the plant's own
        equilibrium), falling back to :func:`scipy.optimize.root` (hybrid method, given the same exact
        Jacobian) when Newton does not converge in a few steps; accepted only with finite values,
        ``0 < delta < pi``, ``E > 0`` and a residual below :data:`EQ_TOL`.
        """
        pp, pc = self.plant_vector(stage, P_m), self.law_vector(stage, P_m)
        if guess is None:
            eq = self.plant_params.equilibrium()
            guess = (eq.delta, 0.0, eq.E, eq.B_L)
        y0 = np.array(guess, float)

        def f(y):
            with np.errstate(all="ignore"):
                try:
                    return self.rhs(y, pp, pc)
                except (ZeroDivisionError, ValueError, OverflowError):
                    return np.full(4, 1e6)

        def jac(y):
            try:
                return self.jacobian(y, pp, pc)
            except (ZeroDivisionError, ValueError, OverflowError):
                return np.eye(4)
        y = _newton(f, jac, y0)
        if y is None:
            from scipy.optimize import root
            with np.errstate(all="ignore"):
                y = root(f, y0, jac=jac, method="hybr", tol=1e-13).x
        if not (np.all(np.isfinite(y)) and 0.0 < y[0] < math.pi and y[2] > 0.0):
            return None
        if not np.max(np.abs(f(y))) < EQ_TOL:
            return None
        return y

    def equilibrium(self, stage=None, P_m=None, guess=None) -> np.ndarray:
        """As :meth:`find_equilibrium`, but raises :class:`SmibInputError` when none is found.

        With the plant equal to the design and the pre-fault network the equilibrium is the
        analytic one of :meth:`PlantParameters.equilibrium` (no root finding).
        """
        if stage is None and P_m is None and guess is None and self.plant_params == self.design_params:
            eq = self.plant_params.equilibrium()
            y = np.array([eq.delta, 0.0, eq.E, eq.B_L])
            if np.max(np.abs(self.rhs(y))) < EQ_TOL:
                return y
        y = self.find_equilibrium(stage, P_m, guess)
        if y is None:
            raise SmibInputError("operating point", {"controller": self.name, "P_m": self.plant_params.P_m},
                                 "one where the closed loop has an equilibrium with 0 < delta < pi nearby")
        return y

    def max_real_eigenvalue(self, y, stage=None, P_m=None) -> float:
        """Largest real part (1/s) of the exact Jacobian's eigenvalues at ``y`` in ``stage``."""
        J = self.jacobian(y, self.plant_vector(stage, P_m), self.law_vector(stage, P_m))
        return float(np.max(np.linalg.eigvals(J).real))

    # ------------------------------------------------------------------ stop tests
    def law_scales(self) -> tuple:
        """``|d_i(x_e)|`` of the law's declared divisors at the nominal equilibrium (empty for none)."""
        if self._scale is None:
            if self.controller is None or not self.kernel.n_law_divisors:
                self._scale = ()
            else:
                eq = self.design_params.equilibrium()
                y = (eq.delta, 0.0, eq.E, eq.B_L)
                c = self.design_params
                diag = self.functions().diag(y, self.plant_vector(plant=c), network.stage_parameter_vector(
                    c, network.prefault(c)), self.k)
                self._scale = tuple(abs(float(v)) for v in diag[3:])
        return self._scale

    def guards(self, delta_low: float = DELTA_MARGIN):
        """The stop tests (:class:`Guard`), in the order the engines report them.

        ``delta_low`` (rad) replaces the lower synchronism bound (the classical model of the
        CCT study uses ``-pi + DELTA_MARGIN``).
        """
        hi = math.pi - DELTA_MARGIN
        gs = [
            Guard("lost_synchronism", lambda y, d: y[0] - delta_low,
                  lambda y: f"loss of synchronism: delta = {y[0]:.6g} rad left ({delta_low:g}, pi - {DELTA_MARGIN:g})"),
            Guard("lost_synchronism", lambda y, d: hi - y[0],
                  lambda y: f"loss of synchronism: delta = {y[0]:.6g} rad left ({delta_low:g}, pi - {DELTA_MARGIN:g})"),
            Guard("resonance", lambda y, d: d[2] - XEQ_RATIO,
                  lambda y: (f"network resonance: X_1 + X_th - X_1 X_th (B_L - B_C) < {XEQ_RATIO:g} (X_1 + X_th) "
                             f"at B_L = {y[3]:.6g} pu")),
        ]
        if self.closed:
            gs.append(Guard("singular", lambda y, d: np.minimum(np.abs(d[0]), np.abs(d[1])) - POWER_EPS,
                            lambda y: f"controller singular set reached: |x3| or |x3 + x4| < {POWER_EPS:g} pu"))
            names = self.kernel.law_divisor_names
            for i, sc in enumerate(self.law_scales()):
                gs.append(Guard("singular",
                                (lambda y, d, i=i, sc=sc: (np.abs(d[3 + i]) / sc if sc > 0 else np.inf)
                                 - LAW_SINGULAR_RATIO),
                                (lambda y, n=names[i]: f"controller singular set reached: {n} fell below "
                                                       f"{LAW_SINGULAR_RATIO:g} of its value at x_e")))
        return gs
