"""
A custom controller: exact linearisation with pole placement
============================================================

A controller is a subclass of :class:`smib_analysis.controllers.base.Controller`.
Its law is written once, symbolically, as the **absolute** input
``v = [u_f/T'_0, u_r/T_r]`` (pu/s) in the paper states
``x = [delta - delta_e, omega - omega_s, P_e, P_svc]`` (rad, rad/s, pu, pu) -- not
as a deviation from the equilibrium input.  :meth:`~smib_analysis.controllers.base.Controller.law_from`
receives the model functions ``f(x)``, ``g(x)`` of (3) (``dx/dt = f + g v``) so the
same law can be evaluated on the derived or on the printed model.

This law places the closed-loop poles directly.  With ``s = x3 + x4 - P_m`` (the
deviation of the electrical power ``P_E``) the mechanical part is
``dx1/dt = x2``, ``M dx2/dt = -D x2 - s``.  Choose ``v`` so that

* ``ds/dt = -k1 x1 - k2 x2 - k3 s`` with ``k1, k2, k3`` from the wanted poles
  ``-p1, -p2, -p3`` (characteristic polynomial
  ``M l^3 + (D + k3 M) l^2 + (k3 D - k2) l - k1``), and
* ``dx4/dt = -p4 x4`` (the SVC power decays on its own).

Then (rows 3 and 4 of (3)) ``v1 = (dx3/dt - f3)/g31`` and
``v2 = (dx4/dt - f4 - g41 v1)/g42``.  The gains are the pole magnitudes
``p1..p4`` (1/s), symbols like any other gains, so the law stays exact for every
parameter set.  It is simulated beside the paper's law (16).
"""

# %%
# The controller class
# --------------------
import dataclasses
import os
from pathlib import Path

import control
import numpy as np
import sympy as sp
from matplotlib.figure import Figure

from smib_analysis import PlantParameters
from smib_analysis import symbols as S
from smib_analysis.controllers import get_controller
from smib_analysis.controllers.base import Controller, Gains
from smib_analysis.linear import closed_loop_statespace
from smib_analysis.scenarios import get_case
from smib_analysis.simulate import simulate

OUT = Path(os.environ.get("SMIB_EXAMPLES_OUT", "."))  # where the figures go


@dataclasses.dataclass(frozen=True)
class PoleGains(Gains):
    """Closed-loop pole magnitudes (1/s): poles at ``-p1, -p2, -p3`` (swing + field) and ``-p4`` (SVC)."""

    p1: float = 4.0
    p2: float = 6.0
    p3: float = 8.0
    p4: float = 20.0


class PolePlacement(Controller):
    """Exact linearisation of (3) with the closed-loop poles placed at ``-p1 .. -p4`` (1/s)."""

    name = "pole_placement"
    label = "Pole placement (example)"
    provenance = "examples/plot_custom_controller.py (not in the paper)"
    gains_type = PoleGains

    def _targets(self):
        """``(ds/dt, dx4/dt)`` wanted, as expressions in x, parameters and gains."""
        p1, p2, p3, p4 = self.gain_symbols
        a2, a1, a0 = p1 + p2 + p3, p1 * p2 + p1 * p3 + p2 * p3, p1 * p2 * p3
        k3 = a2 - S.D / S.M
        k2 = k3 * S.D - S.M * a1
        k1 = -S.M * a0
        s = S.x3 + S.x4 - S.P_m
        return -k1 * S.x1 - k2 * S.x2 - k3 * s, -p4 * S.x4

    def law_from(self, f, g):
        ds, dx4 = self._targets()
        dx3 = ds - dx4
        v1 = (dx3 - f[2]) / g[2, 0]
        v2 = (dx4 - f[3] - g[3, 0] * v1) / g[3, 1]
        return sp.ImmutableMatrix([v1, v2])

    def lyapunov(self):
        """A quadratic certificate of the linear closed loop in ``(x1, x2, s, x4)`` at the paper's values."""
        p = PlantParameters.paper()
        k = self.gains
        M, D = p.M, p.D
        a2, a1, a0 = k.p1 + k.p2 + k.p3, k.p1 * k.p2 + k.p1 * k.p3 + k.p2 * k.p3, k.p1 * k.p2 * k.p3
        k3 = a2 - D / M
        A = np.array([[0, 1, 0, 0], [0, -D / M, -1 / M, 0],
                      [M * a0, M * a1 - k3 * D, -k3, 0], [0, 0, 0, -k.p4]], dtype=float)
        P = control.lyap(A.T, np.eye(4))
        z = sp.Matrix([S.x1, S.x2, S.x3 + S.x4 - S.P_m, S.x4])
        return sp.expand((z.T * sp.Matrix((P + P.T) / 2) * z)[0, 0])


# %%
# The law is symbolic and can be printed
# --------------------------------------
ctrl = PolePlacement()
print(ctrl, "->", sp.count_ops(ctrl.law()), "operations")

# %%
# The poles are where we put them
# -------------------------------
# The exact linearisation (physical coordinates, python-control) has the
# eigenvalues ``-p1 .. -p4``: a change of coordinates does not move eigenvalues.
params = PlantParameters.paper()
poles = np.sort(control.poles(closed_loop_statespace(ctrl, params)).real)
print("closed-loop poles (1/s):", poles)
assert np.allclose(poles, [-20.0, -8.0, -6.0, -4.0], atol=1e-8)

# %%
# Other gains: another instance, same class
# ------------------------------------------
faster = PolePlacement(PoleGains(p1=8.0, p2=10.0, p3=12.0, p4=30.0))
print("faster design poles (1/s):", np.sort(control.poles(closed_loop_statespace(faster, params)).real))

# %%
# Simulated beside the paper's law (16) in Case 1
# -----------------------------------------------
# The simulation accepts a Controller instance wherever it accepts a registry name.
# ``measurement="oracle"``: the law sees the actual network and P_m (the paper's
# tacit assumption; see the model page of the documentation for the other models).
case = get_case("1", t_end=5.0)
runs = {c.label: simulate(case, c, params, measurement="oracle")
        for c in (get_controller("backstepping_like"), ctrl)}
fig = Figure(figsize=(8, 6))
axes = fig.subplots(3, 1, sharex=True)
for (label, res), style in zip(runs.items(), ("-", "-.")):
    print(f"{label}: status {res.status}, max delta {res.delta.max():.4f} rad")
    axes[0].plot(res.t, res.delta, style, label=label)
    axes[1].plot(res.t, res.V_t, style)
    axes[2].plot(res.t, res.u_f, style)
axes[0].set_ylabel("δ (rad)")
axes[1].set_ylabel("V_t (pu)")
axes[2].set_ylabel("u_f (pu)")
axes[2].set_xlabel("time (s)")
for ax in axes:
    ax.grid(True, alpha=0.3)
axes[0].legend(fontsize=8)
fig.suptitle("Case 1 (oracle measurement): law (16) and a custom pole placement")
fig.tight_layout()
fig.savefig(OUT / "custom_controller.png", dpi=90)
print("wrote", OUT / "custom_controller.png")
