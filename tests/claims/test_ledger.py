"""The claims ledger: each verdict follows from the evidence, flips when the evidence crosses its tolerance,
and does not flip on round-off."""

import copy
import math

import pytest

from smib_analysis.claims import CLAIMS, criteria as K, evaluate_claims
from smib_analysis.claims.checks import BS, II, PROPOSED
from tests.claims.fakes import convergence_record, ideal_evidence, run_metrics

KEYS = [c.key for c in CLAIMS]


def _verdicts(ev):
    return {r.key: r for r in evaluate_claims({"only": ev}, claims=CLAIMS)}


def _verdict(ev, key):
    return _verdicts(ev)[key].base_verdict


def test_every_claim_supported_in_the_ideal_world():
    bad = {k: (r.verdict, r.evidence) for k, r in _verdicts(ideal_evidence()).items() if r.base_verdict != "supported"}
    assert not bad


def test_claim_keys_unique_and_documented():
    assert len(KEYS) == len(set(KEYS))
    for c in CLAIMS:
        assert c.quote and c.criterion and c.source


def _set(case, ctrl, **kw):
    return lambda e, x: e["cases"][case][ctrl].update({k: (x if v is None else v(x)) for k, v in kw.items()})


def _lin(ctrl, key):
    return lambda e, x: e["linear"][ctrl].update({key: x})


def _sim(case):
    return lambda e, x: e["similarity"][case].update(max=x)


def _rel(case, ctrl, key, other, factor=1.0):
    """Set ``key`` of ``ctrl`` to ``x`` times the same key of ``other`` (times ``factor``)."""
    def f(e, x):
        e["cases"][case][ctrl][key] = x * factor * e["cases"][case][other][key]
    return f


def _asym(case, ctrl, key):
    return lambda e, x: e["asymptotic"][case][ctrl].update({key: x})


def _lyap(ctrl):
    return lambda e, x: e["lyapunov"][ctrl].update(rate_claim_holds=x)


_BELOW, _ABOVE = 1 - 1e-3, 1 + 1e-3
_WIN = 1 - 2 * K.TIE_REL          # clearly better: beyond the tie tolerance
# (claim, set(evidence, x), x under which it holds, x under which it fails): the two values straddle the
# claim's tolerance closely, so the verdict flips exactly where the evidence crosses it
CROSSINGS = [
    ("stated_vt", lambda e, x: e["equilibrium"].update(V_t=x), K.STATED_VT - 0.99 * K.VT_ROUND,
     K.STATED_VT - 1.01 * K.VT_ROUND),
    ("abstract_regulation", _set("1", PROPOSED, vt_dev_open=None), K.VT_BAND_OPEN * _BELOW, K.VT_BAND_OPEN * _ABOVE),
    ("abstract_stability", _lin(PROPOSED, "max_real"), -1e-9, 1e-9),
    ("abstract_good_dynamics", _rel("2", PROPOSED, "delta_settle", II, K.COMPARABLE), 1.0, 1 + 2 * K.TIE_REL),
    ("theorem3_asymptotic", _lin(PROPOSED, "max_real"), -1e-9, 1e-9),
    ("eq17", _lyap(PROPOSED), True, False),
    ("eq18_limits", _asym("2", PROPOSED, "P_E_outcome"), "converged", "still moving"),
    ("theorem4_rate", _lyap(BS), True, False),
    ("theorem4_stable", _lin(BS, "max_real"), -1e-9, 1e-9),
    ("case1_return", _asym("1", BS, "delta_max"), K.REGION[1] * _BELOW, K.REGION[1] * _ABOVE),
    ("case1_return_ii", _asym("1", II, "delta_max"), K.REGION[1] * _BELOW, K.REGION[1] * _ABOVE),
    ("case1_similar_over_bs", _rel("1", II, "delta_settle", BS), _WIN, 1.0),
    ("case1_greatly_better", _rel("1", PROPOSED, "delta_settle", BS, K.GREATLY), _WIN, 1.0),
    ("case1_overshoot", _rel("1", PROPOSED, "omega_peak", BS), _WIN, 1.0),
    ("case2_settle", _asym("2", BS, "delta_min"), 1e-6, -1e-6),
    ("case2_settle_ii", _asym("2", II, "omega_outcome"), "converged", "diverging"),
    ("case2_vt_regulated", _set("2", PROPOSED, vt_dev_other=None), K.VT_BAND * _BELOW, K.VT_BAND * _ABOVE),
    ("case2_damps", _rel("2", PROPOSED, "V_t_settle", BS), _WIN, 1.0),
    ("case2_vt_close", _rel("2", PROPOSED, "V_t_peak", BS), _WIN, 1.0),
    ("case2_identical_ii", _sim("2"), K.ALMOST_IDENTICAL * _BELOW, K.ALMOST_IDENTICAL * _ABOVE),
    ("case2_better_than_ii", _rel("2", PROPOSED, "delta_settle", II), _WIN, 1.0),
    ("requirements", _lin(PROPOSED, "max_real"), -1e-9, 1e-9),
    ("quick", _set("1", PROPOSED, P_E_settle=None), K.QUICK * _BELOW, K.QUICK * _ABOVE),
    ("slightly_differ", _sim("1"), K.SLIGHTLY_DIFFER * _BELOW, K.SLIGHTLY_DIFFER * _ABOVE),
    ("outperforms_bs", _rel("2", PROPOSED, "delta_peak", BS), _WIN, 1.0),
    ("conclusion_large_disturbance", _set("1", PROPOSED, vt_dev_other=None), K.VT_BAND * _BELOW,
     K.VT_BAND * _ABOVE),
    ("conclusion_stable_equilibrium", _asym("1", PROPOSED, "E_outcome"), "converged", "still moving"),
    ("conclusion_vs_ii_bs", _rel("1", PROPOSED, "delta_settle", BS, K.GREATLY), _WIN, 1.0),
    ("conclusion_vt", _set("2", PROPOSED, vt_dev_other=None), K.VT_BAND * _BELOW, K.VT_BAND * _ABOVE),
]


