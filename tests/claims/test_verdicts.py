"""The verdict framework (smib_analysis.claims.verdicts): cells on every variant, 'depends on <axes>', coverage,
the settling band's absolute floor."""

import math

import numpy as np
import pytest

from smib_analysis.claims import Claim, MissingEvidence, criteria as K, evaluate_claims
from smib_analysis.claims.evidence import settle_time
from smib_analysis.claims.verdicts import Cell, NOT_MEASURABLE, dependence
from tests.claims.fakes import VARIANTS, claim_of


def _judge(fn, variants=VARIANTS):
    ev = {k: {"r": r} for k, r in variants.items()}
    return evaluate_claims(ev, variants, claims=[claim_of(fn)])[0]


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

    claims = [claim_of(lambda ev: ("t", ev["r"].limits == "off"), "a"), claim_of(lambda ev: ("t", True), "b")]
    res = evaluate_claims({k: {"r": r} for k, r in VARIANTS.items()}, VARIANTS, claims=claims)
    t = verdict_matrix(res, VARIANTS)
    assert len(t.columns) == len(VARIANTS) + 5 and len(t.rows) == 2      # claim, kind, quote, cells, verdict, criterion
    for v, r in VARIANTS.items():
        col = t.column(r.short)
        assert col == ["✓" if r.limits == "off" else "✗", "✓"]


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
