"""Slices of the region of attraction in ``(delta_0, omega_0 - omega_s)`` for each controller.

Grid: ``delta_0`` (rad) and ``omega_0 - omega_s`` (rad/s) on a rectangular grid, ``E`` and
``B_L`` at the pre-fault closed-loop equilibrium (:meth:`ClosedLoop.find_equilibrium`);
healthy pre-fault network, nominal ``P_m``, no events, horizon ``t_end`` (default 10 s).
Converged: the state enters :data:`~.cct.BAND` about the equilibrium before ``t_end``
with no stop (synchronism, singular set, resonance, failure); all grid points of a
controller are lanes of one vectorised integration (:func:`smib_analysis.engines.integrate`, ``engine="batch"``),
split over the worker processes.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .. import bounds
from ..closedloop import ClosedLoop
from ..engines import integrate
from ..parameters import PlantParameters
from ..scenarios import Scenario
from .cct import BAND
from ..executor import DEFAULT_WORKERS, parallel_map
from .common import loops_for, warm, write_table

__all__ = ["region_study", "RegionResult", "plot_region", "DEFAULT_DELTA_RANGE", "DEFAULT_OMEGA_RANGE"]

#: default delta_0 range (rad) and omega_0 - omega_s range (rad/s)
DEFAULT_DELTA_RANGE = (0.05, 3.09)
DEFAULT_OMEGA_RANGE = (-15.0, 15.0)


@dataclass
class RegionResult:
    """Converged flags on the grid, per controller.

    Attributes
    ----------
    delta0 : ndarray (nd,)
        rad.
    omega0 : ndarray (nw,)
        ``omega_0 - omega_s`` (rad/s).
    converged : dict controller -> ndarray of bool (nw, nd)
    status : dict controller -> ndarray of str (nw, nd)
    equilibrium : dict controller -> ndarray (4,)
    meta : dict
    """

    delta0: np.ndarray
    omega0: np.ndarray
    converged: dict
    status: dict
    equilibrium: dict
    meta: dict = field(default_factory=dict)

    def area_fraction(self) -> dict:
        """Fraction of grid points that converge, per controller."""
        return {c: float(np.mean(v)) for c, v in self.converged.items()}

    def rows(self) -> list[dict]:
        """One row per (controller, grid point)."""
        return [{"controller": c, "delta0": float(d), "omega0": float(w), "converged": bool(self.converged[c][i, j]),
                 "status": str(self.status[c][i, j])}
                for c in self.converged for i, w in enumerate(self.omega0) for j, d in enumerate(self.delta0)]

    def to_csv(self, path=None) -> str:
        """CSV (rad, rad/s); atomic write to ``path``."""
        return write_table(self.rows(), path, "csv")

    def to_json(self, path=None) -> str:
        """JSON ``{"meta", "rows"}``; atomic write to ``path``."""
        return write_table(self.rows(), path, "json", dict(self.meta, area_fraction=self.area_fraction()))

    def to_pandas(self):
        """:meth:`rows` as a :class:`pandas.DataFrame` (the optional extra ``smib-analysis[pandas]``); ``attrs``: meta."""
        from ..optional import require
        df = require("pandas", "RegionResult.to_pandas()").DataFrame(self.rows())
        df.attrs = dict(self.meta)
        return df

    def plot(self, fig=None):
        """The study's figure (:func:`plot_region`); a :class:`matplotlib.figure.Figure`."""
        return plot_region(self, fig)


def _job(job):
    """Worker: one batched integration of grid points ``pts`` from the loop's equilibrium ``eq``."""
    name, params, t_end, eq, pts = job
    loop = ClosedLoop(name, "measured", params)
    y0 = np.array([[d, w, eq[2], eq[3]] for d, w in pts])
    res = integrate(loop, Scenario("region", (), t_end), engine="batch", y0=y0, dt_out=None, outputs=False,
                    band=np.asarray(BAND), target=eq)
    return name, [str(s) for s in np.atleast_1d(res.status)]


def region_study(controllers=None, *, n_delta=41, n_omega=41, delta_range=DEFAULT_DELTA_RANGE,
                 omega_range=DEFAULT_OMEGA_RANGE, t_end=10.0, params=None, workers=DEFAULT_WORKERS,
                 quiet=True) -> RegionResult:
    """Region-of-attraction slices (see the module docstring) for ``controllers`` (default: open loop + registry).

    At most :data:`~smib_analysis.bounds.MAX_REGION_POINTS` grid points ``n_delta * n_omega``
    and a horizon ``t_end`` (s) of at most :data:`~smib_analysis.bounds.MAX_T_END`.
    """
    from ..controllers import available_controllers
    from ..errors import check_real
    from ..progress import Progress
    names = ["open_loop", *available_controllers()] if controllers is None else list(controllers)
    p = PlantParameters() if params is None else params
    nd, nw = int(check_real("n_delta", n_delta, lo=1.0, lo_open=False)), int(check_real("n_omega", n_omega, lo=1.0, lo_open=False))
    bounds.check_count("n_delta * n_omega", nd * nw, "MAX_REGION_POINTS")
    t_end = bounds.check_horizon("t_end", t_end)
    d0 = np.linspace(*delta_range, nd)
    w0 = np.linspace(*omega_range, nw)
    pts = [(d, w) for w in w0 for d in d0]
    t = time.perf_counter()
    loops = loops_for(names, params=p)
    warm(loops.values())
    eqs, jobs = {}, []
    for c, loop in loops.items():
        e = loop.find_equilibrium()
        eqs[c] = e
        if e is not None:
            for i in range(max(1, workers)):
                if pts[i::workers]:
                    jobs.append((c, p, float(t_end), e, pts[i::workers]))  # the points last: the progress weight
    with Progress(sum(len(j[-1]) for j in jobs), "region", quiet) as prog:
        parts = parallel_map(_job, jobs, workers=workers, progress=prog)
    conv, stat = {}, {}
    for c in names:
        stat[c] = np.full(len(pts), "no equilibrium", dtype=object)
    k = {c: 0 for c in names}
    for (c, _, _, _, sub), (_, sts) in zip(jobs, parts):
        i = k[c]
        stat[c][i::workers] = sts
        k[c] += 1
    for c in names:
        stat[c] = stat[c].reshape(nw, nd)
        conv[c] = stat[c] == "settled"
    meta = {"t_end_s": t_end, "band": BAND, "wall_time_s": time.perf_counter() - t, "points": len(pts)}
    return RegionResult(d0, w0, conv, stat, eqs, meta)


def plot_region(result: RegionResult, fig=None):
    """One panel per controller: converged grid points (filled) in the (delta_0 (rad), omega_0 - omega_s (rad/s)) plane."""
    from matplotlib.figure import Figure

    from ..plotting import controller_label
    names = list(result.converged)
    ncol = min(4, len(names))
    nrow = -(-len(names) // ncol)
    fig = Figure(figsize=(3 * ncol, 2.6 * nrow)) if fig is None else fig
    for i, c in enumerate(names):
        ax = fig.add_subplot(nrow, ncol, i + 1)
        ax.pcolormesh(result.delta0, result.omega0, result.converged[c].astype(float), cmap="Greys", vmin=0, vmax=1.5,
                      shading="nearest")
        if result.equilibrium[c] is not None:
            ax.plot(result.equilibrium[c][0], 0.0, "r+")
        ax.set_title(controller_label(c), fontsize=8)
        ax.set_xlabel("δ0 (rad)")
        ax.set_ylabel("ω0 − ω_s (rad/s)")
    fig.tight_layout()
    return fig
