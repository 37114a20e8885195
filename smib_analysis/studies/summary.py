"""Entry point for the report: the beyond-the-paper studies as result objects, and their plot functions.

>>> from smib_analysis.studies.summary import summary, PLOTS   # doctest: +SKIP
>>> res = summary(quick=True)                                  # {"cct": CCTResult, "robustness": ..., "region": ...}
>>> fig = PLOTS["cct"](res["cct"])                             # matplotlib Figure
"""

from __future__ import annotations

__all__ = ["summary", "PLOTS"]


def summary(quick: bool = True, quiet: bool = True, controllers=None, *, n_draws=None, grid=None) -> dict:
    """Run the CCT (reclosing and not, lambda = 0.5), robustness and region studies.

    ``quick``: 40 draws and a 21 x 21 grid (else 500 draws, 41 x 41); ``n_draws`` and
    ``grid`` (points per axis) override them.  Returns
    ``{"cct": CCTResult, "robustness": RobustnessResult, "region": RegionResult}``.
    """
    from .cct import cct_study
    from .region import region_study
    from .robustness import robustness_study
    n, g = (40, 21) if quick else (500, 41)
    n = n if n_draws is None else int(n_draws)
    g = g if grid is None else int(grid)
    return {"cct": cct_study(controllers, quiet=quiet),
            "robustness": robustness_study(controllers, n=n, seed=0, quiet=quiet),
            "region": region_study(controllers, n_delta=g, n_omega=g, quiet=quiet)}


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
