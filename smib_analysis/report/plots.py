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

from ..plotting import FIGURE_FORMATS, STYLES, style  # one table of line styles for the report and the API

__all__ = ["STYLES", "style", "fig_states", "fig_power_voltage", "fig_readings", "fig_pole_map", "fig_sweep",
           "save_figure", "y_range", "FIGURE_FORMATS", "STATE_PANELS", "POWER_VOLTAGE_PANELS"]


def _figure(nrows, ncols, size):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True)
    return fig, axes


def _events(ax, result):
    for ev in result.events:
        ax.axvline(ev["t"], color="0.75", linewidth=0.6, zorder=0)


#: short words for the stop statuses shown in legends and markers
_STOP_WORDS = {"lost_synchronism": "loss of synchronism", "resonance": "network resonance",
               "singular": "controller singular", "failed": "integration failed", "settled": "settled"}


def _label(name, result):
    lab = result.options.get("label") or name
    if result.status != "ok":
        lab += f" (stopped at {result.t_stop:.3g} s: {_STOP_WORDS.get(result.status, result.status)})"
    return lab


def _samples(r, getter, t_max):
    y = np.asarray(getter(r), float)
    return y if t_max is None else y[np.asarray(r.t) <= t_max + 1e-9]


def y_range(results: dict, getter, margin: float = 0.08, t_max: float | None = None):
    """``(lo, hi, clipped)``: the y-range of the runs that completed, and the runs that leave it.

    The range spans every completed run's samples up to ``t_max`` (s; all runs when none
    completed), widened by ``margin`` of its span; ``clipped`` lists the registry names of the
    other runs whose samples leave it (their diverging tails are cut at the axes).
    """
    done = [r for r in results.values() if r.status == "ok" or (t_max is not None and r.t_stop >= t_max)] \
        or list(results.values())
    vals = np.concatenate([_samples(r, getter, t_max) for r in done]) if done else np.zeros(1)
    vals = vals[np.isfinite(vals)]
    lo, hi = (float(vals.min()), float(vals.max())) if vals.size else (0.0, 1.0)
    pad = margin * (hi - lo) if hi > lo else max(abs(hi), 1e-3) * margin
    lo, hi = lo - pad, hi + pad
    clipped = []
    for name, r in results.items():
        y = _samples(r, getter, t_max)
        y = y[np.isfinite(y)]
        if y.size and (y.min() < lo or y.max() > hi):
            clipped.append(name)
    return lo, hi, clipped


