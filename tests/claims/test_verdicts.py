"""The verdict framework and the readings: cells on every variant, 'depends on <axes>', coverage, the product
of the readings, the closest reading, the settling band's absolute floor."""

import math

import numpy as np
import pytest

from smib_analysis.claims import Claim, MissingEvidence, Reading, closest_reading, evaluate_claims, product
from smib_analysis.claims import criteria as K
from smib_analysis.claims.evidence import settle_time
from smib_analysis.claims.readings import AXIS_ORDER, model_defaults
from smib_analysis.claims.verdicts import NOT_MEASURABLE, Cell, dependence
from smib_analysis.config import ReportConfig

VARIANTS = {r.key: r for r in product({"tr_reading": ("second", "first"), "measurement": ("measured", "nominal",
                                                                                          "oracle"),
                                       "limits": ("off", "on")})}


def _claim(fn, key="c"):
    return Claim(key, "src", "quote", "criterion", fn)


def _judge(fn, variants=VARIANTS):
    ev = {k: {"r": r} for k, r in variants.items()}
    return evaluate_claims(ev, variants, claims=[_claim(fn)])[0]


def test_uniform_outcome_is_supported_or_not():
    assert _judge(lambda ev: ("t", True)).verdict == "supported"
    assert _judge(lambda ev: ("t", False)).verdict == "not supported"
    assert _judge(lambda ev: ("t", NOT_MEASURABLE)).verdict == "not measurable"


def test_depends_names_the_single_axis_that_decides():
    r = _judge(lambda ev: ("t", ev["r"].tr_reading == "first"))
    assert r.verdict == "depends on T_r reading" and r.depends_on == ("tr_reading",)
    assert dict(r.by_reading) == {("second",): "fails", ("first",): "holds"}


def test_depends_names_an_interaction_of_two_axes():
    r = _judge(lambda ev: ("t", not (ev["r"].tr_reading == "second" and ev["r"].measurement == "measured")))
    assert r.depends_on == ("tr_reading", "measurement")
    assert r.verdict == "depends on T_r reading and measurement model"
    assert dict(r.by_reading)[("second", "measured")] == "fails"
    assert sum(o == "holds" for _, o in r.by_reading) == 5


def test_smallest_set_of_axes_is_found():
    outcomes = {k: ("holds" if r.limits == "off" else "fails") for k, r in VARIANTS.items()}
    assert dependence(outcomes, VARIANTS) == ("limits",)
    assert dependence({k: "holds" for k in VARIANTS}, VARIANTS) == ()


def test_a_variant_without_evidence_is_a_not_evaluated_cell():
    def check(ev):
        if ev["r"].limits == "on":
            raise MissingEvidence("no CCT with limits")
        return "t", True
    r = _judge(check)
    assert r.verdict == "supported where evaluated" and r.coverage == (6, 12)
    assert len(r.cells) == 12 and sum(c.outcome == "not evaluated" for c in r.cells.values()) == 6
    assert all("no CCT with limits" in c.text for c in r.cells.values() if c.outcome == "not evaluated")

    def never(ev):
        raise MissingEvidence("nothing")
    assert _judge(never).verdict == "not evaluated"


def test_not_evaluated_cells_do_not_make_a_dependence():
    def check(ev):
        if ev["r"].measurement == "oracle":
            raise MissingEvidence("x")
        return "t", ev["r"].limits == "off"
    r = _judge(check)
    assert r.depends_on == ("limits",)
    assert r.coverage == (8, 12)


def test_the_verdict_matrix_covers_every_variant():
    from smib_analysis.report.tables import verdict_matrix

    claims = [_claim(lambda ev: ("t", ev["r"].limits == "off"), "a"), _claim(lambda ev: ("t", True), "b")]
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS, claims=claims)
    t = verdict_matrix(res, VARIANTS)
    assert len(t.columns) == len(VARIANTS) + 5 and len(t.rows) == 2      # claim, kind, quote, cells, verdict, criterion
    for v, r in VARIANTS.items():
        col = t.column(r.short)
        assert col == ["✓" if r.limits == "off" else "✗", "✓"]


def test_product_order_and_names():
    rs = product({"tr_reading": ("second", "first"), "measurement": ("measured", "oracle")})
    assert [r.key for r in rs] == ["tr-second_measured_lim-off", "tr-second_oracle_lim-off",
                                   "tr-first_measured_lim-off", "tr-first_oracle_lim-off"]
    assert rs[2].label == "T_r = 0.2 s, measured, no limits"
    assert Reading(lag="printed").key.endswith("_lag-printed")
    assert Reading().as_dict() == model_defaults()


