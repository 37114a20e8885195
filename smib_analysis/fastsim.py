"""Fast simulation paths for the studies: batched (numpy, many lanes) and scalar (math), on fused right-hand sides.

Both paths integrate the same plant, measurement models and network stages as
:func:`smib_analysis.simulate.simulate` (states ``delta`` (rad), ``omega - omega_s``
(rad/s), ``E``, ``B_L`` (pu)), with the fused closed-loop right-hand sides of
:mod:`smib_analysis.fused` (one generated function per controller and
measurement, compiled once per process).

:func:`integrate_batch` -- explicit Dormand-Prince 5(4) (the tableau of
:class:`scipy.integrate.RK45`, with its error norm and step-size rule), vectorised
over *lanes*: every lane has its own time, step size, event schedule, parameter
vectors and initial state, so a lane's trajectory does not depend on the other
lanes in the batch (the same elementwise arithmetic as a batch of one).  Steps
never cross a lane's event (they are clamped to end on it).  After every
accepted step a lane stops with a status (:data:`STATUS_NAMES`):

``lost_synchronism``  ``delta`` left ``(DELTA_MARGIN, pi - DELTA_MARGIN)``;
``resonance``         the transfer reactance fell below ``XEQ_RATIO (X_1 + X_th)``;
``singular``          closed loop only: ``|x3|`` or ``|x3 + x4|`` below ``POWER_EPS``;
``failed``            a non-finite state or the step size underflowed;
``budget``            the lane used more than ``max_steps`` step attempts (default
                      ``bounds.nfev_budget(t_end) // 7``: the evaluation budget of ``simulate``,
                      growing with the horizon): stopped, not judged;
``settled``           (only when a band is given) after the lane's last event the
                      state is within ``band`` of ``target`` componentwise;
``ok``                reached ``t_end``.

(the thresholds are those of :mod:`smib_analysis.simulate`).  Unlike
``simulate``, a stop is detected at the end of the step that crosses it, not
located by root finding (the stop time is within one step).  Samples on a
common output grid come from the method's 4th-order dense output.

:func:`simulate_scalar` -- one scenario with the ``math`` fused right-hand side and
:func:`scipy.integrate.solve_ivp` (LSODA, the tolerances of ``simulate``), for the
bisections of :mod:`smib_analysis.studies.cct` where lanes cannot be batched.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import RK45, solve_ivp

from . import bounds, fused, network
from .simulate import DELTA_MARGIN, MAX_NFEV, POWER_EPS, XEQ_RATIO

__all__ = ["integrate_batch", "BatchResult", "STATUS_NAMES", "lanes_for", "simulate_batch", "simulate_scalar",
           "ScalarResult", "resolve", "run_to_verdict", "MAX_STEPS"]

#: status code -> name (codes are stored in :attr:`BatchResult.status`)
STATUS_NAMES = ("ok", "settled", "lost_synchronism", "resonance", "singular", "failed", "budget")
_OK, _SETTLED, _LOST, _RES, _SING, _FAIL, _BUDGET = range(7)
#: step attempts per lane of a horizon up to 10 s before it stops with status "budget": 7 evaluations
#: each, so the budget matches simulate's MAX_NFEV right-hand-side evaluations; longer horizons get
#: ``bounds.nfev_budget(t_end) // 7``
MAX_STEPS = MAX_NFEV // 7
_RUN = -1
_A, _B, _C, _E, _P = RK45.A, RK45.B, RK45.C, RK45.E, RK45.P
_IX = {s: i for i, s in enumerate(__import__("smib_analysis.symbols", fromlist=["PARAM_ORDER"]).PARAM_ORDER)}


@dataclass
class BatchResult:
    """Results of :func:`integrate_batch` for ``n`` lanes.

    Attributes
    ----------
    status : ndarray of int (n,)
        Index into :data:`STATUS_NAMES`.
    t_stop : ndarray (n,)
        Time reached (s).
    y : ndarray (n, 4)
        Final state ``(delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))``.
    grid : ndarray (G,) or None
        Output times (s).
    samples : ndarray (n, G, 4) or None
        States on ``grid`` (``nan`` after a lane stopped).
    nfev : int
        Right-hand-side evaluations (lane-evaluations summed over lanes).
    """

    status: np.ndarray
    t_stop: np.ndarray
    y: np.ndarray
    grid: np.ndarray | None
    samples: np.ndarray | None
    nfev: int

    @property
    def status_names(self) -> list[str]:
        """The status of every lane by name."""
        return [STATUS_NAMES[s] for s in self.status]

    @property
    def stable(self) -> np.ndarray:
        """``True`` where the lane reached ``t_end`` or settled."""
        return (self.status == _OK) | (self.status == _SETTLED)


def _eval(fn, y, pp, pc, k):
    """``(derivatives (n, 4), diagnostics (n, 3))`` of the fused function on lanes."""
    out = np.array(np.broadcast_arrays(*fn(y.T, pp.T, pc.T, k.T))).T
    return out[:, :4], out[:, 4:]


def integrate_batch(fn, y0, events, pp, pc, k, t_end, *, rtol=1e-8, atol=1e-10, grid=None, closed=True,
                    band=None, target=None, max_step=math.inf, h0=1e-3, max_steps=None) -> BatchResult:
    """Integrate ``n`` lanes of the fused right-hand side ``fn`` (see the module docstring).

    Parameters
    ----------
    fn : callable
        :func:`smib_analysis.fused.closed_loop_function` with ``modules="numpy"``.
    y0 : array (n, 4)
        Initial states (rad, rad/s, pu, pu).
    events : array (n, m)
        Each lane's event times (s), increasing, padded with ``inf``.
    pp, pc : arrays (n, m + 1, P)
        Plant-stage and controller parameter vectors of each segment.
    k : array (n, nk)
        Each lane's gains (or ``(u_f0, u_r0)`` (pu) for the open loop).
    t_end : float
        Horizon (s).
    rtol, atol : float
        Tolerances of the local error (atol in the states' units).
    grid : array, optional
        Output times (s) in ``[0, t_end]``.
    closed : bool
        Closed loop: apply the singular-set test on the diagnostics ``x3``, ``x3 + x4``.
    band, target : arrays (4,) and (n, 4), optional
        Settling band (rad, rad/s, pu, pu) and the lanes' targets.
    max_step, h0 : float
        Largest and initial step (s).
    max_steps : int, optional
        Step attempts per lane before it stops with status ``budget``; default
        ``bounds.nfev_budget(t_end) // 7`` (grows with the horizon).
    """
    if max_steps is None:
        max_steps = bounds.nfev_budget(t_end) // 7
    y = np.array(y0, float).copy()
    n, m = y.shape[0], np.shape(events)[1]
    events = np.asarray(events, float)
    tn_all = np.minimum(np.concatenate([events, np.full((n, 1), float(t_end))], axis=1), float(t_end))
    t = np.zeros(n)
    h = np.full(n, min(h0, max_step))
    seg = np.zeros(n, int)
    status = np.full(n, _RUN)
    last_seg = (np.isfinite(events) & (events < t_end)).sum(axis=1)
    G = None if grid is None else np.asarray(grid, float)
    samples = None if G is None else np.full((n, G.size, 4), np.nan)
    gnext = np.zeros(n, int)
    steps = np.zeros(n, int)
    if G is not None:
        at0 = G <= 0.0
        samples[:, at0] = y[:, None, :]
        gnext[:] = int(at0.sum())
    ar = np.arange(n)
    with np.errstate(all="ignore"):
        k = np.asarray(k, float)
        F = _eval(fn, y, pp[ar, seg], pc[ar, seg], k)[0]
        nfev = n
        act = ar.copy()
        K = np.empty((7, n, 4))
        while act.size:
            ya, ta, sa = y[act], t[act], seg[act]
            ppa, pca, ka = pp[act, sa], pc[act, sa], k[act]
            tn = tn_all[act, sa]
            ha = np.minimum(h[act], tn - ta)
            hit = ha >= tn - ta
            Ka = K[:, :act.size]
            Ka[0] = F[act]
            hc = ha[:, None]
            for s in range(1, 6):
                ys = ya + hc * np.tensordot(_A[s, :s], Ka[:s], axes=(0, 0))
                Ka[s] = _eval(fn, ys, ppa, pca, ka)[0]
            yn = ya + hc * np.tensordot(_B, Ka[:6], axes=(0, 0))
            Ka[6], diag = _eval(fn, yn, ppa, pca, ka)
            nfev += 6 * act.size
            err = hc * np.tensordot(_E, Ka, axes=(0, 0))
            scale = atol + rtol * np.maximum(np.abs(ya), np.abs(yn))
            en = np.sqrt(np.mean((err / scale) ** 2, axis=1))
            ok = en < 1.0
            bad = ~np.isfinite(en)
            fac = np.where(en == 0.0, 10.0, 0.9 * np.where(en > 0, en, 1.0) ** -0.2)
            fac = np.where(ok, np.clip(fac, 0.2, 10.0), np.clip(fac, 0.2, 1.0))
            fac = np.where(bad, 0.2, fac)
            h[act] = np.minimum(ha * fac, max_step)
            acc = act[ok]
            if acc.size:
                tnew = np.where(hit[ok], tn[ok], ta[ok] + ha[ok])
                if G is not None:
                    _dense(samples, G, gnext, acc, ta[ok], ha[ok], ya[ok], Ka[:, ok], tnew)
                y[acc], t[acc], F[acc] = yn[ok], tnew, Ka[6, ok]
                crossed = hit[ok]
                # stops
                d = yn[ok, 0]
                sg = seg[acc]
                st = np.full(acc.size, _RUN)
                st[~np.all(np.isfinite(yn[ok]), axis=1)] = _FAIL
                dg = diag[ok]
                st[(st == _RUN) & (dg[:, 2] < 0.0)] = _RES
                st[(st == _RUN) & ((d <= DELTA_MARGIN) | (d >= math.pi - DELTA_MARGIN))] = _LOST
                if closed:
                    sing = (np.abs(dg[:, 0]) < POWER_EPS) | (np.abs(dg[:, 1]) < POWER_EPS)
                    st[(st == _RUN) & (sing | ~np.all(np.isfinite(dg), axis=1))] = _SING
                if band is not None:
                    inb = np.all(np.abs(yn[ok] - target[acc]) <= band, axis=1) & (sg >= last_seg[acc])
                    st[(st == _RUN) & inb] = _SETTLED
                fin = crossed & (tn[ok] >= t_end)
                st[(st == _RUN) & fin] = _OK
                status[acc] = st
                # segment switch: new parameters, new first stage
                sw = acc[(st == _RUN) & crossed]
                if sw.size:
                    seg[sw] += 1
                    F[sw] = _eval(fn, y[sw], pp[sw, seg[sw]], pc[sw, seg[sw]], k[sw])[0]
                    nfev += sw.size
            steps[act] += 1
            status[act[(steps[act] > max_steps) & (status[act] == _RUN)]] = _BUDGET
            rej = act[bad | (~ok & (h[act] < 1e-14 * np.maximum(1.0, t[act])))]
            status[rej] = _FAIL
            act = act[status[act] == _RUN]
    return BatchResult(status=status, t_stop=t, y=y, grid=G, samples=samples, nfev=int(nfev))


def _sym(name):
    from . import symbols as S
    return getattr(S, name)


def _dense(samples, G, gnext, acc, t0, h, y0, K, t1):
    """Fill grid samples in ``(t0, t1]`` of the accepted lanes from the RK45 dense output."""
    Q = np.einsum("sni,sj->nij", K, _P)  # (na, 4, 4)
    g = gnext[acc]
    while True:
        gi = np.minimum(g, G.size - 1)
        need = (g < G.size) & (G[gi] <= t1 + 1e-12 * np.maximum(1.0, np.abs(t1)))
        if not need.any():
            break
        idx = np.nonzero(need)[0]
        th = (G[gi[idx]] - t0[idx]) / h[idx]
        pw = np.stack([th, th ** 2, th ** 3, th ** 4], axis=1)  # (k, 4)
        samples[acc[idx], gi[idx]] = y0[idx] + h[idx, None] * np.einsum("nij,nj->ni", Q[idx], pw)
        g[idx] += 1
    gnext[acc] = g


# ------------------------------------------------------------------ lanes
def resolve(controller, gains=None):
    """A controller instance (or ``None`` for the open loop) from a name, instance or ``None``/``"open_loop"``."""
    from .simulate import _resolve_controller
    return _resolve_controller(controller, gains)


def _law_vector(ctrl_p, plant_p, seg, measurement):
    if measurement == "oracle":
        return network.stage_parameter_vector(ctrl_p, seg.stage, P_m=seg.pm_factor * plant_p.P_m)
    return network.stage_parameter_vector(ctrl_p, network.prefault(ctrl_p))


def lanes_for(scenarios, plants, ctrl, ctrl_p, measurement="measured", u0=None):
    """``(events, pp, pc, k)`` arrays for :func:`integrate_batch`, one lane per (scenario, plant) pair.

    ``k`` (n, nk) holds the gains for a closed loop; for the open loop (``ctrl=None``)
    ``u0`` = ``(u_f, u_r)`` (pu) or, by default, each plant's equilibrium inputs.
    """
    segs = [sc.segments(pl) for sc, pl in zip(scenarios, plants)]
    m = max(len(s) for s in segs) - 1
    n, P = len(segs), len(_IX)
    events, pp, pc = np.full((n, m), np.inf), np.empty((n, m + 1, P)), np.empty((n, m + 1, P))
    for i, (ss, pl) in enumerate(zip(segs, plants)):
        for j in range(m + 1):
            sgm = ss[min(j, len(ss) - 1)]
            if 0 < j < len(ss):
                events[i, j - 1] = sgm.t0
            pp[i, j] = network.stage_parameter_vector(pl, sgm.stage, P_m=sgm.pm_factor * pl.P_m)
            pc[i, j] = _law_vector(ctrl_p, pl, sgm, measurement)
    if ctrl is not None:
        k = np.tile(np.asarray(ctrl.gains.values(), float), (n, 1))
    elif u0 is not None:
        k = np.tile(np.asarray(u0, float), (n, 1))
    else:
        k = np.array([[e.u_f, e.u_r] for e in (pl.equilibrium() for pl in plants)])
    return events, pp, pc, k


def simulate_batch(scenarios, controller=None, params=None, plant_params=None, *, measurement="measured",
                   y0=None, t_end=None, rtol=1e-8, atol=1e-10, dt_out=None, band=None, target=None,
                   gains=None, u0=None) -> BatchResult:
    """Simulate many scenarios (and plants) under one controller in one vectorised integration.

    Parameters
    ----------
    scenarios : list of Scenario
        One per lane (their event times may differ).
    controller : str, Controller or None
        Registry name / instance / ``None`` or ``"open_loop"``.
    params : PlantParameters, optional
        The controller's nominal parameters (default: the paper's).
    plant_params : list of PlantParameters, optional
        One plant per lane (default: ``params`` for every lane).
    y0 : array (n, 4), optional
        Initial states (rad, rad/s deviation, pu, pu); default each plant's equilibrium.
    t_end : float, optional
        Horizon (s); default the first scenario's.
    dt_out : float, optional
        Output grid step (s); ``None`` for no samples.
    band, target : see :func:`integrate_batch`.
    u0 : (float, float), optional
        Open loop only: the constant ``(u_f, u_r)`` (pu); default each plant's equilibrium inputs.
    """
    from .parameters import PlantParameters
    ctrl = resolve(controller, gains)
    ctrl_p = PlantParameters() if params is None else params
    n = len(scenarios)
    plants = [ctrl_p] * n if plant_params is None else list(plant_params)
    events, pp, pc, k = lanes_for(scenarios, plants, ctrl, ctrl_p, measurement, u0)
    if y0 is None:
        y0 = np.array([[e.delta, 0.0, e.E, e.B_L] for e in (pl.equilibrium() for pl in plants)])
    t_end = scenarios[0].t_end if t_end is None else float(t_end)
    fn = fused.closed_loop_function(ctrl, measurement, "numpy")
    grid = None if dt_out is None else _grid(t_end, dt_out)
    return integrate_batch(fn, y0, events, pp, pc, k, t_end, rtol=rtol, atol=atol, grid=grid, closed=ctrl is not None,
                           band=band, target=target)


def _grid(t_end, dt_out):
    g = np.arange(0.0, t_end + 0.5 * dt_out, dt_out)
    return g[g <= t_end + 1e-12]


# ------------------------------------------------------------------ scalar path
@dataclass
class ScalarResult:
    """One scalar run (:func:`simulate_scalar`).

    Attributes
    ----------
    status : str
        One of :data:`STATUS_NAMES`.
    t_stop : float
        Time reached (s).
    y : ndarray (4,)
        Final state ``(delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))``.
    t, samples : ndarray (G,), (G, 4) or None
        States on the output grid, when ``dt_out`` was given (``nan`` after a stop).
    nfev : int
    """

    status: str
    t_stop: float
    y: np.ndarray
    t: np.ndarray | None
    samples: np.ndarray | None
    nfev: int

    @property
    def stable(self) -> bool:
        """``True`` for ``ok`` or ``settled``."""
        return self.status in ("ok", "settled")


def _scalar_events(fn, pp, pc, k, closed, band, target):
    def low(t, y):
        return y[0] - DELTA_MARGIN

    def high(t, y):
        return (math.pi - DELTA_MARGIN) - y[0]

    def diag(y):
        try:
            return fn(y, pp, pc, k)[4:]
        except (ZeroDivisionError, ValueError, OverflowError):
            return (0.0, 0.0, -1.0)

    def res(t, y):
        return diag(y)[2]

    evs = [(low, "lost_synchronism"), (high, "lost_synchronism"), (res, "resonance")]
    if closed:
        def sing(t, y):
            d = diag(y)
            return min(abs(d[0]), abs(d[1])) - POWER_EPS
        evs.append((sing, "singular"))
    if band is not None:
        def settle(t, y):
            return max(abs(y[i] - target[i]) / band[i] for i in range(4)) - 1.0
        evs.append((settle, "settled"))
    for e, _ in evs:
        e.terminal = True
    return evs


class _Stop(Exception):
    pass


def _setup(scenario, ctrl, plant_p, measurement, y0, u0):
    fn = fused.closed_loop_function(ctrl, measurement, "math")
    eq = plant_p.equilibrium()
    y = np.array([eq.delta, 0.0, eq.E, eq.B_L] if y0 is None else y0, float)
    k = ctrl.gains.values() if ctrl is not None else (tuple(u0) if u0 is not None else (eq.u_f, eq.u_r))
    return fn, y, tuple(k), scenario.segments(plant_p)


def simulate_scalar(scenario, ctrl, ctrl_p, plant_p, *, measurement="measured", y0=None, u0=None,
                    rtol=1e-8, atol=1e-10, dt_out=None, band=None, target=None, method="LSODA",
                    freeze=None) -> ScalarResult:
    """One scenario with the ``math`` fused right-hand side and :func:`scipy.integrate.solve_ivp` (events located).

    Parameters
    ----------
    scenario : Scenario
    ctrl : Controller or None
        An instance (see :func:`resolve`) or ``None`` for the open loop.
    ctrl_p, plant_p : PlantParameters
        Controller's nominal and the simulated plant's parameters.
    y0 : sequence of 4 floats, optional
        Initial state (rad, rad/s deviation, pu, pu); default the plant's equilibrium.
    u0 : (float, float), optional
        Open loop: constant ``(u_f, u_r)`` (pu); default the plant's equilibrium inputs.
    band, target : sequences of 4 floats, optional
        Stop as ``settled`` once, in the last segment, ``|y - target| <= band`` componentwise.
    freeze : sequence of int, optional
        State indices held constant (e.g. ``(2, 3)``: constant ``E`` and ``B_L``, the
        classical model used by the CCT cross-checks).
    """
    fn, y, k, segs = _setup(scenario, ctrl, plant_p, measurement, y0, u0)
    grid = None if dt_out is None else _grid(scenario.t_end, dt_out)
    samples = None if grid is None else np.full((grid.size, 4), np.nan)
    frozen = tuple(freeze or ())
    nfev, status, t_stop = 0, "ok", 0.0
    for iseg, sgm in enumerate(segs):
        pp = network.stage_parameter_vector(plant_p, sgm.stage, P_m=sgm.pm_factor * plant_p.P_m)
        pc = _law_vector(ctrl_p, plant_p, sgm, measurement)
        last = iseg == len(segs) - 1
        evs = _scalar_events(fn, pp, pc, k, ctrl is not None, band if last else None, target)

        def rhs(t, yy, pp=pp, pc=pc):
            try:
                d = fn(yy, pp, pc, k)[:4]
            except (ZeroDivisionError, ValueError, OverflowError):
                raise _Stop from None
            for i in frozen:
                d[i] = 0.0
            return d
        try:
            sol = solve_ivp(rhs, (sgm.t0, sgm.t1), y, method=method, rtol=rtol, atol=atol,
                            events=[e for e, _ in evs], dense_output=grid is not None)
        except _Stop:
            status = "singular" if ctrl is not None else "failed"
            break
        nfev += sol.nfev
        if grid is not None:
            sel = (grid >= sgm.t0) & (grid <= sol.t[-1]) if iseg == 0 else (grid > sgm.t0) & (grid <= sol.t[-1])
            if sel.any():
                samples[sel] = sol.sol(grid[sel]).T
        y, t_stop = sol.y[:, -1].copy(), float(sol.t[-1])
        if sol.status == -1 or not np.all(np.isfinite(y)):
            status = "failed"
            break
        if sol.status == 1:
            status = next(name for (e, name), te in zip(evs, sol.t_events) if len(te))
            break
    return ScalarResult(status=status, t_stop=t_stop, y=y, t=grid, samples=samples, nfev=nfev)


def run_to_verdict(scenario, ctrl, ctrl_p, plant_p, *, measurement="measured", y0=None, u0=None,
                   rtol=1e-7, atol=1e-9, band=None, target=None, freeze=None, max_steps=None,
                   delta_low=DELTA_MARGIN) -> ScalarResult:
    """Integrate until a stop, ``settled`` or ``t_end`` with DOPRI5 (Fortran, :class:`scipy.integrate.ode`).

    The stop tests of :func:`integrate_batch` (same statuses, same thresholds) run
    after every accepted step through the integrator's ``solout`` callback, so a
    run ends as soon as its verdict is known.  No output grid.  Parameters as
    :func:`simulate_scalar`; ``delta_low`` (rad) replaces the lower synchronism bound
    ``DELTA_MARGIN`` (the classical model of :mod:`smib_analysis.studies.cct` uses
    ``-pi + DELTA_MARGIN``: an undamped back swing below 0 is not a pole slip).  ``max_steps``:
    DOPRI5 steps per segment (default ``max(200000, bounds.nfev_budget(duration) // 6)``);
    exceeding it stops the run with status ``budget``.
    """
    from scipy.integrate import ode
    fn, y, k, segs = _setup(scenario, ctrl, plant_p, measurement, y0, u0)
    frozen = tuple(freeze or ())
    closed = ctrl is not None
    nfev = [0]
    state = {"status": None}
    lo, hi = delta_low, math.pi - DELTA_MARGIN
    t_stop = 0.0
    for iseg, sgm in enumerate(segs):
        pp = network.stage_parameter_vector(plant_p, sgm.stage, P_m=sgm.pm_factor * plant_p.P_m)
        pc = _law_vector(ctrl_p, plant_p, sgm, measurement)
        check_band = band is not None and iseg == len(segs) - 1

        def rhs(t, yy, pp=pp, pc=pc):
            nfev[0] += 1
            try:
                d = fn(yy, pp, pc, k)[:4]
            except (ZeroDivisionError, ValueError, OverflowError):
                state["status"] = state["status"] or ("singular" if closed else "failed")
                return [0.0, 0.0, 0.0, 0.0]
            for i in frozen:
                d[i] = 0.0
            return d

        def solout(t, yy, pp=pp, pc=pc, check_band=check_band):
            if state["status"] is not None:
                return -1
            d0 = yy[0]
            st = None
            if not (d0 == d0 and abs(yy[1]) < 1e12 and abs(yy[2]) < 1e12 and abs(yy[3]) < 1e12):
                st = "failed"
            elif d0 <= lo or d0 >= hi:
                st = "lost_synchronism"
            else:
                try:
                    dg = fn(yy, pp, pc, k)[4:]
                except (ZeroDivisionError, ValueError, OverflowError):
                    dg = (0.0, 0.0, 1.0)
                if dg[2] < 0.0:
                    st = "resonance"
                elif closed and (abs(dg[0]) < POWER_EPS or abs(dg[1]) < POWER_EPS):
                    st = "singular"
                elif check_band and all(abs(yy[i] - target[i]) <= band[i] for i in range(4)):
                    st = "settled"
            if st is not None:
                state["status"] = st
                return -1
            return 0
        nsteps = max_steps or max(200000, bounds.nfev_budget(sgm.t1 - sgm.t0) // 6)
        r = ode(rhs).set_integrator("dopri5", rtol=rtol, atol=atol, nsteps=nsteps)
        r.set_solout(solout)
        r.set_initial_value(y, sgm.t0)
        r.integrate(sgm.t1)
        y, t_stop = np.array(r.y, float), float(r.t)
        if state["status"] is not None:
            break
        if not r.successful():
            state["status"] = "budget" if r.get_return_code() == -2 else "failed"
            break
    return ScalarResult(status=state["status"] or "ok", t_stop=t_stop, y=y, t=None, samples=None, nfev=nfev[0])
