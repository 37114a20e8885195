"""Exact linearisation at the operating point: open loop and every closed loop, as python-control objects.

Coordinates
-----------
Every linear model here is written in the **physical** states
``(delta, omega, E, B_L)`` (rad, rad/s, pu, pu) of model (1), whatever
coordinates a controller was designed in.  Physical coordinates are the ones in
which participation factors mean something (a mode "lives" in the rotor angle,
the field flux or the SVC susceptance) and they are the same for every
controller, so eigenvectors and participation factors of different designs can
be compared state by state.  (Eigenvalues do not depend on the coordinates.)

Input and outputs
-----------------
One input, ``dP_m`` = ``Delta P_m`` (pu), a step of the mechanical power that
the plant sees and the controller does not know about (the controller's
formulas keep their own nominal ``P_m``).  Outputs ``delta`` (rad),
``omega_dev`` = ``omega - omega_s`` (rad/s), ``P_E`` (pu) and ``V_t`` (pu), the
SVC-bus voltage, all from the network solution of :mod:`smib_analysis.model`.

Closed loop
-----------
A controller of the registry gives ``v(x) = [u_f/T'_0, u_r/T_r]`` (pu/s) in the
paper states ``x``.  In physical coordinates the plant (1) receives
``u_f = T'_0 v1(x(phys))``, ``u_r = T_r v2(x(phys))`` with ``x(phys)`` the state
change (2) (:func:`smib_analysis.model.state_map`); ``T'_0``, ``T_r`` and every
parameter inside ``v`` are the controller's *design* parameters.  Which
parameters the state change ``x(phys)`` uses is the ``measurement`` option
(:data:`MEASUREMENTS`, named as in :mod:`smib_analysis.simulate`):
``"measured"`` (default; ``x3 = P_e``, ``x4 = P_svc`` are the plant's true
values, only the set-point ``delta_e`` is the controller's) or ``"nominal"``
(the controller rebuilds ``x`` from ``(delta, omega, E, B_L)`` with its own
nominal formulas (2)).  With matching plant and design parameters the two are
identical.

Exactness
---------
All derivatives are symbolic (SymPy): ``dF/d phys``, ``dF/du``, ``dv/dx``,
``dx/d phys`` and ``dy/d phys`` are differentiated exactly, compiled once by
:mod:`smib_analysis.codegen` and combined by the chain rule at the operating
point, ``A = F_phys + F_u diag(T'_0, T_r) v_x x_phys``.  No finite differences.
:func:`symbolic_closed_loop_jacobian` returns the same product unevaluated.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from . import model
from . import symbols as S
from .codegen import compile_expressions
from .errors import SmibInputError, check_choice

__all__ = [
    "STATE_NAMES", "INPUT_NAMES", "OUTPUT_NAMES", "MEASUREMENTS", "dP_m",
    "OperatingPoint", "open_loop_statespace", "open_loop_system",
    "closed_loop_statespace", "closed_loop_system", "closed_loop_equilibrium",
    "open_loop_equilibrium", "symbolic_closed_loop_jacobian", "plant_x_linearisation",
    "linear_systems", "open_loop_by_tr_reading",
]

#: physical state names, in the order of :data:`smib_analysis.symbols.PHYS`
STATE_NAMES = ("delta", "omega", "E", "B_L")
#: the single input: a mechanical-power step Delta P_m (pu)
INPUT_NAMES = ("dP_m",)
#: outputs: delta (rad), omega - omega_s (rad/s), P_E (pu), V_t (pu)
OUTPUT_NAMES = ("delta", "omega_dev", "P_E", "V_t")

#: symbol of the mechanical-power step seen by the plant only (pu)
dP_m = sp.Symbol("Delta_P_m", real=True)
_U = (S.u_f, S.u_r)
_IDX_DELTA_E = S.PARAM_ORDER.index(S.delta_e)
_IDX_T0 = S.PARAM_ORDER.index(S.T0)
_IDX_TR = S.PARAM_ORDER.index(S.T_r)


def _measure_controller(p_plant, p_ctrl):
    return p_ctrl


def _measure_plant(p_plant, p_ctrl):
    p = list(p_plant)
    p[_IDX_DELTA_E] = p_ctrl[_IDX_DELTA_E]
    return tuple(p)


#: which parameter vector the state change x(phys) of the controller uses
MEASUREMENTS = {"measured": _measure_plant, "nominal": _measure_controller}


# --------------------------------------------------------------- compiled pieces
@lru_cache(maxsize=None)
def _plant_pieces(lag: str, convention: str, e_dynamics: str):
    """Compiled plant F, dF/dphys, dF/du, dF/ddP_m, outputs y and dy/dphys."""
    rhs = model.physical_rhs(lag, convention, e_dynamics).xreplace({S.P_m: S.P_m + dP_m})
    out = sp.ImmutableMatrix([S.delta, S.omega - S.omega_s, model.electrical_power(convention),
                              model.svc_bus_voltage(convention)])
    phys, args = sp.Matrix(S.PHYS), [S.PHYS, _U, S.PARAM_ORDER, (dP_m,)]
    comp = {
        "F": compile_expressions(rhs, args, "math"),
        "F_x": compile_expressions(rhs.jacobian(phys), args, "math"),
        "F_u": compile_expressions(rhs.jacobian(sp.Matrix(_U)), args, "math"),
        "F_d": compile_expressions(rhs.jacobian(sp.Matrix([dP_m])), args, "math"),
        "y": compile_expressions(out, [S.PHYS, S.PARAM_ORDER], "math"),
        "y_x": compile_expressions(out.jacobian(phys), [S.PHYS, S.PARAM_ORDER], "math"),
    }
    return comp


@lru_cache(maxsize=None)
def _map_pieces(convention: str):
    xm = model.state_map(convention)
    args = [S.PHYS, S.PARAM_ORDER]
    return (compile_expressions(xm, args, "math"),
            compile_expressions(xm.jacobian(sp.Matrix(S.PHYS)), args, "math"))


@lru_cache(maxsize=None)
def _law_jacobian(law: sp.ImmutableMatrix, gain_symbols: tuple):
    jac = sp.ImmutableMatrix(law.jacobian(sp.Matrix(S.X)))
    return compile_expressions(jac, [S.X, S.PARAM_ORDER, gain_symbols], "math")


def _mat(values, rows, cols):
    return np.array(values, dtype=float).reshape(rows, cols)


@dataclass(frozen=True)
class OperatingPoint:
    """Everything fixed when a loop is evaluated numerically.

    Attributes
    ----------
    p_plant, p_ctrl, p_meas : tuple of float
        :data:`~smib_analysis.symbols.PARAM_ORDER` values of the plant, of the
        controller's design and of the state change ``x(phys)``.
    u0 : tuple of float
        ``(u_f, u_r)`` (pu) of the open loop (held constant).
    """

    p_plant: tuple
    p_ctrl: tuple
    p_meas: tuple
    u0: tuple


def _operating_point(params, design_params, measurement):
    design_params = params if design_params is None else design_params
    check_choice("measurement", measurement, MEASUREMENTS)
    pp, pc = S.parameter_vector(params), S.parameter_vector(design_params)
    eq = design_params.equilibrium()
    return OperatingPoint(pp, pc, MEASUREMENTS[measurement](pp, pc), (eq.u_f, eq.u_r))


def _options(lag, convention, e_dynamics):
    check_choice("lag", lag, model.LAG_VARIANTS)
    check_choice("convention", convention, model.SVC_CONVENTIONS)
    check_choice("e_dynamics", e_dynamics, model.E_DYNAMICS)
    return lag, convention, e_dynamics


class _Loop:
    """Numeric closed loop (``controller=None``: open loop with constant inputs)."""

    def __init__(self, controller, op: OperatingPoint, lag, convention, e_dynamics):
        self.op = op
        self.plant = _plant_pieces(lag, convention, e_dynamics)
        self.xmap, self.xmap_x = _map_pieces(convention)
        self.controller = controller
        if controller is not None:
            law = controller.law(lag, convention)
            self.law = compile_expressions(law, [S.X, S.PARAM_ORDER, controller.gain_symbols], "math")
            self.law_x = _law_jacobian(sp.ImmutableMatrix(law), tuple(controller.gain_symbols))
            self.k = tuple(controller.gains.values())
            self.scale = np.array([op.p_ctrl[_IDX_T0], op.p_ctrl[_IDX_TR]])

    def inputs(self, phys):
        """``(u_f, u_r)`` (pu) applied at the physical state ``phys``."""
        if self.controller is None:
            return self.op.u0
        v = self.law(self.xmap(phys, self.op.p_meas), self.op.p_ctrl, self.k)
        return (self.scale[0] * v[0], self.scale[1] * v[1])

    def rhs(self, phys, dpm=0.0):
        return np.array(self.plant["F"](phys, self.inputs(phys), self.op.p_plant, (dpm,)))

    def output(self, phys):
        return np.array(self.plant["y"](phys, self.op.p_plant))

    def matrices(self, phys):
        """Exact ``(A, B, C, D)`` at ``phys`` (with ``dP_m = 0``)."""
        u, pp = self.inputs(phys), self.op.p_plant
        A = _mat(self.plant["F_x"](phys, u, pp, (0.0,)), 4, 4)
        if self.controller is not None:
            xm = self.xmap(phys, self.op.p_meas)
            Fu = _mat(self.plant["F_u"](phys, u, pp, (0.0,)), 4, 2)
            vx = _mat(self.law_x(xm, self.op.p_ctrl, self.k), 2, 4)
            A = A + Fu @ np.diag(self.scale) @ vx @ _mat(self.xmap_x(phys, self.op.p_meas), 4, 4)
        B = _mat(self.plant["F_d"](phys, u, pp, (0.0,)), 4, 1)
        C = _mat(self.plant["y_x"](phys, pp), 4, 4)
        return A, B, C, np.zeros((4, 1))

    def equilibrium(self, guess=None, tol=1e-10):
        """The equilibrium nearest ``guess`` (default: the design equilibrium), by scipy.optimize.root.

        Accepted only with ``0 < delta < pi`` (rad) and ``E > 0`` (pu), where the
        state change (2) and the laws (``g31 ~ sin(delta)``) are defined.
        """
        from scipy.optimize import root

        if guess is None:
            guess = _design_equilibrium(self.op)
        guess = np.asarray(guess, dtype=float)
        # solve for the deviation from the guess; omega is ~377 rad/s, the others O(1)
        res = root(lambda d: self.rhs(guess + d), np.zeros(4), jac=lambda d: self.matrices(guess + d)[0],
                   method="hybr", tol=1e-13)
        sol = guess + res.x
        resid = float(np.max(np.abs(self.rhs(sol))))
        if not np.all(np.isfinite(sol)) or resid > tol or not 0.0 < sol[0] < np.pi or sol[2] <= 0.0:
            raise SmibInputError("operating point", tuple(np.round(guess, 6)),
                                 f"one where the closed loop has an equilibrium nearby "
                                 f"(root finder: {res.message.strip()} residual {resid:.3g})")
        return sol


def _design_equilibrium(op):
    """Physical equilibrium of the design parameters ``op.p_ctrl`` (rad, rad/s, pu, pu)."""
    p = dict(zip(S.PARAM_ORDER, op.p_ctrl))
    de = p[S.delta_e]
    E0 = p[S.P_m] * (p[S.X_dp] + p[S.X_T] + p[S.X_L]) / (p[S.V] * np.sin(de))
    return np.array([de, p[S.omega_s], E0, p[S.B_C]])


def _statespace(loop, phys, name):
    import control

    A, B, C, D = loop.matrices(phys)
    return control.ss(A, B, C, D, states=list(STATE_NAMES), inputs=list(INPUT_NAMES),
                      outputs=list(OUTPUT_NAMES), name=name)


def _iosystem(loop, name):
    import control

    def updfcn(t, x, u, params):
        return loop.rhs(x, float(np.asarray(u).ravel()[0]))

    def outfcn(t, x, u, params):
        return loop.output(x)

    return control.nlsys(updfcn, outfcn, states=list(STATE_NAMES), inputs=list(INPUT_NAMES),
                         outputs=list(OUTPUT_NAMES), name=name)


# ------------------------------------------------------------------------ public
def open_loop_statespace(params, *, design_params=None, lag="corrected", convention="printed",
                         e_dynamics="paper", at=None):
    """Exact linearisation of the open loop (constant ``u_f = u_f0``, ``u_r = u_r0``).

    Parameters
    ----------
    params : PlantParameters
        The plant.
    design_params : PlantParameters, optional
        Where ``u_f0``, ``u_r0`` (pu) come from (default ``params``).
    lag, convention, e_dynamics : str
        Model options of :mod:`smib_analysis.model`.
    at : array_like, optional
        Physical point ``(delta, omega, E, B_L)`` (rad, rad/s, pu, pu); default:
        the open-loop equilibrium (``params.equilibrium().physical`` when the
        parameters match).

    Returns
    -------
    control.StateSpace
        States ``delta, omega, E, B_L``; input ``dP_m`` (pu); outputs
        ``delta`` (rad), ``omega_dev`` (rad/s), ``P_E`` (pu), ``V_t`` (pu).

    Examples
    --------
    >>> from smib_analysis.parameters import PlantParameters
    >>> sys = open_loop_statespace(PlantParameters.paper())
    >>> sys.nstates, sys.state_labels[0]
    (4, 'delta')
    """
    loop = _Loop(None, _operating_point(params, design_params, "measured"), *_options(lag, convention, e_dynamics))
    phys = loop.equilibrium() if at is None else np.asarray(at, dtype=float)
    return _statespace(loop, phys, "open_loop")


def open_loop_system(params, *, design_params=None, lag="corrected", convention="printed", e_dynamics="paper"):
    """The open loop as a ``control.NonlinearIOSystem`` (``updfcn(t, x, u, params)``, ``u = [dP_m]``)."""
    loop = _Loop(None, _operating_point(params, design_params, "measured"), *_options(lag, convention, e_dynamics))
    return _iosystem(loop, "open_loop")


def open_loop_equilibrium(params, *, design_params=None, lag="corrected", convention="printed",
                          e_dynamics="paper", guess=None):
    """Physical equilibrium (rad, rad/s, pu, pu) of the open loop with the design's ``u_f0``, ``u_r0``."""
    loop = _Loop(None, _operating_point(params, design_params, "measured"), *_options(lag, convention, e_dynamics))
    return loop.equilibrium(guess)


