"""
Robustness to plant-parameter error
===================================

:func:`smib_analysis.studies.robustness.robustness_study` draws plants around the
nominal one (each of ``H, D, X'_d, X_d, T'_0, X_L, V_inf`` times an independent
factor uniform in ``[1 - spread, 1 + spread]``, seeded), keeps every controller
designed at the nominal values, starts each drawn plant at its own pre-fault
equilibrium under that controller and simulates the paper's Cases 1 and 2.  A
draw is stable when the run reaches ``t_end`` without a stop and ends within a
small band of the initial equilibrium.

The study is batched (all draws of one controller and case are lanes of one
vectorised integration) and split over worker processes.  Here 16 draws keep it
quick; ``smib-analysis sweep --study robustness --n 1000`` is the full-size run.
"""

# %%
# Run the study
# -------------
import os
from pathlib import Path

from smib_analysis.studies.robustness import DRAWN, plot_robustness, robustness_study

OUT = Path(os.environ.get("SMIB_EXAMPLES_OUT", "."))  # where the figures and tables go

result = robustness_study(["open_loop", "lqr", "backstepping_like"], n=16, seed=1, spread=0.3)
print("drawn parameters:", DRAWN)
print(f"{result.meta['scenarios']} scenarios in {result.timing['wall_time_s']:.2f} s")
for controller, by_case in result.fraction_stable().items():
    print(f"{controller:20s}", "  ".join(f"Case {k}: {f:5.0%}" for k, f in by_case.items()))

# %%
# Why a draw failed
# -----------------
# ``status`` names the stop (``lost_synchronism``, ``resonance``, ``singular``,
# ``no equilibrium``, ``not settled``) per draw.
from collections import Counter

for (controller, case), statuses in result.status.items():
    print(controller, "Case", case, dict(Counter(statuses)))

# %%
# Plot and export
# ---------------
# The plot takes the results object (it never runs a simulation).
fig = plot_robustness(result)
fig.savefig(OUT / "robustness.png", dpi=90)
result.to_csv(OUT / "robustness.csv")   # one row per (controller, case, draw)
print("wrote", OUT / "robustness.png", "and", OUT / "robustness.csv")