def test_crossings_cover_every_claim_but_simplicity():
    assert {k for k, *_ in CROSSINGS} == set(KEYS) - {"abstract_simpler"}


@pytest.mark.parametrize("key, setter, ok, bad", CROSSINGS, ids=[c[0] for c in CROSSINGS])
def test_verdict_flips_where_the_evidence_crosses_the_tolerance(key, setter, ok, bad):
    good, worse = ideal_evidence(), ideal_evidence()
    setter(good, ok)
    setter(worse, bad)
    assert _verdict(good, key) == "supported", _verdicts(good)[key].evidence
    assert _verdict(worse, key) == "not supported", _verdicts(worse)[key].evidence


# comparisons of two computed numbers: equal up to round-off is a tie, whichever side the round-off falls
COMPARISONS = [(k, s) for k, s, ok, bad in CROSSINGS if ok == _WIN and bad == 1.0]


@pytest.mark.parametrize("key, setter", COMPARISONS, ids=[c[0] for c in COMPARISONS])
def test_round_off_does_not_flip_a_comparison(key, setter):
    verdicts = set()
    for x in (1 - 1e-8, 1.0, 1 + 1e-8):
        ev = ideal_evidence()
        setter(ev, x)
        verdicts.add(_verdict(ev, key))
    assert verdicts == {"not supported"}


def test_the_settling_times_of_two_laws_with_identical_poles_tie():
    # the old ledger's strict '<' made "better dynamic performance than I&I" flip between two builds
    for mine, theirs in ((5.054627399, 5.054627435), (5.054627435, 5.054627399)):
        ev = ideal_evidence()
        ev["cases"]["2"][PROPOSED]["delta_settle"], ev["cases"]["2"][II]["delta_settle"] = mine, theirs
        r = _verdicts(ev)["case2_better_than_ii"]
        assert r.verdict == "on the reconstruction: not supported" and "(tie)" in r.evidence