def test_config_readings_default_and_extra_axes():
    cfg = ReportConfig()
    rs = cfg.readings()
    assert len(rs) == 2 * 3 * 2 and rs[0] == Reading()
    assert len({r.key for r in rs}) == len(rs)
    more = ReportConfig(compare_lag="all", compare_tr_readings=[], limits="off").readings()
    assert len(more) == 3 * 2 and {r.lag for r in more} == {"corrected", "printed"}
    first = ReportConfig(tr_reading="first").readings()
    assert first[0].tr_reading == "first" and {r.tr_reading for r in first} == {"first", "second"}
    assert set(AXIS_ORDER) == set(cfg.axis_values())


@pytest.mark.parametrize("data", [{"compare_tr_readings": ["third"]}, {"lag": "sideways"},
                                  {"compare_convention": "tcr_magnitudes"}, {"figure_horizon": 2.0},
                                  {"figure_horizon": 12.0}, {"compare_e_dynamics": ["network", "network"]}])
def test_bad_reading_options_raise_input_error(data):
    from smib_analysis import SmibInputError
    from smib_analysis.config import config_from_dict
    with pytest.raises(SmibInputError):
        config_from_dict(data)


def test_closest_reading_is_decided_by_the_figure_claims():
    def fig(ev):
        r = ev["r"]
        return "t", r.tr_reading == "first" and r.measurement == "measured"
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS,
                          claims=[_claim(fig, "case1_return"), _claim(lambda ev: ("t", True), "other")])
    c = closest_reading(res, VARIANTS)
    assert VARIANTS[c.variant] == Reading(tr_reading="first")
    # a variant with limits is never a candidate, even if it scores more
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS,
                          claims=[_claim(lambda ev: ("t", ev["r"].limits == "on"), "case1_return")])
    c = closest_reading(res, VARIANTS)
    assert VARIANTS[c.variant].limits == "off" and c.variant == next(iter(VARIANTS))  # tie -> the default


def test_settling_floor_keeps_round_off_from_deciding():
    t = np.arange(0.0, 5.0 + 1e-9, 0.01)
    rng = np.random.default_rng(0)
    y = 0.99 + 1e-12 * rng.standard_normal(t.size)        # V_t regulated exactly: round-off only
    assert settle_time(t, y, 0.99, 0.5, 5.0, floor=K.TOL_FINAL) == 0.0
    assert math.isinf(settle_time(t, y, 0.99, 0.5, 5.0, floor=0.0))  # without the floor: judged on noise
    # a real decay exp(-(t - 0.5)) of amplitude 0.5: settles into max(2 % A, floor) = 0.01 at ln(50)
    z = np.where(t < 0.5, 0.0, 0.5 * np.exp(-(t - 0.5)))
    assert settle_time(t, z, 0.0, 0.5, 5.0, floor=K.TOL_FINAL) == pytest.approx(math.log(50), abs=2e-3)
    # not settled within the window
    assert math.isinf(settle_time(t, z, 0.0, 0.5, 3.0, floor=1e-6))
    # a run that stopped before the horizon never settles
    assert math.isinf(settle_time(t, z, 0.0, 0.5, 5.0, floor=K.TOL_FINAL, stopped=True))


def test_ties_and_better():
    assert K.tie(5.054627435, 5.054627399) and not K.better(5.054627399, 5.054627435)
    assert K.better(1.0, 1.0 / (1 - 2 * K.TIE_REL)) and not K.better(1.0, 1.005)
    assert K.better(3.0, math.inf) and not K.better(math.inf, math.inf) and not K.better(math.inf, 3.0)


