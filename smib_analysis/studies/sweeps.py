"""Operating-point and robustness sweeps of the closed-loop eigenvalues (linear analysis).

Every controller is designed at the nominal parameters (its formulas keep the
nominal ``P_m``, ``delta_e``, ``X_L``, ``H``, ``D``, ...); the plant's
parameter moves.  When the plant differs from the design, the closed-loop
equilibrium moves too: it is solved numerically (:func:`scipy.optimize.root` on
the closed-loop right-hand side, exact Jacobian, continued from the previous
sweep point) and the loop is linearised exactly there
(:func:`smib_analysis.linear.closed_loop_statespace`).  The open loop keeps the
nominal ``u_f0``, ``u_r0``.  A point without a nearby equilibrium is recorded
with ``converged = False`` and NaN eigenvalues.

Sweeps (:data:`SWEEPS`, parameter -> (default start, default stop, unit)):
``P_m`` 0.2 -> 1.4 pu, ``X_L`` 0.2 -> 0.4 pu (one line of the pair out),
``H`` 2 -> 10 s, ``D`` 0 -> 1 pu/(rad/s).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from ..choices import DEFAULT_CONVENTION, DEFAULT_E_DYNAMICS, DEFAULT_LAG, DEFAULT_MEASUREMENT, IN_PROCESS_EXECUTOR
from ..errors import SmibInputError, check_choice, check_real
from ..export import Exported

__all__ = ["SWEEPS", "SweepResult", "eigenvalue_sweep", "merge_sweeps", "plot_sweep"]

#: swept plant parameter -> (start, stop, unit)
SWEEPS = {"P_m": (0.2, 1.4, "pu"), "X_L": (0.2, 0.4, "pu"), "H": (2.0, 10.0, "s"), "D": (0.0, 1.0, "pu/(rad/s)")}


@dataclass(frozen=True)
class SweepResult(Exported):
    """Closed-loop eigenvalues along a plant-parameter sweep.

    Attributes
    ----------
    parameter : str
        The swept :class:`~smib_analysis.parameters.PlantParameters` field.
    unit : str
        Its unit.
    values : ndarray (n,)
        Plant values of ``parameter``.
    systems : tuple of str
        ``"open_loop"`` and the controller names.
    eigenvalues : ndarray (n_sys, n, 4), complex (1/s)
        Sorted by decreasing real part; NaN where ``converged`` is false.
    equilibria : ndarray (n_sys, n, 4)
        Physical equilibrium ``(delta, omega, E, B_L)`` (rad, rad/s, pu, pu).
    converged : ndarray (n_sys, n), bool
    metadata : dict
        Nominal parameters, measurement model, model options.
    """

    parameter: str
    unit: str
    values: np.ndarray
    systems: tuple
    eigenvalues: np.ndarray
    equilibria: np.ndarray
    converged: np.ndarray
    metadata: dict = field(default_factory=dict)

    @property
    def max_real(self) -> np.ndarray:
        """Largest real part (1/s) per system and point, shape (n_sys, n)."""
        return np.max(self.eigenvalues.real, axis=2)

    def as_dict(self) -> dict:
        """JSON-friendly form (complex as ``[re, im]``, NaN as ``None``)."""
        def clean(a):
            return [clean(v) for v in a] if isinstance(a, list) else (None if a != a else a)

        ev = np.stack([self.eigenvalues.real, self.eigenvalues.imag], axis=-1)
        return {"parameter": self.parameter, "unit": self.unit, "values": self.values.tolist(),
                "systems": list(self.systems), "eigenvalues": clean(ev.tolist()),
                "equilibria": clean(self.equilibria.tolist()), "converged": self.converged.tolist(),
                "metadata": self.metadata}

    def json_text(self) -> str:
        """JSON text of :meth:`as_dict` (``to_json(path)``: :class:`smib_analysis.export.Exported`)."""
        return json.dumps(self.as_dict(), indent=1)

    def csv_text(self) -> str:
        """One row per (system, point, eigenvalue): ``system, <parameter>, k, re, im, converged``.

        The CSV text (``to_csv(path)``: :class:`smib_analysis.export.Exported`).
        """
        lines = [f"system,{self.parameter},k,re_per_s,im_rad_per_s,converged"]
        for i, name in enumerate(self.systems):
            for j, v in enumerate(self.values):
                for k, lam in enumerate(self.eigenvalues[i, j]):
                    lines.append(f"{name},{v!r},{k},{lam.real!r},{lam.imag!r},{bool(self.converged[i, j])}")
        return "\n".join(lines) + "\n"

    def rows(self) -> list[dict]:
        """One dict per (system, point, eigenvalue), as :meth:`csv_text` (the rows of ``to_pandas()``).

        Keys ``system``, the parameter (its unit), ``k``, ``re_per_s`` (1/s), ``im_rad_per_s``
        (rad/s), ``converged``.
        """
        return [{"system": name, self.parameter: float(v), "k": k, "re_per_s": float(lam.real),
                 "im_rad_per_s": float(lam.imag), "converged": bool(self.converged[i, j])}
                for i, name in enumerate(self.systems) for j, v in enumerate(self.values)
                for k, lam in enumerate(self.eigenvalues[i, j])]

    def pandas_attrs(self) -> dict:
        """``DataFrame.attrs`` of ``to_pandas()``: parameter, unit and the metadata."""
        return {"parameter": self.parameter, "unit": self.unit, **self.metadata}

    def plot(self, fig=None):
        """The pole map and least-damped real part (:func:`plot_sweep`); a :class:`matplotlib.figure.Figure`."""
        return plot_sweep(self, fig)


def eigenvalue_sweep(parameter="P_m", values=None, *, n=13, nominal=None, controllers=None,
                     measurement=DEFAULT_MEASUREMENT, lag=DEFAULT_LAG, convention=DEFAULT_CONVENTION,
                     e_dynamics=DEFAULT_E_DYNAMICS, quiet=True, executor=IN_PROCESS_EXECUTOR, workers=None,
                     scheduler=None) -> SweepResult:
    """Closed-loop eigenvalues of every controller as one plant parameter moves.

    Parameters
    ----------
    parameter : {"P_m", "X_L", "H", "D"}
        Plant field to sweep (:data:`SWEEPS`).
    values : array_like, optional
        Plant values (unit of the parameter); default ``n`` points over the
        range of :data:`SWEEPS`.
    n : int
        Number of default points.
    nominal : PlantParameters, optional
        Design parameters (default: the paper's).
    controllers : sequence of Controller, optional
        Default: one of each registry entry with its paper gains.
    measurement, lag, convention, e_dynamics : str
        As in :func:`smib_analysis.linear.closed_loop_statespace`.
    quiet : bool
        No progress messages on stderr when true.
    executor : {"serial", "processes", "dask"} or Executor
        Where the systems are swept, one task per system (the continuation runs along
        each system's points); default ``"serial"``: a sweep is linear algebra, cheap, and
        runs in this process as before.
    workers, scheduler
        As in :class:`smib_analysis.executor.Executor`.

    Returns
    -------
    SweepResult
        The same on every executor.
    """
    from ..executor import DEFAULT_WORKERS, resolve_executor
    from ..parameters import PlantParameters
    from ..progress import Progress

    check_choice("parameter", parameter, SWEEPS)
    nominal = PlantParameters.paper() if nominal is None else nominal
    if values is None:
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise SmibInputError("n", n, "an integer >= 1")
        lo, hi, _ = SWEEPS[parameter]
        values = np.linspace(lo, hi, n)
    values = np.array([check_real(parameter, float(v)) for v in np.atleast_1d(values)])
    for v in values:
        nominal.replace(**{parameter: float(v)})  # validated there, before any work
    if controllers is None:
        from ..controllers import REGISTRY

        controllers = [cls() for cls in REGISTRY.values()]
    systems = ("open_loop",) + tuple(c.name for c in controllers)
    ex = resolve_executor(executor, DEFAULT_WORKERS if workers is None else workers, scheduler)
    opts = (("lag", lag), ("convention", convention), ("e_dynamics", e_dynamics))
    tasks = [_System(c, parameter, tuple(values.tolist()), nominal, measurement, opts)
             for c in [None] + list(controllers)]
    ev = np.full((len(systems), len(values), 4), np.nan + 0j)
    eq = np.full((len(systems), len(values), 4), np.nan)
    ok = np.zeros((len(systems), len(values)), dtype=bool)
    with ex, Progress(ex.progress_total(tasks), f"eigenvalue sweep over {parameter}", quiet) as prog:
        for i, (e, x, k) in ex.imap(_sweep_system, tasks, progress=prog, describe=_System.describe):
            ev[i], eq[i], ok[i] = e, x, k
    meta = {"nominal": nominal.as_dict(), "measurement": measurement, **dict(opts)}
    return SweepResult(parameter, SWEEPS[parameter][2], values, systems, ev, eq, ok, meta)


def merge_sweeps(parts, order=None) -> SweepResult:
    """One :class:`SweepResult` of the systems of ``parts`` (sweeps of one parameter, values and metadata).

    Each system's rows are its own sweep's (a system is swept alone: :func:`eigenvalue_sweep` runs one task
    per system), so the merge of sweeps of disjoint controller sets equals one sweep of them all.  A system
    in several parts (``open_loop`` is in each) is taken from the first; ``order`` (system names) orders the
    result, default the parts' order.  Parts that differ in parameter, values or metadata are refused.
    """
    parts = list(parts)
    if not parts:
        raise SmibInputError("parts", parts, "at least one SweepResult")
    first = parts[0]
    for p in parts[1:]:
        if (p.parameter, p.unit, p.metadata) != (first.parameter, first.unit, first.metadata) or not np.array_equal(
                p.values, first.values):
            raise SmibInputError("parts", p.parameter, f"sweeps of {first.parameter!r} over the same values, with "
                                                       "the same nominal plant, measurement and model options")
    rows = {}
    for p in parts:
        for i, name in enumerate(p.systems):
            rows.setdefault(name, (p, i))
    names = tuple(rows) if order is None else tuple(order)
    if set(names) != set(rows) or len(names) != len(rows):
        raise SmibInputError("order", list(names), f"each of the swept systems {sorted(rows)} once")
    pick = [rows[n] for n in names]
    return SweepResult(first.parameter, first.unit, first.values, names,
                       np.array([p.eigenvalues[i] for p, i in pick]), np.array([p.equilibria[i] for p, i in pick]),
                       np.array([p.converged[i] for p, i in pick]), dict(first.metadata))


@dataclass(frozen=True)
class _System:
    """One task: the sweep of one system (``controller`` None: the open loop); parameters only."""

    controller: object
    parameter: str
    values: tuple
    nominal: object
    measurement: str
    opts: tuple

    @property
    def size(self) -> int:
        """Points of the sweep."""
        return len(self.values)

    def describe(self) -> str:
        """The task and its parameters, for error messages."""
        name = "open_loop" if self.controller is None else self.controller.name
        return f"eigenvalue sweep: {name}, {self.parameter} over {len(self.values)} values"


def _sweep_system(task: _System):
    """Worker: eigenvalues (n, 4), equilibria (n, 4) and converged (n,) along the sweep, from the nominal outwards."""
    from .. import linear
    c, values, nominal = task.controller, np.array(task.values), task.nominal
    opts = dict(task.opts)
    ev = np.full((len(values), 4), np.nan + 0j)
    eq = np.full((len(values), 4), np.nan)
    ok = np.zeros(len(values), dtype=bool)
    # continue from the nominal point outwards
    order = np.argsort(np.abs(values - getattr(nominal, task.parameter)), kind="stable")
    for j in order:
        plant = nominal.replace(**{task.parameter: float(values[j])})
        solved = np.flatnonzero(ok)
        # continuation: start from the solved point nearest in value, then from the design point
        guesses = [eq[solved[np.argmin(np.abs(values[solved] - values[j]))]]] if solved.size else []
        x = _solve(linear, c, plant, nominal, task.measurement, opts, guesses + [None])
        if x is None:
            continue
        if c is None:  # the matrices only: python-control is not imported for a sweep
            sys = linear.open_loop_statespace_data(plant, design_params=nominal, at=x, **opts)
        else:
            sys = linear.closed_loop_statespace_data(c, plant, design_params=nominal, measurement=task.measurement,
                                                     at=x, **opts)
        lam = np.linalg.eigvals(sys["A"])
        ev[j] = lam[np.lexsort((-lam.imag, -lam.real))]
        eq[j], ok[j] = x, True
    return ev, eq, ok


def _solve(linear, c, plant, nominal, measurement, opts, guesses):
    """First equilibrium found from the guesses, or None."""
    for guess in guesses:
        try:
            if c is None:
                return linear.open_loop_equilibrium(plant, design_params=nominal, guess=guess, **opts)
            return linear.closed_loop_equilibrium(c, plant, design_params=nominal, measurement=measurement,
                                                  guess=guess, **opts)
        except SmibInputError:
            continue
    return None


#: line style per system (paper: solid backstepping-like, dashed I&I, dotted backstepping)
_STYLES = {"backstepping_like": "-", "immersion_invariance": "--", "backstepping": ":",
           "backstepping_consistent": ":", "open_loop": "-."}


def plot_sweep(result: SweepResult, fig=None):
    """Pole map (left) and least-damped real part vs the parameter (right).

    Parameters
    ----------
    result : SweepResult
    fig : matplotlib.figure.Figure, optional
        Drawn into (two new axes); default: a new Figure (no pyplot state).

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    from ..plotting import controller_label
    fig = Figure(figsize=(10, 4.2)) if fig is None else fig
    ax_map, ax_re = fig.subplots(1, 2)
    for i, name in enumerate(result.systems):
        ls = _STYLES.get(name, "-")
        lam = result.eigenvalues[i]
        line, = ax_re.plot(result.values, result.max_real[i], ls=ls, label=controller_label(name))
        for k in range(lam.shape[1]):
            ax_map.plot(lam[:, k].real, lam[:, k].imag, ls=ls, color=line.get_color(), lw=1,
                        marker=".", ms=3, label=controller_label(name) if k == 0 else None)
    ax_map.axvline(0.0, color="k", lw=0.6)
    ax_map.set_xlabel("Re $\\lambda$ (1/s)")
    ax_map.set_ylabel("Im $\\lambda$ (rad/s)")
    ax_map.set_title(f"closed-loop poles, {result.parameter} swept")
    ax_map.legend(fontsize=7)
    ax_re.axhline(0.0, color="k", lw=0.6)
    ax_re.set_xlabel(f"plant {result.parameter} ({result.unit})")
    ax_re.set_ylabel("max Re $\\lambda$ (1/s)")
    ax_re.set_title("least-damped eigenvalue")
    fig.tight_layout()
    return fig
