"""Exact linearisation of a :class:`~smib_analysis.closedloop.ClosedLoop` at its equilibrium, as python-control objects.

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
the plant sees; the controller's formulas keep their own nominal ``P_m``, except
under the ``oracle`` measurement model, whose law sees the actual ``P_m``.  Outputs
``delta`` (rad), ``omega_dev`` = ``omega - omega_s`` (rad/s), ``P_E`` (pu) and ``V_t``
(pu), the SVC-bus voltage, from the network solution of :mod:`smib_analysis.model`.

Closed loop
-----------
The loop's compiled kernel composes the plant (1), the measurement model and the
law ``v(x) = [u_f/T'_0, u_r/T_r]``; every parameter inside ``v`` is the controller's
*design* parameter.  Which parameters the state change ``x(phys)`` uses is the
loop's measurement model (:data:`smib_analysis.closedloop.MEASUREMENTS`).

Exactness
---------
All derivatives are symbolic (SymPy): ``dF/dy``, ``dF/du``, ``dv/dx``, ``dx/dy``
and the outputs' ``dy/dy`` are differentiated exactly, compiled once by
:mod:`smib_analysis.codegen` and combined by the chain rule at the operating
point, ``A = F_y + F_u diag(T'_0, T_r) v_x x_y``.  No finite differences.
:func:`symbolic_closed_loop_jacobian` returns the same product unevaluated.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from .choices import DEFAULT_CONVENTION, DEFAULT_E_DYNAMICS, DEFAULT_LAG
from . import model
from . import symbols as S
from .closedloop import DEFAULT_MEASUREMENT, ClosedLoop
from .codegen import compile_expressions
from .kernel import ModelOptions
from .spec import LoopSpec

__all__ = [
    "STATE_NAMES", "INPUT_NAMES", "OUTPUT_NAMES", "statespace", "iosystem", "open_loop_statespace",
    "open_loop_system", "closed_loop_statespace", "closed_loop_system", "closed_loop_equilibrium",
    "open_loop_equilibrium", "symbolic_closed_loop_jacobian", "linear_systems",
    "open_loop_by_tr_reading", "statespace_data", "closed_loop_statespace_data", "open_loop_statespace_data",
]

#: physical state names, in the order of :data:`smib_analysis.symbols.PHYS`
STATE_NAMES = ("delta", "omega", "E", "B_L")
#: the single input: a mechanical-power step Delta P_m (pu)
INPUT_NAMES = ("dP_m",)
#: outputs: delta (rad), omega - omega_s (rad/s), P_E (pu), V_t (pu)
OUTPUT_NAMES = ("delta", "omega_dev", "P_E", "V_t")
_I_PM = S.PARAM_ORDER.index(S.P_m)


@lru_cache(maxsize=None)
def _output_pieces(convention: str):
    """Compiled outputs ``(delta, omega - omega_s, P_E, V_t)`` and their Jacobian in ``(y, pp)``."""
    from .kernel import Y
    out = sp.Matrix([S.delta, Y[1], S.expand_definitions(model.electrical_power(convention)),
                     S.expand_definitions(model.svc_bus_voltage(convention))])
    args = [Y, S.PARAM_ORDER]
    return compile_expressions(out, args), compile_expressions(out.jacobian(sp.Matrix(Y)), args)


def _at(loop, at):
    """The integrated state ``y`` (deviation speed) at the physical point ``at`` or the loop's equilibrium."""
    if at is None:
        return loop.equilibrium()
    phys = np.asarray(at, float)
    return phys - np.array([0.0, loop.plant_params.omega_s, 0.0, 0.0])


def statespace_data(loop: ClosedLoop, at=None, name=None) -> dict:
    """What :func:`statespace` makes a ``control.StateSpace`` of, without importing python-control.

    Returns
    -------
    dict
        ``A`` (4, 4) (1/s), ``B`` (4, 1), ``C`` (4, 4), ``D`` (4, 1) (float arrays), ``states``, ``inputs``,
        ``outputs`` (the labels of :func:`statespace`), ``name`` and ``dt`` (0: continuous time), so that
        ``control.StateSpace(A, B, C, D, states=..., inputs=..., outputs=..., name=..., dt=...)`` is the system.
    """
    y = _at(loop, at)
    A = np.array(loop.jacobian(y), float).reshape(4, 4)
    B = np.array(loop.pm_derivative(y), float).reshape(4, 1)
    C = np.array(_output_pieces(loop.options.convention)[1](y, loop.plant_vector()), float).reshape(4, 4)
    return {"A": A, "B": B, "C": C, "D": np.zeros((4, 1)), "states": list(STATE_NAMES), "inputs": list(INPUT_NAMES),
            "outputs": list(OUTPUT_NAMES), "name": name or loop.name, "dt": 0}


