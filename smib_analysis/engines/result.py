"""The one result type of every engine: sampled trajectories of one or many lanes, with CSV and JSON export.

Like python-control's ``TimeResponseData``, a :class:`SimulationResult` holds one
trace or many ("lanes": one scenario on one plant from one initial state each).
With one lane (what :func:`smib_analysis.simulate.simulate` returns) every
attribute is that lane's: ``t`` is ``(N,)``, ``status`` a string.  With several,
arrays get a leading lane axis and are padded with NaN after each lane's own
samples (``t`` is ``(L, N)``, ``status`` an array of strings); ``result.lane(i)`` and
iteration give one-lane results.

Units: time in s; ``delta`` in rad; ``omega`` in rad/s (absolute speed, ``omega_s``
at synchronism); ``E``, ``B_L``, ``u_f``, ``u_r``, powers and voltages in pu;
``x = [delta - delta_e (rad), omega - omega_s (rad/s), x3 (pu), x4 (pu)]`` as the
controller saw it (:data:`smib_analysis.closedloop.MEASUREMENTS`).
"""

from __future__ import annotations

import csv
import io
import json

import numpy as np

from ..closedloop import STATUSES
from ..jsonsafe import clean
from ..export import Exported

__all__ = ["SimulationResult", "COLUMNS", "STATE_COLUMNS", "STATUSES", "UNITS"]

#: every sampled column, in order (units in the module docstring)
COLUMNS = ("t", "segment", "delta", "omega", "E", "B_L", "x1", "x2", "x3", "x4",
           "u_f", "u_f_cmd", "u_r", "P_E", "P_e", "P_svc", "V_t")
#: the columns of a result sampled without outputs
STATE_COLUMNS = COLUMNS[:6]
#: the unit of every column (``segment``: the index of the constant-network interval)
UNITS = {"t": "s", "segment": "-", "delta": "rad", "omega": "rad/s", "E": "pu", "B_L": "pu", "x1": "rad",
         "x2": "rad/s", "x3": "pu", "x4": "pu", "u_f": "pu", "u_f_cmd": "pu", "u_r": "pu", "P_E": "pu", "P_e": "pu",
         "P_svc": "pu", "V_t": "pu"}

_LANE_FIELDS = ("status", "message", "t_stop", "nfev", "segments", "events", "limit_time", "limit_switches",
                "equilibrium", "scenario")


