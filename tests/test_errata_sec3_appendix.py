"""Errata verdicts of Section 3 and the Appendix (computed by the engine, checked against hand analysis)."""

from __future__ import annotations

import pytest

from smib_analysis.errata import appendix_checks as A
from smib_analysis.errata import section3_checks as S3


def _by_item(records):
    return {r.item: r for r in records}


def test_eq10_last_line_reads_c_as_c1():
    r = _by_item(S3.check_eq10())
    assert r["(10) line 1"].verdict == r["(10) line 2"].verdict == "consistent"
    assert r["(10) line 3"].verdict == "misprint"
    assert r["(10) line 3"].details["correction_edit"] == "replace c by c1"


def test_eq13_cross_term_and_x2_over_3():
    r = _by_item(S3.check_eq13())
    assert r["(13) line 1"].verdict == "misprint" and "add term" in r["(13) line 1"].details["correction_edit"]
    assert r["(13) line 2"].verdict == "misprint"
    assert r["(13) line 2"].details["correction_edit"].startswith("x2/3 -> 1/2 x2")
    assert r["(13) line 3"].verdict == "consistent"


def test_eq14_to_17_consistent():
    recs = S3.check_eq14() + S3.check_eq15_to_17()
    assert [r.verdict for r in recs] == ["consistent"] * len(recs)


def test_appendix_24_and_claim_need_one_over_m():
    r = _by_item(A.check_steps_1_2() + A.check_eq26_and_claim())
    for label in ("(24) dV2/dt", "App. dV3/dt claim"):
        assert r[label].verdict == "misprint"
        assert "by 1/M" in r[label].details["correction_edit"]
    assert r["(26) dV3/dt"].verdict == "misprint"
    assert r["(26) dV3/dt"].details["residual_vs_true_rate"] > 1e-3
    assert r["(23) dV2/dt"].verdict == "consistent"


def test_appendix_27_rows():
    r = _by_item(A.check_eq27())
    assert r["(27) de1/dt"].verdict == "consistent"
    assert all(r[f"(27) de{i}/dt"].verdict != "consistent" for i in (2, 3, 4))


def test_appendix_x3_definition_is_a_misprint():
    r = _by_item(A.check_state_definition())
    assert r["App. x3 definition"].verdict == "misprint"
    assert r["App. x4 definition"].verdict == "consistent"


@pytest.mark.parametrize("label", ["App. x3*", "App. x4*"])
def test_virtual_controls_ambiguous_between_two_readings(label):
    r = _by_item(A.check_virtual_controls())[label]
    assert r.verdict == "ambiguous"
    assert r.details["x24_holds_printed"] is False and r.details["x24_holds_scaled"] is True
