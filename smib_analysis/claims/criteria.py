"""The quantitative criteria of the claims ledger: every threshold and tolerance, named, with its reason.

Nothing in a claim's check is a typed-in number: it uses these constants, and the report
prints them (:data:`CRITERIA`).  Units: rad for ``delta``, rad/s for ``omega - omega_s``,
pu for ``E``, ``B_L``, ``P_E``, ``V_t``; times in s.

Comparisons
-----------
"a is better (smaller) than b" means ``a < (1 - TIE_REL) b``: values within
:data:`TIE_REL` of each other are a **tie**, and a tie is not "better".  A settling time
of a run that did not settle is ``inf``: any finite time beats it, and two ``inf`` tie.
1 % is well above the resolution of the evidence (settling times are interpolated on a
0.01 s grid from runs at ``rtol = 1e-8``; two laws with identical closed-loop poles give
settling times equal to 1e-8 relative) and below any difference a reader would call better.

Settling and return
-------------------
A signal has *settled* at ``t_s`` when from ``t_s`` to the horizon it stays within
``max(SETTLE_BAND * A, SETTLE_FLOOR[signal])`` of its pre-event value, ``A`` the largest
deviation from that value after the first event.  The absolute floor keeps a signal
that barely moves (``V_t`` under a law that regulates it exactly: ``A ~ 1e-12`` pu) from
being judged on round-off; it is :data:`TOL_FINAL` for every signal.  "Returns to the
pre-event state" means "settled by the horizon" (so within the band there).
The settling time counts from the first event; a crossing in the last
:data:`UNSETTLED_TAIL` of the window, or a run that stops before the horizon, is "not
settled".  Everything is judged up to :data:`FIGURE_HORIZON` (the option
``figure_horizon``): the horizon of the paper's Figures 3-6, which the text does not
print (see its docstring).

Asymptotic claims
-----------------
A claim about ``t -> inf`` (``x -> x_e``, "settles to", "regulated to", "driven to a stable
equilibrium") is judged on a run continued to :data:`LONG_HORIZON` (60 s), not on the
figures' window, with **absolute** bands in the states' units (:data:`CONVERGENCE_BAND`) and
no tail rule.  The run has *converged* at ``t_c`` when every signal the claim names stays
within its band about ``x_e`` from ``t_c`` to the long horizon **and** is at rest there
(``max |dev|`` over the last :data:`REST_WINDOW` s at most :data:`REST_FRACTION` x band: a
trajectory that oscillates inside the band is "still moving", not converged).  It has
provably *not* converged when it stopped (lost synchronism, resonance, singular law,
failure), is outside a band at the long horizon and growing ("diverging"), or is still
moving.  The certificate is the long horizon itself: 60 s is 78 time constants of the
slowest closed-loop mode of law (16) (-1.35 1/s), so a mode that has not decayed by then
is not one of the linearisation's.  (Read at a shorter long horizon ``L``, a run converges only if it
is at rest from ``L - REST_WINDOW`` on: the flip point the sweep gives for ``LONG_HORIZON`` is
that time plus 10 s, not the convergence time ``t_c`` the evidence quotes.)

Bands: 1e-3 in every state's unit -- 1e-3 rad = 0.057 deg of power angle, 1e-3 rad/s =
0.16 mHz of frequency, 1e-3 pu of E, B_L, P_E and V_t.  Source: the usual convergence
tolerance of a transient-stability program's initialisation and of a power flow is of
this order (1e-3 pu mismatch or tighter), and every value is below what a plotted
figure of the paper resolves (its axes span ~0.5 rad, ~5 rad/s, ~0.2 pu); the range
1e-4 .. 1e-2 (:data:`PARAMETERS`) is swept for the flip point.

Transients
----------
"Regulation", "returns" and "transiently stable" claims also judge the transient: the
power angle must stay in the region of operation of Section 2, ``D = {0 < x1 + delta_e <
pi/2}`` (corrected form, where the laws' ``g31 ~ sin delta`` keeps its sign), and ``V_t``
within :data:`VT_BAND_OPEN` of its pre-fault value while the line is open and within
:data:`VT_BAND` after the first event in every other stage except the fault itself (a
bolted fault sets the voltage, not the controller).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["LONG_HORIZON", "CONVERGENCE_BAND", "REST_WINDOW", "REST_FRACTION", "PARAMETERS", "Parameter",
           "value", "FIGURE_HORIZON", "TIE_REL", "SETTLE_BAND", "SETTLE_FLOOR", "UNSETTLED_TAIL", "TOL_FINAL", "REGION",
           "VT_BAND_OPEN", "VT_BAND", "GREATLY", "COMPARABLE", "ALMOST_IDENTICAL", "SLIGHTLY_DIFFER", "QUICK",
           "SIMPLER_MARGIN", "STATED_VT", "VT_ROUND", "SAME_CURVE", "CRITERIA", "tie", "better", "at_most",
           "clearly_fewer"]

#: horizon (s) of the paper's Figures 3-6, up to which every time-domain claim is judged.  The text of the
#: paper available here does not print the figures' time axis; 5 s is our assumption: after Case 2's last
#: event (2.5 s), since the text describes the recovery from it, and shorter than the simulations' 10 s
#: (a reviewer who saw the figures reports that they end earlier).  Option ``figure_horizon``.
FIGURE_HORIZON = 5.0
#: relative tolerance of every comparison: closer than this is a tie (-)
TIE_REL = 0.01
#: settling band: fraction of the largest deviation from the pre-event value (-)
SETTLE_BAND = 0.02
#: absolute floor of the settling band (rad, rad/s or pu): "returned" within at least this
TOL_FINAL = 1e-3
#: the floor per signal (rad, rad/s, pu, pu, pu, pu)
SETTLE_FLOOR = {"delta": TOL_FINAL, "omega": TOL_FINAL, "E": TOL_FINAL, "B_L": TOL_FINAL, "P_E": TOL_FINAL,
                "V_t": TOL_FINAL}
#: a crossing in the last UNSETTLED_TAIL of the window is "not settled" (-)
UNSETTLED_TAIL = 0.05
#: region of operation of Section 2 (corrected): 0 < delta < pi/2 (rad) throughout the run
REGION = (0.0, math.pi / 2)
#: |V_t - V_t0| while the line is open at most this (pu): our criterion, the usual order of short-term
#: (emergency) voltage ranges; the paper gives no number
VT_BAND_OPEN = 0.2
#: |V_t - V_t0| after the first event, in every stage but the fault and the open line, at most this (pu):
#: the usual +-10 % normal operating range
VT_BAND = 0.1
#: "greatly better convergence": settling time at most this fraction of the other's (-)
GREATLY = 0.5
#: "good dynamic properties as compared to": settling at most this times the best other's (-)
COMPARABLE = 1.1
#: "almost identical" time histories: relative distance at most this (-)
ALMOST_IDENTICAL = 0.10
#: "slightly differ": relative distance at most this (-)
SLIGHTLY_DIFFER = 0.25
#: "quickly": settled within this many seconds of the first event (s)
QUICK = 3.0
#: a complexity count is clearly smaller when at most (1 - SIMPLER_MARGIN) times the other (-)
SIMPLER_MARGIN = 0.2
#: the terminal voltage Section 4 states (pu) and its printed rounding (pu)
STATED_VT, VT_ROUND = 0.9897, 5e-5
#: two plotted curves closer than this relative distance are drawn as one (captions say so) (-)
SAME_CURVE = 1e-6

#: long horizon (s) of the asymptotic criterion: runs are continued to it (see "Asymptotic claims")
LONG_HORIZON = 60.0
#: absolute convergence band per signal about x_e (rad, rad/s, pu, pu, pu, pu)
CONVERGENCE_BAND = {"delta": 1e-3, "omega": 1e-3, "E": 1e-3, "B_L": 1e-3, "P_E": 1e-3, "V_t": 1e-3}
#: "at rest": over the last REST_WINDOW (s) of the long run, |dev| <= REST_FRACTION x band (-)
REST_WINDOW, REST_FRACTION = 10.0, 0.01

#: (name, value, unit, meaning) of every constant, for the report
CRITERIA = (
    ("FIGURE_HORIZON", FIGURE_HORIZON, "s", "horizon of every time-domain criterion (option figure_horizon; "
                                            "the figures' axis is not printed in the text: our assumption)"),
    ("TIE_REL", TIE_REL, "-", "relative tolerance of every comparison: closer is a tie, and a tie is not 'better'"),
    ("SETTLE_BAND", SETTLE_BAND, "-", "settling band: fraction of the largest deviation from the pre-event value"),
    ("TOL_FINAL", TOL_FINAL, "rad, rad/s, pu", "absolute floor of the settling band (no verdict on round-off)"),
    ("REGION", "0 < δ < π/2", "rad", "region of operation D of Section 2 (corrected), for the whole run"),
    ("VT_BAND_OPEN", VT_BAND_OPEN, "pu", "max |V_t − V_t0| while the line is open"),
    ("VT_BAND", VT_BAND, "pu", "max |V_t − V_t0| after the first event, outside the fault and the open line"),
    ("GREATLY", GREATLY, "-", "'greatly better': settling time at most this fraction of the other's"),
    ("COMPARABLE", COMPARABLE, "-", "'good as compared to': settling at most this times the best other's"),
    ("ALMOST_IDENTICAL", ALMOST_IDENTICAL, "-", "'almost identical': max relative distance of the histories"),
    ("SLIGHTLY_DIFFER", SLIGHTLY_DIFFER, "-", "'slightly differ': max relative distance of the histories"),
    ("QUICK", QUICK, "s", "'quickly': settled within this time of the first event"),
    ("SIMPLER_MARGIN", SIMPLER_MARGIN, "-", "a complexity count is clearly smaller at ≤ (1 − margin) × the other's"),
    ("VT_ROUND", VT_ROUND, "pu", "rounding of the stated V_t = 0.9897 pu"),
    ("LONG_HORIZON", LONG_HORIZON, "s", "asymptotic claims: runs continued to this horizon"),
    ("CONVERGENCE_BAND", CONVERGENCE_BAND["delta"], "rad, rad/s, pu", "asymptotic claims: absolute band about x_e "
                                                                       "of every signal"),
    ("REST_FRACTION", REST_FRACTION, "-", f"asymptotic claims: at rest when |dev| ≤ this × band over the last "
                                          f"{REST_WINDOW:g} s"),
)


@dataclass(frozen=True)
class Parameter:
    """One criterion parameter: its documented default and the range a referee could defend.

    Attributes
    ----------
    name : str
        The constant of this module.
    default, lo, hi : float
        Default and range (the parameter's unit).
    unit : str
    source : str
        Why the default and the range (a source or a stated assumption).
    rereads : bool
        ``True`` when changing it changes the evidence read off the trajectories (the horizon, the
        bands): the sensitivity sweep then re-reads the stored runs (never a new simulation);
        ``False`` for a threshold a check compares with.
    """

    name: str
    default: float
    lo: float
    hi: float
    unit: str
    source: str
    rereads: bool = False


#: every criterion parameter with its default and range (the sensitivity sweep, :mod:`.sensitivity`)
PARAMETERS = {p.name: p for p in (
    Parameter("FIGURE_HORIZON", FIGURE_HORIZON, 3.0, 10.0, "s",
              "the figures' time axis is not printed: from just after Case 2's last event to the simulations' "
              "10 s", rereads=True),
    Parameter("TIE_REL", TIE_REL, 0.001, 0.05, "-", "above the evidence's resolution (1e-8), below a visible "
              "difference (5 %)"),
    Parameter("SETTLE_BAND", SETTLE_BAND, 0.01, 0.05, "-", "the textbook 2 % band, and 1 % / 5 % (Ogata, Modern "
              "Control Engineering, settling time)", rereads=True),
    Parameter("TOL_FINAL", TOL_FINAL, 1e-4, 1e-2, "rad, rad/s, pu", "absolute floor of the transient band",
              rereads=True),
    Parameter("UNSETTLED_TAIL", UNSETTLED_TAIL, 0.0, 0.1, "-", "transient settling only: a crossing this close "
              "to the window's end is not settling", rereads=True),
    Parameter("VT_BAND_OPEN", VT_BAND_OPEN, 0.1, 0.3, "pu", "short-term (emergency) voltage ranges"),
    Parameter("VT_BAND", VT_BAND, 0.05, 0.15, "pu", "normal operating voltage range ±5 .. ±15 %"),
    Parameter("GREATLY", GREATLY, 0.3, 0.7, "-", "'greatly better': at most 30 .. 70 % of the other's time"),
    Parameter("COMPARABLE", COMPARABLE, 1.0, 1.25, "-", "'good as compared to': up to 25 % slower"),
    Parameter("ALMOST_IDENTICAL", ALMOST_IDENTICAL, 0.05, 0.2, "-", "relative distance a reader calls 'almost "
              "identical' on the figures' scale"),
    Parameter("SLIGHTLY_DIFFER", SLIGHTLY_DIFFER, 0.1, 0.5, "-", "relative distance a reader calls 'slightly "
              "different'"),
    Parameter("QUICK", QUICK, 2.0, 5.0, "s", "'quickly': no source; from 2 s to the figures' window"),
    Parameter("SIMPLER_MARGIN", SIMPLER_MARGIN, 0.1, 0.3, "-", "a count 10 .. 30 % smaller is 'clearly' smaller"),
    Parameter("LONG_HORIZON", LONG_HORIZON, 20.0, LONG_HORIZON, "s", "re-read on the stored 60 s runs: 20 s is "
              "26 time constants of law (16)'s slowest mode", rereads=True),
    Parameter("CONVERGENCE_BAND", CONVERGENCE_BAND["delta"], 1e-4, 1e-2, "rad, rad/s, pu",
              "initialisation / power-flow tolerances (see 'Asymptotic claims')", rereads=True),
    Parameter("REST_FRACTION", REST_FRACTION, 1e-3, 0.1, "-", "at rest: the residual motion well inside the band",
              rereads=True),
)}


def value(ev, name: str) -> float:
    """The value of criterion parameter ``name`` for evidence ``ev``: ``ev["criteria"][name]``, else the default.

    The sensitivity sweep (:mod:`.sensitivity`) puts other values in ``ev["criteria"]``.
    """
    got = (ev.get("criteria") or {}) if hasattr(ev, "get") else {}
    return got.get(name, PARAMETERS[name].default if name in PARAMETERS else globals()[name])


def tie(a: float, b: float, rel: float = TIE_REL) -> bool:
    """``True`` when ``a`` and ``b`` are within ``rel`` of the larger magnitude (two ``inf`` tie)."""
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= rel * max(abs(a), abs(b))


def better(a: float, b: float, rel: float = TIE_REL) -> bool:
    """``a`` smaller than ``b`` beyond the tie tolerance (``a < (1 - rel) b``); ``inf`` = worst."""
    if math.isnan(a) or math.isnan(b):
        return False
    if math.isinf(a):
        return False
    if math.isinf(b):
        return True
    return a < b and not tie(a, b, rel)


def at_most(a: float, bound: float) -> bool:
    """``a <= bound`` (``inf``/``nan`` never)."""
    return math.isfinite(a) and a <= bound


def clearly_fewer(a: float, b: float, margin: float = SIMPLER_MARGIN) -> bool:
    """Count ``a`` clearly smaller than ``b``: ``a <= (1 - margin) b``."""
    return a <= (1.0 - margin) * b
