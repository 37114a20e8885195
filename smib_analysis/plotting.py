"""Shared figure style: line styles per controller, axis labels with units, traces of results on given Axes.

Every figure of the package is drawn on an explicit :class:`matplotlib.figure.Figure`
(no pyplot state).  Line styles follow the paper's Figures 3-6 (solid: backstepping-like
law (16), dashed: I&I, dotted: backstepping (19)); the other designs get their own
style and colour (:data:`STYLES`), and a user's controllers heavier lines in colours of their own
(:data:`USER_STYLES`, or the ``style`` their class declares).  Legends name a controller by its label
(``"Backstepping-like (16)"``), never by its registry key.

* :data:`SIGNALS` -- signal name -> axis label with its unit and the
  :class:`~smib_analysis.engines.result.SimulationResult` attribute it reads;
* :func:`draw_traces` -- one signal of several results (and of every lane of each) on one Axes;
* :func:`signals_figure` -- a grid of panels, one signal each, with one shared legend;
* :func:`figure_bytes`, :func:`figure_formats`, :func:`save_figure` -- PNG or SVG bytes (no timestamp or
  software stamp: a new figure of the same data gives the same bytes) and an atomic write through
  :func:`smib_analysis.fileio.atomic_write`.
"""

from __future__ import annotations

import io
import os
import textwrap

import numpy as np

from .errors import SmibInputError

__all__ = ["STYLES", "USER_STYLES", "style", "SIGNALS", "STATE_SIGNALS", "POWER_SIGNALS", "DEFAULT_SIGNALS", "LABELS",
           "controller_label", "trace_label", "draw_traces", "signals_figure", "figure_bytes",
           "figure_formats", "save_figure",
           "figure_format", "FIGURE_FORMATS"]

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
#: styles of the user's controllers (:mod:`smib_analysis.controllers.declare`), in the order they were loaded,
#: unless the class declares its own ``style``: heavier lines in colours no registry law uses
USER_STYLES: tuple = (
    {"linestyle": (0, (7, 2)), "color": "#e67e22", "linewidth": 2.2},
    {"linestyle": (0, (7, 2, 1, 2)), "color": "#d81b60", "linewidth": 2.2},
    {"linestyle": (0, (3, 1.5)), "color": "#00a0b0", "linewidth": 2.2},
    {"linestyle": (0, (9, 2, 2, 2, 2, 2)), "color": "#6d4c41", "linewidth": 2.2},
    {"linestyle": (0, (1.5, 1.5)), "color": "#5e35b1", "linewidth": 2.4},
    {"linestyle": (0, (10, 3)), "color": "#827717", "linewidth": 2.2},
)

#: registry name -> legend label, for results that carry no label of their own
LABELS: dict[str, str] = {"open_loop": "Open loop"}

#: signal -> (axis label with unit, SimulationResult attribute)
SIGNALS: dict[str, tuple[str, str]] = {
    "delta": ("power angle δ (rad)", "delta"),
    "speed_deviation": ("speed deviation ω − ω_s (rad/s)", "speed_deviation"),
    "E": ("transient EMF E (pu)", "E"),
    "B_L": ("SVC susceptance B_L (pu)", "B_L"),
    "P_E": ("active power P_E (pu)", "P_E"),
    "V_t": ("terminal (SVC-bus) voltage V_t (pu)", "V_t"),
    "u_f": ("field voltage u_f (pu)", "u_f"),
    "u_r": ("SVC input u_r (pu)", "u_r"),
    "P_e": ("power without the SVC P_e (pu)", "P_e"),
    "P_svc": ("power due to the SVC P_svc (pu)", "P_svc"),
}
#: the state panels of Figures 3 and 5, and the power/voltage panels of Figures 4 and 6
STATE_SIGNALS = ("delta", "speed_deviation", "E", "B_L")
POWER_SIGNALS = ("P_E", "V_t")
#: what :meth:`SimulationResult.plot` draws by default
DEFAULT_SIGNALS = STATE_SIGNALS + POWER_SIGNALS
#: file formats of :func:`figure_bytes` / :func:`save_figure`
FIGURE_FORMATS = ("png", "svg")


def _user_style(name):
    from .controllers.plugins import controller_class, is_user_controller, user_controller_names
    if not is_user_controller(name):
        return None
    declared = getattr(controller_class(name), "style", None)
    if declared:
        return {**USER_STYLES[0], **declared}
    order = [str(n) for n in user_controller_names()]
    return dict(USER_STYLES[order.index(str(name)) % len(USER_STYLES)])


def style(name: str) -> dict:
    """Line properties of a registry name or a user controller (:data:`USER_STYLES`); a stable fallback otherwise."""
    if name in STYLES:
        return dict(STYLES[name])
    user = _user_style(name)
    if user is not None:
        return user
    return dict(_FALLBACK[sum(map(ord, str(name))) % len(_FALLBACK)])


def controller_label(name: str) -> str:
    """The label of a registry name (``"lqr"`` -> ``"LQR"``) or of a user controller; the name itself otherwise."""
    if name in LABELS:
        return LABELS[name]
    from .controllers import lookup
    cls = lookup(name, load=False)
    return (cls.label or name) if cls is not None else str(name)


def trace_label(result, name: str | None = None) -> str:
    """Legend text of a one-lane result: its controller's label, and where and why it stopped early."""
    opts = result.options or {}
    lab = opts.get("label") or controller_label(name or opts.get("controller", "?"))
    status = str(result.status)
    if status not in ("ok", "settled"):
        lab += f" (stopped at {float(result.t_stop):.3g} s: {status})"
    return lab


