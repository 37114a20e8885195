"""Errata verdicts of Section 3 (smib_analysis.checks.errata.section3_checks), computed by the engine and checked
against hand analysis."""

from __future__ import annotations

from smib_analysis.checks.errata import section3_checks as S3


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
