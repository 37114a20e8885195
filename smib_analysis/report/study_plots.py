"""The report's figures of the studies: critical clearing times, robustness, regions of attraction.

Drawn from the study result objects only (:mod:`smib_analysis.studies`), for reading in a
report: controllers named by their labels on a horizontal axis that fits long names, every bar
with its value printed, a CCT of 0 s shown by a marker and its words (a zero-height bar would be
invisible), a censored CCT (stable at ``t_max``) hatched with "≥"; the region slices with a legend
(converged, the stop reasons of the other points, the equilibrium).  :data:`STUDY_PLOTS` is the
registry the report's studies section uses.
"""

from __future__ import annotations

import textwrap

import numpy as np

from ..plotting import controller_label
from .plots import style

__all__ = ["fig_cct", "fig_region", "fig_robustness", "STUDY_PLOTS", "REGION_CATEGORIES", "wrap_label"]

#: region-of-attraction point categories: (status or "converged", legend words, colour); first match wins
REGION_CATEGORIES = (("converged", "converged (enters the band)", "#1f4e99"),
                     ("lost_synchronism", "not converged: loss of synchronism", "#f2a9a9"),
                     ("resonance", "not converged: network resonance", "#f6d58e"),
                     ("singular", "not converged: controller singular", "#cdb4e0"),
                     ("other", "not converged: other (no settling, failure, no equilibrium)", "#e3e3e3"))
_RECLOSE = {True: ("R: with reclosing", "#1f77b4"), False: ("NR: without reclosing", "#ff7f0e")}


def wrap_label(name: str, width: int = 26) -> str:
    """The controller's label (:func:`smib_analysis.plotting.controller_label`) wrapped to ``width`` characters."""
    return textwrap.fill(controller_label(name), width)


def _figure(size):
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


