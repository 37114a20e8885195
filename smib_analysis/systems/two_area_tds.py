"""Open-loop time-domain runs of the two-area system through the package's event-located engine.

Scenarios (:class:`TwoAreaScenario`) are sequences of network stages, each a set of tripped lines and
fault shunts; every stage has its own Kron-reduced network (:meth:`TwoAreaSystem.parameter_vector`):

* :func:`line_trip_scenario`: the case's own event, ``Line_8`` (bus 8-9) tripped at 2 s;
* :func:`tie_fault_scenario`: a three-phase fault at a bus (default 8) through ANDES's ``Fault``
  impedance ``r_f + j x_f = j 1e-4`` pu, cleared by tripping one circuit at that bus (default ``Line_4``,
  one of the three 7-8 tie circuits), optionally reclosed.

:func:`simulate_open_loop` (and :func:`run_loop` for any :class:`~.two_area_loop.TwoAreaLoop`) integrates
with the package's lanes: :func:`smib_analysis.engines.events.run_lane` (SciPy ``solve_ivp``, piecewise
between events, restarted at each stage change) or, for ``method="DOPRI5"``, the compiled Dormand-Prince
lane :func:`smib_analysis.engines.compiled.run_lane` (numba); both stop on loss of synchronism
(:meth:`TwoAreaLoop.guards`).  States are integrated as deviations ``omega_i - omega_s`` (rad/s) so that
the tolerances mean the same for every state; the result holds physical states.  Inputs stay at the
equilibrium's (open loop).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import choices as C
from ..errors import SmibInputError, check_real

__all__ = ["ANDES_FAULT_IMPEDANCE", "TwoAreaScenario", "TwoAreaRun", "run_from_pieces", "run_from_samples", "run_loop", "run_batch",
           "line_trip_scenario", "tie_fault_scenario", "simulate_open_loop"]

#: ANDES ``Fault`` defaults ``rf = 0``, ``xf = 1e-4`` (pu): the fault impedance used here
ANDES_FAULT_IMPEDANCE = 1e-4j


@dataclass(frozen=True)
class _Stage:
    name: str
    out_of_service: tuple
    faults: tuple  # ((bus, impedance), ...)


@dataclass(frozen=True)
class TwoAreaScenario:
    """A sequence of network stages: ``stages[i]`` holds from ``times[i]`` (s) to the next time or ``t_end``."""

    name: str
    times: tuple
    stages: tuple
    t_end: float


def _connected(case, out_of_service) -> bool:
    """Whether the buses stay one island with ``out_of_service`` lines removed."""
    adj = {b: set() for b in case.bus_ids}
    for ln in case.lines:
        if ln["idx"] not in out_of_service and ln.get("u", 1.0):
            adj[ln["bus1"]].add(ln["bus2"])
            adj[ln["bus2"]].add(ln["bus1"])
    seen, todo = set(), [case.bus_ids[0]]
    while todo:
        b = todo.pop()
        if b not in seen:
            seen.add(b)
            todo += adj[b] - seen
    return len(seen) == len(case.bus_ids)


def _check_trip(case, lines):
    names = [ln["idx"] for ln in case.lines]
    for name in lines:
        if name not in names:
            raise SmibInputError("line", name, "a line of the case: one of " + ", ".join(names))
    if not _connected(case, lines):
        raise SmibInputError("line", list(lines), "lines whose trip leaves the network connected (this one "
                                                  "islands it)")


def line_trip_scenario(case, line: str = "Line_8", t_trip: float = 2.0, t_end: float = 10.0) -> TwoAreaScenario:
    """The case's event: ``line`` tripped at ``t_trip`` (s); horizon ``t_end`` (s)."""
    t_end = check_real("t_end", t_end, lo=0.0, hi=1e4, hi_open=False)
    t_trip = check_real("t_trip", t_trip, lo=0.0, hi=t_end)
    _check_trip(case, (line,))
    return TwoAreaScenario(f"trip {line} at {t_trip:g} s", (0.0, t_trip),
                           (_Stage("pre-fault", (), ()), _Stage("post-trip", (line,), ())), t_end)


