"""The reading closest to the paper's figures (smib_analysis.claims.closest), decided by the figure claims."""

from smib_analysis.claims import Reading, closest_reading, evaluate_claims
from tests.claims.fakes import VARIANTS, claim_of


def test_closest_reading_is_decided_by_the_figure_claims():
    def fig(ev):
        r = ev["r"]
        return "t", r.tr_reading == "first" and r.measurement == "measured"
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS,
                          claims=[claim_of(fig, "case1_return"), claim_of(lambda ev: ("t", True), "other")])
    c = closest_reading(res, VARIANTS)
    assert VARIANTS[c.variant] == Reading(tr_reading="first")
    # a variant with limits is never a candidate, even if it scores more
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS,
                          claims=[claim_of(lambda ev: ("t", ev["r"].limits == "on"), "case1_return")])
    c = closest_reading(res, VARIANTS)
    assert VARIANTS[c.variant].limits == "off" and c.variant == next(iter(VARIANTS))  # tie -> the default
