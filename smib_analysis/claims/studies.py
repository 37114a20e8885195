"""Claims tested by the studies (critical clearing time), and the studies' evidence for the ledger.

The abstract says the coordinated controller is designed "to enhance transient
stability ... after the occurrence of a large disturbance".  The critical clearing
time (CCT) is the standard measure of transient stability for a fault: the claim
holds when the proposed law's CCT exceeds the open loop's (same fault, same
operating point) by at least the bisection tolerance, with and without reclosing.

A censored CCT (stable at the search's upper end ``t_max``) counts as ``>= t_max``;
when both the proposed law's and the open loop's are censored the comparison cannot
be made and the claim is not evaluated.

Evidence (added to every variant whose reading the CCT was computed at: each ``T_r`` reading x
measurement model, without actuator limits -- the CCT study has none -- and on the default model
options; other variants are "not evaluated")::

    {"studies": {"cct": {controller: {"reclose": (cct (s), censored, reason),
                                       "no_reclose": (...)}},
                 "cct_tol": bisection tolerance (s)}}
"""

from __future__ import annotations

from .checks import PROPOSED
from .verdicts import Claim, MissingEvidence

__all__ = ["STUDY_CLAIMS", "study_evidence", "c_enhances_transient_stability"]


def study_evidence(studies: dict) -> dict:
    """The ledger's evidence from :func:`smib_analysis.studies.summary.summary` results."""
    out = {"cct": {}, "cct_tol": None}
    res = studies.get("cct")
    if res is None:
        return out
    out["cct_tol"] = res.meta.get("tol_s")
    for p in res.points:
        key = "reclose" if p.reclose else "no_reclose"
        out["cct"].setdefault(p.controller, {})[key] = (float(p.cct), bool(p.censored), str(p.reason))
    return out


def _cct(ev, ctrl, key):
    try:
        return ev["studies"]["cct"][ctrl][key]
    except (KeyError, TypeError):
        raise MissingEvidence(f"critical clearing time of {ctrl} ({key.replace('_', ' ')})") from None


def _fmt(c):
    cct, censored, _ = c
    return f"≥ {cct:.4g} s" if censored else f"{cct:.4g} s"


def c_enhances_transient_stability(ev):
    """(text, holds): the proposed law's CCT exceeds the open loop's, with and without reclosing."""
    tol = (ev.get("studies") or {}).get("cct_tol") or 0.0
    parts, holds = [], True
    for key in ("reclose", "no_reclose"):
        p, o = _cct(ev, PROPOSED, key), _cct(ev, "open_loop", key)
        if p[1] and o[1]:
            raise MissingEvidence(f"a finite CCT ({key.replace('_', ' ')}: both censored at {p[0]:g} s)")
        ok = p[1] or (not o[1] and p[0] >= o[0] + tol)
        holds = holds and ok
        parts.append(f"{key.replace('_', ' ')}: CCT {PROPOSED} {_fmt(p)}"
                     + ("" if p[1] else (f" (unstable even at t_c = 0.001 s: {p[2]})" if p[0] == 0.0
                                        else f" ({p[2]} beyond it)")) + f" vs open loop {_fmt(o)}")
    return "; ".join(parts) + f" (bisection tolerance {tol:g} s)", holds


STUDY_CLAIMS: tuple[Claim, ...] = (
    Claim("abstract_enhance_transient", "Abstract",
          "a backstepping-like nonlinear coordinated controller for excitation and SVC ... to enhance transient "
          "stability ... after the occurrence of a large disturbance",
          "critical clearing time of a bolted fault at mid-line (λ = 0.5, fault at 0.5 s), with and without "
          "reclosing: proposed law's CCT ≥ open loop's + the bisection tolerance (studies section)",
          c_enhances_transient_stability, kind="comparative"),
)
