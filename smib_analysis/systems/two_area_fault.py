"""The tie fault at the SVC's bus on the two-area system, per controller: closed-loop runs, nonlinear AVR + PSS.

Scenario (:func:`.two_area_tds.tie_fault_scenario`, unchanged): a three-phase fault at the SVC's bus
(bus 8 by default, Kundur's bus 13) through ANDES's ``Fault`` impedance ``j 1e-4`` pu -- the network stage
with that bus shorted, so ``V_s ~ 0`` and the SVC's effect on every machine's power (``g42``) vanishes while
it lasts -- cleared by tripping one of the three 7-8 tie circuits (``Line_4``), with or without reclosing it
(:data:`RECLOSE_DELAY` s later).

Controllers (:data:`FAULT_CONTROLLERS`):

* ``open-loop``: constant ``u_f``, ``u_r``;
* ``avr-pss``: Kundur's AVR + PSS (:mod:`.two_area_baseline`) simulated **nonlinearly**
  (:class:`.two_area_baseline.AvrPssLaw`): the measured terminal voltage ``|V_ti|`` of the actual network
  stage, the PSS's and exciter's blocks as four states per machine (washout, two lead-lags, exciter lag:
  :func:`.two_area_baseline.avr_pss_dynamics`), generated into the loop's kernel; ``u_fi = u_fie + z_fi``;
* ``decentralised-16`` (COI angles) and ``decentralised-16-ref1`` (machine 1's angle): the decentralised law
  (16) (:class:`.two_area_control.DecentralisedLaw16`) under a measurement model of
  :data:`smib_analysis.choices.MEASUREMENTS` (who sees the fault: :mod:`.two_area_control`).

Integration: the package's engines.  Each controller's closed loop is a :class:`~.two_area_loop.TwoAreaLoop`
(:func:`closed_loop_model`), integrated by :func:`.two_area_tds.run_loop` on the compiled Dormand-Prince lane
(:data:`RUN_METHOD`, ``rtol`` :data:`RUN_RTOL`, ``atol`` :data:`RUN_ATOL`; numba, SciPy's RK45 without it): one
stage loop over the scenario's network stages (steps end exactly on each event), with the engine's own stop
tests -- the run stops at the first **loss of synchronism** (some ``|delta_i - delta_COI|`` reaches
:data:`SLIP_ANGLE` = pi rad, :meth:`TwoAreaLoop.guards`, located on the dense output: ``status = "slip"``)
or fails (``status = "failed"``: non-finite state, step-size underflow at the law's singular set, or more
than :data:`MAX_NFEV` right-hand-side evaluations: a stiff blow-up).  Speeds are integrated as deviations
``omega_i - omega_s`` (rad/s).  ``method`` may name a SciPy method instead (the event-located lane,
:func:`smib_analysis.engines.events.run_lane`, on the same loop).  Before, this module ran its own
``solve_ivp`` loop (LSODA, ``rtol`` 1e-6); the tests keep such a loop (DOP853 and Radau on an independent
right-hand side) as the cross-check of these runs.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import choices as C
from ..errors import check_choice, check_real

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
#: integrator and tolerances of the fault runs (atol in rad, rad/s, pu): the compiled Dormand-Prince lane
RUN_METHOD = C.COMPILED_METHODS[0]
RUN_RTOL = 1e-8
RUN_ATOL = 1e-10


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
def closed_loop_model(system, controller: str, measurement: str = C.DEFAULT_MEASUREMENT):
    """The :class:`~.two_area_loop.TwoAreaLoop` of ``controller`` (:data:`FAULT_CONTROLLERS`) on ``system`` under
    ``measurement`` (:data:`smib_analysis.choices.MEASUREMENTS`; read by the decentralised law only): the open
    loop, the nonlinear AVR + PSS (:class:`.two_area_baseline.AvrPssLaw`, its ``4 n`` states integrated with the
    plant's) or the decentralised law (16) (:class:`.two_area_control.DecentralisedLaw16`)."""
    from .two_area_loop import CONTROLLERS, TwoAreaLoop
    check_choice("controller", controller, FAULT_CONTROLLERS)
    check_choice("measurement", measurement, C.MEASUREMENTS)
    if controller == "avr-pss":
        from .two_area_baseline import AvrPssLaw
        return TwoAreaLoop(system, AvrPssLaw(system), controller)
    opts = CONTROLLERS[controller]
    if opts is None:
        return TwoAreaLoop(system, None, controller)
    from .two_area_control import DecentralisedLaw16
    return TwoAreaLoop(system, DecentralisedLaw16(system, measurement=measurement, **opts), controller)


def x_e_stable(system, controller: str) -> tuple:
    """``(stable, rightmost Re lambda (1/s))`` of ``controller``'s closed loop at ``x_e`` (intact network; the
    linear study :func:`.two_area_study.linear_study`, the angle reference excluded)."""
    from .two_area_study import linear_study
    d = linear_study(system, [controller])[controller]
    return bool(d["stable"]), float(d["rightmost"].eigenvalue.real)


# ------------------------------------------------------------------ runs
#: the compiled lane's stop statuses -> :attr:`FaultRun.status`
_STATUS = {"ok": "ok", "lost_synchronism": "slip"}


def simulate_fault(system, controller: str, t_clear: float, reclose: bool, *,
                   measurement: str = C.DEFAULT_MEASUREMENT, settle: float = 10.0, dt_out: float | None = 0.01,
                   rtol: float = RUN_RTOL, atol: float = RUN_ATOL, max_nfev: int = MAX_NFEV, model=None,
                   method: str = RUN_METHOD) -> FaultRun:
    """Integrate ``controller``'s closed loop from ``x_e`` through :func:`fault_scenario` (module docstring).

    ``dt_out`` (s): the output grid (``None``: the stage ends only, for the CCT's verdicts); ``rtol``, ``atol``
    (rad, rad/s, pu) and ``max_nfev`` (right-hand-side evaluations) of the lane; ``model`` a
    :func:`closed_loop_model` to reuse (its compiled kernel); ``method`` :data:`RUN_METHOD` (the compiled lane)
    or a SciPy method of the event-located lane (the same loop, stop tests and stages).
    """
    from .two_area_tds import run_loop
    loop = closed_loop_model(system, controller, measurement) if model is None else model
    sc = fault_scenario(system, t_clear, reclose, settle=settle)
    n, ns = system.n, len(system.symbols.states)
    run = run_loop(loop, sc, rtol=rtol, atol=atol, method=method, t_out=[0.0] if dt_out is None else None,
                   dt_out=0.01 if dt_out is None else dt_out, voltages=False, max_nfev=max_nfev)
    status = _STATUS.get(run.status, "failed")
    message = run.message
    if message.startswith("evaluation budget exhausted") and " in segment " in message:  # MAX_NFEV, not the lane's
        message = (f"more than {int(max_nfev)} right-hand-side evaluations (a stiff blow-up or the law's singular "
                   "set)" + message[message.index(" in segment "):])
    x = np.array(run.x[:, :ns], float)
    w = np.asarray(system.case.gen["M"], float)
    d = x[:, :n]
    coi = np.abs(d - (d @ w / w.sum())[:, None])
    t_stop = sc.t_end if status == "ok" else float(run.t[-1])
    return FaultRun(controller, measurement, sc.name, np.asarray(run.t, float), x, status, message, float(t_stop),
                    float(coi.max()), float(np.ptp(x[-1, n:2 * n])), int(run.nfev),
                    {"reclose": bool(reclose), "t_clear": float(t_clear), "method": method, "rtol": rtol,
                     "atol": atol, "slip_angle": SLIP_ANGLE, "max_nfev": int(max_nfev)})
