"""Event-driven nonlinear simulation of the SMIB + SVC plant under a registered controller.

The plant is the physical model (1) with the corrected (stable) SVC lag, states
``(delta (rad), omega (rad/s), E (pu), B_L (pu))``, right-hand side generated once
by :func:`smib_analysis.codegen.compile_expressions` from
:func:`smib_analysis.model.physical_rhs`.  In each scenario segment the network is
the stage's Thevenin equivalent (:mod:`smib_analysis.network`): the parameter vector
has ``X_L -> X_th``, ``V_inf -> V_th`` and the segment's ``P_m``.  Integration is
piecewise between events with :func:`scipy.integrate.solve_ivp` (never across a
discontinuity), restarted from the state reached at each event.

Controllers come from the registry (:mod:`smib_analysis.controllers`); a law
``fn(x, p, k) -> [v1, v2]`` gives ``u_f = T'_0 v1``, ``u_r = T_r v2`` with the
controller's nominal ``T'_0``, ``T_r``.  ``controller=None`` or ``"open_loop"`` holds
``u_f = u_f0`` and ``u_r = u_r0`` of the plant's equilibrium.

Measurement models (:data:`MEASUREMENTS`, default ``"measured"``):

``measured``
    ``x3``, ``x4`` are the actual ``P_e``, ``P_svc`` of the actual network stage
    (:func:`smib_analysis.network.excitation_power`); the law uses the nominal
    parameters and the nominal ``P_m``.
``nominal``
    the controller rebuilds ``x3``, ``x4`` from ``(delta, E, B_L)`` with the pre-fault
    network formulas (2) of its nominal parameters.
``oracle``
    the law's parameter vector has the actual stage's ``X_th``, ``V_th`` and the actual
    ``P_m``; ``x`` is computed with that network (as in ``measured``).

Terminal events: loss of synchronism (``delta`` leaves ``(eps, pi - eps)``,
:data:`DELTA_MARGIN`; the laws' ``g31 ~ sin(delta)`` vanishes at the same place),
the controller's singular set (``|x3|`` or ``|x3 + x4|`` below :data:`POWER_EPS`: the
other denominators of (16) and (19), ``g42 ~ (x3 + x4)^2/x3``; and any divisor a law
declares in ``Controller.singular_denominators`` falling below :data:`LAW_SINGULAR_RATIO`
of its value at ``x_e``), a non-finite state or control.  The result says which, where and when; no traceback escapes.

Actuator limits (:class:`~smib_analysis.saturation.Limits`, off by default) make the right-hand
side piecewise smooth (``u_f`` clipped, ``B_L`` held at a bound); the integration is
restarted at every limit switch located by events (:class:`~smib_analysis.saturation.Hybrid`),
so no step crosses a kink or a jump.  Integrating across them made LSODA crawl past
:data:`MAX_NFEV` in 5 of the 14 limited paper runs; with the restarts each takes a few
thousand evaluations.  ``limit_time`` is the exact time spent in each limit mode (s).

Default integrator: :data:`DEFAULT_METHOD` = LSODA (Adams/BDF with automatic stiffness
switching) with ``rtol = 1e-8``, ``atol = 1e-10``.  The speed is integrated as
``omega - omega_s`` (rad/s): with the absolute ``omega ~ 377`` rad/s the relative
tolerance alone would allow ``rtol * omega_s = 4e-6`` rad/s of error.  The open-loop SVC
pole ``-1/T_r = -50`` 1/s makes the plant mildly stiff: at rest an explicit method takes
steps far outside its stability region and lets round-off grow to the tolerance (DOP853:
drift 7e-8 in 10 s at x_e; LSODA: 1e-10).  Measured on this machine against an
independent fixed-step RK4 (h = 1.25e-4 s, converged to 1e-13) for open-loop Case 1 up to
3 s: global state error LSODA 3e-8, DOP853 1e-8; Radau and BDF were 2-4 times slower.
A paper case takes about 20-60 ms per controller after warm-up (``benchmarks/bench_simulate.py``;
the machine was shared while measuring).
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict
from functools import lru_cache

import numpy as np
from scipy.integrate import solve_ivp

from . import bounds, network
from . import symbols as S
from .errors import SmibInputError, check_choice, check_real
from .parameters import PlantParameters
from .results import SimulationResult
from .saturation import (BL_MAX_FACTOR, MAX_LIMIT_SWITCHES, UF_CEILING_FACTOR, Hybrid, Limits,
                         limit_time_of_modes)
from .scenarios import Scenario, get_case

__all__ = [
    "simulate", "Limits", "MEASUREMENTS", "DEFAULT_MEASUREMENT", "METHODS", "DEFAULT_METHOD",
    "DEFAULT_RTOL", "DEFAULT_ATOL", "DEFAULT_DT_OUT", "DELTA_MARGIN", "POWER_EPS", "XEQ_RATIO",
    "UF_CEILING_FACTOR", "BL_MAX_FACTOR", "OPEN_LOOP", "MAX_NFEV", "MAX_LIMIT_SWITCHES",
]

DEFAULT_RTOL = 1e-8
DEFAULT_ATOL = 1e-10
#: output grid step (s)
DEFAULT_DT_OUT = 0.01
METHODS = ("LSODA", "DOP853", "RK45", "Radau", "BDF")
DEFAULT_METHOD = "LSODA"
#: loss-of-synchronism margin (rad): delta must stay in (DELTA_MARGIN, pi - DELTA_MARGIN)
DELTA_MARGIN = 1e-3
#: smallest relative tolerance accepted: SciPy's own floor ``100 * eps`` (it clips smaller values silently)
MIN_RTOL = float(100 * np.finfo(float).eps)

#: singular-set threshold on |x3| and |x3 + x4| (pu)
POWER_EPS = 1e-6
#: a law's declared extra divisors (Controller.singular_denominators) must keep at least this
#: fraction of their magnitude at x_e; below it the run stops with status "singular"
LAW_SINGULAR_RATIO = 1e-2
#: network-resonance threshold: the run stops when the transfer reactance
#: X_1 + X_th - X_1 X_th (B_L - B_C) falls below XEQ_RATIO * (X_1 + X_th) (P_E 100x its no-SVC value)
XEQ_RATIO = 1e-2
#: floor of the budget of right-hand-side evaluations per simulation (a paper case needs ~500-5000);
#: the budget is ``bounds.nfev_budget(t_end) = max(MAX_NFEV, NFEV_PER_SECOND * t_end)``, so it grows
#: with the horizon; exhausting it stops the run with status "failed" and the message
#: "evaluation budget exhausted" (the run was stopped, not judged)
MAX_NFEV = bounds.NFEV_BUDGET_FLOOR
OPEN_LOOP = "open_loop"


# ------------------------------------------------------------ measurement models
def _network_x(net_p: PlantParameters, st: network.Stage, de: float, ws: float):
    x1c, xth, vth, bc = net_p.X1, st.X_th, st.V_th, net_p.B_C
    d0 = x1c + xth

    def xf(d, w, E, BL):
        s = E * vth * math.sin(d)
        x3 = s / d0
        return (d - de, w - ws, x3, s / (d0 - x1c * xth * (BL - bc)) - x3)
    return xf


def _measured(ctrl_p, plant_p, seg):
    return (_network_x(plant_p, seg.stage, ctrl_p.delta_e, ctrl_p.omega_s),
            network.stage_parameter_vector(ctrl_p, network.prefault(ctrl_p)))


def _nominal(ctrl_p, plant_p, seg):
    pre = network.prefault(ctrl_p)
    return (_network_x(ctrl_p, pre, ctrl_p.delta_e, ctrl_p.omega_s),
            network.stage_parameter_vector(ctrl_p, pre))


def _oracle(ctrl_p, plant_p, seg):
    return (_network_x(plant_p, seg.stage, ctrl_p.delta_e, ctrl_p.omega_s),
            network.stage_parameter_vector(ctrl_p, seg.stage, P_m=seg.pm_factor * plant_p.P_m))


#: name -> ``setup(controller_params, plant_params, segment) -> (x_of_state, law_parameter_vector)``
MEASUREMENTS = {"measured": _measured, "nominal": _nominal, "oracle": _oracle}
DEFAULT_MEASUREMENT = "measured"


@lru_cache(maxsize=None)
def _plant_function():
    from . import model
    from .codegen import compile_expressions
    return compile_expressions(model.physical_rhs(), [S.PHYS, (S.u_f, S.u_r), S.PARAM_ORDER], "math")


class _Stop(Exception):
    def __init__(self, status, message):
        super().__init__(message)
        self.status, self.message = status, message


def _resolve_controller(controller, gains):
    if controller is None or controller == OPEN_LOOP:
        return None
    if isinstance(controller, str):
        from .controllers import REGISTRY, get_controller
        check_choice("controller", controller, (OPEN_LOOP, *REGISTRY))
        return get_controller(controller, gains)
    from .controllers import Controller
    if not isinstance(controller, Controller):
        raise SmibInputError("controller", controller, "a registered name, 'open_loop', None or a Controller")
    return controller


def _resolve_limits(limits, plant_p):
    if limits is None or limits is False:
        return None
    if limits is True:
        return Limits.default(plant_p)
    if not isinstance(limits, Limits):
        raise SmibInputError("limits", limits, "None, False, True or a Limits")
    return limits


def simulate(scenario, controller=None, params=None, *, plant_params=None,
             measurement: str = DEFAULT_MEASUREMENT, limits=None, t_end=None,
             rtol: float = DEFAULT_RTOL, atol: float = DEFAULT_ATOL,
             dt_out: float = DEFAULT_DT_OUT, method: str = DEFAULT_METHOD, max_step: float = math.inf,
             gains=None, wall_budget: float | None = None) -> SimulationResult:
    """Simulate ``scenario`` under ``controller``.

    Parameters
    ----------
    scenario : Scenario or str
        A :class:`~smib_analysis.scenarios.Scenario` or a paper case name ("1", "2").
    controller : str, Controller or None
        A registry name, a controller instance, or ``None`` / ``"open_loop"``.
    params : PlantParameters, optional
        The controller's nominal parameters (default: the paper's).
    plant_params : PlantParameters, optional
        The simulated plant (default: ``params``).  It starts at its own equilibrium.
    measurement : {"measured", "nominal", "oracle"}
        What the controller receives (:data:`MEASUREMENTS`).
    limits : None, bool or Limits
        Actuator limits; ``True`` = :meth:`Limits.default`, ``None``/``False`` = off.
    t_end : float, optional
        Horizon (s), at most :data:`~smib_analysis.bounds.MAX_T_END`; default the scenario's.
    rtol, atol : float
        Integrator tolerances (atol in the states' units).  ``rtol`` must be at least
        :data:`MIN_RTOL` (SciPy would otherwise raise it silently to that floor).
    dt_out : float
        Output grid step (s); ``t_end / dt_out`` at most :data:`~smib_analysis.bounds.MAX_OUTPUT_SAMPLES`.
    method : str
        One of :data:`METHODS`.
    max_step : float
        Largest integrator step (s); default unbounded, else at least :data:`~smib_analysis.bounds.MIN_MAX_STEP`.
    gains : Gains, optional
        Gains when ``controller`` is a name.
    wall_budget : float, optional
        Wall-clock seconds the integration may take (default ``None``: unlimited; else in
        ``[MIN_TIME_BUDGET, MAX_TIME_BUDGET]`` of :mod:`smib_analysis.bounds`).  Past it the
        run stops with status ``"failed"`` and a message saying the budget was exhausted.
        The evaluation budget is :func:`smib_analysis.bounds.nfev_budget` of ``t_end``.

    Returns
    -------
    SimulationResult
        Never raises for a failed integration: see ``status`` and ``message``.
    """
    if isinstance(scenario, str):
        scenario = get_case(scenario)
    if not isinstance(scenario, Scenario):
        raise SmibInputError("scenario", scenario, "a Scenario or a case name")
    if t_end is not None:
        scenario = scenario.with_t_end(check_real("t_end", t_end, lo=0.0))
    ctrl_p = PlantParameters() if params is None else params
    plant_p = ctrl_p if plant_params is None else plant_params
    for name, p in (("params", ctrl_p), ("plant_params", plant_p)):
        if not isinstance(p, PlantParameters):
            raise SmibInputError(name, p, "a PlantParameters")
    check_choice("measurement", measurement, MEASUREMENTS)
    check_choice("method", method, METHODS)
    rtol = check_real("rtol", rtol, lo=MIN_RTOL, hi=1.0, lo_open=False)
    atol = check_real("atol", atol, lo=0.0)
    max_step = bounds.check_max_step(max_step)
    dt_out = check_real("dt_out", dt_out, lo=0.0, hi=scenario.t_end, hi_open=False)
    bounds.check_samples(scenario.t_end, dt_out, len(scenario.events))
    wall_budget = bounds.check_time_budget("wall_budget", wall_budget)
    ctrl = _resolve_controller(controller, gains)
    lim = _resolve_limits(limits, plant_p)
    eq = plant_p.equilibrium()
    if lim is not None and not (lim.uf_min <= eq.u_f <= lim.uf_max and lim.bl_min <= eq.B_L <= lim.bl_max):
        raise SmibInputError("limits", asdict(lim), f"bounds containing the equilibrium u_f0 = {eq.u_f!r}, B_L0 = {eq.B_L!r}")

    options = {
        "scenario": scenario.name, "controller": OPEN_LOOP if ctrl is None else ctrl.name,
        "label": "Open loop" if ctrl is None else ctrl.label,
        "gains": {} if ctrl is None else asdict(ctrl.gains), "measurement": measurement,
        "limits": None if lim is None else asdict(lim), "method": method, "rtol": rtol, "atol": atol,
        "dt_out": dt_out, "max_step": max_step, "t_end": scenario.t_end, "omega_s": plant_p.omega_s,
        "max_nfev": bounds.nfev_budget(scenario.t_end), "wall_budget": wall_budget,
        "params": ctrl_p.as_dict(), "plant_params": plant_p.as_dict(),
    }
    return _run(scenario, ctrl, ctrl_p, plant_p, measurement, lim, eq, rtol, atol, dt_out, method, options,
                max_step)


def _make_control(ctrl, ctrl_p, plant_p, seg, measurement, eq):
    """``(xf, control, margin)``: measurement, ``control(d, w, E, BL) -> (x, u_f_cmd, u_r)`` and
    ``margin(x) -> (value, description)`` of the law's declared divisors (``None`` if it declares none)."""
    xf, pc = MEASUREMENTS[measurement](ctrl_p, plant_p, seg)
    if ctrl is None:
        uf0, ur0 = eq.u_f, eq.u_r

        def control(d, w, E, BL):
            return xf(d, w, E, BL), uf0, ur0
        return xf, control, None
    law, k = ctrl.law_function(), ctrl.gains.values()
    T0, Tr = ctrl_p.T_d0, ctrl_p.T_r

    def control(d, w, E, BL):
        x = xf(d, w, E, BL)
        try:
            v1, v2 = law(x, pc, k)
        except (ZeroDivisionError, ValueError, OverflowError) as exc:
            raise _Stop("singular", f"controller law failed at x = {x}: {exc}") from None
        uf, ur = T0 * v1, Tr * v2
        if not (math.isfinite(uf) and math.isfinite(ur)):
            raise _Stop("singular", f"controller returned a non-finite input at x = {x}")
        return x, uf, ur
    return xf, control, _law_margin(ctrl, ctrl_p, pc, k)


def _law_margin(ctrl, ctrl_p, pc, k):
    """Smallest ``|d_i(x)| / |d_i(x_e)|`` over the law's declared divisors, minus :data:`LAW_SINGULAR_RATIO`."""
    dens = ctrl.denominator_function()
    if dens is None:
        return None
    names = [n for n, _ in ctrl.singular_denominators()]
    scale = [abs(v) for v in dens(ctrl_p.equilibrium().x, S.parameter_vector(ctrl_p), k)]

    def margin(x):
        try:
            vals = dens(x, pc, k)
        except (ZeroDivisionError, ValueError, OverflowError):
            return -1.0, names[0]
        ratios = [abs(v) / s if s > 0 else math.inf for v, s in zip(vals, scale)]
        i = min(range(len(ratios)), key=ratios.__getitem__)
        return ratios[i] - LAW_SINGULAR_RATIO, names[i]
    return margin


def _run(scenario, ctrl, ctrl_p, plant_p, measurement, lim, eq, rtol, atol, dt_out, method, options,
         max_step=np.inf):
    plant = _plant_function()
    counter = [0, 0]  # right-hand-side evaluations, limit switches
    ws = plant_p.omega_s  # omega is integrated as omega - omega_s (see the module docstring)
    y = np.array([eq.delta, 0.0, eq.E, eq.B_L])
    grid = np.arange(0.0, scenario.t_end + 0.5 * dt_out, dt_out)
    grid = grid[grid < scenario.t_end]
    parts, seg_info, modes = [], [], []
    status, message, t_stop = "ok", "reached t_end", 0.0
    wall = time.perf_counter()
    budget = (options["max_nfev"], options["wall_budget"], wall + (options["wall_budget"] or math.inf))
    solver_kw = dict(method=method, rtol=rtol, atol=atol, max_step=max_step)
    segs = scenario.segments(plant_p)
    for iseg, seg in enumerate(segs):
        pp = network.stage_parameter_vector(plant_p, seg.stage, P_m=seg.pm_factor * plant_p.P_m)
        xf, control, margin = _make_control(ctrl, ctrl_p, plant_p, seg, measurement, eq)
        seg_info.append({"t0": seg.t0, "t1": seg.t1, "stage": seg.stage.name, "V_th": seg.stage.V_th,
                         "X_th": seg.stage.X_th, "P_m": seg.pm_factor * plant_p.P_m,
                         "location": seg.stage.location, "reactance": seg.stage.reactance})
        events = _make_events(xf, ctrl is not None, plant_p, seg.stage, ws, margin)
        stop = _check_start(events, seg.t0, y)
        pieces = []
        if stop is None:
            pieces, stop = _integrate(plant, control, pp, lim, ws, counter, events, seg, y, solver_kw, budget)
        if pieces:
            t_end_seg = pieces[-1][1]
            ts = np.concatenate(([seg.t0], grid[(grid > seg.t0) & (grid < t_end_seg)], [t_end_seg]))
            ys = _evaluate_pieces(pieces, ts)
            y = np.array(pieces[-1][4], float)
            modes += [(p[0], p[1], p[5]) for p in pieces]
        else:
            t_end_seg, ts, ys = seg.t0, np.array([seg.t0]), y[None, :].copy()
        ys = ys.copy()
        ys[:, 1] += ws
        parts.append(_sample(iseg, ts, ys, control, lim, plant_p, seg.stage))
        t_stop = t_end_seg
        if stop is not None:
            if stop[2] is not None:  # when it happened (inside a step, or the event time)
                t_stop = stop[2]
            status = stop[0]
            message = (f"{stop[1]} in segment {iseg} (stage {seg.stage.name!r}, "
                       f"{seg.t0:g} s to {seg.t1:g} s) at t = {t_stop:.6g} s")
            break
    out = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    options = dict(options, wall_time_s=time.perf_counter() - wall)
    if lim is not None:
        options["limit_switches"] = counter[1]
    return SimulationResult(
        t=out["t"], segment=out["segment"].astype(int), states=out["states"], x=out["x"],
        u_f=out["u_f"], u_f_cmd=out["u_f_cmd"], u_r=out["u_r"], P_E=out["P_E"], P_e=out["P_e"],
        P_svc=out["P_svc"], V_t=out["V_t"], segments=seg_info,
        events=[e.as_dict() for e in scenario.events], options=options, status=status, message=message,
        t_stop=t_stop, limit_time={} if lim is None else limit_time_of_modes(modes),
        equilibrium={"delta": eq.delta, "omega": eq.omega, "E": eq.E, "B_L": eq.B_L, "u_f": eq.u_f,
                     "u_r": eq.u_r, "V_t": eq.V_t, "P_E": eq.P_E},
        nfev=counter[0])


def _integrate(plant, control, pp, lim, ws, counter, events, seg, y, solver_kw, budget=(MAX_NFEV, None, math.inf)):
    """Integrate one scenario segment; returns ``(pieces, stop)``.

    ``pieces``: ``[(t_a, t_b, dense solution, y_a, y_b, limit mode)]``, one per solve_ivp
    call (one without limits; with limits one per actuator mode of
    :class:`smib_analysis.saturation.Hybrid`, restarted at every switch so that no step
    crosses a kink or jump of the right-hand side).  ``stop`` is ``None`` or
    ``(status, message, t)``.  ``budget``: ``(evaluations, wall seconds or None, perf_counter deadline)``.
    """
    max_nfev, wall_s, deadline = budget
    clock = time.perf_counter
    last_t = [math.nan]  # time of the latest call, reported when the integration stops inside a step
    isfinite = math.isfinite

    def before(t, y_):
        last_t[0] = t
        counter[0] += 1
        if counter[0] > max_nfev:
            raise _Stop("failed", f"evaluation budget exhausted: more than {max_nfev} right-hand-side evaluations "
                                  "(smib_analysis.bounds.nfev_budget of t_end); stopped, not judged")
        if counter[0] % 32 == 0 and clock() > deadline:
            raise _Stop("failed", f"wall-clock budget exhausted: wall_budget = {wall_s!r} s; stopped, not judged")

    def after(dy, y_):
        if not all(map(isfinite, dy)):
            raise _Stop("failed", f"non-finite derivative at state {tuple(map(float, y_))}")

    hybrid = None if lim is None else Hybrid(lim, plant, control, pp, ws)
    t, pieces = seg.t0, []
    try:
        if hybrid is None:
            mode, switching = None, []
            rhs = _make_rhs(plant, control, pp, ws, before, after)
        else:
            mode, y = hybrid.initial_mode(y)
        while True:
            if hybrid is not None:
                switching = hybrid.events(mode)
                rhs = hybrid.rhs(mode, before, after)
            sol = solve_ivp(rhs, (t, seg.t1), y, dense_output=True, events=events + switching, **solver_kw)
            if sol.t.size >= 2:
                pieces.append((float(sol.t[0]), float(sol.t[-1]), sol.sol, sol.y[:, 0].copy(),
                               sol.y[:, -1].copy(), mode))
            stop = _interpret(sol, events)
            if stop is not None or sol.status != 1:
                return pieces, stop
            fired = [i for i, te in enumerate(sol.t_events[len(events):]) if len(te)]
            counter[1] += 1
            if counter[1] > MAX_LIMIT_SWITCHES:
                return pieces, ("failed", f"more than MAX_LIMIT_SWITCHES = {MAX_LIMIT_SWITCHES} actuator-limit "
                                          "switches (chattering at a bound)", float(sol.t[-1]))
            t = float(sol.t[-1])
            mode, y = hybrid.switch(switching[fired[0]], sol.y[:, -1])
    except _Stop as exc:  # raised inside a step: the samples end where the last piece ended
        return pieces, (exc.status, exc.message, last_t[0])
    except (ValueError, ArithmeticError) as exc:  # e.g. SciPy's event root finding on a blown-up state
        return pieces, ("failed", f"integrator failed: {type(exc).__name__}: {exc}", last_t[0])


def _evaluate_pieces(pieces, ts):
    """States at the times ``ts`` from the pieces' dense output (exact states at the piece ends)."""
    ys = np.empty((len(ts), 4))
    for ta, tb, sol, ya, yb, _ in pieces:
        sel = (ts >= ta) & (ts <= tb)
        if sel.any():
            ys[sel] = sol(ts[sel]).T
        ys[ts == ta] = ya
        ys[ts == tb] = yb
    return ys


def _make_rhs(plant, control, pp, ws, before, after):
    """Right-hand side without limits (``before`` / ``after``: the evaluation budget and finiteness checks)."""
    def rhs(t, y):
        before(t, y)
        d, dw, E, BL = y
        w = dw + ws
        _, uf, ur = control(d, w, E, BL)
        dy = plant((d, w, E, BL), (uf, ur), pp)
        after(dy, y)
        return dy
    return rhs


_EVENT_REASONS = ("lost_synchronism", "lost_synchronism", "resonance", "singular", "singular")


def _make_events(xf, closed_loop, plant_p, st, ws, margin=None):
    def low(t, y):
        return y[0] - DELTA_MARGIN

    def high(t, y):
        return (math.pi - DELTA_MARGIN) - y[0]

    x1c, xth, bc = plant_p.X1, st.X_th, plant_p.B_C
    xeq_min = XEQ_RATIO * (x1c + xth)

    def resonance(t, y):
        return (x1c + xth - x1c * xth * (y[3] - bc)) - xeq_min

    def sing(t, y):
        x = xf(y[0], y[1] + ws, y[2], y[3])
        return min(abs(x[2]), abs(x[2] + x[3])) - POWER_EPS

    def law_sing(t, y):
        return margin(xf(y[0], y[1] + ws, y[2], y[3]))[0]

    law_sing.describe = lambda y: margin(xf(y[0], y[1] + ws, y[2], y[3]))[1]
    evs = [low, high, resonance] + ([sing] if closed_loop else []) + ([law_sing] if margin else [])
    for e in evs:
        e.terminal = True
    return evs


def _describe(events, i, y):
    if hasattr(events[i], "describe"):  # a divisor the law declared (Controller.singular_denominators)
        return (f"controller singular set reached: {events[i].describe(y)} fell below "
                f"{LAW_SINGULAR_RATIO:g} of its value at x_e")
    if i < 2:
        return f"loss of synchronism: delta = {y[0]:.6g} rad left ({DELTA_MARGIN:g}, pi - {DELTA_MARGIN:g})"
    if i == 2:
        return (f"network resonance: X_1 + X_th - X_1 X_th (B_L - B_C) < {XEQ_RATIO:g} (X_1 + X_th) "
                f"at B_L = {y[3]:.6g} pu")
    return f"controller singular set reached: |x3| or |x3 + x4| < {POWER_EPS:g} pu"


def _check_start(events, t0, y):
    for i, ev in enumerate(events):
        if ev(t0, y) <= 0.0:
            return (_EVENT_REASONS[i], _describe(events, i, y), None)
    return None


def _interpret(sol, events):
    if sol.status == -1:
        return ("failed", f"integrator failed: {sol.message}", None)
    if sol.status == 1:
        for i, te in enumerate(sol.t_events[:len(events)]):  # the stopping events (not limit switches)
            if len(te):
                return (_EVENT_REASONS[i], _describe(events, i, sol.y_events[i][0]), float(te[0]))
    return None


def _sample(iseg, ts, ys, control, lim, plant_p, st):
    """Outputs on the samples: the controller's x and inputs, the actual stage's powers and V_t.

    Samples where the state is not finite or the law is undefined (the singular set) are dropped,
    so that no returned array holds NaN or inf; the result's message says where the run stopped.
    """
    n = len(ts)
    xs = np.empty((n, 4))
    ufc, ur = np.empty(n), np.empty(n)
    keep = np.isfinite(ys).all(axis=1)
    BLe = ys[:, 3] if lim is None else np.clip(ys[:, 3], lim.bl_min, lim.bl_max)
    for i in np.flatnonzero(keep):
        try:
            x, ufc[i], ur[i] = control(ys[i, 0], ys[i, 1], ys[i, 2], BLe[i])
        except _Stop:
            keep[i] = False
            continue
        xs[i] = x
        keep[i] = math.isfinite(ufc[i]) and math.isfinite(ur[i]) and all(map(math.isfinite, x))
    if not keep.all():
        ts, ys, xs, ufc, ur, BLe, n = ts[keep], ys[keep], xs[keep], ufc[keep], ur[keep], BLe[keep], int(keep.sum())
    uf = ufc if lim is None else np.clip(ufc, lim.uf_min, lim.uf_max)
    if lim is not None:  # the held state: excursions past a bound are O(atol) integration error
        ys[:, 3] = BLe
    d, E = ys[:, 0], ys[:, 2]
    pE = network.electrical_power(plant_p, st, d, E, BLe)
    pe = network.excitation_power(plant_p, st, d, E)
    return {"t": ts, "segment": np.full(n, iseg), "states": ys, "x": xs, "u_f": uf, "u_f_cmd": ufc,
            "u_r": ur, "P_E": pE, "P_e": pe, "P_svc": pE - pe,
            "V_t": network.svc_bus_voltage(plant_p, st, d, E, BLe)}