def tie_fault_scenario(case, bus: int = 8, circuit: str = "Line_4", t_fault: float = 1.0, t_clear: float = 1.1,
                       t_reclose: float | None = None, t_end: float = 10.0) -> TwoAreaScenario:
    """A three-phase fault at ``bus`` from ``t_fault`` to ``t_clear`` (s), cleared by tripping ``circuit``
    (a line at ``bus``), reclosed at ``t_reclose`` (s) if given; horizon ``t_end`` (s)."""
    t_end = check_real("t_end", t_end, lo=0.0, hi=1e4, hi_open=False)
    case.bus_index(bus, "fault bus")
    t_fault = check_real("t_fault", t_fault, lo=0.0, hi=t_end, lo_open=False)
    t_clear = check_real("t_clear", t_clear, lo=t_fault, hi=t_end)
    line = next((ln for ln in case.lines if ln["idx"] == circuit), None)
    if line is None or int(bus) not in (line["bus1"], line["bus2"]):
        at = [ln["idx"] for ln in case.lines if int(bus) in (ln["bus1"], ln["bus2"])]
        raise SmibInputError("circuit", circuit, f"a line at the fault bus {bus}: one of " + ", ".join(at))
    _check_trip(case, (circuit,))
    fault = ((int(bus), ANDES_FAULT_IMPEDANCE),)
    times = [0.0, t_fault, t_clear]
    stages = [_Stage("pre-fault", (), ()), _Stage("fault", (), fault), _Stage("post-fault", (circuit,), ())]
    if t_reclose is not None:
        times.append(check_real("t_reclose", t_reclose, lo=t_clear, hi=t_end))
        stages.append(_Stage("reclosed", (), ()))
    return TwoAreaScenario(f"fault at bus {bus} {t_fault:g}-{t_clear:g} s, {circuit} tripped", tuple(times),
                           tuple(stages), t_end)


