"""MathML of the report (smib_analysis.report.mathml): fractions, the paper's names, relations and the minus sign."""

from __future__ import annotations

import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.report.mathml import math_element, math_html, symbol_parts
from tests.helpers import parse_markup


# ------------------------------------------------------------------ MathML
def test_mathml_of_a_fraction_has_numerator_and_denominator_tokens():
    x1, M = sp.Symbol("x1"), sp.Symbol("M")
    t = parse_markup(math_element((x1 + 2) / M))
    assert t.tags[0] == "math" and "mfrac" in t.tags[1:3]
    assert [v for _, v in t.tokens] == ["x", "1", "+", "2", "M"]


def test_mathml_names_are_written_as_in_the_paper():
    assert symbol_parts("X'_dSigma") == ("X′", None, ["dΣ"], [])
    assert symbol_parts("V_inf") == ("V", None, ["∞"], [])
    assert symbol_parts("omega_s") == ("ω", None, ["s"], [])
    assert symbol_parts("Ptilde") == ("P", "~", [], [])
    assert symbol_parts("xdot_2") == ("x", "˙", ["2"], [])
    t = parse_markup(math_element(S.X_dSp))
    assert [v for _, v in t.tokens] == ["X", "′", "dΣ"] and "msub" in t.tags
    assert "mover" in parse_markup(math_element(sp.Symbol("Ptilde"))).tags


def test_mathml_escapes_relations_and_writes_the_minus_sign():
    x = sp.Symbol("x")
    m = math_element(sp.And(0 < x, x < sp.pi / 2))
    assert "<mo><</mo>" not in m and "&lt;" in m
    t = parse_markup(m)
    assert ("mo", "<") in t.tokens
    assert ("mo", "−") in parse_markup(math_element(x - 1)).tokens


def test_math_html_of_record_values():
    assert math_html(None) == "–"
    assert "<math" not in math_html("law (19) is a static state feedback") and "&lt;" in math_html("a < b")
    d = math_html({"paper": S.E + 1, "network": S.E})
    assert d.count("<li>") == 2 and d.count("<math") == 2 and "paper:" in d
    assert math_html((0.0, 1.0)).count("<mn>") == 2           # python floats as numbers
    assert "mtable" in math_html(sp.Matrix([[1, S.E], [0, 1]]))
