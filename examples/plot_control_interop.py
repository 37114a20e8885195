"""
python-control interoperability
===============================

:func:`smib_analysis.linear.closed_loop_statespace` returns an ordinary
:class:`control.StateSpace`, linearised exactly (symbolic derivatives) at the
operating point, with labelled signals: one input ``dP_m`` (a step of the
mechanical power, pu, that the controller does not know about), states
``delta, omega, E, B_L`` (rad, rad/s, pu, pu) and outputs ``delta`` (rad),
``omega_dev`` (rad/s), ``P_E`` and ``V_t`` (pu).  Everything python-control offers
works on it: here :func:`control.damp`, :func:`control.step_response`,
:func:`control.frequency_response` and :func:`control.dcgain` for the paper's
law (16) and the LQR comparison design.
"""

# %%
# The closed loops as StateSpace objects
# --------------------------------------
import os
from pathlib import Path

import control
import numpy as np
from matplotlib.figure import Figure

from smib_analysis import PlantParameters
from smib_analysis.controllers import get_controller
from smib_analysis.linear import closed_loop_statespace

OUT = Path(os.environ.get("SMIB_EXAMPLES_OUT", "."))  # where the figures go

params = PlantParameters.paper()  # T_r = 0.02 s (the "second" reading)
systems = {name: closed_loop_statespace(get_controller(name), params)
           for name in ("backstepping_like", "lqr")}
ss = systems["backstepping_like"]
print(ss.input_labels, ss.state_labels, ss.output_labels)

# %%
# Damping of every mode
# ---------------------
# ``control.damp`` prints eigenvalue, damping ratio and natural frequency (rad/s).
for name, sys in systems.items():
    print(name)
    wn, zeta, poles = control.damp(sys)
    assert np.all(poles.real < 0), f"{name}: unstable closed loop"

# %%
# Steady state: the electrical power follows the mechanical power
# ----------------------------------------------------------------
# At any new equilibrium the machine delivers what the turbine gives, so the DC
# gain from ``dP_m`` to ``P_E`` is exactly 1 pu/pu whatever the controller.
for name, sys in systems.items():
    gain = control.dcgain(sys)[:, 0]
    print(f"{name}: DC gain dP_m -> delta {gain[0]:.4f} rad/pu, P_E {gain[2]:.6f} pu/pu, "
          f"V_t {gain[3]:.4f} pu/pu")
    assert abs(gain[2] - 1.0) < 1e-9

# %%
# Step response to a 0.1 pu step of P_m
# --------------------------------------
T = np.linspace(0.0, 6.0, 601)
fig = Figure(figsize=(8, 5.5))
axes = fig.subplots(2, 2, sharex=True).ravel()
styles = {"backstepping_like": "-", "lqr": "-."}
for name, sys in systems.items():
    resp = control.step_response(0.1 * sys, T=T)  # linear: 0.1 x the unit step
    for ax, label in zip(axes, resp.output_labels):
        ax.plot(resp.time, resp.outputs[resp.output_labels.index(label), 0, :], styles[name],
                label=get_controller(name).label)
AXIS = {"delta": "Δδ (rad)", "omega_dev": "ω − ω_s (rad/s)", "P_E": "ΔP_E (pu)", "V_t": "ΔV_t (pu)"}
for ax, label in zip(axes, ss.output_labels):
    ax.set_ylabel(AXIS[label])
    ax.grid(True, alpha=0.3)
for ax in axes[2:]:
    ax.set_xlabel("time (s)")
axes[0].legend(fontsize=8)
fig.suptitle("Linearised closed loops: step of 0.1 pu in P_m")
fig.tight_layout()
fig.savefig(OUT / "interop_step.png", dpi=90)

# %%
# Frequency response from dP_m to the rotor angle
# ------------------------------------------------
omega = np.logspace(-1, 2, 300)  # rad/s
fig2 = Figure(figsize=(7, 5))
ax_mag, ax_ph = fig2.subplots(2, 1, sharex=True)
for name, sys in systems.items():
    fr = control.frequency_response(sys["delta", "dP_m"], omega)
    ax_mag.loglog(fr.omega, np.ravel(fr.magnitude), styles[name], label=get_controller(name).label)
    ax_ph.semilogx(fr.omega, np.degrees(np.unwrap(np.ravel(fr.phase))), styles[name])
ax_mag.set_ylabel("|δ / ΔP_m| (rad/pu)")
ax_ph.set_ylabel("phase (deg)")
ax_ph.set_xlabel("frequency (rad/s)")
for ax in (ax_mag, ax_ph):
    ax.grid(True, which="both", alpha=0.3)
ax_mag.legend(fontsize=8)
fig2.tight_layout()
fig2.savefig(OUT / "interop_bode.png", dpi=90)
print("wrote", OUT / "interop_step.png", "and", OUT / "interop_bode.png")
