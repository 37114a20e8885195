"""Entry point for the report: the beyond-the-paper studies as result objects, and their plot functions.

>>> from smib_analysis.studies.summary import summary, PLOTS   # doctest: +SKIP
>>> res = summary(quick=True)                                  # {"cct": CCTResult, "robustness": ..., "region": ...}
>>> fig = PLOTS["cct"](res["cct"])                             # matplotlib Figure
"""

from __future__ import annotations

__all__ = ["summary", "PLOTS"]


def summary(quick: bool = True, quiet: bool = True, controllers=None, *, n_draws=None, grid=None, executor=None,
            scheduler=None, workers=None) -> dict:
    """Run the CCT (reclosing and not, lambda = 0.5), robustness and region studies.

    Parameters
    ----------
    quick : bool
        40 draws and a 21 x 21 grid (else 500 draws, 41 x 41).
    quiet : bool
        No progress bars.
    controllers : list of str, optional
        Default: the open loop and every registered controller.
    n_draws, grid : int, optional
        Override the draws and the grid points per axis.
    executor : {"processes", "serial", "dask"} or Executor, optional
        Where the three studies run (default the local pool); a Dask ``LocalCluster`` is
        started once for the three (see :class:`smib_analysis.executor.Executor`).
    scheduler : str, optional
        Dask scheduler address (default ``$DASK_SCHEDULER_ADDRESS``, else a ``LocalCluster``).
    workers : int, optional
        Local processes or ``LocalCluster`` workers (default
        :data:`~smib_analysis.executor.DEFAULT_WORKERS`).

    Returns
    -------
    dict
        ``{"cct": CCTResult, "robustness": RobustnessResult, "region": RegionResult}``; the
        results are the same on every executor.
    """
    from ..executor import DEFAULT_WORKERS, resolve_executor
    from .cct import cct_study
    from .region import region_study
    from .robustness import robustness_study
    n, g = (40, 21) if quick else (500, 41)
    n = n if n_draws is None else int(n_draws)
    g = g if grid is None else int(grid)
    ex = resolve_executor(executor, DEFAULT_WORKERS if workers is None else workers, scheduler)
    with ex:
        return {"cct": cct_study(controllers, quiet=quiet, executor=ex),
                "robustness": robustness_study(controllers, n=n, seed=0, quiet=quiet, executor=ex),
                "region": region_study(controllers, n_delta=g, n_omega=g, quiet=quiet, executor=ex)}


def _plots():
    from .cct import plot_cct
    from .region import plot_region
    from .robustness import plot_robustness
    return {"cct": plot_cct, "robustness": plot_robustness, "region": plot_region}


class _LazyPlots(dict):
    def __missing__(self, key):
        self.update(_plots())
        return dict.__getitem__(self, key)


#: study name -> plot function ``fn(result, fig=None) -> Figure``
PLOTS = _LazyPlots()
