"""Lyapunov checks: V-dot identities, definiteness and singular sets of every paper law, one record each.

:func:`lyapunov_checks` returns one :class:`~smib_analysis.checks.record.CheckRecord`
per claim (``controller`` = registry name, ``item`` = the claim, verdict
``consistent`` = the claim holds, ``inconsistent`` = it does not).  Every identity is
decided by the engine's zero test (:func:`smib_analysis.checks.engine.compare`): the
exact test and the numeric second opinion at the random points of
:func:`~smib_analysis.checks.lyapunov.common.lyapunov_env` (every gain in (0.5, 30),
parameters within 20 % of nominal), under
:data:`~smib_analysis.checks.engine.TOLERANCE`.  For a claim that fails, the note and
``details["difference"]`` give the exact difference (computed - claimed).

Most identities are tested on :func:`smib_analysis.controllers.base.generic_model`
(the structure of (6) with opaque ``f3, f4, g31, g41, g42``), which proves them for
every plant of that form, including the derived model; the model-specific claims
(printed vs corrected model, singular sets, V_t) use the concrete ``f, g``.

Groups (:data:`CHECKS`, run in order): law (16) (:mod:`.law16`), the Appendix's
law (19) and its repair (:mod:`.backstepping`), the I&I reconstruction
(:mod:`.immersion`).  :func:`lyapunov_evidence` gives the claims ledger its inputs.
"""

from __future__ import annotations

from functools import lru_cache

from ..record import CheckRecord
from .backstepping import checks_backstepping
from .common import EVIDENCE_DEFINITE, EVIDENCE_RATE, printed_fg
from .immersion import checks_ii
from .law16 import checks_16

__all__ = ["lyapunov_checks", "lyapunov_evidence", "printed_fg", "CHECKS", "EVIDENCE_KEYS"]

#: groups of checks, run in order by :func:`lyapunov_checks`
CHECKS = {"backstepping_like": checks_16, "backstepping": checks_backstepping, "immersion_invariance": checks_ii}
#: evidence keys a record may carry in ``details["evidence"]``
EVIDENCE_KEYS = (EVIDENCE_RATE, EVIDENCE_DEFINITE)


@lru_cache(maxsize=1)
def _run() -> tuple:
    out = []
    for chk in CHECKS.values():
        out.extend(chk())
    return tuple(out)


def lyapunov_checks() -> list[CheckRecord]:
    """Every Lyapunov claim with its computed verdict (cached per process), in :data:`CHECKS` order."""
    return list(_run())


def lyapunov_evidence(records) -> dict:
    """``{controller: {"rate_claim_holds": bool, "positive_definite": bool}}`` from the records.

    ``rate_claim_holds``: whether the closed-loop ``dV/dt`` equals the rate the paper
    claims ((17) for law (16) on the derived model, ``-sum c_i e_i^2`` for (19) and its
    repair); ``positive_definite``: every definiteness record of the controller holds.
    A key without a record is absent (the claim is then "not evaluated").
    """
    ev: dict = {}
    for r in records:
        key = r.details.get("evidence")
        if r.controller is None or key not in EVIDENCE_KEYS:
            continue
        e = ev.setdefault(r.controller, {})
        e[key] = r.holds and e.get(key, True)
    return ev
