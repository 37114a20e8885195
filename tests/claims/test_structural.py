"""The statements no simulation decides, against hand-derived facts: Remark 2's dependence, the (18) map, the last
step of Theorem 4, the region of attraction's counter-example, Remark 1 not evaluated."""

import numpy as np
import pytest

from smib_analysis.claims import evaluate_claims
from smib_analysis.claims.checks import PROPOSED
from smib_analysis.claims.structural import STRUCTURAL_CLAIMS, structure_evidence, symbolic_structure


@pytest.fixture(scope="module")
def sym():
    return symbolic_structure()


class _Region:
    """A region-study result on a 3 x 4 grid (rad, rad/s) with one non-converged point inside D."""

    delta0 = np.array([0.3, 0.6, 1.2, 2.0])
    omega0 = np.array([-5.0, 0.0, 5.0])

    def __init__(self, fail=None):
        conv = np.ones((3, 4), bool)
        conv[:, 3] = False                  # δ0 = 2.0 rad: outside D, not counted
        st = np.where(conv, "ok", "lost_synchronism")
        if fail is not None:
            conv[fail] = False
            st[fail] = "singular"
        self.converged, self.status = {PROPOSED: conv}, {PROPOSED: st}
        self.equilibrium = {PROPOSED: np.array([0.4964, 0.0, 1.1, 0.3])}


def _judge(sym, **kw):
    args = dict(gains={PROPOSED: {"c1": 10.0, "c2": 10.0, "c3": 10.0}}, errata=[], sims=None, region=None,
                equilibria=None, p_m=1.0)
    args.update(kw)
    ev = {"structure": structure_evidence(sym, **args), "lyapunov": {PROPOSED: {"rate_claim_holds": True}}}
    return {r.key: r for r in evaluate_claims({"v": ev}, claims=STRUCTURAL_CLAIMS)}


def test_remark2_x2_depends_on_x3_and_x4_so_6_is_not_strict_feedback(sym):
    # (6): dx2/dt = (P_m - D x2 - x3 - x4) / M
    assert sym["remark2"]["rows"]["x2"] == ["x2", "x3", "x4"]
    assert sym["remark2"]["strict_feedback"] is False
    assert _judge(sym)["remark2_strict_feedback"].verdict == "supported"


def test_eq18_map_is_affine_with_determinant_one_over_m_squared(sym):
    # (x1, c1x1 + x2, P, Q): rows (1,0,0,0), (c1,1,0,0), (., ., -1/M, 0), (., ., 0, -1/M) -> det = 1/M^2
    assert sym["eq18"]["det"] == "M**(-2)" and sym["eq18"]["solutions"] == 1
    assert sym["eq18"]["at_zero"] == {"x1": "0", "x2": "0", "x3": "P_m", "x4": "0"}
    assert _judge(sym)["eq18_implication"].verdict == "supported"


def test_theorem4_last_step_fails_because_x3_tends_to_p_m(sym):
    r = _judge(sym, p_m=1.0)["theorem4_last_step"]
    assert r.verdict == "not supported" and "x3 = P_m = 1 pu" in r.evidence


def test_measurability_contradicts_the_papers_own_words(sym):
    assert "E" in sym["measurable"]["needs"]["x3"] and "B_L" in sym["measurable"]["needs"]["x4"]
    assert _judge(sym)["measurable_states"].verdict == "not supported"


def test_region_counter_example_is_the_failing_point_inside_d(sym):
    r = _judge(sym, region=_Region())["region_of_attraction"]
    assert r.verdict == "supported" and "9 of 9 points converge" in r.evidence
    r = _judge(sym, region=_Region(fail=(2, 1)))["region_of_attraction"]
    assert r.verdict == "not supported" and r.kind == "regional"
    assert "8 of 9" in r.evidence and "counter-example: δ0 = 0.6 rad, ω0 − ω_s = 5 rad/s (singular)" in r.evidence


def test_uniqueness_needs_one_equilibrium_in_d(sym):
    one = {"found": [[0.4964, 0.0, 1.1, 0.3]], "starts": 54}
    assert _judge(sym, equilibria=one)["unique_equilibrium"].verdict == "supported"
    two = {"found": [[0.4964, 0.0, 1.1, 0.3], [1.2, 0.0, 1.5, 0.2]], "starts": 54}
    assert _judge(sym, equilibria=two)["unique_equilibrium"].verdict == "not supported"


def test_remark1_is_not_evaluated_with_the_reason(sym):
    r = _judge(sym)["remark1_multimachine"]
    assert r.verdict == "not evaluated" and "the two-area study is off in this report's configuration" in r.evidence


def test_eq26_left_side_as_printed_is_not_25_but_its_derivative(sym):
    # V2 + e3 ė3 + e4 ė4 - (V2 + (e3² + e4²)/2) = e3(ė3 - e3/2) + e4(ė4 - e4/2) ≠ 0; d/dt (25) = V̇2 + e3 ė3 + e4 ė4
    assert sym["eq26"] == {"equals_25": False, "is_rate_of_25": True}
    r = _judge(sym)["eq26_lhs"]
    assert r.verdict == "not supported" and "the left side means V̇3" in r.evidence