def _plot_signals(results: dict, panels, title, ncols, notes=None, t_max=None):
    nrows = -(-len(panels) // ncols)
    fig, axes = _figure(nrows, ncols, (8.0 if ncols == 2 else 7.0, 2.5 * nrows + 1.0))
    first = None
    for k, (ylabel, getter) in enumerate(panels):
        ax = axes[k // ncols][k % ncols]
        lo, hi, clipped = y_range(results, getter, t_max=t_max)
        for name, r in results.items():
            y = getter(r)
            ax.plot(r.t, y, label=_label(name, r), **style(name))
            if r.status != "ok" and len(r.t) and (t_max is None or r.t[-1] <= t_max):
                yl = float(np.clip(y[-1], lo, hi)) if np.isfinite(y[-1]) else hi
                ax.plot([r.t[-1]], [yl], marker="X", markersize=7, color=style(name)["color"], linestyle="none")
            first = first or r
        if first is not None:
            _events(ax, first)
        ax.set_ylim(lo, hi)
        if t_max is not None:
            ax.set_xlim(0.0, t_max)
        if clipped:
            ax.text(0.99, 0.02, "clipped: " + ", ".join(clipped), transform=ax.transAxes, ha="right", va="bottom",
                    fontsize=6, color="0.35")
            if notes is not None:
                notes.append((ylabel, tuple(clipped)))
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


#: the panels of Figures 3 and 5, and of Figures 4 and 6: (y label with unit, getter)
STATE_PANELS = (("power angle δ (rad)", lambda r: r.delta),
                ("speed deviation ω − ω_s (rad/s)", lambda r: r.speed_deviation),
                ("transient EMF E (pu)", lambda r: r.E),
                ("SVC susceptance B_L (pu)", lambda r: r.B_L))
POWER_VOLTAGE_PANELS = (("active power P_E (pu)", lambda r: r.P_E),
                        ("terminal (SVC-bus) voltage V_t (pu)", lambda r: r.V_t))


def fig_states(results: dict, title: str = "", notes: list | None = None, t_max: float | None = None):
    """δ, ω − ω_s, E and B_L in a 2x2 grid (Figures 3 and 5).

    Runs that stopped early are drawn up to the stop with a cross and the reason in the legend;
    each panel's y-range is that of the completed runs (:func:`y_range`), the other runs' tails
    are clipped and named in the panel.

    Parameters
    ----------
    results : dict
        ``{registry name: SimulationResult}``, drawn in this order.
    title : str
    notes : list, optional
        Receives ``(panel y label, (clipped run names...))`` for every panel that clips a run.
    t_max : float, optional
        Right end of the time axis (s), e.g. the paper's figures' horizon; default the runs' end.

    Returns
    -------
    matplotlib.figure.Figure
    """
    return _plot_signals(results, STATE_PANELS, title, 2, notes, t_max)


def fig_power_voltage(results: dict, title: str = "", notes: list | None = None, t_max: float | None = None):
    """P_E and V_t stacked (Figures 4 and 6); arguments as :func:`fig_states`."""
    return _plot_signals(results, POWER_VOLTAGE_PANELS, title, 1, notes, t_max)


def fig_readings(runs: dict, titles: dict, ylabel: str, getter, title: str = "", ncols: int = 3):
    """One small panel per variant (the same signal, every controller), on a shared y-range.

    Parameters
    ----------
    runs : dict
        ``{variant: {registry name: SimulationResult}}``.
    titles : dict
        ``{variant: panel title}`` (the reading).
    ylabel : str
        The signal with its unit.
    getter : callable
        ``getter(result) -> samples``.
    """
    from matplotlib.figure import Figure

    n = len(runs)
    nrows = -(-n // ncols)
    fig = Figure(figsize=(9.0, 1.9 * nrows + 1.2), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True)
    every = {f"{v}/{k}": r for v, by in runs.items() for k, r in by.items()}
    lo, hi, _ = y_range(every, getter)
    for i, (v, by) in enumerate(runs.items()):
        ax = axes[i // ncols][i % ncols]
        for name, r in by.items():
            y = getter(r)
            ax.plot(r.t, y, label=_label(name, r).split(" (stopped")[0], **style(name))
            if r.status != "ok" and len(r.t):
                yl = float(np.clip(y[-1], lo, hi)) if np.isfinite(y[-1]) else hi
                ax.plot([r.t[-1]], [yl], marker="X", markersize=6, color=style(name)["color"], linestyle="none")
        ax.set_ylim(lo, hi)
        ax.set_title(titles.get(v, v), fontsize=7)
        ax.grid(True, linewidth=0.3, alpha=0.6)
    for j in range(n, nrows * ncols):
        axes[j // ncols][j % ncols].set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel, fontsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)", fontsize=7)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=max(1, len(labels)), fontsize=7, frameon=False)
    fig.suptitle(textwrap.fill(title + " (×: the run stopped there)", 110), fontsize=9)
    return fig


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
    """Write ``fig`` as ``<stem>.png`` and ``<stem>.svg`` in ``folder``; returns ``{format: file name}``.

    ``fig`` is a Matplotlib ``Figure`` (rendered here at ``dpi``) or a
    :class:`~smib_analysis.report.figcache.RenderedFigure` (its bytes written as they are).
    """
    from ..plotting import figure_formats

    out = {}
    drawn = None if isinstance(getattr(fig, "png", None), bytes) else figure_formats(fig, dpi)
    for fmt_ in ("png", "svg"):
        name = f"{stem}.{fmt_}"
        data = getattr(fig, fmt_) if drawn is None else drawn[fmt_]
        with open(os.path.join(folder, name), "wb") as fh:
            fh.write(data)
        out[fmt_] = name
    return out
