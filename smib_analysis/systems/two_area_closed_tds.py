"""Closed-loop time domain of the two-area system under the decentralised law (16), through the package's engine.

The same scenarios as the open loop (:mod:`.two_area_tds`) and the same engine
(:func:`smib_analysis.engines.events.run_lane`, SciPy, piecewise between network stages).  The law is
evaluated with each stage's network (its local models and the measured ``P_E,i``, ``I_d,i`` follow the
topology: the law is told of a line trip, as a protection signal would); there are no field-voltage or
SVC limits.  Results are physical states; :func:`coi_angles` gives every machine's ``delta_i - delta_COI``.
"""

from __future__ import annotations

import numpy as np

from .. import choices as C

__all__ = ["simulate_closed_loop", "coi_angles"]


class _Functions:
    def __init__(self, law):
        s = law.system
        self._rhs, self._law, self._extra = s.kernel.rhs, law.kernel.law, law.extra
        self._u0 = np.array(s.equilibrium["u"], float)
        self._n = s.n
        self._shift = np.zeros(len(s.symbols.states))
        self._shift[s.n:2 * s.n] = s.omega_s

    def rhs(self, y, pp, pc, k):
        x = y + self._shift
        u = self._u0.copy()
        v = self._law(x, pp, self._extra)
        u[:self._n], u[-1] = v[:self._n], v[self._n]
        return self._rhs(x, u, pp)


class _Segment:
    def __init__(self, t0, t1, stage):
        self.t0, self.t1, self.stage = t0, t1, stage


class _Lane:
    """The lane protocol of :func:`smib_analysis.engines.events.run_lane` for the closed loop."""

    limits = None
    closed = False
    k = None

    def __init__(self, law):
        self.law = law
        self._f = _Functions(law)

    def functions(self, flavour):
        return self._f

    def guards(self, delta_low=None):
        return []

    def segments(self, scenario, plant):
        out = []
        ends = scenario.times[1:] + (scenario.t_end,)
        u = self.law.system.equilibrium["u"]
        for t0, t1, st in zip(scenario.times, ends, scenario.stages):
            if t1 > t0:
                pp = self.law.system.parameter_vector(st.out_of_service, {b: 1.0 / z for b, z in st.faults})
                out.append((_Segment(t0, t1, st), pp, u))
        return out


def simulate_closed_loop(law, scenario, *, rtol: float = 1e-8, atol: float = 1e-10, dt_out: float = 0.01,
                         method: str = C.DEFAULT_METHOD):
    """Integrate ``law`` (:class:`.two_area_control.DecentralisedLaw16`) on its system from ``x_e`` through
    ``scenario`` (:class:`.two_area_tds.TwoAreaScenario`); a :class:`.two_area_tds.TwoAreaRun`.

    ``rtol``, ``atol`` (rad, rad/s, pu), ``dt_out`` (s), ``method`` as
    :func:`.two_area_tds.simulate_open_loop`.
    """
    from ..bounds import nfev_budget
    from ..engines.events import SCIPY_METHODS, run_lane
    from ..errors import check_choice
    from .two_area_tds import run_from_pieces
    check_choice("method", method, SCIPY_METHODS)
    s = law.system
    y0 = np.array(s.equilibrium["x"], float)
    y0[s.n:2 * s.n] -= s.omega_s
    grid = np.arange(0.0, scenario.t_end + 0.5 * dt_out, dt_out)
    raw = run_lane(_Lane(law), scenario, None, y0, grid=grid, rtol=rtol, atol=atol, method=method,
                   max_nfev=nfev_budget(scenario.t_end) * 10)
    return run_from_pieces(s, scenario, raw, grid)


def coi_angles(run, system) -> np.ndarray:
    """``delta_i - delta_COI`` (rad), shape ``(len(run.t), n)``, ``delta_COI = sum M_j delta_j / sum M_j``."""
    n = system.n
    m = np.asarray(system.case.gen["M"], float)
    d = run.x[:, :n]
    return d - (d @ m / m.sum())[:, None]
