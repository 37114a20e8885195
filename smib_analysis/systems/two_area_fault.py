"""The tie fault at the SVC's bus on the two-area system, per controller: closed-loop runs, nonlinear AVR + PSS.

Scenario (:func:`.two_area_tds.tie_fault_scenario`, unchanged): a three-phase fault at the SVC's bus
(bus 8 by default, Kundur's bus 13) through ANDES's ``Fault`` impedance ``j 1e-4`` pu -- the network stage
with that bus shorted, so ``V_s ~ 0`` and the SVC's effect on every machine's power (``g42``) vanishes while
it lasts -- cleared by tripping one of the three 7-8 tie circuits (``Line_4``), with or without reclosing it
(:data:`RECLOSE_DELAY` s later).

Controllers (:data:`FAULT_CONTROLLERS`):

* ``open-loop``: constant ``u_f``, ``u_r``;
* ``avr-pss``: Kundur's AVR + PSS (:mod:`.two_area_baseline`) simulated **nonlinearly**: the measured
  terminal voltage ``|V_ti|`` of the actual network stage (the compiled :func:`.two_area_baseline.terminal_voltage`),
  the PSS's and exciter's linear blocks as a state-space realisation per machine (four states: washout and
  two lead-lags, exciter lag); ``u_fi = u_fie + v_i``;
* ``decentralised-16`` (COI angles) and ``decentralised-16-ref1`` (machine 1's angle): the decentralised law
  (16) (:class:`.two_area_control.DecentralisedLaw16`) under a measurement model of
  :data:`smib_analysis.choices.MEASUREMENTS` (who sees the fault: :mod:`.two_area_control`).

Integration: SciPy ``solve_ivp`` (:data:`RUN_METHOD`, ``rtol`` :data:`RUN_RTOL`, ``atol`` :data:`RUN_ATOL`)
piecewise between the stages, restarted at each; the run stops at the first **loss of synchronism**
(some ``|delta_i - delta_COI|`` reaches :data:`SLIP_ANGLE` = pi rad: a pole slip against the rest of the
system; located by an event) or when the right-hand side has been evaluated :data:`MAX_NFEV` times
(``status = "failed"``: the law's singular set or a stiff blow-up).  Speeds are integrated as deviations
``omega_i - omega_s`` (rad/s).  (The package's events engine, :func:`smib_analysis.engines.events.run_lane`,
is not used here: its lane carries the plant's states only and no two-area stop test.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import choices as C
from ..errors import SmibInputError, check_choice, check_real

__all__ = ["FAULT_CONTROLLERS", "SLIP_ANGLE", "MAX_NFEV", "RECLOSE_DELAY", "T_FAULT", "RUN_METHOD", "RUN_RTOL",
           "RUN_ATOL", "FaultRun", "closed_loop_model", "fault_scenario", "simulate_fault", "x_e_stable"]

#: controllers of the fault study (names of :data:`.two_area_study.CONTROLLERS`)
FAULT_CONTROLLERS = ("open-loop", "avr-pss", "decentralised-16", "decentralised-16-ref1")
#: a machine's angle from the centre of inertia at which synchronism is lost (rad)
SLIP_ANGLE = float(np.pi)
#: right-hand-side evaluations one run may take (a run beyond it is "failed")
MAX_NFEV = 60_000
#: reclosing delay after clearing (s), as the SMIB's CCT (:data:`smib_analysis.studies.cct.RECLOSE_DELAY`)
RECLOSE_DELAY = 0.5
#: fault instant (s), as the SMIB's CCT
T_FAULT = 0.5
#: integrator and tolerances of the fault runs (atol in rad, rad/s, pu)
RUN_METHOD = "LSODA"
RUN_RTOL = 1e-6
RUN_ATOL = 1e-8


class _Budget(Exception):
    pass


@dataclass(frozen=True)
class FaultRun:
    """One run through a fault scenario.

    Attributes
    ----------
    controller, measurement : str
    scenario : str
    t : ndarray (m,) (s)
    x : ndarray (m, 3n + 1): physical plant states (``delta_i`` rad, ``omega_i`` rad/s, ``E_i`` pu, ``B_L`` pu)
    status : str
        ``"ok"`` (reached ``t_end`` in synchronism), ``"slip"`` (loss of synchronism) or ``"failed"``.
    message : str
    t_stop : float (s)
    max_coi_angle : float (rad)
        Largest ``|delta_i - delta_COI|`` of the run.
    speed_spread_end : float (rad/s)
        ``max_i omega_i - min_i omega_i`` at the run's end (0 when the machines swing together).
    nfev : int
    """

    controller: str
    measurement: str
    scenario: str
    t: np.ndarray
    x: np.ndarray
    status: str
    message: str
    t_stop: float
    max_coi_angle: float
    speed_spread_end: float
    nfev: int
    meta: dict = field(default_factory=dict)

    @property
    def stable(self) -> bool:
        """Synchronism kept to the horizon (:data:`SLIP_ANGLE`) with no integration failure."""
        return self.status == "ok"

    def summary(self) -> dict:
        return {"controller": self.controller, "measurement": self.measurement, "scenario": self.scenario,
                "status": self.status, "message": self.message, "t_stop": self.t_stop,
                "max_coi_angle": self.max_coi_angle, "speed_spread_end": self.speed_spread_end, "nfev": self.nfev}


def fault_scenario(system, t_clear: float, reclose: bool, *, t_fault: float = T_FAULT, settle: float = 10.0,
                   circuit: str = "Line_4"):
    """The tie fault at the SVC's bus from ``t_fault`` for ``t_clear`` s (s), ``circuit`` tripped, reclosed
    :data:`RECLOSE_DELAY` s later when ``reclose``; horizon ``settle`` s after the last event."""
    from .two_area_tds import tie_fault_scenario
    t_clear = check_real("t_clear", t_clear, lo=0.0)
    settle = check_real("settle", settle, lo=0.0, hi=1e3, hi_open=False)
    t_cl = t_fault + t_clear
    t_rc = t_cl + RECLOSE_DELAY if reclose else None
    return tie_fault_scenario(system.case, bus=system.svc_bus, circuit=circuit, t_fault=t_fault, t_clear=t_cl,
                              t_reclose=t_rc, t_end=(t_rc if reclose else t_cl) + settle)


# ------------------------------------------------------------------ closed-loop models
class _Model:
    """``rhs(y, pp)`` of a closed loop in ``y = (delta, omega - omega_s, E, B_L, controller states)``."""

    def __init__(self, system, name, measurement):
        self.system, self.name, self.measurement = system, name, measurement
        n = system.n
        self._shift = np.zeros(len(system.symbols.states))
        self._shift[n:2 * n] = system.omega_s
        self._u0 = np.array(system.equilibrium["u"], float)
        self._rhs = system.kernel.rhs
        self.n_extra = 0
        self._law = None
        if name.startswith("decentralised"):
            from .two_area_control import DecentralisedLaw16
            opts = {"reference": "machine", "ref_machine": 1} if name.endswith("ref1") else {}
            self._law = DecentralisedLaw16(system, measurement=measurement, **opts)
            self._kl, self._extra = self._law.kernel.law, self._law.extra
        elif name == "avr-pss":
            self._avr_pss()

    def _avr_pss(self):
        import control

        from .two_area_baseline import KUNDUR_AVR_PSS, terminal_voltage_function
        s, g, n = self.system, KUNDUR_AVR_PSS, self.system.n
        sv = control.tf("s")
        pss = g.K_STAB * (sv * g.T_w / (1 + sv * g.T_w)) * (1 + sv * g.T1) / (1 + sv * g.T2) \
            * (1 + sv * g.T3) / (1 + sv * g.T4) / s.omega_s
        ss = control.ss(pss)
        self._pa, self._pb = np.asarray(ss.A, float), np.asarray(ss.B, float).ravel()
        self._pc, self._pd = np.asarray(ss.C, float).ravel(), float(np.asarray(ss.D).ravel()[0])
        self._np = self._pa.shape[0]
        self._ka, self._tr = g.K_A, g.T_R
        self._vt = terminal_voltage_function(s)
        self._vref = self._vt(s.equilibrium["x"], s.parameter_vector())
        self.n_extra = n * (self._np + 1)

    def y0(self) -> np.ndarray:
        s = self.system
        y = np.concatenate([s.equilibrium["x"], np.zeros(self.n_extra)])
        y[s.n:2 * s.n] -= s.omega_s
        return y

    def rhs(self, y, pp):
        s, n = self.system, self.system.n
        ns = len(self._shift)
        x = y[:ns] + self._shift
        u = self._u0.copy()
        if self._law is not None:
            v = self._kl(x, pp, self._extra)
            u[:n], u[-1] = v[:n], v[n]
            return np.asarray(self._rhs(x, u, pp), float)
        if self.n_extra == 0:
            return np.asarray(self._rhs(x, u, pp), float)
        z = y[ns:].reshape(n, self._np + 1)
        dw = x[n:2 * n] - s.omega_s
        vt = self._vt(x, pp)
        dz = np.empty_like(z)
        for i in range(n):
            q = z[i, :self._np]
            vs = self._pc @ q + self._pd * dw[i]
            dz[i, :self._np] = self._pa @ q + self._pb * dw[i]
            dz[i, -1] = (self._ka * (self._vref[i] - vt[i] + vs) - z[i, -1]) / self._tr
        u[:n] += z[:, -1]
        return np.concatenate([np.asarray(self._rhs(x, u, pp), float), dz.ravel()])


def closed_loop_model(system, controller: str, measurement: str = C.DEFAULT_MEASUREMENT) -> _Model:
    """The closed loop of ``controller`` (:data:`FAULT_CONTROLLERS`) on ``system`` under ``measurement``
    (:data:`smib_analysis.choices.MEASUREMENTS`; read by the decentralised law only)."""
    check_choice("controller", controller, FAULT_CONTROLLERS)
    check_choice("measurement", measurement, C.MEASUREMENTS)
    return _Model(system, controller, measurement)


def x_e_stable(system, controller: str) -> tuple:
    """``(stable, rightmost Re lambda (1/s))`` of ``controller``'s closed loop at ``x_e`` (intact network; the
    linear study :func:`.two_area_study.linear_study`, the angle reference excluded)."""
    from .two_area_study import linear_study
    d = linear_study(system, [controller])[controller]
    return bool(d["stable"]), float(d["rightmost"].eigenvalue.real)


# ------------------------------------------------------------------ runs
def simulate_fault(system, controller: str, t_clear: float, reclose: bool, *,
                   measurement: str = C.DEFAULT_MEASUREMENT, settle: float = 10.0, dt_out: float | None = 0.01,
                   rtol: float = RUN_RTOL, atol: float = RUN_ATOL, max_nfev: int = MAX_NFEV, model=None) -> FaultRun:
    """Integrate ``controller``'s closed loop from ``x_e`` through :func:`fault_scenario` (module docstring).

    ``dt_out`` (s): the output grid (``None``: the stage ends only, for the CCT's verdicts).
    """
    from scipy.integrate import solve_ivp
    m = closed_loop_model(system, controller, measurement) if model is None else model
    sc = fault_scenario(system, t_clear, reclose, settle=settle)
    n = system.n
    w = np.asarray(system.case.gen["M"], float)
    w = w / w.sum()
    ns = len(system.symbols.states)
    count = {"nfev": 0}

    def slip(t, y):
        d = y[:n]
        return SLIP_ANGLE - np.max(np.abs(d - d @ w))
    slip.terminal, slip.direction = True, -1
    ends = sc.times[1:] + (sc.t_end,)
    y = m.y0()
    ts, xs = [np.array([0.0])], [y[None, :ns].copy()]
    status, message, t_stop = "ok", "reached t_end", sc.t_end
    for t0, t1, st in zip(sc.times, ends, sc.stages):
        if t1 <= t0:
            continue
        pp = system.parameter_vector(st.out_of_service, {b: 1.0 / z for b, z in st.faults})

        def f(t, yy, pp=pp):
            count["nfev"] += 1
            count["t"], count["y"] = t, yy
            if count["nfev"] > max_nfev:
                raise _Budget()
            return m.rhs(yy, pp)
        grid = None if dt_out is None else np.arange(np.ceil(t0 / dt_out) * dt_out, t1, dt_out)
        grid = None if grid is None else np.unique(np.concatenate([grid[(grid > t0) & (grid < t1)], [t1]]))
        try:
            with np.errstate(all="ignore"):
                sol = solve_ivp(f, (t0, t1), y, method=RUN_METHOD, rtol=rtol, atol=atol, events=slip,
                                t_eval=grid if grid is not None else [t1])
        except _Budget:
            yl = count["y"]
            status, message, t_stop = "failed", (f"more than {max_nfev} right-hand-side evaluations in stage "
                                                 f"{st.name!r} (the law's singular set or a stiff blow-up), stuck at "
                                                 f"t = {count['t']:.4g} s with max E = {np.max(yl[2 * n:3 * n]):.3g} "
                                                 f"pu, B_L = {yl[3 * n]:.3g} pu"), float(count["t"])
            break
        sy = np.asarray(sol.y, float).reshape(len(y), -1)  # SciPy leaves [] when no t_eval point was reached
        if sol.status < 0 or not np.all(np.isfinite(sy)):
            status, message, t_stop = "failed", f"integration failed in stage {st.name!r}: {sol.message}", t0
            break
        ts.append(np.asarray(sol.t, float))
        xs.append(sy[:ns].T)
        if sol.status == 1:
            te = float(sol.t_events[0][0])
            ts.append(np.array([te]))
            xs.append(sol.y_events[0][:1, :ns])
            status, message, t_stop = "slip", f"|delta_i - delta_COI| reached pi rad at t = {te:.4g} s", te
            break
        y = sy[:, -1].copy()
    t = np.concatenate(ts)
    x = np.concatenate(xs)
    x[:, n:2 * n] += system.omega_s
    d = x[:, :n]
    coi = np.abs(d - (d @ w)[:, None])
    return FaultRun(controller, measurement, sc.name, t, x, status, message, float(t_stop), float(coi.max()),
                    float(np.ptp(x[-1, n:2 * n])), int(count["nfev"]),
                    {"reclose": bool(reclose), "t_clear": float(t_clear), "method": RUN_METHOD, "rtol": rtol,
                     "atol": atol, "slip_angle": SLIP_ANGLE})
