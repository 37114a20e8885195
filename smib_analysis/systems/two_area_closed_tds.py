"""Closed-loop time domain of the two-area system under the decentralised law (16), through the package's engine.

The same scenarios as the open loop (:mod:`.two_area_tds`), the same loop type
(:class:`~.two_area_loop.TwoAreaLoop`, with the law) and the same lanes (:func:`.two_area_tds.run_loop`:
SciPy piecewise between network stages, or the compiled Dormand-Prince lane).  The law is
evaluated with each stage's network (its local models and the measured ``P_E,i``, ``I_d,i`` follow the
topology: the law is told of a line trip, as a protection signal would); there are no field-voltage or
SVC limits.  Results are physical states; :func:`coi_angles` gives every machine's ``delta_i - delta_COI``.
"""

from __future__ import annotations

import numpy as np

from .. import choices as C

__all__ = ["simulate_closed_loop", "coi_angles"]


def simulate_closed_loop(law, scenario, *, rtol: float = 1e-8, atol: float = 1e-10, dt_out: float = 0.01,
                         method: str = C.DEFAULT_METHOD, tol: float | None = None, loop=None, voltages: bool = True):
    """Integrate ``law`` (:class:`.two_area_control.DecentralisedLaw16`) on its system from ``x_e`` through
    ``scenario`` (:class:`.two_area_tds.TwoAreaScenario`); a :class:`.two_area_tds.TwoAreaRun`.

    ``rtol``, ``atol`` (rad, rad/s, pu), ``dt_out`` (s), ``method`` (a SciPy method or ``"DOPRI5"``, the
    compiled lane), ``tol``, ``voltages`` as :func:`.two_area_tds.simulate_open_loop`; ``loop`` a
    :class:`~.two_area_loop.TwoAreaLoop` of ``law`` to reuse (its compiled kernel).
    """
    from .two_area_loop import TwoAreaLoop
    from .two_area_tds import run_loop
    loop = TwoAreaLoop(law.system, law) if loop is None else loop
    return run_loop(loop, scenario, rtol=rtol, atol=atol, dt_out=dt_out, method=method, tol=tol, nfev_factor=10,
                    voltages=voltages)


def coi_angles(run, system) -> np.ndarray:
    """``delta_i - delta_COI`` (rad), shape ``(len(run.t), n)``, ``delta_COI = sum M_j delta_j / sum M_j``."""
    n = system.n
    m = np.asarray(system.case.gen["M"], float)
    d = run.x[:, :n]
    return d - (d @ m / m.sum())[:, None]
