"""Evidence for the claims ledger, read off results objects (no physics is recomputed here).

* :func:`run_metrics` -- :func:`smib_analysis.metrics.result_metrics` plus the same
  signal metrics (:func:`smib_analysis.metrics.signal_metrics`) of ``E`` (``e_*``)
  and ``B_L`` (``bl_*``), so that "returns to the pre-fault state" can be judged on
  all four states;
* :func:`similarity` -- relative distance of two time histories;
* :func:`linear_summary` -- least stable real part and least damping ratio of a modal result;
* :func:`law_complexity` -- SymPy operation count of a controller's law;
* :func:`variant_evidence` -- the dict one claims evaluation reads (see :mod:`.claims`).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["run_metrics", "similarity", "SIMILARITY_SIGNALS", "linear_summary", "law_complexity",
           "variant_evidence"]

#: signals compared by :func:`similarity`: name -> (getter, key of the reference in ``result.equilibrium``)
SIMILARITY_SIGNALS = {
    "delta": (lambda r: r.delta, "delta"),
    "omega": (lambda r: r.speed_deviation, None),
    "E": (lambda r: r.E, "E"),
    "B_L": (lambda r: r.B_L, "B_L"),
    "P_E": (lambda r: r.P_E, "P_E"),
    "V_t": (lambda r: r.V_t, "V_t"),
}


def run_metrics(result) -> dict:
    """Metrics of one simulation (units as :mod:`smib_analysis.metrics`; ``e_*``, ``bl_*`` in pu)."""
    from ..metrics import result_metrics, signal_metrics

    m = dict(result_metrics(result))
    t0 = result.events[0]["t"] if result.events else 0.0
    early = result.status != "ok"
    for prefix, y in (("e", result.E), ("bl", result.B_L)):
        for k, v in signal_metrics(result.t, y, t0, stopped_early=early).items():
            m.setdefault(f"{prefix}_{k}", v)
    return m


def similarity(a, b) -> dict:
    """Relative distance of two runs on the same grid, per signal of :data:`SIMILARITY_SIGNALS`.

    ``d = ||y_a - y_b||_2 / max(||y_a - y_0||_2, ||y_b - y_0||_2)`` with ``y_0`` the
    pre-event equilibrium value; 0 means identical histories, 1 a difference as large
    as the response itself.  A run that stopped early, or grids that differ, give ``inf``.

    Returns
    -------
    dict
        ``{"signals": {name: d}, "max": max d}``.
    """
    same = (a.status == "ok" and b.status == "ok" and a.t.shape == b.t.shape and np.allclose(a.t, b.t))
    out = {}
    for name, (get, ref) in SIMILARITY_SIGNALS.items():
        if not same:
            out[name] = math.inf
            continue
        y0 = 0.0 if ref is None else a.equilibrium[ref]
        ya, yb = np.asarray(get(a), float), np.asarray(get(b), float)
        scale = max(np.linalg.norm(ya - y0), np.linalg.norm(yb - y0))
        out[name] = float(np.linalg.norm(ya - yb) / scale) if scale > 0 else 0.0
    return {"signals": out, "max": max(out.values()) if out else math.inf}


def linear_summary(modal) -> dict:
    """``{"max_real": largest Re λ (1/s), "min_damping": least ζ (-)}`` of a :class:`ModalResult`."""
    lam = np.asarray(modal.eigenvalues)
    return {"max_real": float(np.max(lam.real)), "min_damping": float(np.min(modal.zeta))}


def law_complexity(controller) -> int:
    """Number of SymPy operations (``count_ops``) of ``controller.law()`` (both components)."""
    import sympy as sp

    return int(sum(sp.count_ops(e) for e in controller.law()))


def variant_evidence(metrics: dict, sims: dict, linear: dict, lyapunov: dict, complexity: dict,
                     equilibrium: dict, pair=("backstepping_like", "immersion_invariance")) -> dict:
    """The evidence dict of one variant (see :mod:`smib_analysis.claims.ledger`).

    Parameters
    ----------
    metrics : dict
        ``{case: {controller: run_metrics}}``.
    sims : dict
        ``{case: {controller: SimulationResult}}`` (for :func:`similarity` of ``pair``).
    linear, lyapunov, complexity, equilibrium : dict
        Variant-independent evidence.
    """
    sim = {}
    for case, by in sims.items():
        if pair[0] in by and pair[1] in by:
            sim[case] = similarity(by[pair[0]], by[pair[1]])
    return {"cases": metrics, "similarity": sim, "linear": linear, "lyapunov": lyapunov,
            "complexity": complexity, "equilibrium": equilibrium}