def _as_items(results):
    """``[(registry name, one-lane result)]`` from a result, a list of results or ``{name: result}``."""
    if hasattr(results, "n_lanes"):
        results = [results]
    items = list(results.items()) if isinstance(results, dict) else [(None, r) for r in results]
    out = []
    for name, r in items:
        for lane in (r if r.n_lanes != 1 else [r]):
            out.append((name if name is not None else lane.options.get("controller", "?"), lane))
    return out


def draw_traces(ax, results, signal: str, *, labels: dict | None = None, events: bool = True) -> list:
    """Draw ``signal`` of every result (every lane of each) on the Axes ``ax``; returns the lines.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    results : SimulationResult, sequence of them, or dict registry name -> SimulationResult
        Drawn in this order; each lane is one line, styled by its controller (:func:`style`).
    signal : str
        A key of :data:`SIGNALS`.
    labels : dict, optional
        Registry name -> legend label (default: :func:`trace_label`).
    events : bool
        Thin grey vertical lines at the first result's event times (s).

    A run that stopped early (any status but ``ok``/``settled``) is drawn up to its stop and
    marked there with an ``x``; the y label carries the unit.
    """
    if signal not in SIGNALS:
        raise SmibInputError("signal", signal, "one of " + ", ".join(SIGNALS))
    ylabel, attr = SIGNALS[signal]
    lines = []
    items = _as_items(results)
    for name, r in items:
        st = style(name)
        lab = (labels or {}).get(name) or trace_label(r, name)
        y = np.asarray(getattr(r, attr), float)
        line, = ax.plot(r.t, y, label=lab, **st)
        lines.append(line)
        if str(r.status) not in ("ok", "settled") and len(r.t):
            ax.plot([r.t[-1]], [y[-1]], marker="x", color=st["color"], markersize=6, linestyle="none")
    if events and items:
        for ev in items[0][1].events or ():
            ax.axvline(ev["t"], color="0.75", linewidth=0.6, zorder=0)
    ax.set_ylabel(ylabel)
    ax.set_xlabel("time t (s)")
    ax.grid(True, linewidth=0.3, alpha=0.6)
    return lines


def signals_figure(results, signals=DEFAULT_SIGNALS, *, ncols: int = 2, title: str = "", labels=None, fig=None):
    """A grid of panels, one per signal (:func:`draw_traces`), with one legend below them.

    Parameters
    ----------
    results : see :func:`draw_traces`
    signals : sequence of str
        Keys of :data:`SIGNALS`, drawn row by row.
    ncols : int
        Panels per row.
    title : str
        Figure title (wrapped).
    labels : dict, optional
        Registry name -> legend label.
    fig : matplotlib.figure.Figure, optional
        Drawn into (new axes); default a new Figure.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure
    signals = tuple(signals)
    if not signals:
        raise SmibInputError("signals", signals, "at least one of " + ", ".join(SIGNALS))
    ncols = max(1, min(int(ncols), len(signals)))
    nrows = -(-len(signals) // ncols)
    if fig is None:
        fig = Figure(figsize=(8.0 if ncols > 1 else 7.0, 2.4 * nrows + 1.2), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True)
    for k, sig in enumerate(signals):
        ax = axes[k // ncols][k % ncols]
        draw_traces(ax, results, sig, labels=labels)
        if k // ncols != nrows - 1 and (k + ncols) < len(signals):
            ax.set_xlabel("")
    for k in range(len(signals), nrows * ncols):
        axes[k // ncols][k % ncols].set_visible(False)
    handles, texts = axes[0][0].get_legend_handles_labels()
    width = max(map(len, texts), default=0)
    fig.legend(handles, texts, loc="outside lower center", frameon=False, fontsize=8,
               ncols=max(1, min(len(texts), 1 if width > 45 else 2 if width > 25 else 3)))
    if title:
        fig.suptitle(textwrap.fill(title, 95), fontsize=10)
    return fig


def figure_format(path) -> str:
    """``"png"`` or ``"svg"`` from a file name's suffix (:class:`SmibInputError` for any other)."""
    ext = os.path.splitext(os.fsdecode(os.fspath(path)))[1].lower().lstrip(".")
    if ext not in FIGURE_FORMATS:
        raise SmibInputError("figure file", os.fspath(path), "a name ending in .png or .svg")
    return ext


def figure_bytes(fig, fmt: str = "png", dpi: int = 110) -> bytes:
    """The figure as PNG or SVG bytes, without a date or software stamp (the same data, the same bytes)."""
    import matplotlib
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    if fmt not in FIGURE_FORMATS:
        raise SmibInputError("figure format", fmt, "png or svg")
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.fonttype": "none", "svg.hashsalt": "smib-analysis"}):
        if fmt == "png":
            FigureCanvasAgg(fig)
            fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
        else:
            FigureCanvasSVG(fig)
            fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


def figure_formats(fig, dpi: int = 110) -> dict:
    """``{"png": bytes, "svg": bytes}`` of ``fig`` (as :func:`figure_bytes`), its layout computed once.

    The PNG is drawn first, with the figure's layout engine (constrained layout: about a third of a
    drawing's time); the SVG is then drawn at the positions that layout gave, with the engine off, so it is
    not solved a second time (the figure's layout engine is ``"none"`` afterwards).  Positions are in figure
    fractions, so the SVG's layout is the PNG's.
    """
    out = {"png": figure_bytes(fig, "png", dpi)}
    if fig.get_layout_engine() is not None:
        fig.set_layout_engine("none")
    out["svg"] = figure_bytes(fig, "svg", dpi)
    return out


def save_figure(fig, path, dpi: int = 110) -> str:
    """Write ``fig`` to ``path`` (``.png`` or ``.svg``, from the name) atomically; returns the format."""
    from .fileio import atomic_write
    fmt = figure_format(path)
    atomic_write(path, figure_bytes(fig, fmt, dpi), what="figure file")
    return fmt
