"""Figures of the report, drawn from results objects only (no simulation, no physics).

Every function makes an explicit :class:`matplotlib.figure.Figure` (no pyplot
state), labels every axis with its unit and uses the paper's line styles
(:data:`STYLES`: solid backstepping-like, dashed I&I, dotted backstepping; other
designs other styles and colours).  :func:`save_figure` writes PNG and SVG
through the Agg / SVG canvases.
"""

from __future__ import annotations

import os
import textwrap

import numpy as np

__all__ = ["STYLES", "style", "fig_states", "fig_power_voltage", "fig_pole_map", "fig_sweep", "save_figure",
           "FIGURE_FORMATS"]

#: registry name -> matplotlib line properties (Figures 3-6 captions for the first three)
STYLES: dict[str, dict] = {
    "backstepping_like": {"linestyle": "-", "color": "#1f4e99", "linewidth": 1.6},
    "immersion_invariance": {"linestyle": "--", "color": "#c0392b", "linewidth": 1.4},
    "backstepping": {"linestyle": ":", "color": "#1e8449", "linewidth": 1.8},
    "backstepping_consistent": {"linestyle": (0, (1, 1, 4, 1)), "color": "#7d3c98", "linewidth": 1.3},
    "linearised_backstepping_like": {"linestyle": "-.", "color": "#ca6f1e", "linewidth": 1.3},
    "lqr": {"linestyle": (0, (5, 1)), "color": "#117a65", "linewidth": 1.2},
    "conventional": {"linestyle": (0, (3, 1, 1, 1, 1, 1)), "color": "#7f8c8d", "linewidth": 1.2},
    "open_loop": {"linestyle": (0, (1, 2)), "color": "#000000", "linewidth": 1.0},
}
_FALLBACK = [{"linestyle": ls, "color": c, "linewidth": 1.2}
             for ls, c in zip(["-", "--", "-.", ":"] * 3, ["#8e44ad", "#d35400", "#2c3e50", "#16a085"] * 3)]
#: file formats written by :func:`save_figure`
FIGURE_FORMATS = ("png", "svg")


def style(name: str) -> dict:
    """Line properties of a registry name (a stable fallback for unknown names)."""
    if name in STYLES:
        return dict(STYLES[name])
    return dict(_FALLBACK[sum(map(ord, name)) % len(_FALLBACK)])


def _figure(nrows, ncols, size):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True)
    return fig, axes


def _events(ax, result):
    for ev in result.events:
        ax.axvline(ev["t"], color="0.75", linewidth=0.6, zorder=0)


def _label(name, result):
    lab = result.options.get("label") or name
    if result.status != "ok":
        lab += f" (stopped at {result.t_stop:.3g} s: {result.status})"
    return lab