def closed_loop_equilibrium(controller, params, *, design_params=None, measurement="measured",
                            lag="corrected", convention="printed", e_dynamics="paper", guess=None):
    """Physical equilibrium (rad, rad/s, pu, pu) of plant ``params`` under ``controller`` designed at ``design_params``.

    Solved with :func:`scipy.optimize.root` (exact Jacobian) from ``guess``
    (default: the design equilibrium); raises :class:`SmibInputError` if no
    equilibrium is found nearby.
    """
    loop = _Loop(controller, _operating_point(params, design_params, measurement),
                 *_options(lag, convention, e_dynamics))
    return loop.equilibrium(guess)


def closed_loop_statespace(controller, params, *, design_params=None, measurement="measured",
                           lag="corrected", convention="printed", e_dynamics="paper", at=None):
    """Exact linearisation of plant (1) under ``controller`` (see the module docstring).

    Parameters
    ----------
    controller : Controller
        Any registry controller (its law ``v(x)``, pu/s).
    params : PlantParameters
        The plant.
    design_params : PlantParameters, optional
        Parameters inside the controller's formulas (default ``params``).
    measurement : {"measured", "nominal"}
        Parameters of the state change ``x(phys)`` (:data:`MEASUREMENTS`).
    lag, convention, e_dynamics : str
        Model options; the law is :meth:`Controller.law` ``(lag, convention)``.
    at : array_like, optional
        Physical point; default: the closed-loop equilibrium
        (:func:`closed_loop_equilibrium`), which is ``Equilibrium.physical``
        when plant and design match.

    Returns
    -------
    control.StateSpace
        As :func:`open_loop_statespace`, named after the controller.
    """
    loop = _Loop(controller, _operating_point(params, design_params, measurement),
                 *_options(lag, convention, e_dynamics))
    phys = loop.equilibrium() if at is None else np.asarray(at, dtype=float)
    return _statespace(loop, phys, controller.name)


