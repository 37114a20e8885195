"""
Critical clearing time of three controllers
===========================================

The critical clearing time (CCT) is the longest fault duration after which the
closed loop still returns to its post-fault equilibrium.
:func:`smib_analysis.studies.cct.cct_study` finds it by bisection on the clearing
time ``t_c`` (1 ms tolerance) for a bolted three-phase fault at the fraction
``lambda`` of one line, at 0.5 s, cleared by opening the line at ``0.5 + t_c``,
with or without reclosing 0.5 s later.  A run counts as stable when ``delta``
stays in ``(0, pi)``, no other stop occurs (singular set, network resonance,
integration failure) and the state enters a small band about the post-fault
equilibrium within 20 s of the last event.  ``censored`` means stable up to the
search limit (2 s): the CCT is at least that.

Here: the open loop, the LQR comparison design and the AVR + PSS + SVC
(static) design, at two fault locations.
"""

# %%
# Run the study
# -------------
import os
from pathlib import Path

from smib_analysis.studies.cct import cct_study, plot_cct

OUT = Path(os.environ.get("SMIB_EXAMPLES_OUT", "."))  # where the figures and tables go

controllers = ["open_loop", "lqr", "conventional"]
result = cct_study(controllers, locations=(0.1, 0.5), reclose=(True, False))
for p in result.points:
    bound = ">=" if p.censored else "  "
    print(f"{p.controller:14s} lambda {p.location:.1f} {'reclose   ' if p.reclose else 'no reclose'} "
          f"CCT {bound}{p.cct:.3f} s  (beyond it: {p.reason}; {p.runs} runs)")

# %%
# Reclosing does not always help
# ------------------------------
# Reclosing restores the pre-fault network half a second after clearing; whether
# that helps depends on where in its swing the rotor is at that instant.
for name in controllers:
    for lam in (0.1, 0.5):
        r = result.select(controller=name, location=lam, reclose=True)[0]
        n = result.select(controller=name, location=lam, reclose=False)[0]
        print(f"{name:14s} lambda {lam}: {r.cct:.3f} s with reclosing, {n.cct:.3f} s without")

# %%
# Cross-check against the equal-area criterion
# --------------------------------------------
# With the classical model (``E`` and ``B_L`` constant, ``D = 0``; open loop only)
# and a bolted fault at the SVC bus (``lambda = 0``: no power crosses during the
# fault), the textbook equal-area criterion gives the CCT in closed form.  After
# clearing, one line is open: ``P_max = E_0 V / (X'_d + X_T + 2 X_L)`` (``X_L``
# is the two lines in parallel).  Critical clearing angle
# ``cos(d_cr) = (P_m (d_max - d_0) + P_max cos(d_max)) / P_max`` with
# ``d_max = pi - asin(P_m/P_max)``, and with zero electrical power during the fault
# ``t_cr = sqrt(2 M (d_cr - d_0) / P_m)``.
import math

from smib_analysis import PlantParameters
from smib_analysis.studies.cct import critical_clearing_time

p = PlantParameters.paper()
e0 = p.equilibrium().E
p_max = e0 * p.V_inf / (p.X1 + 2 * p.X_L)
d0 = p.delta_e
d_max = math.pi - math.asin(p.P_m / p_max)
d_cr = math.acos((p.P_m * (d_max - d0) + p_max * math.cos(d_max)) / p_max)
t_cr = math.sqrt(2 * p.M * (d_cr - d0) / p.P_m)
classical = critical_clearing_time("open_loop", location=0.0, reclose=False, classical=True)
print(f"equal-area CCT {t_cr:.4f} s, bisection {classical.cct:.4f} s (tolerance 1 ms)")
assert classical.cct <= t_cr < classical.cct + 1e-3 + 1e-6

# %%
# Plot and export
# ---------------
fig = plot_cct(result)
fig.savefig(OUT / "cct.png", dpi=90)
result.to_json(OUT / "cct.json")
print("wrote", OUT / "cct.png", "and", OUT / "cct.json")