class SimulationResult(Exported):
    """Sampled trajectories of ``L`` lanes (see the module docstring).

    Parameters
    ----------
    data : ndarray (L, N, C)
        Samples of the columns ``columns``, NaN after ``n_samples[i]``.
    n_samples : ndarray of int (L,)
    columns : tuple of str
        :data:`COLUMNS` or :data:`STATE_COLUMNS`.
    status, message : sequences of str (L,)
        One of :data:`STATUSES` per lane, and a human-readable reason naming the stage and time.
    t_stop : array (L,)
        Last time integrated (s).
    final : array (L, 4)
        State at ``t_stop``: ``delta`` (rad), ``omega`` (rad/s), ``E``, ``B_L`` (pu).
    nfev : array of int (L,)
        Right-hand-side evaluations (a batch's lane-evaluations are counted per lane).
    segments, events : lists (L) of lists of dict
        Each lane's constant-network intervals (``t0, t1`` in s, stage, ``V_th``, ``X_th``, ``P_m`` in pu)
        and its scenario's events.
    limit_time : list (L) of dict
        Seconds each actuator limit was active (empty when limits are off).
    limit_switches : sequence of int (L,)
        Actuator-limit mode switches located (0 when limits are off).
    equilibrium : list (L) of dict
        The plant's pre-event operating point of each lane (``delta``, ``omega``, ``E``, ``B_L``,
        ``u_f``, ``u_r``, ``V_t``, ``P_E``).
    scenario : list (L) of str
        Scenario names.
    exact : list (L) of dict or None, optional
        Each lane's metrics from the integrator's dense output on the fixed metric grid
        (:func:`smib_analysis.engines.metric_grid`, independent of ``dt_out``), which
        :func:`smib_analysis.metrics.result_metrics` returns; ``None``: computed from the samples.
    options : dict
        Shared: the closed loop (:meth:`ClosedLoop.describe`), engine, method, tolerances, grid step.
    """

    def __init__(self, data, n_samples, columns, *, status, message, t_stop, final, nfev, segments, events,
                 limit_time, limit_switches, equilibrium, scenario, options, exact=None):
        self.data = np.asarray(data, float)
        self.n_samples = np.asarray(n_samples, int)
        self.columns_names = tuple(columns)
        self._lanes = {"status": np.asarray(status, dtype=object), "message": np.asarray(message, dtype=object),
                       "t_stop": np.asarray(t_stop, float), "nfev": np.asarray(nfev, int),
                       "segments": list(segments), "events": list(events), "limit_time": list(limit_time),
                       "limit_switches": np.asarray(limit_switches, int),
                       "equilibrium": list(equilibrium), "scenario": list(scenario),
                       "exact": [None] * len(status) if exact is None else list(exact)}
        self.final = np.asarray(final, float).reshape(-1, 4)
        self.options = options

    # ------------------------------------------------------------ lanes
    @property
    def n_lanes(self) -> int:
        """Number of lanes ``L``."""
        return int(self.data.shape[0])

    def __len__(self):
        return self.n_lanes

    def lane(self, i: int) -> "SimulationResult":
        """Lane ``i`` as a one-lane result (arrays trimmed to its own samples)."""
        n = int(self.n_samples[i])
        kw = {k: [v[i]] for k, v in self._lanes.items()}
        return SimulationResult(self.data[i:i + 1, :n], [n], self.columns_names, final=self.final[i:i + 1],
                                options=self.options, **kw)

    def __iter__(self):
        return (self.lane(i) for i in range(self.n_lanes))

    def _lane_value(self, name):
        v = self._lanes[name]
        return v[0] if self.n_lanes == 1 else v

    def column(self, name: str) -> np.ndarray:
        """One sampled column: ``(N,)`` for one lane, ``(L, N)`` (NaN padded) for several."""
        if name not in self.columns_names:
            raise KeyError(f"{name!r} was not sampled (columns: {', '.join(self.columns_names)})")
        j = self.columns_names.index(name)
        col = self.data[:, :, j]
        return col[0, :int(self.n_samples[0])] if self.n_lanes == 1 else col

    # ------------------------------------------------------------ per-lane facts
    status = property(lambda self: self._lane_value("status"), doc="One of :data:`STATUSES` (per lane).")
    message = property(lambda self: self._lane_value("message"), doc="Why the lane ended (stage and time).")
    t_stop = property(lambda self: self._lane_value("t_stop"), doc="Last time integrated (s).")
    nfev = property(lambda self: self._lane_value("nfev"), doc="Right-hand-side evaluations.")
    segments = property(lambda self: self._lane_value("segments"), doc="Constant-network intervals.")
    events = property(lambda self: self._lane_value("events"), doc="The scenario's events.")
    limit_time = property(lambda self: self._lane_value("limit_time"), doc="Seconds each limit was active.")
    limit_switches = property(lambda self: self._lane_value("limit_switches"), doc="Limit switches located.")
    equilibrium = property(lambda self: self._lane_value("equilibrium"), doc="Pre-event operating point.")
    scenario = property(lambda self: self._lane_value("scenario"), doc="Scenario name.")

    @property
    def stable_status(self) -> np.ndarray:
        """``True`` per lane where the status is ``ok`` or ``settled``."""
        return np.isin(self._lanes["status"].astype(str), ("ok", "settled"))

    @property
    def ok(self):
        """True when the run reached ``t_end`` (per lane)."""
        v = self._lanes["status"] == "ok"
        return bool(v[0]) if self.n_lanes == 1 else v

    @property
    def synchronism(self):
        """True if ``delta`` stayed in ``(eps, pi - eps)`` to the end, False if it left, None if undecided."""
        def one(s):
            return True if s in ("ok", "settled") else (False if s == "lost_synchronism" else None)
        out = [one(s) for s in self._lanes["status"]]
        return out[0] if self.n_lanes == 1 else out

    # ------------------------------------------------------------ signals
    t = property(lambda self: self.column("t"), doc="Sample times (s).")
    segment = property(lambda self: self.column("segment").astype(int), doc="Segment index of each sample.")
    delta = property(lambda self: self.column("delta"), doc="Power angle (rad).")
    omega = property(lambda self: self.column("omega"), doc="Rotor speed (rad/s).")
    E = property(lambda self: self.column("E"), doc="Transient EMF (pu).")
    B_L = property(lambda self: self.column("B_L"), doc="TCR susceptance (pu).")
    u_f = property(lambda self: self.column("u_f"), doc="Applied field voltage (pu).")
    u_f_cmd = property(lambda self: self.column("u_f_cmd"), doc="Commanded field voltage, before limits (pu).")
    u_r = property(lambda self: self.column("u_r"), doc="SVC input (pu).")
    P_E = property(lambda self: self.column("P_E"), doc="Electrical power in the actual stage (pu).")
    P_e = property(lambda self: self.column("P_e"), doc="Its part without the SVC (pu).")
    P_svc = property(lambda self: self.column("P_svc"), doc="Its part due to the SVC (pu).")
    V_t = property(lambda self: self.column("V_t"), doc="SVC-bus voltage (pu).")

    @property
    def states(self) -> np.ndarray:
        """Physical states ``(delta, omega, E, B_L)``: ``(N, 4)`` or ``(L, N, 4)``."""
        j = self.columns_names.index("delta")
        s = self.data[:, :, j:j + 4]
        return s[0, :int(self.n_samples[0])] if self.n_lanes == 1 else s

    @property
    def x(self) -> np.ndarray:
        """The paper states the controller received: ``(N, 4)`` or ``(L, N, 4)``."""
        j = self.columns_names.index("x1")
        s = self.data[:, :, j:j + 4]
        return s[0, :int(self.n_samples[0])] if self.n_lanes == 1 else s

    @property
    def speed_deviation(self) -> np.ndarray:
        """``omega - omega_s`` (rad/s)."""
        return self.omega - self.options["omega_s"]

    # ------------------------------------------------------------ export
    def columns(self) -> dict:
        """The sampled signals by column name (one lane; see the module docstring for units)."""
        self._one("columns()")
        return {c: self.column(c) for c in self.columns_names}

    def _one(self, what):
        if self.n_lanes != 1:
            raise ValueError(f"{what} needs a one-lane result: use result.lane(i) (this one has {self.n_lanes})")

    def as_dict(self, signals: bool = True) -> dict:
        """Plain-data form (JSON-ready; non-finite numbers become ``None``); a list of lanes for several."""
        if self.n_lanes != 1:
            return clean({"options": self.options, "lanes": [ln.as_dict(signals) for ln in self]})
        out = {"status": self.status, "message": self.message, "t_stop": self.t_stop,
               "synchronism": self.synchronism, "options": self.options, "events": self.events,
               "segments": self.segments, "limit_time": self.limit_time, "limit_switches": self.limit_switches,
               "equilibrium": self.equilibrium, "nfev": self.nfev}
        if signals:
            out["signals"] = self.columns()
        return clean(out)

    def to_json(self, path=None, signals: bool = True, indent: int | None = None) -> str:
        """JSON text of :meth:`as_dict`; written atomically to ``path`` when given (:class:`~smib_analysis.export.Exported`)."""
        return super().to_json(path, signals=signals, indent=indent)

    def json_text(self, signals: bool = True, indent: int | None = None) -> str:
        """JSON text of :meth:`as_dict` (``signals``: with the sampled signals; ``indent`` as :func:`json.dumps`)."""
        return json.dumps(self.as_dict(signals), indent=indent, allow_nan=False)

    def csv_text(self) -> str:
        """CSV of the sampled signals (header row of column names; a ``lane`` column first for several lanes)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        multi = self.n_lanes != 1
        w.writerow((("lane",) if multi else ()) + self.columns_names)
        iseg = self.columns_names.index("segment")
        for i in range(self.n_lanes):
            for row in self.data[i, :int(self.n_samples[i])]:
                vals = [int(v) if j == iseg else repr(float(v)) for j, v in enumerate(row)]
                w.writerow(([i] if multi else []) + vals)
        return buf.getvalue()

    def rows(self) -> list[dict]:
        """One dict per sample, the rows of :meth:`csv_text` (``lane`` first for several lanes; units: :data:`COLUMNS`)."""
        multi, names = self.n_lanes != 1, self.columns_names
        iseg = names.index("segment")
        out = []
        for i in range(self.n_lanes):
            for row in self.data[i, :int(self.n_samples[i])]:
                d = {"lane": i} if multi else {}
                d.update((n, int(v) if j == iseg else float(v)) for j, (n, v) in enumerate(zip(names, row)))
                out.append(d)
        return out

    def to_pandas(self):
        """The sampled signals as a :class:`pandas.DataFrame` (the optional extra ``smib-analysis[pandas]``).

        Indexed by time: a :class:`pandas.MultiIndex` of ``t`` (s) and ``segment`` (the constant-network
        interval), so that the two samples at an event instant (the end of one interval, the start of the
        next) are distinct rows; ``lane`` is the first level for several lanes.  One column per other
        :data:`COLUMNS` entry.  ``df.attrs`` holds ``units`` (``{column or level: unit}``, :data:`UNITS`),
        ``status``, ``message``, ``t_stop`` (s, per lane for several), ``controller`` and ``measurement``.
        ``df.reset_index()`` gives the flat table of :meth:`to_csv`; ``df.xs(0, level="segment")`` one
        interval.

        Raises
        ------
        SmibInputError
            When pandas is not installed (the message says how to install it).
        """
        from ..optional import require
        pd = require("pandas", "SimulationResult.to_pandas()")
        frames = []
        for i in range(self.n_lanes):
            block = self.data[i, :int(self.n_samples[i])]
            df = pd.DataFrame(block, columns=list(self.columns_names))
            df["segment"] = df["segment"].astype(int)
            if self.n_lanes != 1:
                df.insert(0, "lane", i)
            frames.append(df)
        out = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=list(self.columns_names))
        out = out.set_index((["lane"] if self.n_lanes != 1 else []) + ["t", "segment"])
        st = self._lanes
        one = self.n_lanes == 1
        out.attrs = {"units": {k: UNITS[k] for k in ("lane", *self.columns_names) if k in UNITS},
                     "status": str(st["status"][0]) if one else [str(s) for s in st["status"]],
                     "message": str(st["message"][0]) if one else [str(s) for s in st["message"]],
                     "t_stop": float(st["t_stop"][0]) if one else [float(v) for v in st["t_stop"]],
                     "controller": self.options.get("controller"), "measurement": self.options.get("measurement")}
        return out

    def plot(self, signals=None, *, fig=None, title: str | None = None, ncols: int = 2):
        """The report's figure of this run: states and power/voltage panels, one line per lane.

        Parameters
        ----------
        signals : sequence of str, optional
            Keys of :data:`smib_analysis.plotting.SIGNALS`; default δ (rad), ω − ω_s (rad/s),
            E, B_L, P_E, V_t (pu) (:data:`~smib_analysis.plotting.DEFAULT_SIGNALS`).  A result
            sampled without outputs has only the state panels.
        fig : matplotlib.figure.Figure, optional
            Drawn into; default a new Figure (no pyplot state).
        title : str, optional
            Default: scenario, controller label, measurement model, limits and ``T_r`` (s).
        ncols : int
            Panels per row.

        Returns
        -------
        matplotlib.figure.Figure
            Save it with :func:`smib_analysis.plotting.save_figure` (PNG or SVG).
        """
        from .. import plotting
        if signals is None:
            signals = plotting.DEFAULT_SIGNALS if "P_E" in self.columns_names else plotting.STATE_SIGNALS
        if title is None:
            o = self.options
            scen = self._lanes["scenario"][0] if self.n_lanes else ""
            tr = (o.get("params") or {}).get("T_r")
            title = (f"case {scen} | {o.get('label') or o.get('controller')} | measurement {o.get('measurement')} | "
                     f"limits {'on' if o.get('limits') else 'off'}" + (f" | T_r = {tr:g} s" if tr else ""))
        return plotting.signals_figure(self, signals, ncols=ncols, title=title, fig=fig)

    def _repr_html_(self) -> str:
        """A table of the lanes for Jupyter (:func:`smib_analysis.richdisplay.simulation_html`)."""
        from ..richdisplay import simulation_html
        return simulation_html(self)

    def __repr__(self):
        st = self._lanes["status"]
        if self.n_lanes == 1:
            return f"SimulationResult({self.scenario!r}, {self.options.get('controller')!r}, status={st[0]!r})"
        counts = {s: int(np.sum(st == s)) for s in dict.fromkeys(st)}
        return f"SimulationResult({self.n_lanes} lanes, {self.options.get('controller')!r}, {counts})"


def stack(parts: list, columns, options) -> SimulationResult:
    """One result from per-lane dicts ``{"data" (N, C), "final" (4,), and the lane fields}``."""
    n = np.array([p["data"].shape[0] for p in parts], int)
    N = int(n.max()) if n.size else 0
    data = np.full((len(parts), N, len(columns)), np.nan)
    for i, p in enumerate(parts):
        data[i, :n[i]] = p["data"]
    kw = {k: [p[k] for p in parts] for k in _LANE_FIELDS}
    kw["exact"] = [p.get("exact") for p in parts]
    final = np.array([p["final"] for p in parts], float).reshape(-1, 4)
    return SimulationResult(data, n, columns, final=final, options=options, **kw)
