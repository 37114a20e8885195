"""The figure of a two-area open-loop run (rendering only: it takes a :class:`~.two_area_tds.TwoAreaRun`).

Five panels, shared time axis (s): every machine's ``delta_i - delta_COI`` (rad, centre of inertia
``sum M_i delta_i / sum M_i``), ``omega_i - omega_s`` (rad/s), ``E'_qi`` (pu), the SVC's ``B_L`` (pu) and
every bus voltage magnitude (pu).  Explicit Figure/Axes (no pyplot state), as :mod:`smib_analysis.plotting`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["two_area_figure", "fault_figure"]


def two_area_figure(run, inertia, omega_s: float):
    """A :class:`matplotlib.figure.Figure` of ``run``.

    Parameters
    ----------
    run : TwoAreaRun
    inertia : array (n,)
        ``M_i`` (any consistent unit) for the centre of inertia.
    omega_s : float
        Synchronous speed (rad/s).
    """
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8.0, 11.0), layout="constrained")
    axes = fig.subplots(5, 1, sharex=True)
    n = run.n
    panels = [(run.delta_coi(inertia), "delta - delta_COI (rad)"),
              (run.x[:, n:2 * n] - omega_s, "omega - omega_s (rad/s)"),
              (run.x[:, 2 * n:3 * n], "E'_q (pu)")]
    for ax, (data, label) in zip(axes[:3], panels):
        for i in range(n):
            ax.plot(run.t, data[:, i], label=f"G{i + 1}")
        ax.set_ylabel(label)
        ax.legend(loc="best", fontsize="small", ncol=n)
    axes[3].plot(run.t, run.x[:, -1], color="k")
    axes[3].set_ylabel("B_L (pu)")
    for j, b in enumerate(run.bus_ids):
        axes[4].plot(run.t, run.v_bus[:, j], label=str(b), lw=1.0)
    axes[4].set_ylabel("|V| (pu)")
    axes[4].legend(loc="best", fontsize="x-small", ncol=5, title="bus")
    axes[4].set_xlabel("t (s)")
    fig.suptitle(f"two-area open loop | {run.scenario} | {run.status}")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return fig


def fault_figure(runs: dict, labels: dict, inertia, omega_s: float, title: str):
    """A :class:`matplotlib.figure.Figure` of fault runs (``{name: FaultRun}``, ``labels``: name -> legend):
    the largest ``|delta_i - delta_COI|`` (rad), the speed spread ``max omega_i - min omega_i`` (rad/s) and the
    SVC's ``B_L`` (pu) against time (s)."""
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8.0, 8.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    m = np.asarray(inertia, float)
    for name, r in runs.items():
        n = (r.x.shape[1] - 1) // 3
        d = r.x[:, :n]
        coi = np.abs(d - (d @ m / m.sum())[:, None]).max(axis=1)
        lab = f"{labels.get(name, name)} ({r.status})"
        axes[0].plot(r.t, coi, label=lab)
        axes[1].plot(r.t, np.ptp(r.x[:, n:2 * n], axis=1), label=lab)
        axes[2].plot(r.t, r.x[:, -1], label=lab)
    axes[0].axhline(np.pi, color="k", lw=0.8, ls=":")
    axes[0].set_ylabel("max |delta_i - delta_COI| (rad)")
    axes[1].set_ylabel("max omega_i - min omega_i (rad/s)")
    axes[2].set_ylabel("B_L (pu)")
    axes[2].set_xlabel("t (s)")
    axes[0].legend(loc="best", fontsize="small")
    fig.suptitle(title)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return fig
