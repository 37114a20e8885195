"""The engines behind one entry point, :func:`integrate`, and their one result type.

The registry :data:`ENGINES` (name -> :class:`~.lanes.Engine`):

``engine="events"`` (:mod:`.events`)
    one lane at a time with :func:`scipy.integrate.solve_ivp`: stops, limit switches and
    settling located exactly by root finding; actuator limits supported.  The default.
``engine="batch"`` (:mod:`.batch`)
    every lane in one vectorised Dormand-Prince integration (NumPy): for sweeps of many
    plants, initial states or scenarios; stops detected at the end of the step that
    crosses them; no actuator limits.

Both have a compiled implementation, :mod:`.compiled` (one Dormand-Prince 5(4) lane in
machine code, numba), chosen by ``backend`` (:data:`BACKENDS`).  Every implementation takes
a :class:`~smib_analysis.closedloop.ClosedLoop` and returns one :class:`~.lanes.Lane` record
per (scenario, plant, initial state); :func:`integrate` assembles them into one
:class:`~.result.SimulationResult`.  Adding an engine is one module with
``run_lanes(loop, lanes, request)`` (:mod:`.lanes`) and one line in :data:`ENGINES`.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .. import bounds
from .. import choices as _choices
from ..closedloop import ClosedLoop
from ..errors import SmibInputError, check_choice, check_real
from ..parameters import PlantParameters
from ..scenarios import Scenario, get_case
from . import batch, compiled, events
from .batch import MAX_STEPS
from .events import DEFAULT_METHOD, MAX_NFEV
from .grids import MAX_METRIC_SAMPLES, METRIC_DT, metric_grid, output_grid
from .lanes import Engine, Lane, Request
from .result import COLUMNS, STATE_COLUMNS, SimulationResult, stack

__all__ = ["integrate", "tolerances", "ENGINES", "BACKENDS", "SimulationResult", "METHODS", "DEFAULT_METHOD", "DEFAULT_RTOL",
           "DEFAULT_ATOL", "DEFAULT_DT_OUT", "MIN_RTOL", "MAX_NFEV", "MAX_STEPS", "COLUMNS", "STATE_COLUMNS",
           "output_grid", "metric_grid", "METRIC_DT", "MAX_METRIC_SAMPLES", "Engine", "Lane", "Request"]

#: engine name -> :class:`~.lanes.Engine` (one line per engine module)
ENGINES: dict[str, Engine] = {e.name: e for e in (
    Engine("events", events.run_lanes, "event-located SciPy lanes, actuator limits supported", limits=True,
           freeze=True, methods=True, exact=True, label=events.method_label),
    Engine("batch", batch.run_lanes, "every lane in one vectorised Dormand-Prince integration (NumPy)",
           compiled=True, label=lambda method: "DOPRI5 (NumPy lanes)"),
)}
#: the compiled implementation of both engines (chosen by ``backend``, see :func:`integrate`)
COMPILED = Engine("compiled", compiled.run_lanes, "one Dormand-Prince 5(4) lane in machine code (numba)",
                  freeze=True, label=lambda method: "DOPRI5 (compiled)")
#: implementations: the compiled lane (numba) or SciPy / NumPy
BACKENDS = ("auto", "compiled", "python")
DEFAULT_RTOL = 1e-8
DEFAULT_ATOL = 1e-10
#: output grid step (s)
DEFAULT_DT_OUT = 0.01
#: smallest relative tolerance accepted: SciPy's own floor ``100 * eps`` (it clips smaller values silently)
MIN_RTOL = float(100 * np.finfo(float).eps)


#: events-engine methods: SciPy's, and the compiled Dormand-Prince 5(4) lane (:data:`smib_analysis.choices.METHODS`)
METHODS = tuple(_choices.METHODS)


def tolerances(tol=None, rtol=None, atol=None) -> tuple[float, float]:
    """``(rtol, atol)`` from an accuracy ``tol`` for ``delta`` (rad), or the given / default tolerances.

    ``tol`` and explicit ``rtol``/``atol`` exclude each other (a :class:`SmibInputError`).
    """
    if tol is None:
        return (DEFAULT_RTOL if rtol is None else rtol), (DEFAULT_ATOL if atol is None else atol)
    if rtol is not None or atol is not None:
        raise SmibInputError("tol", tol, "either tol or rtol/atol, not both")
    tol = check_real("tol", tol, lo=10 * MIN_RTOL, hi=1.0)
    return tol / 10, tol / 1000


def _use_compiled(backend, engine, method, loop) -> bool:
    """Whether the compiled lane runs (see :func:`integrate`, ``backend``)."""
    wants = ENGINES[engine].compiled or method in _choices.COMPILED_METHODS
    if backend == "python" or not wants:
        return False
    if loop.limits is not None:
        if backend == "compiled":
            raise SmibInputError("backend", backend, "'auto' or 'python' with actuator limits (SciPy locates "
                                 "their switches)")
        return False
    if compiled.available():
        return True
    if backend == "compiled":
        raise SmibInputError("backend", backend, "'auto' or 'python' (numba is not installed, or "
                             f"{compiled.ENV_OFF} is set)")
    return False


def _engines_with(flag: str) -> str:
    """``'events'`` (or ``'a' or 'b'``): the engines whose :class:`~.lanes.Engine` ``flag`` is set."""
    return " or ".join(repr(n) for n, e in ENGINES.items() if getattr(e, flag))


def _scenarios(scenarios):
    if isinstance(scenarios, (str, Scenario)):
        scenarios = [scenarios]
    out = []
    for sc in scenarios:
        sc = get_case(sc) if isinstance(sc, str) else sc
        if not isinstance(sc, Scenario):
            raise SmibInputError("scenario", sc, "a Scenario or a case name")
        out.append(sc)
    if not out:
        raise SmibInputError("scenarios", scenarios, "at least one scenario")
    return out


def _lanes(loop, scenarios, plants, y0):
    sc = _scenarios(scenarios)
    if plants is None or isinstance(plants, PlantParameters):
        pl = [loop.plant_params if plants is None else plants]
    else:
        pl = list(plants)
        for p in pl:
            if not isinstance(p, PlantParameters):
                raise SmibInputError("plants", p, "PlantParameters")
    arr = None if y0 is None else np.asarray(y0, float)
    n = max(len(sc), len(pl), arr.shape[0] if arr is not None and arr.ndim == 2 else 1)
    for name, seq in (("scenarios", sc), ("plants", pl)):
        if len(seq) not in (1, n):
            raise SmibInputError(name, len(seq), f"1 or {n} (one per lane)")
    sc, pl = sc * (n // len(sc)), pl * (n // len(pl))
    if y0 is None:
        eqs = {}
        ys = []
        for p in pl:
            if p not in eqs:
                eqs[p] = loop.with_plant(p).equilibrium()
            ys.append(eqs[p])
    else:
        if arr.shape == (4,):
            arr = np.tile(arr, (n, 1))
        if arr.shape != (n, 4) or not np.all(np.isfinite(arr)):
            raise SmibInputError("y0", np.shape(y0), f"finite values of shape (4,) or ({n}, 4)")
        ys = list(arr)
    return list(zip(sc, pl, ys))


def integrate(loop: ClosedLoop, scenarios, *, engine: str = "events", plants=None, y0=None, t_end=None,
              dt_out=DEFAULT_DT_OUT, outputs: bool = True, rtol: float | None = None, atol: float | None = None,
              method: str = DEFAULT_METHOD, max_step: float = math.inf, band=None, target=None, delta_low=None,
              freeze=None, wall_budget=None, max_nfev: int | None = None, backend: str = "auto",
              tol: float | None = None) -> SimulationResult:
    """Simulate the lanes ``zip(scenarios, plants, y0)`` of ``loop`` with one engine.

    Parameters
    ----------
    loop : ClosedLoop
    scenarios : Scenario, case name, or a sequence of them
        One per lane (a single one is used for every lane).
    engine : {"events", "batch"}
        :data:`ENGINES` (see the module docstring).
    plants : PlantParameters or sequence, optional
        One plant per lane (default: ``loop.plant_params``); the law keeps ``loop.design_params``.
    y0 : array (4,) or (L, 4), optional
        Initial ``(delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))``; default each
        lane's closed-loop equilibrium (:meth:`ClosedLoop.equilibrium`).
    t_end : float, optional
        Horizon (s) for every lane; default each scenario's.
    dt_out : float or None
        Output grid step (s); ``None`` samples only segment ends (events) or the stop (batch).
    outputs : bool
        Compute ``x``, the inputs, ``P_E``, ``P_e``, ``P_svc``, ``V_t`` (:data:`COLUMNS`), or only
        the states (:data:`STATE_COLUMNS`).
    rtol, atol : float, optional
        Local error tolerances (atol in the states' units); ``rtol >= MIN_RTOL``; default
        :data:`DEFAULT_RTOL`, :data:`DEFAULT_ATOL`, or from ``tol``.
    tol : float, optional
        The accuracy wanted for ``delta`` (rad), instead of ``rtol``/``atol``: ``rtol = tol / 10``,
        ``atol = tol / 1000`` (:func:`tolerances`).  Measured on every paper case of every registered
        controller with ``method="DOPRI5"`` (``benchmarks/bench_precision.py``; checked by
        ``tests/engines/test_engines.py``): the largest error in ``delta`` against a tight reference is between
        ``tol / 20`` and ``tol / 2``.
    method : str
        Events engine: one of :data:`METHODS`: a SciPy method, or ``"DOPRI5"``, the compiled
        Dormand-Prince 5(4) lane (:mod:`.compiled`; SciPy's RK45 when the compiled backend is not
        available or limits are on).  The batch engine is always Dormand-Prince 5(4).
    max_step : float
        Largest step (s): ``inf`` or at least :data:`~smib_analysis.bounds.MIN_MAX_STEP`.
    band, target : arrays (4,) and (4,) or (L, 4), optional
        Stop with status ``settled`` once, after a lane's last event, ``|y - target| <= band``
        (rad, rad/s, pu, pu); ``target`` in the coordinates of ``y0``.
    delta_low : float, optional
        Lower synchronism bound (rad); default ``DELTA_MARGIN``.
    freeze : sequence of int, optional
        Events engine: state indices held constant (``(2, 3)``: the classical model).
    wall_budget : float, optional
        Wall-clock seconds for the whole call (``None``: unlimited; else within
        :data:`~smib_analysis.bounds.MIN_TIME_BUDGET` .. ``MAX_TIME_BUDGET``); lanes still running then
        stop with ``failed`` and a message saying so.
    max_nfev : int, optional
        Right-hand-side evaluations per lane before it stops with ``failed`` ("evaluation budget
        exhausted"); default :func:`smib_analysis.bounds.nfev_budget` of the lane's horizon (the
        Dormand-Prince integrators count step attempts, 7 evaluations each).
    backend : {"auto", "compiled", "python"}
        :data:`BACKENDS`.  ``"auto"``: the compiled lane (:mod:`.compiled`, numba) for the batch
        engine and for ``method="DOPRI5"`` when it is available and the loop has no limits, else
        SciPy / NumPy.  ``"compiled"`` insists (an error when numba is missing); ``"python"`` never
        compiles (the pure NumPy/SciPy fall-back).

    Returns
    -------
    SimulationResult
        One lane per (scenario, plant, initial state).  Never raises for a failed
        integration: see each lane's ``status`` and ``message``.
    """
    if not isinstance(loop, ClosedLoop):
        raise SmibInputError("loop", loop, "a ClosedLoop")
    check_choice("engine", engine, ENGINES)
    check_choice("backend", backend, BACKENDS)
    eng = ENGINES[engine]
    if freeze and not eng.freeze:
        raise SmibInputError("freeze", freeze, "only with engine=" + _engines_with("freeze"))
    rtol, atol = tolerances(tol, rtol, atol)
    rtol = check_real("rtol", rtol, lo=MIN_RTOL, hi=1.0, lo_open=False)
    atol = check_real("atol", atol, lo=0.0)
    max_step = bounds.check_max_step(max_step)
    wall_budget = bounds.check_time_budget("wall_budget", wall_budget)
    if eng.methods:
        check_choice("method", method, METHODS)
    if loop.limits is not None and not eng.limits:
        raise SmibInputError("engine", engine, _engines_with("limits") + " for a loop with actuator limits (their "
                                               "switches are located)")
    if t_end is not None:
        t_end = bounds.check_horizon("t_end", t_end)
        scenarios = [sc.with_t_end(t_end) for sc in _scenarios(scenarios)]
    lanes = _lanes(loop, scenarios, plants, y0)
    horizon = max(sc.t_end for sc, _, _ in lanes)
    grid = None
    if dt_out is not None:
        dt_out = check_real("dt_out", dt_out, lo=0.0, hi=horizon, hi_open=False)
        bounds.check_samples(horizon, dt_out, max(len(sc.events) for sc, _, _ in lanes))
        grid = output_grid(horizon, dt_out)
    if band is not None:
        band = np.asarray(band, float)
        if band.shape != (4,) or not np.all(band > 0):
            raise SmibInputError("band", band.tolist(), "four positive numbers (rad, rad/s, pu, pu)")
        if target is None:
            target = np.array([y0 for _, _, y0 in lanes])
        target = np.broadcast_to(np.asarray(target, float), (len(lanes), 4))
    wall = time.perf_counter()
    use_compiled = _use_compiled(backend, engine, method, loop)
    impl = COMPILED if use_compiled else eng
    request = Request(grid, rtol, atol, max_step, band, target, delta_low, tuple(freeze or ()), method, wall,
                      wall_budget, max_nfev, metrics=outputs and eng.exact)
    parts = [lane.assemble(loop, outputs) for lane in impl.run(loop, lanes, request)]
    used = impl.label(method)
    options = dict(loop.describe(), engine=engine, method=used, backend="compiled" if use_compiled else "python",
                   rtol=rtol, atol=atol, dt_out=dt_out, max_step=max_step, t_end=horizon, wall_budget=wall_budget,
                   max_nfev=bounds.nfev_budget(horizon) if max_nfev is None else int(max_nfev),
                   wall_time_s=time.perf_counter() - wall)
    return stack(parts, COLUMNS if outputs else STATE_COLUMNS, options)