def closed_loop_system(controller, params, *, design_params=None, measurement="measured",
                       lag="corrected", convention="printed", e_dynamics="paper"):
    """The closed loop as a ``control.NonlinearIOSystem``.

    ``updfcn(t, x, u, params)`` with ``x = (delta, omega, E, B_L)`` (rad, rad/s,
    pu, pu) and ``u = [dP_m]`` (pu); outputs as :data:`OUTPUT_NAMES`.  The
    ``params`` argument of python-control is not used (everything is fixed here).
    """
    loop = _Loop(controller, _operating_point(params, design_params, measurement),
                 *_options(lag, convention, e_dynamics))
    return _iosystem(loop, controller.name)


def symbolic_closed_loop_jacobian(controller, lag="corrected", convention="printed", e_dynamics="paper"):
    """The closed-loop Jacobian ``dF/d phys`` as an unevaluated SymPy chain-rule product.

    Returned as ``(A, subs)``: ``A`` is in ``PHYS``, the ``PARAM_ORDER`` symbols
    (plant = design), gains and the placeholders ``x1..x4``, ``u_f``, ``u_r``;
    ``subs`` maps the placeholders to ``x(phys)`` and ``T'_0 v1(x)``, ``T_r v2(x)``.
    """
    _options(lag, convention, e_dynamics)
    rhs = model.physical_rhs(lag, convention, e_dynamics)
    law = controller.law(lag, convention)
    xm = model.state_map(convention)
    A = (rhs.jacobian(sp.Matrix(S.PHYS)) + rhs.jacobian(sp.Matrix(_U)) * sp.diag(S.T0, S.T_r)
         * law.jacobian(sp.Matrix(S.X)) * xm.jacobian(sp.Matrix(S.PHYS)))
    subs = dict(zip(S.X, xm))
    subs.update({S.u_f: S.T0 * law[0], S.u_r: S.T_r * law[1]})
    return sp.ImmutableMatrix(A), subs