def statespace(loop: ClosedLoop, at=None, name=None):
    """Exact linearisation of ``loop`` at ``at`` (physical ``(delta, omega, E, B_L)``; default its equilibrium).

    Returns
    -------
    control.StateSpace
        States ``delta, omega, E, B_L``; input ``dP_m`` (pu); outputs ``delta`` (rad),
        ``omega_dev`` (rad/s), ``P_E`` (pu), ``V_t`` (pu); named after the controller.
    """
    return _system(statespace_data(loop, at, name))


def _system(d: dict):
    """The ``control.StateSpace`` of a :func:`statespace_data`."""
    import control
    return control.ss(d["A"], d["B"], d["C"], d["D"], states=d["states"], inputs=d["inputs"], outputs=d["outputs"],
                      name=d["name"])


def iosystem(loop: ClosedLoop, name=None):
    """``loop`` as a ``control.NonlinearIOSystem``: ``x = (delta, omega, E, B_L)`` (rad, rad/s, pu, pu), ``u = [dP_m]``.

    The ``params`` argument of python-control is not used (everything is fixed by the loop);
    actuator limits are not applied here (use the engines for limited runs).
    """
    import control
    ws = loop.plant_params.omega_s
    pp0, pc0 = list(loop.plant_vector()), list(loop.law_vector())
    sees = loop.measurement.law_sees_stage
    out_fn = _output_pieces(loop.options.convention)[0]

    def vectors(u):
        dpm = float(np.asarray(u).ravel()[0])
        pp, pc = list(pp0), list(pc0)
        pp[_I_PM] += dpm
        if sees:
            pc[_I_PM] += dpm
        return pp, pc

    def updfcn(t, x, u, params):
        pp, pc = vectors(u)
        return loop.rhs(np.asarray(x, float) - [0.0, ws, 0.0, 0.0], pp, pc)

    def outfcn(t, x, u, params):
        return np.array(out_fn(np.asarray(x, float) - [0.0, ws, 0.0, 0.0], pp0), float)

    return control.nlsys(updfcn, outfcn, states=list(STATE_NAMES), inputs=list(INPUT_NAMES),
                         outputs=list(OUTPUT_NAMES), name=name or loop.name)


def _loop(controller, params, design_params, measurement, lag, convention, e_dynamics):
    return LoopSpec(controller, measurement=measurement, options=ModelOptions(lag, convention, e_dynamics),
                    params=design_params if design_params is not None else params, plant_params=params).build()


def _equilibrium(loop, guess=None):
    """Physical equilibrium (rad, rad/s, pu, pu) of ``loop`` from ``guess`` (physical; default the design's)."""
    ws = loop.plant_params.omega_s
    if guess is None:
        eq = loop.design_params.equilibrium()
        guess = (eq.delta, ws, eq.E, eq.B_L)
    y = loop.equilibrium(guess=np.asarray(guess, float) - [0.0, ws, 0.0, 0.0])
    return y + [0.0, ws, 0.0, 0.0]


# ------------------------------------------------------------------ the familiar wrappers
def open_loop_statespace(params, *, design_params=None, lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION,
                         e_dynamics=DEFAULT_E_DYNAMICS, at=None):
    """Exact linearisation of the open loop (constant ``u_f0``, ``u_r0`` of ``design_params``, default ``params``).

    Examples
    --------
    >>> from smib_analysis.parameters import PlantParameters
    >>> sys = open_loop_statespace(PlantParameters.paper())
    >>> sys.nstates, sys.state_labels[0]
    (4, 'delta')
    """
    return _system(open_loop_statespace_data(params, design_params=design_params, lag=lag, convention=convention,
                                             e_dynamics=e_dynamics, at=at))


def open_loop_statespace_data(params, *, design_params=None, lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION,
                              e_dynamics=DEFAULT_E_DYNAMICS, at=None) -> dict:
    """:func:`statespace_data` of :func:`open_loop_statespace` (same arguments), without importing python-control."""
    return statespace_data(_loop(None, params, design_params, DEFAULT_MEASUREMENT, lag, convention, e_dynamics), at)


def open_loop_system(params, *, design_params=None, lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION,
                     e_dynamics=DEFAULT_E_DYNAMICS):
    """The open loop as a ``control.NonlinearIOSystem`` (``updfcn(t, x, u, params)``, ``u = [dP_m]``)."""
    return iosystem(_loop(None, params, design_params, DEFAULT_MEASUREMENT, lag, convention, e_dynamics))


def open_loop_equilibrium(params, *, design_params=None, lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION,
                          e_dynamics=DEFAULT_E_DYNAMICS, guess=None):
    """Physical equilibrium (rad, rad/s, pu, pu) of the open loop with the design's ``u_f0``, ``u_r0``."""
    return closed_loop_equilibrium(None, params, design_params=design_params, lag=lag, convention=convention,
                                   e_dynamics=e_dynamics, guess=guess)


