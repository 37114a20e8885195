"""The claims ledger: verdicts follow from the evidence (change a number, the verdict changes)."""

import copy
import math

import pytest

from smib_analysis.claims import ledger as C

PROPOSED, II, BS = C.PROPOSED, C.II, C.BS


def _run(status="ok", settle=1.0, peak=0.3, final=0.0, vt_peak=0.05):
    """Metrics of one run, with the keys of smib_analysis.metrics.result_metrics used by the claims."""
    m = {"status": status, "synchronism": status == "ok" if status in ("ok", "lost_synchronism") else None,
         "settling_time_delta": settle}
    for sig in ("omega", "pe", "vt"):
        m[f"{sig}_settling_2"] = settle
    for k in ("delta", "omega", "vt", "pe", "e", "bl"):
        m[f"{k}_final_offset"] = final
    m["delta_peak_deviation"] = peak
    m["omega_peak_deviation"] = 2 * peak
    m["vt_peak_deviation"] = -vt_peak
    m["pe_peak_deviation"] = peak
    return m


def _evidence():
    """A world in which every claim of the paper is true."""
    cases = {}
    for case in ("1", "2"):
        cases[case] = {PROPOSED: _run(settle=1.0, peak=0.2, vt_peak=0.02),
                       II: _run(settle=1.05, peak=0.21, vt_peak=0.02),
                       BS: _run(settle=3.0, peak=0.5, vt_peak=0.08)}
    return {"cases": cases,
            "similarity": {c: {"signals": {"delta": 0.01, "V_t": 0.05}, "max": 0.05} for c in ("1", "2")},
            "linear": {PROPOSED: {"max_real": -1.3, "min_damping": 0.9}, II: {"max_real": -1.0, "min_damping": 0.8},
                       BS: {"max_real": -0.5, "min_damping": 0.3}},
            "lyapunov": {PROPOSED: {"rate_claim_holds": True}, BS: {"rate_claim_holds": True}},
            "complexity": {PROPOSED: 100, II: 500, BS: 300},
            "equilibrium": {"V_t": 0.98967}}


def _verdicts(ev, variants=None, **more):
    evidence = {"default": ev, **more}
    return {r.key: r for r in C.evaluate_claims(evidence, variants)}


def test_every_claim_supported_in_the_ideal_world():
    res = _verdicts(_evidence())
    bad = {k: (r.verdict, r.evidence) for k, r in res.items() if r.verdict != "supported"}
    assert not bad


def test_claim_keys_unique_and_documented():
    keys = [c.key for c in C.CLAIMS]
    assert len(keys) == len(set(keys))
    for c in C.CLAIMS:
        assert c.quote and c.criterion and c.source


# (claim key, mutation of the evidence that must make it fail)
MUTATIONS = [
    ("stated_vt", lambda e: e["equilibrium"].update(V_t=0.9890)),
    ("abstract_regulation", lambda e: e["cases"]["2"][PROPOSED].update(vt_final_offset=0.01)),
    ("abstract_stability", lambda e: e["cases"]["1"][PROPOSED].update(status="lost_synchronism",
                                                                       synchronism=False)),
    ("abstract_stability", lambda e: e["linear"][PROPOSED].update(max_real=0.2)),
    ("abstract_simpler", lambda e: e["complexity"].update({PROPOSED: 400})),
    ("abstract_good_dynamics", lambda e: e["cases"]["1"][PROPOSED].update(settling_time_delta=2.0)),
    ("theorem3_asymptotic", lambda e: e["linear"][PROPOSED].update(max_real=1e-3)),
    ("eq17", lambda e: e["lyapunov"][PROPOSED].update(rate_claim_holds=False)),
    ("eq18_limits", lambda e: e["cases"]["1"][PROPOSED].update(pe_final_offset=-0.01)),
    ("theorem4_rate", lambda e: e["lyapunov"][BS].update(rate_claim_holds=False)),
    ("theorem4_stable", lambda e: e["linear"][BS].update(max_real=0.0)),
    ("case1_return", lambda e: e["cases"]["1"][BS].update(bl_final_offset=0.002)),
    ("case1_return", lambda e: e["cases"]["1"][II].update(status="resonance", synchronism=None)),
    ("case1_similar_over_bs", lambda e: e["cases"]["1"][II].update(settling_time_delta=3.5)),
    ("case1_similar_over_bs", lambda e: e["similarity"]["1"].update(max=0.3)),
    ("case1_greatly_better", lambda e: e["cases"]["1"][PROPOSED].update(settling_time_delta=1.6)),
    ("case1_greatly_better", lambda e: e["linear"][BS].update(min_damping=0.95)),
    ("case1_overshoot", lambda e: e["cases"]["1"][PROPOSED].update(omega_peak_deviation=-1.5)),
    ("case2_settle", lambda e: e["cases"]["2"][II].update(e_final_offset=0.005)),
    ("case2_vt_regulated", lambda e: e["cases"]["2"][PROPOSED].update(omega_final_offset=0.002)),
    ("case2_damps", lambda e: e["cases"]["2"][PROPOSED].update(vt_settling_2=math.nan)),
    ("case2_vt_close", lambda e: e["cases"]["2"][PROPOSED].update(vt_peak_deviation=0.1)),
    ("case2_identical_ii", lambda e: e["similarity"]["2"].update(max=0.11)),
    ("case2_better_than_ii", lambda e: e["cases"]["2"][II].update(settling_time_delta=0.9)),
    ("requirements", lambda e: e["linear"][PROPOSED].update(max_real=0.5)),
    ("quick", lambda e: e["cases"]["1"][PROPOSED].update(pe_settling_2=C.QUICK + 0.1)),
    ("slightly_differ", lambda e: e["similarity"]["1"].update(max=math.inf)),
    ("outperforms_bs", lambda e: e["cases"]["2"][PROPOSED].update(delta_peak_deviation=-0.6)),
    ("conclusion_large_disturbance", lambda e: e["cases"]["1"][PROPOSED].update(delta_final_offset=0.01)),
    ("conclusion_stable_equilibrium", lambda e: e["cases"]["2"][PROPOSED].update(e_final_offset=0.01)),
    ("conclusion_vs_ii_bs", lambda e: e["cases"]["2"][BS].update(settling_time_delta=1.5)),
    ("conclusion_vt", lambda e: e["cases"]["1"][PROPOSED].update(vt_final_offset=-2e-3)),
]


