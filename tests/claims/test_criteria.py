"""The claims' criteria (smib_analysis.claims.criteria): documented values pinned literally, comparisons at
values chosen by hand on either side of the tolerance.

Every number in the "pinned" tests is typed in from the module's documentation (and the report's criteria
table), not read from the module: changing a documented threshold must change a test, so it is a visible
decision.  The comparison tests use hand-picked numbers whose verdict follows from the 1 % rule alone.
"""

import math

import pytest

from smib_analysis.claims import CLAIMS, criteria as K, evaluate_claims
from smib_analysis.claims.checks import II, PROPOSED


def test_tie_tolerance_is_one_percent():
    assert K.TIE_REL == 0.01


def test_settling_criteria_are_the_documented_values():
    assert K.SETTLE_BAND == 0.02
    assert K.TOL_FINAL == 1e-3
    assert K.SETTLE_FLOOR == {s: 1e-3 for s in ("delta", "omega", "E", "B_L", "P_E", "V_t")}
    assert K.UNSETTLED_TAIL == 0.05
    assert K.FIGURE_HORIZON == 5.0


def test_transient_bands_and_region_are_the_documented_values():
    assert K.REGION == (0.0, math.pi / 2)
    assert K.VT_BAND_OPEN == 0.2
    assert K.VT_BAND == 0.1


def test_wording_thresholds_are_the_documented_values():
    assert (K.GREATLY, K.COMPARABLE, K.ALMOST_IDENTICAL, K.SLIGHTLY_DIFFER) == (0.5, 1.1, 0.10, 0.25)
    assert (K.QUICK, K.SIMPLER_MARGIN, K.SAME_CURVE) == (3.0, 0.2, 1e-6)
    assert (K.STATED_VT, K.VT_ROUND) == (0.9897, 5e-5)


def test_criteria_table_prints_the_constants_it_names():
    table = {name: value for name, value, _unit, _meaning in K.CRITERIA}
    assert table["TIE_REL"] == 0.01 and table["SETTLE_BAND"] == 0.02 and table["QUICK"] == 3.0
    for name, value in table.items():
        if name == "CONVERGENCE_BAND":  # one absolute band for every signal, printed once
            assert set(K.CONVERGENCE_BAND.values()) == {value} == {1e-3}, name
        elif name != "REGION":  # printed as the inequality
            assert getattr(K, name) == value, name


# 1.5 % apart: beyond the 1 % tolerance (better), within 2 % (a tie under a doubled tolerance)
@pytest.mark.parametrize("a, b", [(0.985, 1.0), (98.5, 100.0)])
def test_a_difference_between_one_and_two_percent_is_better_not_a_tie(a, b):
    assert not K.tie(a, b) and not K.tie(b, a)
    assert K.better(a, b) and not K.better(b, a)


@pytest.mark.parametrize("a, b", [(0.995, 1.0), (1.0, 1.0), (99.05, 100.0)])
def test_a_difference_below_one_percent_is_a_tie(a, b):
    assert K.tie(a, b) and K.tie(b, a)
    assert not K.better(a, b) and not K.better(b, a)


def test_tie_is_relative_to_the_larger_magnitude():
    # |a - b| = 0.0101 vs 1 % of 1.0101 = 0.010101: a tie; 1 % of the smaller (0.01) would not be
    assert K.tie(1.0, 1.0101)
    assert not K.tie(1.0, 1.0102)  # 0.0102 > 0.010102
    assert K.tie(-1.0, -1.005) and not K.tie(-1.0, 1.0)


def test_infinite_and_nan_comparisons():
    assert K.tie(math.inf, math.inf) and not K.tie(1.0, math.inf) and not K.tie(math.inf, 1.0)
    assert K.better(3.0, math.inf) and not K.better(math.inf, 3.0) and not K.better(math.inf, math.inf)
    assert not K.better(math.nan, 1.0) and not K.better(1.0, math.nan)


def test_at_most_and_clearly_fewer():
    assert K.at_most(3.0, 3.0) and not K.at_most(3.0000001, 3.0)
    assert not K.at_most(math.inf, math.inf) and not K.at_most(math.nan, 1.0)
    assert K.clearly_fewer(80, 100) and not K.clearly_fewer(81, 100)  # margin 0.2: at most 80 of 100
    assert K.clearly_fewer(8, 10, margin=0.2) and not K.clearly_fewer(9, 10, margin=0.2)


def _run(settle):
    m = {"status": "ok", "completed": True, "t_stop": 10.0, "message": "", "reached_horizon": True,
         "horizon": 5.0, "delta_max": 0.7, "delta_min": 0.45, "vt_dev_open": 0.05, "vt_dev_other": 0.02}
    for s in ("delta", "omega", "E", "B_L", "P_E", "V_t"):
        m[f"{s}_settle"], m[f"{s}_peak"], m[f"{s}_final"] = settle, 0.2, 1e-5
    return m


@pytest.mark.parametrize("ratio, verdict", [(0.985, "supported"), (0.995, "not supported")])
def test_claim_verdict_at_one_and_a_half_percent(ratio, verdict):
    """'better than I&I in Case 2': delta settles in 0.985 of I&I's time is better, 0.995 is a tie."""
    from tests.claims.fakes import ideal_evidence
    ev = ideal_evidence()
    ev["cases"]["2"][II] = _run(1.0)
    ev["cases"]["2"][PROPOSED] = _run(ratio)
    (res,) = evaluate_claims({"only": ev}, claims=[c for c in CLAIMS if c.key == "case2_better_than_ii"])
    # the comparison with I&I rests on this package's reconstruction of it: a verdict class of its own
    assert res.verdict == "on the reconstruction: " + verdict, res.evidence


def test_tie_includes_the_exact_boundary_and_equal_zeros():
    # |100 - 99| = 1 = 0.01 * 100 exactly (binary floating point): on the boundary is a tie
    assert 0.01 * 100.0 == 1.0
    assert K.tie(100.0, 99.0) and K.tie(99.0, 100.0) and not K.better(99.0, 100.0)
    assert K.tie(0.0, 0.0) and not K.better(0.0, 0.0)


def test_better_passes_its_own_tolerance_to_the_tie():
    # 3 % apart: better at the default 1 %, a tie at rel = 5 %, better again at rel = 2 %
    assert K.better(0.97, 1.0) and not K.better(0.97, 1.0, rel=0.05) and K.better(0.97, 1.0, rel=0.02)
    assert K.tie(0.97, 1.0, rel=0.05) and not K.tie(0.97, 1.0, rel=0.02)


def test_nan_is_never_better_even_against_inf():
    assert not K.better(math.nan, math.inf) and not K.better(math.inf, math.nan)
    assert not K.better(math.nan, math.nan)