def fig_cct(result):
    """Critical clearing time (s) per controller, with and without reclosing, as horizontal bars.

    Every bar's value is printed beside it; a CCT of 0 s (even the smallest clearing time
    unstable) is a marker on the axis with the words "0 s (unstable even at t_c = 0.001 s)"; a censored
    CCT is hatched and printed "≥ t_max".  More than one fault location or P_m: the study's own
    plot (:func:`smib_analysis.studies.cct.plot_cct`).

    Parameters
    ----------
    result : smib_analysis.studies.cct.CCTResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    from ..studies.cct import T_MIN, plot_cct

    if len({(p.location, p.P_m) for p in result.points}) > 1:
        return plot_cct(result)
    names = list(dict.fromkeys(p.controller for p in result.points))
    modes = sorted({p.reclose for p in result.points}, reverse=True)
    fig = _figure((8.0, 1.0 + 0.75 * len(names) * max(1, len(modes)) ** 0.6))
    ax = fig.subplots()
    h = 0.8 / max(1, len(modes))
    top = max([p.cct for p in result.points] + [result.meta.get("t_max_s") or 0.0, 1e-3])
    labelled = set()
    for j, rc in enumerate(modes):
        words, colour = _RECLOSE[rc]
        for i, n in enumerate(names):
            pts = result.select(controller=n, reclose=rc)
            if not pts:
                continue
            p = pts[0]
            y = i + (j - (len(modes) - 1) / 2) * h
            ax.barh(y, p.cct, h * 0.9, color=colour, hatch="//" if p.censored else None, edgecolor="white",
                    label=None if rc in labelled else words)
            labelled.add(rc)
            if p.cct <= 0:
                ax.plot([0.0], [y], marker="x", markersize=8, markeredgewidth=2, color=colour, linestyle="none",
                        clip_on=False)
                text = f"0 s (unstable even at t_c = {T_MIN:g} s)"
            else:
                text = f"≥ {p.cct:g} s (stable at t_max)" if p.censored else f"{p.cct:.3g} s"
            ax.text(p.cct + (0.025 if p.cct <= 0 else 0.012) * top, y, text, va="center", fontsize=7.5)
    ax.set_yticks(range(len(names)), [wrap_label(n) for n in names], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlim(0.0, top * 1.45)
    ax.set_xlabel("critical clearing time t_c (s)")
    ax.grid(True, axis="x", linewidth=0.3, alpha=0.6)
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=max(1, len(labels)), fontsize=8, frameon=False)
    fig.suptitle("Critical clearing time per controller (×: CCT = 0 s; hatched: censored at t_max)", fontsize=10)
    return fig


def _category(converged: bool, status: str) -> int:
    if converged:
        return 0
    keys = [k for k, _, _ in REGION_CATEGORIES]
    return keys.index(status) if status in keys[1:-1] else len(keys) - 1


def fig_region(result):
    """One panel per controller: each grid point of (δ0 (rad), ω0 − ω_s (rad/s)) coloured by its outcome.

    Categories (:data:`REGION_CATEGORIES`): converged, or the stop that ended the run; the
    closed-loop equilibrium is a red +.  One legend below the panels lists the categories present.

    Parameters
    ----------
    result : smib_analysis.studies.region.RegionResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    names = list(result.converged)
    ncol = min(4, max(1, len(names)))
    nrow = -(-len(names) // ncol)
    fig = _figure((2.6 * ncol + 0.6, 2.5 * nrow + 1.3))
    axes = np.atleast_1d(fig.subplots(nrow, ncol, squeeze=False, sharex=True, sharey=True)).ravel()
    cmap = ListedColormap([c for _, _, c in REGION_CATEGORIES])
    norm = BoundaryNorm(np.arange(len(REGION_CATEGORIES) + 1) - 0.5, cmap.N)
    present = set()
    for ax, c in zip(axes, names):
        conv, stat = np.asarray(result.converged[c]), np.asarray(result.status[c]).astype(str)
        cat = np.vectorize(_category)(conv, stat)
        present |= set(np.unique(cat).tolist())
        ax.pcolormesh(result.delta0, result.omega0, cat, cmap=cmap, norm=norm, shading="nearest",
                      edgecolors="white", linewidth=0.4)
        eq = result.equilibrium.get(c)
        if eq is not None:
            ax.plot(eq[0], 0.0, marker="+", markersize=11, markeredgewidth=2.2, color="#d62728", linestyle="none")
        ax.set_title(wrap_label(c, 30), fontsize=8)
    for ax in axes[len(names):]:
        ax.set_visible(False)
    for ax in axes[-ncol:]:
        ax.set_xlabel("δ0 (rad)")
    for ax in axes[::ncol]:
        ax.set_ylabel("ω0 − ω_s (rad/s)")
    handles = [Patch(facecolor=col, edgecolor="0.6", label=words)
               for k, (_, words, col) in enumerate(REGION_CATEGORIES) if k in present]
    handles.append(Line2D([], [], marker="+", markersize=10, markeredgewidth=2, color="#d62728", linestyle="none",
                          label="closed-loop equilibrium"))
    fig.legend(handles=handles, loc="outside lower center", ncols=min(3, len(handles)), fontsize=7.5, frameon=False)
    fig.suptitle("Regions of attraction: outcome of every initial condition of the grid", fontsize=10)
    return fig


def fig_robustness(result):
    """Fraction of drawn plants kept stable per controller and case (bars with values), and the peak |δ − δ0|
    (rad) of the stable draws of the first case (one dot per draw, a bar at the median).

    Parameters
    ----------
    result : smib_analysis.studies.robustness.RobustnessResult

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = list(result.controllers)
    fr = result.fraction_stable()
    fig = _figure((9.0, 1.3 + 0.65 * len(names)))
    ax1, ax2 = fig.subplots(1, 2, sharey=True)
    h = 0.8 / max(1, len(result.cases))
    colours = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd")
    for j, k in enumerate(result.cases):
        ys = np.arange(len(names)) + (j - (len(result.cases) - 1) / 2) * h
        vals = [fr[c][k] for c in names]
        ax1.barh(ys, vals, h * 0.9, color=colours[j % len(colours)], label=f"Case {k}")
        for y, v in zip(ys, vals):
            ax1.text(v + 0.01, y, f"{v:.2f}", va="center", fontsize=7)
            if v <= 0:
                ax1.plot([0.0], [y], marker="x", markersize=6, markeredgewidth=1.6, color=colours[j % len(colours)],
                         clip_on=False)
    ax1.set_xlim(0.0, 1.18)
    ax1.set_xlabel("fraction of draws stable (-)")
    ax1.set_yticks(range(len(names)), [wrap_label(n) for n in names], fontsize=8)
    ax1.invert_yaxis()
    fig.legend(*ax1.get_legend_handles_labels(), loc="outside lower center", ncols=len(result.cases), fontsize=8,
               frameon=False)
    case = result.cases[0]
    rng = np.random.default_rng(0)   # jitter of the dots only (drawing, not data)
    for i, c in enumerate(names):
        d = np.asarray(result.metrics[(c, case)]["delta_dev_max"], float)
        d = d[np.isfinite(d)]
        if d.size:
            ax2.plot(d, i + rng.uniform(-0.15, 0.15, d.size), "o", markersize=3.5, alpha=0.7,
                     color=style(c)["color"])
            ax2.plot([np.median(d)] * 2, [i - 0.3, i + 0.3], color="k", linewidth=1.2)
        else:
            ax2.text(0.02, i, "no stable draw", va="center", fontsize=7, transform=ax2.get_yaxis_transform())
    ax2.set_xlabel(f"peak |δ − δ0| of the stable draws, Case {case} (rad)")
    for ax in (ax1, ax2):
        ax.grid(True, axis="x", linewidth=0.3, alpha=0.6)
    fig.suptitle(f"Robustness: {result.meta.get('n')} plants drawn, parameters ±{100 * result.meta.get('spread', 0):.0f} %",
                 fontsize=10)
    return fig


#: study name -> report figure of its result
STUDY_PLOTS = {"cct": fig_cct, "robustness": fig_robustness, "region": fig_region}