def _plot_signals(results: dict, panels, title, ncols):
    nrows = -(-len(panels) // ncols)
    fig, axes = _figure(nrows, ncols, (8.0 if ncols == 2 else 7.0, 2.5 * nrows + 1.0))
    first = None
    for k, (ylabel, getter) in enumerate(panels):
        ax = axes[k // ncols][k % ncols]
        for name, r in results.items():
            ax.plot(r.t, getter(r), label=_label(name, r), **style(name))
            first = first or r
        if first is not None:
            _events(ax, first)
        ax.set_ylabel(ylabel)
        ax.grid(True, linewidth=0.3, alpha=0.6)
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)")
    handles, labels = axes[0][0].get_legend_handles_labels()
    ncol = 1 if max(map(len, labels), default=0) > 45 else 2 if max(map(len, labels), default=0) > 25 else 3
    fig.legend(handles, labels, loc="outside lower center", ncols=min(ncol, max(1, len(labels))), fontsize=8,
               frameon=False)
    fig.suptitle(textwrap.fill(title, 95), fontsize=10)
    return fig


def fig_states(results: dict, title: str = ""):
    """δ, ω − ω_s, E and B_L in a 2x2 grid (Figures 3 and 5).

    Parameters
    ----------
    results : dict
        ``{registry name: SimulationResult}``, drawn in this order.
    title : str

    Returns
    -------
    matplotlib.figure.Figure
    """
    panels = [("power angle δ (rad)", lambda r: r.delta),
              ("speed deviation ω − ω_s (rad/s)", lambda r: r.speed_deviation),
              ("transient EMF E (pu)", lambda r: r.E),
              ("SVC susceptance B_L (pu)", lambda r: r.B_L)]
    return _plot_signals(results, panels, title, 2)


def fig_power_voltage(results: dict, title: str = ""):
    """P_E and V_t stacked (Figures 4 and 6); ``results`` as :func:`fig_states`."""
    panels = [("active power P_E (pu)", lambda r: r.P_E), ("terminal (SVC-bus) voltage V_t (pu)", lambda r: r.V_t)]
    return _plot_signals(results, panels, title, 1)


def fig_pole_map(eigenvalues: dict, labels: dict | None = None, title: str = "Poles at x_e"):
    """Eigenvalues in the complex plane, one marker series per system.

    Parameters
    ----------
    eigenvalues : dict
        ``{name: array of complex eigenvalues (1/s)}``.
    labels : dict, optional
        ``{name: legend label}``.
    """
    from matplotlib.figure import Figure

    labels = labels or {}
    fig = Figure(figsize=(7.0, 4.6), layout="constrained")
    ax = fig.subplots()
    markers = "osD^v<>ph*X"
    for i, (name, lam) in enumerate(eigenvalues.items()):
        lam = np.asarray(lam, dtype=complex)
        st = style(name)
        ax.scatter(lam.real, lam.imag, marker=markers[i % len(markers)], s=36, facecolors="none",
                   edgecolors=st["color"], linewidths=1.2, label=labels.get(name, name))
    ax.axvline(0.0, color="k", linewidth=0.6)
    ax.axhline(0.0, color="k", linewidth=0.3)
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_xlabel("Re λ (1/s, symmetric log scale)")
    ax.set_ylabel("Im λ (rad/s)")
    ax.grid(True, linewidth=0.3, alpha=0.6)
    ax.legend(fontsize=7, loc="best")
    ax.set_title(title, fontsize=10)
    return fig


def fig_sweep(sweep, labels: dict | None = None):
    """Least-damped real part and least damping ratio along an operating-point sweep.

    Parameters
    ----------
    sweep : smib_analysis.studies.sweeps.SweepResult
    labels : dict, optional
    """
    from matplotlib.figure import Figure

    labels = labels or {}
    fig = Figure(figsize=(9.0, 3.6), layout="constrained")
    ax_re, ax_z = fig.subplots(1, 2, sharex=True)
    lam = np.asarray(sweep.eigenvalues)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = -lam.real / np.abs(lam)
    for i, name in enumerate(sweep.systems):
        st = style(name)
        ax_re.plot(sweep.values, np.max(lam[i].real, axis=1), marker=".", label=labels.get(name, name), **st)
        # least damping per point; NaN where the sweep found no equilibrium (no all-NaN warning)
        least = np.full(zeta.shape[1], np.nan)
        found = ~np.all(np.isnan(zeta[i]), axis=1)
        least[found] = np.nanmin(zeta[i][found], axis=1)
        ax_z.plot(sweep.values, least, marker=".", **st)
    ax_re.axhline(0.0, color="k", linewidth=0.6)
    ax_re.set_yscale("symlog", linthresh=1.0)
    ax_re.set_ylabel("max Re λ (1/s)")
    ax_z.set_ylabel("least damping ratio ζ (-)")
    for ax in (ax_re, ax_z):
        ax.set_xlabel(f"plant {sweep.parameter} ({sweep.unit})")
        ax.grid(True, linewidth=0.3, alpha=0.6)
    fig.legend(*ax_re.get_legend_handles_labels(), loc="outside lower center", ncols=4, fontsize=7, frameon=False)
    fig.suptitle(f"Operating-point sweep of {sweep.parameter} (controllers designed at the nominal point)",
                 fontsize=10)
    return fig


def save_figure(fig, folder, stem: str, dpi: int = 110) -> dict:
    """Write ``fig`` as ``<stem>.png`` and ``<stem>.svg`` in ``folder``; returns ``{format: file name}``."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_svg import FigureCanvasSVG

    out = {}
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "smib-analysis"}):
        for fmt_, canvas in (("png", FigureCanvasAgg), ("svg", FigureCanvasSVG)):
            name = f"{stem}.{fmt_}"
            canvas(fig)
            kw = {"dpi": dpi} if fmt_ == "png" else {"metadata": {"Date": None}}
            if fmt_ == "png":
                kw["metadata"] = {"Software": None}
            fig.savefig(os.path.join(folder, name), format=fmt_, **kw)
            out[fmt_] = name
    return out
