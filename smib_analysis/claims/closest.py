"""Which reading is closest to the paper's Figures 3-6, decided from the verdicts (not assumed).

Figures 3-6 show every controller returning to the pre-fault state in both cases and the
proposed law close to the I&I one (:data:`~.ledger.FIGURE_CLAIMS`).  Among the variants the
paper could have simulated -- no actuator limits (it has none) and the package's default model
options -- the closest is the one under which most of those claims hold; ties go to the one
under which most claims of the whole ledger hold, then to the earlier variant (the default
reading comes first).
"""

from __future__ import annotations

from dataclasses import dataclass

from .ledger import FIGURE_CLAIMS
from .readings import model_defaults

__all__ = ["Closest", "closest_reading"]


@dataclass(frozen=True)
class Closest:
    """The variant chosen and the scores of every candidate.

    Attributes
    ----------
    variant : str
    scores : dict
        ``{variant: (figure claims holding, claims holding)}`` for every candidate.
    figure_claims : tuple of str
    rule : str
        The rule, in words (shown in the report).
    """

    variant: str
    scores: dict
    figure_claims: tuple
    rule: str


def closest_reading(results, readings: dict, figure_claims=FIGURE_CLAIMS) -> Closest | None:
    """The candidate variant under which most ``figure_claims`` hold (see the module docstring).

    Parameters
    ----------
    results : sequence of ClaimResult
    readings : dict
        ``{variant: Reading}`` in the variants' order.
    figure_claims : sequence of str

    Returns
    -------
    Closest or None
        ``None`` when no variant is a candidate.
    """
    d = model_defaults()
    cand = [v for v, r in readings.items()
            if r.limits == "off" and all(r.get(a) == d[a] for a in ("lag", "convention", "e_dynamics"))]
    if not cand:
        return None
    by_key = {c.key: c for c in results}
    scores = {}
    for v in cand:
        fig = sum(1 for k in figure_claims if k in by_key and by_key[k].cells.get(v) is not None
                  and by_key[k].cells[v].outcome == "holds")
        every = sum(1 for c in results if c.cells.get(v) is not None and c.cells[v].outcome == "holds")
        scores[v] = (fig, every)
    best = max(cand, key=lambda v: (scores[v], -cand.index(v)))
    rule = ("among the variants without actuator limits on the default model options, the one under which most "
            "of the claims about Figures 3-6 hold (" + ", ".join(figure_claims) + "); ties: most claims of the "
            "ledger, then the default reading")
    return Closest(best, scores, tuple(figure_claims), rule)
