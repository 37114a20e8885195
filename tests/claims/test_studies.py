"""The claims the studies decide (smib_analysis.claims.studies): enhanced transient stability flips with the CCTs."""

from __future__ import annotations

from smib_analysis.claims import evaluate_claims
from smib_analysis.claims.studies import STUDY_CLAIMS, c_enhances_transient_stability


def _ev(p, o, p_cens=False, o_cens=False, tol=1e-3):
    cct = {"backstepping_like": {k: (p, p_cens, "lost_synchronism") for k in ("reclose", "no_reclose")},
           "open_loop": {k: (o, o_cens, "lost_synchronism") for k in ("reclose", "no_reclose")}}
    return {"studies": {"cct": cct, "cct_tol": tol}}


def test_enhanced_transient_stability_claim_flips_with_the_ccts():
    assert c_enhances_transient_stability(_ev(0.30, 0.20))[1] is True
    assert c_enhances_transient_stability(_ev(0.20, 0.30))[1] is False
    assert c_enhances_transient_stability(_ev(0.2005, 0.20))[1] is False  # within the bisection tolerance
    assert c_enhances_transient_stability(_ev(2.0, 0.5, p_cens=True))[1] is True
    assert c_enhances_transient_stability(_ev(0.5, 2.0, o_cens=True))[1] is False
    ledger = evaluate_claims({"default": _ev(2.0, 2.0, True, True)}, claims=STUDY_CLAIMS)
    assert ledger[0].verdict == "not evaluated"  # both censored: cannot compare
    assert evaluate_claims({"default": {}}, claims=STUDY_CLAIMS)[0].verdict == "not evaluated"
    flips = {evaluate_claims({"default": _ev(p, 0.25)}, claims=STUDY_CLAIMS)[0].verdict for p in (0.1, 0.4)}
    assert flips == {"supported", "not supported"}
