"""Simulate one scenario under one controller: the user-facing call on top of :class:`ClosedLoop` and the engines.

``simulate(scenario, controller, params, ...)`` builds the
:class:`~smib_analysis.closedloop.ClosedLoop` (controller, measurement model,
nominal and plant parameters, limits) and runs it with the event-located engine
(:mod:`smib_analysis.engines.events`: piecewise between events, stops and limit
switches located exactly) from the loop's pre-event equilibrium.  The result is a
one-lane :class:`~smib_analysis.engines.result.SimulationResult`.  For many
scenarios, plants or initial states at once use
:func:`smib_analysis.engines.integrate` with ``engine="batch"``.

Measurement models, stop tests and their thresholds are those of
:mod:`smib_analysis.closedloop`; integrator defaults those of
:mod:`smib_analysis.engines` (LSODA, ``rtol = 1e-8``, ``atol = 1e-10``, output every
0.01 s).  Measured on this machine against an independent fixed-step RK4
(h = 1.25e-4 s, converged to 1e-13) for open-loop Case 1 up to 3 s: global state error
LSODA 3e-8, DOP853 1e-8; Radau and BDF were 2-4 times slower.
"""

from __future__ import annotations

import math
import sys
import types

from .closedloop import DEFAULT_MEASUREMENT, MEASUREMENTS, OPEN_LOOP, ClosedLoop
from .engines import (DEFAULT_ATOL, DEFAULT_DT_OUT, DEFAULT_METHOD, DEFAULT_RTOL, MAX_NFEV, METHODS, MIN_RTOL,
                      SimulationResult, integrate)
from .errors import SmibInputError
from .saturation import Limits
from .scenarios import Scenario, get_case
from .spec import LoopSpec

__all__ = ["simulate", "Limits", "MEASUREMENTS", "DEFAULT_MEASUREMENT", "METHODS", "DEFAULT_METHOD",
           "DEFAULT_RTOL", "DEFAULT_ATOL", "DEFAULT_DT_OUT", "MIN_RTOL", "OPEN_LOOP", "MAX_NFEV"]


def simulate(scenario, controller=None, params=None, *, plant_params=None,
             measurement: str = DEFAULT_MEASUREMENT, limits=None, t_end=None,
             rtol: float | None = None, atol: float | None = None,
             dt_out: float = DEFAULT_DT_OUT, method: str = DEFAULT_METHOD, max_step: float = math.inf,
             gains=None, wall_budget=None, y0=None, tol: float | None = None) -> SimulationResult:
    """Simulate ``scenario`` under ``controller`` (event-located engine).

    Parameters
    ----------
    scenario : Scenario or str
        A :class:`~smib_analysis.scenarios.Scenario` or a paper case name ("1", "2").
    controller : str, Controller, ClosedLoop or None
        A registry name, a controller instance, ``None`` / ``"open_loop"``, or a ready
        :class:`ClosedLoop` (then ``params``, ``plant_params``, ``measurement``, ``limits``
        and ``gains`` must be left at their defaults).
    params : PlantParameters, optional
        The controller's nominal parameters (default: the paper's).
    plant_params : PlantParameters, optional
        The simulated plant (default: ``params``).  It starts at the closed loop's
        pre-event equilibrium (:meth:`ClosedLoop.equilibrium`).
    measurement : {"measured", "nominal", "oracle"}
        What the controller receives (:data:`MEASUREMENTS`).
    limits : None, bool or Limits
        Actuator limits; ``True`` = :meth:`Limits.default`, ``None``/``False`` = off.
    t_end : float, optional
        Horizon (s), at most :data:`~smib_analysis.bounds.MAX_T_END`; default the scenario's.
    rtol, atol : float, optional
        Integrator tolerances (atol in the states' units); ``rtol >= MIN_RTOL``; default
        ``DEFAULT_RTOL`` = 1e-8, ``DEFAULT_ATOL`` = 1e-10.
    tol : float, optional
        Instead of ``rtol``/``atol``: the accuracy wanted for ``delta`` (rad), see
        :func:`smib_analysis.engines.integrate`; with ``method="DOPRI5"`` (the compiled lane) a paper
        case takes about a millisecond.
    dt_out : float
        Output grid step (s); ``t_end / dt_out`` at most :data:`~smib_analysis.bounds.MAX_OUTPUT_SAMPLES`.
    method : str
        One of :data:`METHODS`.
    max_step : float
        Largest integrator step (s); default unbounded.
    gains : Gains, optional
        Gains when ``controller`` is a name.
    wall_budget : float, optional
        Wall-clock seconds (``None``: unlimited); past it the run stops with status ``failed`` and says so.
        The evaluation budget is :func:`smib_analysis.bounds.nfev_budget` of the horizon (it grows with
        ``t_end``, so a long quiet run is not stopped as "crawling").
    y0 : sequence of 4 floats, optional
        Initial ``(delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))``; default the loop's
        pre-event equilibrium (:meth:`ClosedLoop.equilibrium`).

    Returns
    -------
    SimulationResult
        One lane.  Never raises for a failed integration: see ``status`` and ``message``.

    Examples
    --------
    >>> res = simulate("2", "backstepping_like", t_end=3.0)
    >>> res.status, round(float(res.delta.max()), 3)
    ('ok', 0.527)
    """
    if isinstance(scenario, str):
        scenario = get_case(scenario)
    if not isinstance(scenario, Scenario):
        raise SmibInputError("scenario", scenario, "a Scenario or a case name")
    if isinstance(controller, ClosedLoop):
        given = {"params": params, "plant_params": plant_params, "limits": limits, "gains": gains}
        extra = [k for k, v in given.items() if v is not None] + (
            ["measurement"] if measurement != DEFAULT_MEASUREMENT else [])
        if extra:
            raise SmibInputError(extra[0], "given with a ClosedLoop", "left out (the loop fixes it)")
        loop = controller
    else:
        loop = LoopSpec(controller, gains, measurement=measurement, limits=limits, params=params,
                        plant_params=plant_params).build()
    return integrate(loop, scenario, engine="events", t_end=t_end, dt_out=dt_out, rtol=rtol, atol=atol, tol=tol,
                     method=method, max_step=max_step, wall_budget=wall_budget, y0=y0)


class _CallableModule(types.ModuleType):
    """This module, callable as its function :func:`simulate`.

    ``smib_analysis.simulate`` is the package's public function, and also the name of this module: once any
    code imports the module (``from smib_analysis.simulate import ...``), Python's import system sets the
    package's attribute ``simulate`` to the module, so ``from smib_analysis import simulate`` would give the
    module.  Calling the module calls the function, so both spellings run the same simulation.
    """

    def __call__(self, *args, **kwargs):
        return simulate(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
