"""A nonlinear PSS-plus-AVR design written in the physical states (delta, omega, E, B_L).

Run it beside the paper's laws::

    smib-analysis report --controller examples/controllers/pss_avr.py:PssAvr --out /tmp/report-pss

The field voltage is an AVR on the SVC-bus voltage with a speed stabiliser, the SVC a voltage
regulator with a power-oscillation damper; both stabilising terms are *damping injections*: the
speed deviation times the sensitivity of the electrical power ``P_E(delta, E, B_L)`` to the
actuator's state, so each actuator pushes ``P_E`` up while the rotor accelerates, in proportion to
how much it can move ``P_E`` at the present operating point (a nonlinear, state-dependent gain)::

    u_f = u_f0 + K_A (V_t0 - V_t) + K_S (omega - omega_s) dP_E/dE
    u_r = u_r0 + K_V (V_t0 - V_t) + K_B (omega - omega_s) dP_E/dB_L

``V_t(delta, E, B_L)`` and ``P_E(delta, E, B_L)`` are the package's network solution (``d.V_t``,
``d.P_E``), ``V_t0`` their value at the equilibrium ``d.x_e``, ``u_f0, u_r0`` the equilibrium inputs
(``d.u_e``).  The law is the absolute input ``[u_f, u_r]`` (pu); the package divides by ``T'_0``,
``T_r`` and writes it in the paper states.  No Lyapunov candidate is declared: the report judges it
by its linearisation, its simulations and the studies.
"""

import sympy as sp

from smib_analysis.controllers.declare import UserController


class PssAvr(UserController):
    """AVR + damping-injection PSS on the field, voltage regulator + oscillation damper on the SVC."""

    name = "pss_avr"
    label = "Nonlinear PSS + AVR (example)"
    provenance = "examples/controllers/pss_avr.py: AVR and voltage regulator with damping injection (not in the paper)"
    states = "physical"
    gains = {"K_A": 20.0, "K_S": 2.0, "K_V": 2.0, "K_B": 2.0}

    def feedback(self, d):
        delta, omega, E, B_L = d.x
        k = d.k
        vt0 = d.V_t.xreplace(d.x_e)
        dw = omega - d.p.omega_s
        u_f = d.u_e[0] + k.K_A * (vt0 - d.V_t) + k.K_S * dw * sp.diff(d.P_E, E)
        u_r = d.u_e[1] + k.K_V * (vt0 - d.V_t) + k.K_B * dw * sp.diff(d.P_E, B_L)
        return [u_f, u_r]
