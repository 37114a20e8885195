"""The sample grids of the engines: the output grid a user asks for, and the fixed metric grid.

The events engine (SciPy and the compiled lane) evaluates each lane's dense output on
:func:`metric_grid`, independent of ``dt_out``, and stores the metrics of
:func:`smib_analysis.metrics.exact_metrics` computed there (:func:`lane_metrics`): peaks, minima,
settling times and effort integrals do not depend on the output grid.
"""

from __future__ import annotations

import numpy as np

from .result import COLUMNS, stack
from .sampling import assemble_lane

__all__ = ["output_grid", "metric_grid", "METRIC_DT", "MAX_METRIC_SAMPLES", "lane_metrics", "split_samples"]

#: step (s) of the fixed grid on which the events engine evaluates its dense output for the metrics
METRIC_DT = 1e-3
#: at most this many metric samples per lane (a longer horizon gets a coarser metric grid)
MAX_METRIC_SAMPLES = 100_000


def output_grid(t_end: float, dt_out: float) -> np.ndarray:
    """The uniform output times ``0, dt_out, 2 dt_out, ... < t_end`` (s); ``t_end`` itself is a segment end."""
    g = np.arange(0.0, t_end + 0.5 * dt_out, dt_out)
    return g[g < t_end]


def metric_grid(t_end: float) -> np.ndarray:
    """The metric grid (s): step ``max(METRIC_DT, t_end / MAX_METRIC_SAMPLES)``, independent of ``dt_out``.

    A peak read there is off by at most ``|y''| h^2 / 8`` (h = 1 ms: about 1e-6 rad for delta in
    the paper's cases), a settling time by the linear interpolation of its crossing within 1 ms.
    """
    return output_grid(t_end, max(METRIC_DT, t_end / MAX_METRIC_SAMPLES))


def lane_metrics(loop, lane, ts, segidx, ys) -> dict:
    """The metrics of one :class:`~.lanes.Lane` from its metric samples ``ts`` (s), ``segidx``, ``ys`` (states)."""
    from ..metrics import exact_metrics
    part = assemble_lane(loop, lane.plant, lane.segments, ts, segidx, ys, y_end=lane.y_end, t_stop=lane.t_stop,
                         status=lane.status, message=lane.message, nfev=lane.nfev, scenario=lane.scenario,
                         y0=lane.y0, modes=lane.modes, switches=lane.switches, outputs=True)
    return exact_metrics(stack([part], COLUMNS, {"omega_s": lane.plant.omega_s}))


def split_samples(raw, grid, mgrid):
    """The compiled lane run on ``grid`` united with ``mgrid``: ``(output samples, metric samples)`` of ``raw``,
    each ``(ts, segidx, ys)``; segment starts and ends and the stop belong to both."""
    ts = raw["ts"]
    union = np.union1d(grid, mgrid) if grid is not None else mgrid
    extra = ~np.isin(ts, union)
    out = np.isin(ts, grid) | extra if grid is not None else extra
    met = np.isin(ts, mgrid) | extra
    return [(ts[m], raw["segidx"][m], raw["ys"][m]) for m in (out, met)]