def closed_loop_equilibrium(controller, params, *, design_params=None, measurement=DEFAULT_MEASUREMENT,
                            lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION, e_dynamics=DEFAULT_E_DYNAMICS, guess=None):
    """Physical equilibrium (rad, rad/s, pu, pu) of plant ``params`` under ``controller`` designed at ``design_params``.

    Solved by :meth:`ClosedLoop.equilibrium` from ``guess`` (physical; default the design
    equilibrium); raises :class:`~smib_analysis.errors.SmibInputError` if none is found nearby.
    """
    return _equilibrium(_loop(controller, params, design_params, measurement, lag, convention, e_dynamics), guess)


def closed_loop_statespace(controller, params, *, design_params=None, measurement=DEFAULT_MEASUREMENT,
                           lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION, e_dynamics=DEFAULT_E_DYNAMICS, at=None):
    """Exact linearisation of plant ``params`` under ``controller`` (see the module docstring).

    Parameters
    ----------
    controller : str or Controller
        Any registry controller (its law ``v(x)``, pu/s).
    params : PlantParameters
        The plant.
    design_params : PlantParameters, optional
        Parameters inside the controller's formulas (default ``params``).
    measurement : {"measured", "nominal", "oracle"}
        :data:`smib_analysis.closedloop.MEASUREMENTS`.
    lag, convention, e_dynamics : str
        Model options; the law is :meth:`Controller.law` ``(lag, convention)``.
    at : array_like, optional
        Physical point; default the closed-loop equilibrium (:func:`closed_loop_equilibrium`),
        which is ``Equilibrium.physical`` when plant and design match.

    Returns
    -------
    control.StateSpace
        As :func:`statespace`, named after the controller.
    """
    return _system(closed_loop_statespace_data(controller, params, design_params=design_params, measurement=measurement,
                                               lag=lag, convention=convention, e_dynamics=e_dynamics, at=at))


def closed_loop_statespace_data(controller, params, *, design_params=None, measurement=DEFAULT_MEASUREMENT,
                                lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION, e_dynamics=DEFAULT_E_DYNAMICS,
                                at=None) -> dict:
    """:func:`statespace_data` of :func:`closed_loop_statespace` (same arguments), without importing python-control."""
    loop = _loop(controller, params, design_params, measurement, lag, convention, e_dynamics)
    return statespace_data(loop, _equilibrium(loop) if at is None else at)


def closed_loop_system(controller, params, *, design_params=None, measurement=DEFAULT_MEASUREMENT,
                       lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION, e_dynamics=DEFAULT_E_DYNAMICS):
    """The closed loop as a ``control.NonlinearIOSystem`` (see :func:`iosystem`)."""
    return iosystem(_loop(controller, params, design_params, measurement, lag, convention, e_dynamics))


def symbolic_closed_loop_jacobian(controller, lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION,
                                  e_dynamics=DEFAULT_E_DYNAMICS):
    """The closed-loop Jacobian ``dF/d phys`` as an unevaluated SymPy chain-rule product.

    Returned as ``(A, subs)``: ``A`` is in ``PHYS``, the ``PARAM_ORDER`` symbols
    (plant = design), gains and the placeholders ``x1..x4``, ``u_f``, ``u_r``;
    ``subs`` maps the placeholders to ``x(phys)`` and ``T'_0 v1(x)``, ``T_r v2(x)``.
    """
    ModelOptions(lag, convention, e_dynamics)
    rhs = model.physical_rhs(lag, convention, e_dynamics)
    law = controller.law(lag, convention)
    xm = model.state_map(convention)
    U = sp.Matrix([S.u_f, S.u_r])
    A = (rhs.jacobian(sp.Matrix(S.PHYS)) + rhs.jacobian(U) * sp.diag(S.T0, S.T_r)
         * law.jacobian(sp.Matrix(S.X)) * xm.jacobian(sp.Matrix(S.PHYS)))
    subs = dict(zip(S.X, xm))
    subs.update({S.u_f: S.T0 * law[0], S.u_r: S.T_r * law[1]})
    return sp.ImmutableMatrix(A), subs


def linear_systems(params, controllers=None, *, measurement=DEFAULT_MEASUREMENT, lag=DEFAULT_LAG,
                   convention=DEFAULT_CONVENTION, e_dynamics=DEFAULT_E_DYNAMICS):
    """``{"open_loop": StateSpace, name: StateSpace, ...}`` for every registry controller (or those given)."""
    if controllers is None:
        from .controllers import REGISTRY
        controllers = [cls() for cls in REGISTRY.values()]
    opts = dict(lag=lag, convention=convention, e_dynamics=e_dynamics)
    out = {"open_loop": open_loop_statespace(params, **opts)}
    for c in controllers:
        out[c.name] = closed_loop_statespace(c, params, measurement=measurement, **opts)
    return out


def open_loop_by_tr_reading(lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION, e_dynamics=DEFAULT_E_DYNAMICS):
    """``{reading: StateSpace}`` of the paper plant for each printed ``T_r`` (:data:`~smib_analysis.parameters.TR_READINGS`)."""
    from .parameters import TR_READINGS, PlantParameters
    return {r: open_loop_statespace(PlantParameters.paper(r), lag=lag, convention=convention,
                                    e_dynamics=e_dynamics) for r in TR_READINGS}