def test_mutations_cover_every_claim():
    assert {k for k, _ in MUTATIONS} == {c.key for c in C.CLAIMS}


@pytest.mark.parametrize("key, mutate", MUTATIONS, ids=[f"{k}-{i}" for i, (k, _) in enumerate(MUTATIONS)])
def test_changing_a_metric_changes_the_verdict(key, mutate):
    ev = _evidence()
    assert _verdicts(ev)[key].verdict == "supported"
    bad = copy.deepcopy(ev)
    mutate(bad)
    assert _verdicts(bad)[key].verdict == "not supported"


def test_thresholds_are_used_not_typed():
    # "almost identical" flips exactly at ALMOST_IDENTICAL
    ev = _evidence()
    ev["similarity"]["2"]["max"] = C.ALMOST_IDENTICAL
    assert _verdicts(ev)["case2_identical_ii"].verdict == "supported"
    ev["similarity"]["2"]["max"] = C.ALMOST_IDENTICAL * 1.0001
    assert _verdicts(ev)["case2_identical_ii"].verdict == "not supported"


def test_unsettled_run_counts_as_slowest():
    ev = _evidence()
    ev["cases"]["1"][BS]["settling_time_delta"] = math.nan       # backstepping never settles
    assert _verdicts(ev)["case1_greatly_better"].verdict == "supported"
    ev["cases"]["1"][PROPOSED]["settling_time_delta"] = math.nan  # neither settles: no winner
    assert _verdicts(ev)["case1_greatly_better"].verdict == "not supported"


def test_verdict_depends_on_the_option_that_flips_it():
    ev = _evidence()
    other = copy.deepcopy(ev)
    other["cases"]["1"][PROPOSED].update(status="lost_synchronism", synchronism=False)
    same = copy.deepcopy(ev)
    res = _verdicts(ev, {"measurement=nominal": "measurement", "limits": "limits"},
                    **{"measurement=nominal": other, "limits": same})
    assert res["abstract_stability"].verdict == "depends on measurement"
    assert res["theorem3_asymptotic"].verdict == "supported"
    res = _verdicts(ev, {"measurement=nominal": "measurement", "limits": "limits"},
                    **{"measurement=nominal": other, "limits": other})
    assert res["abstract_stability"].verdict == "depends on measurement and limits"
    res = _verdicts(ev, {"limits": "limits"}, limits=other)
    assert res["case1_return"].verdict == "depends on limits"
    assert "limits: fails" in res["case1_return"].evidence


def test_missing_evidence_is_not_evaluated():
    ev = _evidence()
    del ev["cases"]["2"]
    ev["lyapunov"] = {}
    res = _verdicts(ev)
    assert res["case2_settle"].verdict == "not evaluated"
    assert res["eq17"].verdict == "not evaluated"
    assert "missing evidence" in res["eq17"].evidence
    assert res["case1_return"].verdict == "supported"


def test_evidence_quotes_the_measured_numbers():
    ev = _evidence()
    ev["cases"]["1"][PROPOSED]["settling_time_delta"] = 1.2345
    text = _verdicts(ev)["case1_overshoot"].evidence
    assert "1.234 s" in text or "1.235 s" in text


def test_stated_vt_claim_on_the_computed_equilibrium():
    from smib_analysis import PlantParameters

    vt = PlantParameters.paper().equilibrium().V_t
    ev = _evidence()
    ev["equilibrium"]["V_t"] = vt
    assert _verdicts(ev)["stated_vt"].verdict == "supported"


def test_default_variant_required():
    with pytest.raises(ValueError):
        C.evaluate_claims({"limits": _evidence()})
