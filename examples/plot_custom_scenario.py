"""
A custom scenario file
======================

A scenario is an ordered list of timed events in a TOML file: a ``[scenario]``
table (``name``, ``description``, ``t_end`` in s, all optional) and one
``[[event]]`` table per event with ``t`` (s) and ``kind``:

=============  ==============================================================
``fault``      ``location`` (fraction of one line from the SVC bus, 0..1,
               default 0.5), ``reactance`` (fault reactance, pu, default 0)
``open_line``  opens the faulted line (on a healthy network: trips one line)
``reclose``    recloses the open line, without the fault
``set_pm``     ``factor`` > 0: ``P_m = factor x P_m,nominal`` from then on
=============  ==============================================================

Times must increase strictly; every value is checked (a bad file gives one
line naming the field, never a traceback).  The same file runs from the shell::

    smib-analysis simulate --scenario my_events.toml --controller lqr

Here: a fault close to the infinite bus, cleared without reclosing, followed by
a 10 % load pick-up, under three controllers.
"""

# %%
# Write and load the file
# -----------------------
import os
from pathlib import Path

from matplotlib.figure import Figure

from smib_analysis.cli import main as cli
from smib_analysis.controllers import get_controller
from smib_analysis.scenarios import load_scenario
from smib_analysis.simulate import simulate

OUT = Path(os.environ.get("SMIB_EXAMPLES_OUT", "."))  # where the figures go

TOML = """
[scenario]
name = "far-fault-then-load"
description = "fault at 90 % of one line, line opened after 0.1 s for good, P_m +10 % at 3 s"
t_end = 6.0

[[event]]
t = 0.5
kind = "fault"
location = 0.9

[[event]]
t = 0.6
kind = "open_line"

[[event]]
t = 3.0
kind = "set_pm"
factor = 1.1
"""
path = OUT / "far_fault_then_load.toml"
path.write_text(TOML, encoding="utf-8")
scenario = load_scenario(path)
print(scenario.name, "-", scenario.description)
for ev in scenario.events:
    print("  ", ev.as_dict())

# %%
# Simulate it under three controllers
# -----------------------------------
runs = {}
for name in ("open_loop", "lqr", "conventional"):
    res = simulate(scenario, name)
    label = "Open loop" if name == "open_loop" else get_controller(name).label
    runs[label] = res
    print(f"{label:28s} status {res.status:8s} delta(t_end) = {res.delta[-1]:.4f} rad, "
          f"min V_t = {res.V_t.min():.3f} pu")

fig = Figure(figsize=(8, 5))
ax1, ax2 = fig.subplots(2, 1, sharex=True)
for (label, res), style in zip(runs.items(), ("--", "-", ":")):
    ax1.plot(res.t, res.delta, style, label=label)
    ax2.plot(res.t, res.P_E, style)
for ev in scenario.events:
    for ax in (ax1, ax2):
        ax.axvline(ev.t, color="0.6", lw=0.7)
ax1.set_ylabel("δ (rad)")
ax2.set_ylabel("P_E (pu)")
ax2.set_xlabel("time (s)")
ax1.legend(fontsize=8)
for ax in (ax1, ax2):
    ax.grid(True, alpha=0.3)
fig.suptitle(scenario.description, fontsize=10)
fig.tight_layout()
fig.savefig(OUT / "custom_scenario.png", dpi=90)
print("wrote", OUT / "custom_scenario.png")

# %%
# The same file through the command line
# --------------------------------------
# :func:`smib_analysis.cli.main` is what the ``smib-analysis`` command runs.
code = cli(["simulate", "--scenario", str(path), "--controller", "lqr"])
assert code == 0

# %%
# The files shipped in ``examples/scenarios``
# -------------------------------------------
try:
    here = Path(__file__).resolve().parent
except NameError:  # sphinx-gallery runs the examples from their own folder, without __file__
    here = Path.cwd()
for shipped in sorted((here / "scenarios").glob("*.toml")):
    sc = load_scenario(shipped)
    print(f"{shipped.name:16s} {len(sc.events)} events, t_end {sc.t_end:g} s: {sc.description}")
