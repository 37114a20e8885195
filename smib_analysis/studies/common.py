"""Shared pieces of the nonlinear studies: closed-loop equilibria, local stability, export (and, re-exported,
:func:`smib_analysis.executor.parallel_map`).

Equilibria are found on the fused right-hand side (:mod:`smib_analysis.fused`)
with :func:`scipy.optimize.root` (hybrid method, numeric Jacobian) from a
guess, and accepted only with ``0 < delta < pi`` and a residual below
:data:`EQ_TOL`; local asymptotic stability is judged by the eigenvalues of a
central-difference Jacobian (largest real part below :data:`STABLE_MARGIN`).
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np

from .. import fused, network
from ..executor import DEFAULT_WORKERS, parallel_map  # re-exported: the package's one process pool
from ..results import _clean, atomic_write

__all__ = ["closed_loop_equilibrium", "local_max_real", "parallel_map", "write_table", "EQ_TOL", "STABLE_MARGIN",
           "DEFAULT_WORKERS", "warm"]

#: residual tolerance of an equilibrium (max |f|, in the state derivatives' units)
EQ_TOL = 1e-9
#: an equilibrium is locally asymptotically stable when max Re(eig) < -STABLE_MARGIN (1/s)
STABLE_MARGIN = 1e-6


def _fun(ctrl, measurement, pp, pc, k):
    fn = fused.closed_loop_function(ctrl, measurement, "math")

    def f(y):
        try:
            return np.array(fn(y, pp, pc, k)[:4], float)
        except (ZeroDivisionError, ValueError, OverflowError):
            return np.full(4, 1e6)
    return f


def closed_loop_equilibrium(ctrl, ctrl_p, plant_p, stage=None, *, measurement="measured", guess=None, u0=None,
                            P_m=None):
    """Equilibrium ``(delta (rad), 0, E (pu), B_L (pu))`` of ``plant_p`` in ``stage`` under ``ctrl``, or ``None``.

    Parameters
    ----------
    ctrl : Controller or None
        ``None``: open loop with ``u0`` (default the plant's equilibrium ``(u_f0, u_r0)``, pu).
    ctrl_p, plant_p : PlantParameters
        Controller's nominal parameters, the plant.
    stage : network.Stage, optional
        Network (default: the plant's pre-fault network).
    guess : sequence of 4 floats, optional
        Starting point (default: the plant's own equilibrium).
    """
    from scipy.optimize import root
    st = network.prefault(plant_p) if stage is None else stage
    pp = network.stage_parameter_vector(plant_p, st, P_m=P_m)
    if measurement == "oracle":
        pc = network.stage_parameter_vector(ctrl_p, st, P_m=plant_p.P_m if P_m is None else P_m)
    else:
        pc = network.stage_parameter_vector(ctrl_p, network.prefault(ctrl_p))
    eq = plant_p.equilibrium()
    k = ctrl.gains.values() if ctrl is not None else (tuple(u0) if u0 is not None else (eq.u_f, eq.u_r))
    f = _fun(ctrl, measurement, pp, pc, k)
    y0 = np.array([eq.delta, 0.0, eq.E, eq.B_L] if guess is None else guess, float)
    sol = root(f, y0, method="hybr", tol=1e-13)
    y = sol.x
    if not (np.all(np.isfinite(y)) and 0.0 < y[0] < math.pi and np.max(np.abs(f(y))) < EQ_TOL):
        return None
    return y, f


def local_max_real(f, y, h=1e-6) -> float:
    """Largest real part (1/s) of the eigenvalues of the central-difference Jacobian of ``f`` at ``y``."""
    J = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h * max(1.0, abs(y[j]))
        J[:, j] = (f(y + e) - f(y - e)) / (2 * e[j])
    return float(np.max(np.linalg.eigvals(J).real))


def warm(controllers, measurement="measured") -> None:
    """Compile the fused right-hand sides (math and numpy) of ``controllers`` (names) in this process.

    Called before :func:`parallel_map` forks, so every worker inherits the compiled code once.
    """
    from ..fastsim import resolve
    for name in controllers:
        ctrl = resolve(name)
        for mod in ("math", "numpy"):
            fused.closed_loop_function(ctrl, measurement, mod)


def write_table(rows: list[dict], path=None, fmt="csv", meta=None) -> str:
    """Rows as CSV (header = keys of the first row) or JSON ``{"meta", "rows"}``; atomic write to ``path``."""
    if fmt == "json":
        text = json.dumps(_clean({"meta": meta or {}, "rows": rows}), allow_nan=False, indent=1)
    else:
        buf = io.StringIO()
        keys = list(rows[0]) if rows else []
        w = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()})
        text = buf.getvalue()
    if path is not None:
        atomic_write(path, text)
    return text
