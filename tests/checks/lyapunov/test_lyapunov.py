"""The Lyapunov checks as a whole (smib_analysis.checks.lyapunov): the exact zero, the records, the evidence."""

from __future__ import annotations

import pytest
import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.engine import exact_difference
from smib_analysis.checks.lyapunov import lyapunov_checks, lyapunov_evidence
from smib_analysis.checks.record import CheckRecord


def test_exact_zero_detects_nonzero():
    assert exact_difference(sp.sin(S.x1 + S.delta_e) ** 2 - sp.sin(S.x1 + S.delta_e)) != 0


@pytest.mark.slow
def test_lyapunov_checks_records():
    recs = lyapunov_checks()
    assert all(isinstance(r, CheckRecord) and r.controller for r in recs)
    assert all(r.verdict in ("consistent", "inconsistent") for r in recs)
    by = {(r.controller, r.item): r.holds for r in recs}
    assert by[("backstepping_like", "(17) holds on the derived, corrected model")] is True
    assert by[("backstepping", "claimed dV3/dt = -sum_i c_i e_i^2 (after (26))")] is False
    assert by[("backstepping_consistent", "claimed dV3/dt = -sum_i c_i e_i^2 (after (26))")] is True
    assert by[("backstepping", "(27) as printed is the closed-loop error dynamics")] is False
    ii_recs = [r for r in recs if r.controller == "immersion_invariance"]
    assert ii_recs and all(r.holds for r in ii_recs)
    d_recs = [r for r in recs if "printed region D" in r.item]
    assert d_recs and not d_recs[0].holds
    # a failing identity states its exact difference: claimed - actual = -(c2 - c2/M) e2^2 for (19)
    rate = next(r for r in recs if r.controller == "backstepping" and r.item.startswith("claimed dV3/dt"))
    assert rate.details["difference"] == "c2*(M - 1)*(c1*x1 + x2)**2/M"
    # the evidence the claims ledger reads
    ev = lyapunov_evidence(recs)
    assert ev["backstepping_like"] == {"rate_claim_holds": True, "positive_definite": True}
    assert ev["backstepping"]["rate_claim_holds"] is False
    assert ev["backstepping_consistent"]["rate_claim_holds"] is True
    assert ev["immersion_invariance"] == {"positive_definite": True}


def test_lyapunov_evidence_reads_the_evidence_key_only():
    def rec(ctrl, holds, key=None):
        return CheckRecord("(17)", f"claim {ctrl} {key}", None, None, "consistent" if holds else "inconsistent",
                           details={} if key is None else {"evidence": key}, controller=ctrl)
    recs = [rec("a", True, "rate_claim_holds"), rec("a", False, "positive_definite"),
            rec("a", True, "positive_definite"), rec("b", False), rec(None, True, "rate_claim_holds")]
    assert lyapunov_evidence(recs) == {"a": {"rate_claim_holds": True, "positive_definite": False}}
