"""The contract between :func:`smib_analysis.engines.integrate` and its engines.

An engine is one module with a function ``run_lanes(loop, lanes, request) -> list[Lane]`` and one
line in :data:`smib_analysis.engines.ENGINES` (an :class:`Engine` record).  ``integrate`` checks
the inputs, builds the lanes ``[(scenario, plant, y0)]`` and the :class:`Request` (the options every
lane shares), calls the engine, and assembles each :class:`Lane` into the one result type
(:func:`smib_analysis.engines.sampling.assemble_lane`, :class:`~smib_analysis.engines.result.SimulationResult`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .. import bounds
from .sampling import assemble_lane

__all__ = ["Lane", "Request", "Engine", "budget_lane"]


@dataclass
class Lane:
    """What every engine returns for one lane.

    Attributes
    ----------
    scenario : Scenario
        The lane's scenario (its ``t_end`` is the horizon, s).
    plant : PlantParameters
        The lane's plant.
    y0 : array (4,)
        Initial integrated state ``(delta (rad), omega - omega_s (rad/s), E (pu), B_L (pu))``.
    segments : list
        ``loop.segments(scenario, plant)``: ``(segment, pp, pc)`` per constant-network interval.
    ts, segidx, ys : arrays (N,), (N,), (N, 4)
        Sample times (s), the segment index of each sample and the integrated state there.
    y_end : array (4,)
        The integrated state at ``t_stop``.
    t_stop : float
        Where the lane stopped (s): ``t_end``, or the time of its stop.
    status : str
        One of :data:`smib_analysis.closedloop.STATUSES`.
    message : str
        Why it stopped (one line), with the segment and the time for every status but ``ok``.
    nfev : int
        Right-hand-side evaluations used.
    modes : sequence of (t_a, t_b, mode)
        Actuator-limit modes of the integrated pieces (engines with limits only).
    switches : int
        Limit switches located (engines with limits only).
    exact : dict or None
        The lane's metrics from the dense output on the fixed metric grid
        (:func:`smib_analysis.engines.grids.lane_metrics`), when the request asked for them
        (``Request.metrics``); ``None``: the metrics are read from the samples.
    """

    scenario: object
    plant: object
    y0: np.ndarray
    segments: list
    ts: np.ndarray
    segidx: np.ndarray
    ys: np.ndarray
    y_end: np.ndarray
    t_stop: float
    status: str
    message: str
    nfev: int
    modes: list = field(default_factory=list)
    switches: int = 0
    exact: dict | None = None

    def assemble(self, loop, outputs: bool = True) -> dict:
        """The lane of :func:`smib_analysis.engines.result.stack` (outputs computed when ``outputs``)."""
        part = assemble_lane(loop, self.plant, self.segments, self.ts, self.segidx, self.ys, y_end=self.y_end,
                             t_stop=self.t_stop, status=self.status, message=self.message, nfev=self.nfev,
                             scenario=self.scenario, y0=self.y0, modes=self.modes, switches=self.switches,
                             outputs=outputs)
        part["exact"] = self.exact
        return part


@dataclass(frozen=True)
class Request:
    """The integration options every lane of one :func:`~smib_analysis.engines.integrate` call shares (checked).

    ``grid`` output times (s) or ``None``; ``rtol``, ``atol`` (states' units); ``max_step`` (s);
    ``band`` (4,) and ``target`` (L, 4) of the settling stop, or ``None``; ``delta_low`` (rad) or
    ``None``; ``freeze`` held state indices; ``method`` the events engine's method; ``started`` the
    ``time.perf_counter()`` value at the call's start and ``wall_budget`` (s) or ``None``;
    ``max_nfev`` the evaluations per lane, or ``None`` for :func:`smib_analysis.bounds.nfev_budget`;
    ``metrics`` whether each lane also stores its metrics from the dense output on the fixed metric grid
    (:attr:`Lane.exact`, :func:`smib_analysis.engines.grids.metric_grid`).
    """

    grid: np.ndarray | None
    rtol: float
    atol: float
    max_step: float = math.inf
    band: np.ndarray | None = None
    target: np.ndarray | None = None
    delta_low: float | None = None
    freeze: tuple = ()
    method: str | None = None
    started: float = 0.0
    wall_budget: float | None = None
    max_nfev: int | None = None
    metrics: bool = False

    def nfev(self, t_end: float) -> int:
        """The evaluation budget of a lane (or of the batch) with horizon ``t_end`` (s)."""
        return bounds.nfev_budget(t_end) if self.max_nfev is None else int(self.max_nfev)

    def target_of(self, i: int):
        """The settling target of lane ``i`` (``None`` without a band)."""
        return None if self.band is None else self.target[i]

    def over_budget(self) -> bool:
        """Whether the call's wall-clock budget is spent."""
        return self.wall_budget is not None and time.perf_counter() - self.started > self.wall_budget


@dataclass(frozen=True)
class Engine:
    """One engine of :data:`smib_analysis.engines.ENGINES`.

    Attributes
    ----------
    name : str
    run : callable
        ``run(loop, lanes, request) -> list[Lane]`` with ``lanes = [(scenario, plant, y0)]``.
    description : str
    limits : bool
        Whether it runs a loop with actuator limits.
    freeze : bool
        Whether it holds states constant (``freeze``).
    methods : bool
        Whether it takes ``method`` (one of :data:`~smib_analysis.engines.METHODS`).
    exact : bool
        Whether its lanes store their metrics from the dense output (:attr:`Lane.exact`) when outputs
        are asked for.
    compiled : bool
        Whether it runs the compiled lane (:mod:`~smib_analysis.engines.compiled`) whatever the method,
        when the backend allows (otherwise only for a compiled method).
    label : callable
        ``label(method) -> str``: the integrator recorded in the result's options.
    """

    name: str
    run: Callable
    description: str
    limits: bool = False
    freeze: bool = False
    methods: bool = False
    compiled: bool = False
    label: Callable = str
    exact: bool = False


def budget_lane(loop, scenario, plant, y, wall_budget) -> Lane:
    """A lane not started because the call's wall-clock budget was spent."""
    segs = loop.segments(scenario, plant)
    return Lane(scenario, plant, y, segs, np.array([0.0]), np.array([0]), np.array([y], float), np.array(y, float),
                0.0, "failed",
                f"wall-clock budget exhausted: wall_budget = {wall_budget!r} s; stopped, not judged "
                f"(not started) in segment 0 (stage {segs[0][0].stage.name!r}) at t = 0 s", 0)
