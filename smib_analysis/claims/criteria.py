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

__all__ = ["FIGURE_HORIZON", "TIE_REL", "SETTLE_BAND", "SETTLE_FLOOR", "UNSETTLED_TAIL", "TOL_FINAL", "REGION",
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
)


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