def test_bottom_line_says_what_holds_what_fails_and_the_first_finding():
    from smib_analysis.report.verdicts import bottom_line

    claims = [Claim("ok", "Sec. 1", "it is fine", "c", lambda ev: ("fine", True), kind="structural"),
              Claim("lim", "Thm. 3", "x tends to x_e", "c",
                    lambda ev: ("stopped at 1.3 s", ev["r"].measurement != "measured"), kind="asymptotic"),
              Claim("rec", "Sec. 4", "like I&I", "c", lambda ev: ("t", False), kind="comparative",
                    reconstruction=True)]
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS, claims=claims,
                          default=next(iter(VARIANTS)))
    text = bottom_line(res)
    assert text.startswith("Bottom line: of the 2 claims on what the paper itself gives, 1 hold under every "
                           "reading (ok), 1 hold or fail with the reading (lim fails under measured)")
    assert "I&I law of [15] (not printed in the paper, so never a verdict on that law): not supported: 1" in text
    assert ("The one finding to know first: 'x tends to x_e' (lim, Thm. 3) has the verdict 'depends on measurement "
            "model': it fails under measured") in text
    assert "At the default reading: stopped at 1.3 s" in text


# ---------------------------------------------------------------- the framework's plain data and edge cases

def test_claim_result_as_dict_and_per_variant_by_hand():
    two = {"a": {"axis": "x"}, "b": {"axis": "y"}}

    def check(ev):
        if ev["v"] == "b":
            return "b-text", False
        return "a-text", True
    (r,) = evaluate_claims({"a": {"v": "a"}, "b": {"v": "b"}}, two, claims=[Claim("k", "S", "Q", "C", check)],
                           axes=("axis",))
    assert r.verdict == "depends on axis" and r.depends_on == ("axis",) and r.evidence == "a-text"
    assert r.per_variant == {"a": ("a-text", True), "b": ("b-text", False)}
    assert r.as_dict() == {
        "key": "k", "source": "S", "quote": "Q", "criterion": "C", "verdict": "depends on axis",
        "evidence": "a-text", "depends_on": ["axis"], "kind": "transient", "reconstruction": False,
        "robust": None, "sensitivity": [],
        "by_reading": [{"reading": ["x"], "outcome": "holds"}, {"reading": ["y"], "outcome": "fails"}],
        "coverage": {"evaluated": 2, "variants": 2},
        "cells": {"a": {"outcome": "holds", "evidence": "a-text"}, "b": {"outcome": "fails", "evidence": "b-text"}}}


def test_default_variant_gives_the_evidence_text_and_readings_default_to_the_variants():
    ev = {"a": {"t": "first"}, "b": {"t": "second"}}
    claim = [Claim("k", "S", "Q", "C", lambda e: (e["t"], e["t"] == "first"))]
    (r,) = evaluate_claims(ev, claims=claim)
    assert r.evidence == "first" and r.verdict == "depends on variant" and r.depends_on == ("variant",)
    (r,) = evaluate_claims(ev, claims=claim, default="b")
    assert r.evidence == "second"
    assert dict(r.by_reading) == {("a",): "holds", ("b",): "fails"}


def test_where_evaluated_verdicts_and_not_measurable():
    def check(ev):
        if ev["v"] == "c":
            raise MissingEvidence("gone")
        return "t", ev["out"]
    for out, verdict in ((False, "not supported where evaluated"), (NOT_MEASURABLE, "not measurable where evaluated"),
                         (True, "supported where evaluated")):
        ev = {v: {"v": v, "out": out} for v in "abc"}
        (r,) = evaluate_claims(ev, claims=[Claim("k", "S", "Q", "C", check)])
        assert r.verdict == verdict and r.coverage == (2, 3)
        assert r.cells["c"] == Cell("not evaluated", "missing evidence: gone")
        assert r.per_variant["c"] == ("missing evidence: gone", None)
    # a truthy non-boolean is "holds", a falsy one "fails"
    (r,) = evaluate_claims({"a": {}}, claims=[Claim("k", "S", "Q", "C", lambda e: ("t", 1))])
    assert r.cells["a"] == Cell("holds", "t")
    (r,) = evaluate_claims({"a": {}}, claims=[Claim("k", "S", "Q", "C", lambda e: ("t", 0))])
    assert r.cells["a"] == Cell("fails", "t")


def test_not_evaluated_combination_in_the_reading_table():
    readings = {"a": {"x": 1, "y": 1}, "b": {"x": 2, "y": 1}, "c": {"x": 3, "y": 2}}

    def check(ev):
        if ev["v"] == "c":
            raise MissingEvidence("m")
        return "t", ev["v"] == "a"
    (r,) = evaluate_claims({v: {"v": v} for v in "abc"}, readings, claims=[Claim("k", "S", "Q", "C", check)],
                           axes=("y", "x"))
    # y does not separate a from b; x does
    assert r.depends_on == ("x",) and r.verdict == "depends on x"
    assert dict(r.by_reading) == {(1,): "holds", (2,): "fails", (3,): "not evaluated"}


