"""A per-machine AVR with a speed stabiliser and an SVC voltage regulator, declared for the two-area system.

Run it on Kundur's two-area network (``system = "two-area"`` below)::

    smib-analysis linear   --system two-area --controller examples/controllers/two_area_avr.py:TwoAreaAvr
    smib-analysis simulate --system two-area --event tie-fault --controller examples/controllers/two_area_avr.py:TwoAreaAvr
    smib-analysis cct      --system two-area --controller examples/controllers/two_area_avr.py:TwoAreaAvr

    # the same field law without the SVC regulator, on the network without an SVC (bus 8 a plain bus)
    smib-analysis linear   --system two-area --svc-bus none --controller examples/controllers/two_area_avr.py:TwoAreaAvrNoSvc

Machine ``i``'s field voltage is a static exciter on its terminal voltage with a speed stabiliser; the SVC
a proportional regulator of its bus voltage (all absolute inputs, pu)::

    u_fi = u_fie + K_A,i (V_tie - V_ti) + K_S,i (omega_i - omega_s)
    u_r  = K_V (V_se - V_s)                 (u_r = 0 at the equilibrium)

``V_ti`` and ``V_s`` are the measured signals (``d.V_t``, ``d.V_s``), ``V_tie``, ``u_fie``, ``V_se`` their
equilibrium values (``d.V_te``, ``d.u_fe``, ``d.V_se``).  Every gain is per machine (``d.k.K_A`` is a tuple
of four symbols; ``K_V`` is declared per machine too and the SVC uses machine 1's entry).  The speed term
raises the field while the rotor accelerates (``K_S`` in pu per rad/s); with these gains ``x_e`` is
asymptotically stable, inter-area mode about -0.20 +/- 4.72j 1/s (zeta 0.042; ``smib-analysis linear``).
"""

from smib_analysis.controllers.declare import UserController


class TwoAreaAvr(UserController):
    """Static exciter + speed stabiliser per machine, proportional SVC voltage regulator."""

    system = "two-area"
    name = "two_area_avr"
    label = "AVR + speed stabiliser, two-area (example)"
    provenance = "examples/controllers/two_area_avr.py: proportional AVR per machine and SVC voltage regulator"
    gains = {"K_A": 20.0, "K_S": 2.0, "K_V": 5.0}
    gain_units = {"K_A": "pu/pu", "K_S": "pu s/rad", "K_V": "pu/pu"}

    def field(self, d):
        k = d.k
        return [d.u_fe[i] + k.K_A[i] * (d.V_te[i] - d.V_t[i]) + k.K_S[i] * (d.omega[i] - d.p.omega_s)
                for i in range(d.n)]

    def feedback(self, d):
        return self.field(d) + [d.k.K_V[0] * (d.V_se - d.V_s)]


class TwoAreaAvrNoSvc(TwoAreaAvr):
    """The field law alone (``svc_input = False``): it runs on the system without an SVC."""

    name = "two_area_avr_no_svc"
    label = "AVR + speed stabiliser, no SVC input (example)"
    svc_input = False
    gains = {"K_A": 20.0, "K_S": 2.0}
    gain_units = {"K_A": "pu/pu", "K_S": "pu s/rad"}

    def feedback(self, d):
        return self.field(d)
