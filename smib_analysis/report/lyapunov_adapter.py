"""Adapter from :func:`smib_analysis.lyapunov.lyapunov_checks` records to report tables and claims evidence.

The claims read, per controller, ``rate_claim_holds``: whether the closed-loop
``dV/dt`` equals the rate the paper claims for it ((17) for law (16),
``-sum c_i e_i^2`` for law (19)).
"""

from __future__ import annotations

from .tables import Table

__all__ = ["evidence_from_checks", "lyapunov_table", "CLAIM_KEYS"]


def _record(obj) -> dict:
    if hasattr(obj, "as_dict"):
        return dict(obj.as_dict())
    if isinstance(obj, dict):
        return dict(obj)
    return dict(vars(obj))


#: (controller, start of the check's ``claim`` text) -> evidence key.  The rate the paper
#: claims: (17) for law (16) on the derived model, -sum c_i e_i^2 for (19) and its repair.
CLAIM_KEYS = {
    ("backstepping_like", "(17) holds on the derived, corrected model"): "rate_claim_holds",
    ("backstepping", "claimed dV3/dt = -sum_i c_i e_i^2"): "rate_claim_holds",
    ("backstepping_consistent", "claimed dV3/dt = -sum_i c_i e_i^2"): "rate_claim_holds",
}


def evidence_from_checks(checks) -> tuple[list, dict]:
    """``(records as dicts, {controller: {"rate_claim_holds": bool, "positive_definite": bool}})``.

    ``checks`` is the list of ``{"controller", "claim", "holds", "residual"}`` of
    :func:`smib_analysis.lyapunov.lyapunov_checks`; a check whose claim text starts
    with a :data:`CLAIM_KEYS` entry gives that key, one containing "positive definite"
    gives ``positive_definite``.  An absent key leaves the claim "not evaluated".
    """
    recs = [_record(c) for c in (checks.values() if isinstance(checks, dict) else checks)]
    ev: dict = {}
    for r in recs:
        name, claim, holds = r.get("controller"), str(r.get("claim", "")), r.get("holds")
        if name is None or holds is None:
            continue
        e = ev.setdefault(name, {})
        for (ctrl, start), key in CLAIM_KEYS.items():
            if ctrl == name and claim.startswith(start):
                e[key] = bool(holds)
        if "positive definite" in claim:
            e["positive_definite"] = bool(holds) and e.get("positive_definite", True)
    return recs, ev


def lyapunov_table(records) -> Table:
    """One row per check record; columns are the union of the records' scalar fields."""
    cols: list[str] = []
    for r in records:
        for k, v in r.items():
            if k not in cols and (v is None or isinstance(v, (str, bool, int, float))):
                cols.append(k)
    rows = [tuple(r.get(k) for k in cols) for r in records]
    return Table("lyapunov", "Lyapunov checks", tuple(cols), rows)