def plant_x_linearisation(f, g, params):
    """Open-loop linearisation in the paper states ``x`` at ``x_e`` with input ``v = [u_f/T'_0, u_r/T_r]``.

    Parameters
    ----------
    f, g : sympy matrices
        ``f(x)`` (4x1) and ``g(x)`` (4x2) of (3).
    params : PlantParameters
        Numeric parameters.

    Returns
    -------
    A : ndarray (4, 4), B : ndarray (4, 2), v_e : ndarray (2,)
        ``dx/dt ~ A (x - x_e) + B (v - v_e)``; ``v_e`` (pu/s) holds ``x_e``.
    """
    v = sp.Matrix([S.v1, S.v2])
    rhs = sp.Matrix(f) + sp.Matrix(g) * v
    xe = {S.x1: 0, S.x2: 0, S.x3: S.P_m, S.x4: 0}
    ve1 = -f[2] / g[2, 0]
    ve2 = (-f[3] - g[3, 0] * ve1) / g[3, 1]
    vals = S.parameter_values(params)
    ve = [float(e.xreplace(xe).xreplace(S.DEFINITIONS).xreplace(vals)) for e in (ve1, ve2)]
    at = dict(xe)
    at.update({S.v1: ve[0], S.v2: ve[1]})

    def num(m):
        return np.array(m.xreplace(at).xreplace(S.DEFINITIONS).xreplace(vals), dtype=float)

    return num(rhs.jacobian(sp.Matrix(S.X))), num(sp.Matrix(g)), np.array(ve)


def linear_systems(params, controllers=None, *, lag="corrected", convention="printed", e_dynamics="paper"):
    """``{"open_loop": StateSpace, name: StateSpace, ...}`` for every registry controller (or those given)."""
    if controllers is None:
        from .controllers import REGISTRY

        controllers = [cls() for cls in REGISTRY.values()]
    out = {"open_loop": open_loop_statespace(params, lag=lag, convention=convention, e_dynamics=e_dynamics)}
    for c in controllers:
        out[c.name] = closed_loop_statespace(c, params, lag=lag, convention=convention, e_dynamics=e_dynamics)
    return out


def open_loop_by_tr_reading(lag="corrected", convention="printed", e_dynamics="paper"):
    """``{reading: StateSpace}`` of the paper plant for each printed ``T_r`` (:data:`~smib_analysis.parameters.TR_READINGS`)."""
    from .parameters import TR_READINGS, PlantParameters

    return {r: open_loop_statespace(PlantParameters.paper(r), lag=lag, convention=convention,
                                    e_dynamics=e_dynamics) for r in TR_READINGS}