@dataclass(frozen=True)
class TwoAreaRun:
    """An open-loop run.

    Attributes
    ----------
    t : ndarray (m,) (s), the output grid with each stage change twice (end of one stage, start of the next)
    x : ndarray (m, 3n + 1) physical states (``delta_i`` rad, ``omega_i`` rad/s, ``E_i`` pu, ``B_L`` pu)
    states : tuple of str
    status, message : str
        The engine's (``"ok"``, ``"reached t_end"`` or a failure).
    nfev : int
    v_bus : ndarray (m, n_bus)
        Bus voltage magnitudes (pu) of each sample's stage (:meth:`TwoAreaSystem.bus_voltages`).
    bus_ids : tuple of int
    scenario : str
        The scenario's name.
    """

    t: np.ndarray
    x: np.ndarray
    states: tuple
    status: str
    message: str
    nfev: int
    v_bus: np.ndarray
    bus_ids: tuple
    scenario: str

    @property
    def n(self) -> int:
        """Number of machines."""
        return len(self.states) // 3

    def delta_coi(self, inertia) -> np.ndarray:
        """``delta_i - delta_COI`` (rad), ``delta_COI = sum M_i delta_i / sum M_i`` with ``inertia`` the ``M_i``."""
        m = np.asarray(inertia, float)
        d = self.x[:, :self.n]
        return d - (d @ m / m.sum())[:, None]

    def delta_at(self, times) -> np.ndarray:
        """``delta_i`` (rad) at ``times`` (s), linear interpolation of the samples (after any stage change)."""
        return np.column_stack([np.interp(times, self.t, self.x[:, i]) for i in range(len(self.states) // 3)])


def simulate_open_loop(system, scenario: TwoAreaScenario, *, rtol: float = 1e-10, atol: float = 1e-12,
                       dt_out: float = 0.01, method: str = C.DEFAULT_METHOD, t_out=None, tol: float | None = None,
                       loop=None, voltages: bool = True) -> TwoAreaRun:
    """Integrate the open loop of ``system`` from its equilibrium through ``scenario``.

    Parameters
    ----------
    system : TwoAreaSystem
    scenario : TwoAreaScenario
    rtol, atol : float
        Local error tolerances (atol in rad, rad/s, pu).
    dt_out : float
        Output grid step (s).
    method : str
        A SciPy method of :data:`smib_analysis.engines.events.SCIPY_METHODS` (the event-located lane), or
        ``"DOPRI5"``: the compiled Dormand-Prince 5(4) lane (:func:`smib_analysis.engines.compiled.run_lane`,
        numba; SciPy's RK45 when numba is not available).
    t_out : array, optional
        Output times (s) instead of the grid of ``dt_out`` (the dense output of the engine at them).
    tol : float, optional
        The accuracy wanted for ``delta`` (rad) instead of ``rtol``/``atol``
        (:func:`smib_analysis.engines.tolerances`: ``rtol = tol/10``, ``atol = tol/1000``).
    loop : TwoAreaLoop, optional
        The loop to run (default the open loop of ``system``; pass one to reuse its compiled kernel).
    voltages : bool
        Compute the bus voltages of every sample (:attr:`TwoAreaRun.v_bus`; ``False``: an empty array).
    """
    from .two_area_loop import TwoAreaLoop
    loop = TwoAreaLoop(system) if loop is None else loop
    return run_loop(loop, scenario, rtol=rtol, atol=atol, dt_out=dt_out, method=method, t_out=t_out, tol=tol,
                    voltages=voltages)


def run_loop(loop, scenario: TwoAreaScenario, *, rtol: float = 1e-10, atol: float = 1e-12, dt_out: float = 0.01,
             method: str = C.DEFAULT_METHOD, t_out=None, tol: float | None = None, nfev_factor: int = 1,
             voltages: bool = True, max_nfev: int | None = None) -> TwoAreaRun:
    """Integrate a :class:`~.two_area_loop.TwoAreaLoop` from its equilibrium through ``scenario`` with one of the
    package's lanes (options as :func:`simulate_open_loop`); a :class:`TwoAreaRun` (physical states, then the
    controller's own states when it has any).

    ``nfev_factor`` multiplies the evaluation budget (:func:`smib_analysis.bounds.nfev_budget` of ``t_end``);
    ``max_nfev`` (right-hand-side evaluations), when given, is the budget instead.
    """
    from ..bounds import nfev_budget
    from ..engines import compiled, tolerances
    from ..engines.events import SCIPY_METHODS, run_lane
    from ..errors import check_choice
    check_choice("method", method, SCIPY_METHODS + C.COMPILED_METHODS)
    if tol is not None:
        rtol, atol = tolerances(tol)
    system = loop.system
    y0 = loop.equilibrium()
    grid = (np.arange(0.0, scenario.t_end + 0.5 * dt_out, dt_out) if t_out is None
            else np.unique(np.asarray(t_out, float)))
    budget = nfev_budget(scenario.t_end) * nfev_factor if max_nfev is None else int(max_nfev)
    if method in C.COMPILED_METHODS and compiled.available():
        raw = compiled.run_lane(loop, scenario, None, y0, grid=grid, rtol=rtol, atol=atol, max_nfev=budget)
        return run_from_samples(system, scenario, raw, voltages)
    stand_in = "RK45" if method in C.COMPILED_METHODS else method
    raw = run_lane(loop, scenario, None, y0, grid=grid, rtol=rtol, atol=atol, method=stand_in, max_nfev=budget)
    return run_from_pieces(system, scenario, raw, grid, voltages)


def run_batch(loop, scenarios, *, rtol: float = 1e-8, atol: float = 1e-10, dt_out: float = 0.01,
              tol: float | None = None, nfev_factor: int = 1, voltages: bool = True) -> list:
    """Every scenario of ``scenarios`` on ``loop`` (a :class:`~.two_area_loop.TwoAreaLoop`) in one vectorised
    Dormand-Prince integration (the batch engine, NumPy lanes: :func:`smib_analysis.engines.batch.run_batch`);
    one :class:`TwoAreaRun` per scenario.  A stop ends at the end of the step that crossed it (not located).
    Options as :func:`run_loop`."""
    from ..bounds import nfev_budget
    from ..engines import tolerances
    from ..engines.batch import run_batch as batch
    if tol is not None:
        rtol, atol = tolerances(tol)
    scenarios = list(scenarios)
    horizon = max(sc.t_end for sc in scenarios)
    grid = np.arange(0.0, horizon + 0.5 * dt_out, dt_out)
    y0 = loop.equilibrium()
    raws = batch(loop, [(sc, None, y0) for sc in scenarios], grid=grid, rtol=rtol, atol=atol,
                 max_steps=nfev_budget(horizon) * nfev_factor // 7)
    return [run_from_samples(loop.system, sc, raw, voltages) for sc, raw in zip(scenarios, raws)]


def run_from_pieces(system, scenario, raw, grid, voltages: bool = True) -> TwoAreaRun:
    """The :class:`TwoAreaRun` of an events-engine lane ``raw`` of ``system`` (its pieces sampled on ``grid``
    (s) and at each stage's ends; speeds shifted back to absolute rad/s; bus voltages per stage, pu)."""
    ts, xs, segs = [], [], []
    for iseg, ta, tb, sol, yb, _ in raw["pieces"]:
        inner = grid[(grid > ta) & (grid < tb)]
        tt = np.concatenate(([ta], inner, [tb]))
        yy = sol(tt).T if sol is not None else np.tile(yb, (tt.size, 1))
        yy[-1] = yb
        ts.append(tt)
        xs.append(yy)
        segs.append(np.full(tt.size, iseg))
    return _run(system, scenario, raw, np.concatenate(ts), np.concatenate(segs), np.concatenate(xs), voltages)


def run_from_samples(system, scenario, raw, voltages: bool = True) -> TwoAreaRun:
    """The :class:`TwoAreaRun` of a compiled lane ``raw`` (:func:`smib_analysis.engines.compiled.run_lane`: its
    samples on the grid and at each stage's ends)."""
    return _run(system, scenario, raw, raw["ts"], raw["segidx"], np.array(raw["ys"], float), voltages)


def _run(system, scenario, raw, t, segidx, y, voltages) -> TwoAreaRun:
    """Physical states (speeds back to absolute rad/s) and, per stage, the bus voltages (pu) of the samples."""
    y[:, system.n:2 * system.n] += system.omega_s
    nb = len(system.case.bus_ids)
    v = np.empty((t.size, nb if voltages else 0))
    if voltages:
        for iseg in np.unique(segidx):
            rows = segidx == iseg
            st = raw["segments"][int(iseg)][0].stage
            v[rows] = np.abs(system.bus_voltages(y[rows, :len(system.symbols.states)], st.out_of_service,
                                                 {b: 1.0 / z for b, z in st.faults}))
    return TwoAreaRun(t, y, system.symbols.state_names, raw["status"], raw["message"], raw["nfev"], v,
                      system.case.bus_ids, scenario.name)