def test_simplicity_is_not_measurable_unless_the_proxies_agree():
    ev = ideal_evidence()
    assert _verdict(ev, "abstract_simpler") == "supported"
    # against backstepping every proxy a tie (700 vs 693 operations, ...): no clear difference
    ev["complexity"][BS] = {"operations": 99, "terms": 51, "operations_cse": 31, "design_constants": 3,
                            "full_state_model": 1}
    r = _verdicts(ev)["abstract_simpler"]
    assert r.base_verdict == "not measurable" and "no clear difference" in r.evidence
    # the proxies contradict each other: still not measurable
    ev["complexity"][BS] = {"operations": 300, "terms": 150, "operations_cse": 10, "design_constants": 3,
                            "full_state_model": 1}
    assert _verdict(ev, "abstract_simpler") == "not measurable"
    # clearly more complex on a majority, none against: not supported
    ev["complexity"][BS] = {"operations": 50, "terms": 20, "operations_cse": 10, "design_constants": 2,
                            "full_state_model": 1}
    assert _verdict(ev, "abstract_simpler") == "not supported"


def test_clearly_fewer_is_the_margin():
    ev = ideal_evidence()
    for k in ("operations", "terms", "operations_cse"):
        ev["complexity"][BS][k] = ev["complexity"][PROPOSED][k] / (1 - K.SIMPLER_MARGIN)
    ev["complexity"][BS]["design_constants"] = 3
    assert _verdict(ev, "abstract_simpler") == "supported"       # exactly at the margin: fewer
    for k in ("operations", "terms", "operations_cse"):
        ev["complexity"][BS][k] *= 0.99
    assert _verdict(ev, "abstract_simpler") == "not measurable"  # just inside it: a tie


def test_a_run_that_stopped_fails_every_return_claim():
    ev = ideal_evidence()
    ev["asymptotic"]["1"][II] = convergence_record(status="resonance")
    r = _verdicts(ev)["case1_return_ii"]
    assert r.verdict == "on the reconstruction: not supported"
    assert "not determined, the run stopped at 1.08 s (resonance)" in r.evidence
    assert _verdicts(ev)["case1_return"].verdict == "supported"   # the I&I reconstruction is not law (16) or (19)


def test_the_transient_is_judged_not_only_the_final_value():
    ev = ideal_evidence()
    ev["cases"]["1"][PROPOSED]["vt_dev_open"] = 0.7   # V_t 1.7 pu while the line is open, settled at the end
    assert _verdict(ev, "conclusion_large_disturbance") == "not supported"
    assert "line open 0.7 pu" in _verdicts(ev)["conclusion_large_disturbance"].evidence
    ev = ideal_evidence()
    ev["asymptotic"]["1"][PROPOSED]["delta_max"] = 1.85    # beyond the region of operation, back at the end
    assert _verdict(ev, "conclusion_stable_equilibrium") == "not supported"


def test_missing_evidence_is_not_evaluated_never_dropped():
    ev = ideal_evidence()
    del ev["cases"]["2"]
    del ev["asymptotic"]["2"]
    del ev["lyapunov"]
    res = _verdicts(ev)
    assert res["case2_settle"].verdict == "not evaluated" and res["eq17"].verdict == "not evaluated"
    assert "missing evidence" in res["eq17"].evidence
    assert res["case1_return"].verdict == "supported"
    # on two variants, one without the evidence: the cell says so and the verdict says 'where evaluated'
    full = ideal_evidence()
    out = {r.key: r for r in evaluate_claims({"a": full, "b": ev}, claims=CLAIMS)}
    assert out["eq17"].cells["b"].outcome == "not evaluated"
    assert out["eq17"].verdict == "supported where evaluated" and out["eq17"].coverage == (1, 2)


def test_evidence_quotes_the_measured_numbers():
    ev = ideal_evidence()
    ev["cases"]["1"][PROPOSED]["delta_settle"] = 1.2345
    text = _verdicts(ev)["case1_overshoot"].evidence
    assert "1.234 s" in text or "1.235 s" in text


def test_stated_vt_claim_on_the_computed_equilibrium():
    from smib_analysis import PlantParameters

    ev = ideal_evidence()
    ev["equilibrium"]["V_t"] = PlantParameters.paper().equilibrium().V_t
    assert _verdict(ev, "stated_vt") == "supported"


def test_verdicts_do_not_depend_on_the_order_of_the_evidence():
    ev = copy.deepcopy(ideal_evidence())
    a = [r.verdict for r in evaluate_claims({"x": ev}, claims=CLAIMS)]
    b = [r.verdict for r in evaluate_claims({"x": copy.deepcopy(ev)}, claims=tuple(CLAIMS))]
    assert a == b
