"""Exact linearisation with pole placement: law (16)'s cancellation, other closed-loop poles.

Run it beside the paper's laws::

    smib-analysis report --controller examples/controllers/pole_placement.py:PolePlacement --out /tmp/report-pp
    smib-analysis simulate --case 2 --controller examples/controllers/pole_placement.py:PolePlacement

Law (16) cancels the model functions ``f3, f4`` through ``g31, g42`` (rows 3, 4 of (3)) and
leaves a linear closed loop in ``z = (x1, c1 x1 + x2, P, Q)`` with the poles
``(s + 10)^2 (s^2 + 11 s + 13)`` at the paper's gains.  This variant makes the same cancellation
but asks for another linear closed loop: with ``s = x3 + x4 - P_m`` (the deviation of the
electrical power ``P_E``) the mechanical part is ``dx1/dt = x2``, ``M dx2/dt = -D x2 - s``, and the
law imposes

* ``ds/dt = -k1 x1 - k2 x2 - k3 s``, with ``k1, k2, k3`` such that the swing-and-field poles are
  ``-p1, -p2, -p3`` (characteristic polynomial ``M l^3 + (D + k3 M) l^2 + (k3 D - k2) l - k1``);
* ``dx4/dt = -p4 x4``: the SVC's power decays on its own at ``p4``.

The gains are the pole magnitudes ``p1 .. p4`` (1/s), kept symbolic, so the law holds ``x_e`` for
every parameter value.  The Lyapunov candidate is the quadratic ``z^T P z`` of the linear closed
loop in ``z = (x1, x2, s, x4)`` with ``A^T P + P A = -I`` at the paper's parameters: a certificate of
*local* stability (its ``dV/dt`` is ``-|z|^2`` at those parameters).
"""

import numpy as np
import sympy as sp
from scipy.linalg import solve_continuous_lyapunov

from smib_analysis.controllers.declare import UserController
from smib_analysis.parameters import PlantParameters


class PolePlacement(UserController):
    """Exact linearisation of (3), closed-loop poles at ``-p1, -p2, -p3`` (swing and field) and ``-p4`` (SVC)."""

    name = "pole_placement"
    label = "Pole placement (poles 2, 3, 5, 20 1/s)"
    provenance = "examples/controllers/pole_placement.py: law (16)'s cancellation with other poles (not in the paper)"
    states = "paper"
    gains = {"p1": 2.0, "p2": 3.0, "p3": 5.0, "p4": 20.0}

    @staticmethod
    def coefficients(p1, p2, p3, M, D):
        """``(k1, k2, k3)`` of ``ds/dt = -k1 x1 - k2 x2 - k3 s`` for the poles ``-p1, -p2, -p3``."""
        a2, a1, a0 = p1 + p2 + p3, p1 * p2 + p1 * p3 + p2 * p3, p1 * p2 * p3
        k3 = a2 - D / M
        return -M * a0, k3 * D - M * a1, k3

    def feedback(self, d):
        x1, x2, x3, x4 = d.x
        k, p = d.k, d.p
        k1, k2, k3 = self.coefficients(k.p1, k.p2, k.p3, p.M, p.D)
        s = x3 + x4 - p.P_m
        ds = -k1 * x1 - k2 * x2 - k3 * s          # wanted d(P_E - P_m)/dt
        dx4 = -k.p4 * x4                            # wanted dP_svc/dt
        v1 = (ds - dx4 - d.f[2]) / d.g[2, 0]        # row 3 of (3): dx3/dt = f3 + g31 v1
        v2 = (dx4 - d.f[3] - d.g[3, 0] * v1) / d.g[3, 1]   # row 4: dx4/dt = f4 + g41 v1 + g42 v2
        return [v1, v2]

    def lyapunov_candidate(self, d):
        x1, x2, x3, x4 = d.x
        g, pp = self.gains, PlantParameters.paper()
        k1, k2, k3 = self.coefficients(g.p1, g.p2, g.p3, pp.M, pp.D)
        A = np.array([[0, 1, 0, 0], [0, -pp.D / pp.M, -1 / pp.M, 0], [-k1, -k2, -k3, 0], [0, 0, 0, -g.p4]])
        P = solve_continuous_lyapunov(A.T, -np.eye(4))
        z = sp.Matrix([x1, x2, x3 + x4 - d.p.P_m, x4])
        return sp.expand((z.T * sp.Matrix((P + P.T) / 2) * z)[0, 0])