def test_dependence_on_every_varying_axis_when_no_subset_decides():
    readings = {"a": {"x": 1, "y": 1}, "b": {"x": 1, "y": 1}, "c": {"x": 2, "y": 1}}
    # a and b read alike but differ: no set of axes determines the outcome; only x varies
    assert dependence({"a": "holds", "b": "fails", "c": "holds"}, readings, ("x", "y")) == ("x",)
    # among sets of one size the first axis in the given order wins
    both = {"a": {"x": 1, "y": 1}, "b": {"x": 2, "y": 2}}
    assert dependence({"a": "holds", "b": "fails"}, both, ("y", "x")) == ("y",)
    assert dependence({"a": "holds", "b": "fails"}, both, ("x", "y")) == ("x",)


def test_all_parts_joins_texts_and_needs_every_part_true():
    from smib_analysis.claims.verdicts import all_parts
    assert all_parts([("a", True), ("b", True)]) == ("a; b", True)
    assert all_parts([("a", True), ("b", False)]) == ("a; b", False)
    assert all_parts([("a", True), ("b", 1)]) == ("a; b", False)   # only True counts
    assert all_parts([]) == ("", True)


def test_evaluate_claims_refuses_inconsistent_arguments():
    claim = [Claim("k", "S", "Q", "C", lambda e: ("t", True))]
    with pytest.raises(ValueError, match="^evidence of at least one variant is needed$"):
        evaluate_claims({}, claims=claim)
    with pytest.raises(ValueError, match=r"^no reading given for variant\(s\) b, c$"):
        evaluate_claims({"a": {}, "b": {}, "c": {}}, {"a": {"v": 1}}, claims=claim)
    with pytest.raises(ValueError, match="^default variant 'z' has no evidence$"):
        evaluate_claims({"a": {}}, claims=claim, default="z")


def test_framework_vocabulary():
    from smib_analysis.claims import verdicts as V
    assert V.NOT_MEASURABLE == "not measurable"
    assert V.OUTCOMES == ("holds", "fails", "not measurable", "not evaluated")
    assert V.VERDICTS == ("supported", "not supported", "not measurable", "supported where evaluated",
                          "not supported where evaluated", "not measurable where evaluated", "depends on <axes>",
                          "not evaluated")


def test_coverage_in_plain_data_counts_evaluated_and_all_cells():
    def check(ev):
        if ev["v"] == "c":
            raise MissingEvidence("m")
        return "t", True
    (r,) = evaluate_claims({v: {"v": v} for v in "abc"}, claims=[Claim("k", "S", "Q", "C", check)])
    assert r.as_dict()["coverage"] == {"evaluated": 2, "variants": 3}


def test_readings_may_be_plain_objects_with_attributes():
    from types import SimpleNamespace
    readings = {"a": SimpleNamespace(x=1), "b": SimpleNamespace(x=2)}
    (r,) = evaluate_claims({"a": {"v": "a"}, "b": {"v": "b"}}, readings,
                           claims=[Claim("k", "S", "Q", "C", lambda e: ("t", e["v"] == "a"))], axes=("x",))
    assert r.depends_on == ("x",) and dict(r.by_reading) == {(1,): "holds", (2,): "fails"}


def test_a_reading_combination_with_an_evaluated_cell_shows_its_outcome():
    # variants sharing a value of the deciding axis: one evaluated, one not; the evaluated outcome is shown
    readings = {f"{o}{i}": {"x": o, "y": i} for o in ("h", "f", "n") for i in (0, 1)}
    out = {"h": True, "f": False, "n": NOT_MEASURABLE}

    def check(ev):
        if ev["v"].endswith("1"):
            raise MissingEvidence("m")
        return "t", out[ev["v"][0]]
    (r,) = evaluate_claims({v: {"v": v} for v in readings}, readings, claims=[Claim("k", "S", "Q", "C", check)],
                           axes=("x", "y"))
    assert r.depends_on == ("x",)
    assert dict(r.by_reading) == {("h",): "holds", ("f",): "fails", ("n",): NOT_MEASURABLE}


def test_a_uniform_verdict_has_no_reading_table():
    for holds in (True, False, NOT_MEASURABLE):
        r = _judge(lambda ev, h=holds: ("t", h))
        assert r.depends_on == () and r.by_reading == ()
