"""The claims step's helpers of the pipeline: structural evidence, the equilibria in D, the criterion sweep.

Called by :meth:`smib_analysis.pipeline.Pipeline.claims` with the pipeline itself (its config,
controllers, plant and the evidence gathered so far); nothing here simulates.
"""

from __future__ import annotations

from . import claims as C
from .progress import Progress

__all__ = ["equilibria", "add_structure", "criterion_sensitivity"]


def equilibria(pipe) -> dict | None:
    """Every equilibrium of law (16)'s closed loop in ``D`` found by Newton from a grid of starts (default reading).

    ``{"found": [[delta (rad), omega (rad/s), E (pu), B_L (pu)], ...], "starts": n}``; ``None`` without law (16).
    """
    import itertools
    import math

    import numpy as np

    from .closedloop import ClosedLoop
    cfg = pipe.config
    if C.PROPOSED not in pipe.controllers:
        return None
    loop = ClosedLoop(C.PROPOSED, cfg.measurement, pipe.plant)
    starts = list(itertools.product(np.linspace(0.1, 1.47, 6), (0.8, 1.1, 1.4), (0.1, 0.3, 0.5)))
    found = []
    for d0, e0, b0 in starts:
        y = loop.find_equilibrium(guess=(d0, 0.0, e0, b0))
        if y is None or not 0.0 < y[0] < math.pi / 2:
            continue
        if not any(np.max(np.abs(y - f)) < 1e-6 for f in found):
            found.append(y)
    return {"found": [[float(v) for v in y] for y in found], "starts": len(starts)}


def add_structure(pipe, evidence):
    """``evidence["structure"]`` of every variant on the default model options (:mod:`smib_analysis.claims.structural`)."""
    import dataclasses

    from .claims.readings import model_defaults
    from .claims.structural import structure_evidence, symbolic_structure
    d, md = pipe.data, model_defaults()
    sym = symbolic_structure()
    gains = {n: {f.name: float(getattr(c.gains, f.name)) for f in dataclasses.fields(c.gains)}
             for n, c in pipe.controllers.items() if n in (C.PROPOSED, C.BS, C.II) and c.gains is not None}
    eq = equilibria(pipe)
    region = (d.studies or {}).get("region")
    pm = float(pipe.plant.P_m)
    for key, r in d.variants.items():
        if not all(r.get(a) == md[a] for a in ("lag", "convention", "e_dynamics")):
            continue
        default = key == d.default_variant
        evidence[key]["structure"] = structure_evidence(sym, gains, d.errata, d.sims.get(key),
                                                        region if default else None,
                                                        eq if default else None, pm)


def criterion_sensitivity(pipe, claims):
    """Each verdict over the range of every criterion parameter it reads (:mod:`smib_analysis.claims.sensitivity`).

    Re-reads the stored runs only; the figures' horizon is swept up to the simulations' ``t_end``.
    """
    from .claims import sensitivity as S
    from .claims.criteria import PARAMETERS
    from .claims.evidence import reread
    d, cfg = pipe.data, pipe.config
    paper = tuple(cfg.paper_controllers)
    fh = PARAMETERS["FIGURE_HORIZON"]
    ranges = {"FIGURE_HORIZON": (min(fh.lo, cfg.t_end), min(fh.hi, cfg.t_end))}

    def build(crit):
        return {v: reread(ev, d.sims[v], d.long_sims.get(v), crit, controllers=paper)
                for v, ev in d.evidence.items()}
    with Progress(0, "criterion sensitivity (re-reading the runs)", pipe.quiet):
        d.flips = S.sweep(claims, d.evidence, d.variants, d.default_variant, build,
                          base={r.key: r.verdict for r in d.claims}, ranges=ranges,
                          defaults={"FIGURE_HORIZON": cfg.figure_horizon})
    d.claims = S.apply(list(zip(d.claims, claims)), d.flips, ranges)
