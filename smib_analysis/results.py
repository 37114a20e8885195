"""The results object of a nonlinear simulation, with CSV and JSON export (atomic writes, :mod:`.fileio`).

Units: time in s; ``delta`` in rad; ``omega`` in rad/s (absolute speed, ``omega_s``
at synchronism); ``E``, ``B_L``, ``u_f``, ``u_r``, powers and voltages in pu;
``x = [delta - delta_e (rad), omega - omega_s (rad/s), x3 (pu), x4 (pu)]`` as the
controller saw it (see :data:`smib_analysis.simulate.MEASUREMENTS`).
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass, field

import numpy as np

from .fileio import atomic_write  # re-exported: the one safe writer (smib_analysis.fileio)

__all__ = ["SimulationResult", "STATUSES", "atomic_write"]

#: status -> meaning
STATUSES = {
    "ok": "reached t_end",
    "lost_synchronism": "delta left (eps, pi - eps): pole slip (the laws' g31 ~ sin(delta) also vanishes there)",
    "resonance": "the transfer reactance X_1 + X_th - X_1 X_th (B_L - B_C) reached ~0 (SVC-network resonance; P_E, V_t unbounded)",
    "singular": "the controller reached its singular set (x3 or x3 + x4 near 0) or returned a non-finite value",
    "failed": "the integrator failed, the state became non-finite, or the run exhausted its evaluation or "
              "wall-clock budget (the message says which)",
}

_COLUMNS = ("t", "segment", "delta", "omega", "E", "B_L", "x1", "x2", "x3", "x4",
            "u_f", "u_f_cmd", "u_r", "P_E", "P_e", "P_svc", "V_t")


def _clean(obj):
    """JSON-safe copy: numpy -> python, non-finite floats -> None."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


@dataclass
class SimulationResult:
    """One simulated scenario.

    Attributes
    ----------
    t : ndarray (N,)
        Sample times (s): a uniform grid of step ``dt_out`` plus every event time
        twice (end of one segment, start of the next) and the stop time.
    segment : ndarray of int (N,)
        Index into :attr:`segments` of each sample.
    states : ndarray (N, 4)
        Physical states ``delta`` (rad), ``omega`` (rad/s), ``E`` (pu), ``B_L`` (pu).
    x : ndarray (N, 4)
        The paper states the controller received.
    u_f, u_f_cmd, u_r : ndarray (N,)
        Applied field voltage, commanded field voltage (before any limit) and SVC input (pu).
    P_E, P_e, P_svc, V_t : ndarray (N,)
        Electrical power, its excitation and SVC parts in the actual network stage, SVC-bus voltage (pu).
    segments : list of dict
        ``t0, t1`` (s), ``stage``, ``V_th``, ``X_th`` (pu), ``P_m`` (pu) of each interval.
    events : list of dict
        The scenario's events.
    options : dict
        Controller, gains, measurement model, limits, tolerances, method, parameters.
    status : str
        One of :data:`STATUSES`.
    message : str
        Human-readable reason, naming the stage and time when the run stopped early.
    t_stop : float
        Last time integrated (s).
    limit_time : dict
        Seconds each limit was active (``u_f_lower``, ``u_f_upper``, ``B_L_lower``,
        ``B_L_upper``), measured on the output grid; empty when limits are off.
    equilibrium : dict
        The plant's pre-event equilibrium (``delta``, ``omega``, ``E``, ``B_L``, ``u_f``, ``u_r``, ``V_t``, ``P_E``).
    nfev : int
        Right-hand-side evaluations.
    """

    t: np.ndarray
    segment: np.ndarray
    states: np.ndarray
    x: np.ndarray
    u_f: np.ndarray
    u_f_cmd: np.ndarray
    u_r: np.ndarray
    P_E: np.ndarray
    P_e: np.ndarray
    P_svc: np.ndarray
    V_t: np.ndarray
    segments: list
    events: list
    options: dict
    status: str
    message: str
    t_stop: float
    limit_time: dict = field(default_factory=dict)
    equilibrium: dict = field(default_factory=dict)
    nfev: int = 0

    # ------------------------------------------------------------ views
    @property
    def delta(self) -> np.ndarray:
        """Power angle (rad)."""
        return self.states[:, 0]

    @property
    def omega(self) -> np.ndarray:
        """Rotor speed (rad/s)."""
        return self.states[:, 1]

    @property
    def speed_deviation(self) -> np.ndarray:
        """``omega - omega_s`` (rad/s)."""
        return self.states[:, 1] - self.options["omega_s"]

    @property
    def E(self) -> np.ndarray:
        """Transient EMF (pu)."""
        return self.states[:, 2]

    @property
    def B_L(self) -> np.ndarray:
        """TCR susceptance (pu)."""
        return self.states[:, 3]

    @property
    def ok(self) -> bool:
        """True when the run reached ``t_end``."""
        return self.status == "ok"

    @property
    def synchronism(self) -> bool | None:
        """True if ``delta`` stayed in ``(eps, pi - eps)`` to ``t_end``, False if it left, None if undecided (stopped for another reason)."""
        if self.status == "ok":
            return True
        if self.status == "lost_synchronism":
            return False
        return None

    # ------------------------------------------------------------ export
    def columns(self) -> dict[str, np.ndarray]:
        """The sampled signals by column name (see the class docstring for units)."""
        return {"t": self.t, "segment": self.segment, "delta": self.delta, "omega": self.omega,
                "E": self.E, "B_L": self.B_L, "x1": self.x[:, 0], "x2": self.x[:, 1],
                "x3": self.x[:, 2], "x4": self.x[:, 3], "u_f": self.u_f, "u_f_cmd": self.u_f_cmd,
                "u_r": self.u_r, "P_E": self.P_E, "P_e": self.P_e, "P_svc": self.P_svc, "V_t": self.V_t}

    def as_dict(self, signals: bool = True) -> dict:
        """Plain-data form (JSON-ready; non-finite numbers become ``None``)."""
        out = {"status": self.status, "message": self.message, "t_stop": self.t_stop,
               "synchronism": self.synchronism, "options": self.options, "events": self.events,
               "segments": self.segments, "limit_time": self.limit_time,
               "equilibrium": self.equilibrium, "nfev": self.nfev}
        if signals:
            out["signals"] = self.columns()
        return _clean(out)

    def to_json(self, path=None, signals: bool = True, indent: int | None = None) -> str:
        """JSON text of :meth:`as_dict`; written atomically to ``path`` when given."""
        text = json.dumps(self.as_dict(signals), indent=indent, allow_nan=False)
        if path is not None:
            atomic_write(path, text)
        return text

    def to_csv(self, path=None) -> str:
        """CSV of the sampled signals (one header row; units in :data:`_COLUMNS` docs); written atomically to ``path``."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(_COLUMNS)
        cols = self.columns()
        for i in range(len(self.t)):
            w.writerow([int(cols[c][i]) if c == "segment" else repr(float(cols[c][i])) for c in _COLUMNS])
        text = buf.getvalue()
        if path is not None:
            atomic_write(path, text)
        return text
