"""The HTML of the report, without a browser: MathML, verdict badges and legends, links, layout CSS, study figures."""

from __future__ import annotations

import re
from html.parser import HTMLParser

import numpy as np
import pytest
import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.record import CheckRecord
from smib_analysis.report import badges as BD
from smib_analysis.report import equations as EQ
from smib_analysis.report import study_plots as SP
from smib_analysis.report import tables as T
from smib_analysis.report.document import Document, Preformatted
from smib_analysis.report.mathml import math_element, math_html, symbol_parts
from smib_analysis.report.style import CSS


class _Tree(HTMLParser):
    """(tag, text) of every MathML token element, in document order; checks that tags balance."""

    TOKENS = ("mi", "mn", "mo", "mtext")

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack, self.tokens, self.tags = [], [], []

    def handle_starttag(self, tag, attrs):
        self.stack.append(tag)
        self.tags.append(tag)

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, (self.stack, tag)
        self.stack.pop()

    def handle_data(self, data):
        if self.stack and self.stack[-1] in self.TOKENS and data.strip():
            self.tokens.append((self.stack[-1], data))


def _parse(markup):
    t = _Tree()
    t.feed(markup)
    t.close()
    assert not t.stack
    return t


# ------------------------------------------------------------------ MathML
def test_mathml_of_a_fraction_has_numerator_and_denominator_tokens():
    x1, M = sp.Symbol("x1"), sp.Symbol("M")
    t = _parse(math_element((x1 + 2) / M))
    assert t.tags[0] == "math" and "mfrac" in t.tags[1:3]
    assert [v for _, v in t.tokens] == ["x", "1", "+", "2", "M"]


def test_mathml_names_are_written_as_in_the_paper():
    assert symbol_parts("X'_dSigma") == ("X′", None, ["dΣ"], [])
    assert symbol_parts("V_inf") == ("V", None, ["∞"], [])
    assert symbol_parts("omega_s") == ("ω", None, ["s"], [])
    assert symbol_parts("Ptilde") == ("P", "~", [], [])
    assert symbol_parts("xdot_2") == ("x", "˙", ["2"], [])
    t = _parse(math_element(S.X_dSp))
    assert [v for _, v in t.tokens] == ["X", "′", "dΣ"] and "msub" in t.tags
    assert "mover" in _parse(math_element(sp.Symbol("Ptilde"))).tags


def test_mathml_escapes_relations_and_writes_the_minus_sign():
    x = sp.Symbol("x")
    m = math_element(sp.And(0 < x, x < sp.pi / 2))
    assert "<mo><</mo>" not in m and "&lt;" in m
    t = _parse(m)
    assert ("mo", "<") in t.tokens
    assert ("mo", "−") in _parse(math_element(x - 1)).tokens


def test_math_html_of_record_values():
    assert math_html(None) == "–"
    assert "<math" not in math_html("law (19) is a static state feedback") and "&lt;" in math_html("a < b")
    d = math_html({"paper": S.E + 1, "network": S.E})
    assert d.count("<li>") == 2 and d.count("<math") == 2 and "paper:" in d
    assert math_html((0.0, 1.0)).count("<mn>") == 2           # python floats as numbers
    assert "mtable" in math_html(sp.Matrix([[1, S.E], [0, 1]]))


# ------------------------------------------------------------------ equation blocks
def _record(item, printed, verdict="consistent", correction=None):
    return CheckRecord(item.split(" ")[0], item, printed, printed, verdict, correction)


def test_model_block_shows_checked_expressions_as_mathml_and_plain_text_in_markdown():
    lag = (-(S.B_L - S.B_L0) + S.u_r) / S.T_r
    recs = [_record("(1) ddelta/dt", S.omega - S.omega_s), _record("(1) domega/dt", S.P_m / S.M),
            _record("(1) dE/dt", S.u_f / S.T0, "ambiguous"),
            _record("(1) dB_L/dt", (S.B_L - S.B_L0 + S.u_r) / S.T_r, "misprint", lag),
            _record("(1) P_E", S.E * S.V)]
    block = EQ.model_equations(recs)
    h = block.to_html()
    assert h.count('<div class="equation">') == 5 and h.count("<mfrac>") >= 4   # four d/dt and the lag
    assert block.to_markdown() == "```text\n" + EQ.MODEL_TEXT + "\n```\n"
    # the misprinted lag is shown corrected: −B_L + B_L0 + u_r over T_r, not the printed +B_L
    lag_html = h.split('<div class="equation">')[4]
    assert "(−B_L + B_L0 + u_r)/T_r" in lag_html or "-B_L + B_L0 + u_r" in lag_html
    assert isinstance(EQ.model_equations(recs[:4]), Preformatted)   # a missing record: the plain text


def test_laws_block_skips_inconsistent_items():
    recs = [_record("(16) u_f/T'_0", S.v1), _record("(19) u_f/T'_0", S.v1, "inconsistent")]
    block = EQ.law_equations(recs)
    assert [e.label for e in block.equations] == ["(16)"]
    assert EQ.law_equations([]) is None


# ------------------------------------------------------------------ badges
_EXPECTED = {"supported": "b-ok", "not supported": "b-bad", "not measurable": "b-nm", "not evaluated": "b-ne",
             "supported where evaluated": "b-ok b-partial", "not supported where evaluated": "b-bad b-partial",
             "not measurable where evaluated": "b-nm b-partial", "depends on T_r reading": "b-dep"}


@pytest.mark.parametrize("verdict, cls", list(_EXPECTED.items()))
def test_claim_verdict_badges(verdict, cls):
    assert BD.badge_class("claim", verdict) == f"badge {cls}"


def test_every_verdict_of_the_package_has_a_badge_and_a_legend_entry():
    from smib_analysis.checks.record import VERDICTS as ERRATA
    from smib_analysis.claims.verdicts import OUTCOMES, VERDICTS

    for v in VERDICTS:
        assert "b-other" not in BD.badge_class("claim", v.replace("<axes>", "T_r reading")), v
    for v in ERRATA:
        assert "b-other" not in BD.badge_class("errata", v)
    assert {BD.badge_class("errata", v) for v in ERRATA} == {"badge b-ok", "badge b-mis", "badge b-amb",
                                                            "badge b-bad"}
    for o in OUTCOMES:
        assert "b-other" not in BD.badge_class("cell", BD.CELL_MARKS[o])
        assert "b-other" not in BD.badge_class("outcome", o)
    legend = BD.legend_html("claim")
    for word in ("supported", "not supported", "depends on", "not measurable", "not evaluated", "… where evaluated"):
        assert f">{word}" in legend
    assert all(f">{w}<" in BD.legend_html("errata") for w in ERRATA)
    for cls in ("b-ok", "b-bad", "b-dep", "b-nm", "b-ne", "b-mis", "b-amb"):   # every class has a colour
        assert re.search(r"\." + cls + r"[,{][^}]*background:#", CSS), cls


class _Claim:
    def __init__(self, key, verdict, outcomes):
        self.key, self.verdict = key, verdict
        self.cells = {v: type("Cell", (), {"outcome": o})() for v, o in outcomes.items()}


def test_verdict_matrix_html_has_badges_and_legends_markdown_and_csv_keep_words():
    reading = type("R", (), {"short": "0.02 s"})()
    ledger = [_Claim("a", "supported", {"v": "holds"}), _Claim("b", "depends on T_r reading", {"v": "fails"}),
              _Claim("c", "not evaluated", {"v": "not evaluated"})]
    t = T.verdict_matrix(ledger, {"v": reading})
    h = t.to_html()
    spans = re.findall(r'<span class="badge ([^"]+)">([^<]+)</span>', h.split("<table", 1)[1])
    assert spans == [("b-ok", "✓"), ("b-ok", "supported"), ("b-bad", "✗"), ("b-dep", "depends on T_r reading"),
                     ("b-ne", "n/e"), ("b-ne", "not evaluated")]
    assert h.index('class="legend"') < h.index("<table")
    assert "badge" not in t.to_markdown() and "badge" not in t.to_csv()
    assert t.to_csv().splitlines()[2] == "b,,,✗,–,depends on T_r reading"   # no kind, quote or sweep here


def test_errata_table_html_shows_mathml_while_csv_keeps_text():
    rec = CheckRecord("(1)", "(1) dB_L/dt", (S.B_L + S.u_r) / S.T_r, (-S.B_L + S.u_r) / S.T_r, "misprint",
                      (-S.B_L + S.u_r) / S.T_r)
    t = T.errata_table([rec])
    h = t.to_html()
    assert h.count("<math") == 3 and '<span class="badge b-mis">misprint</span>' in h
    assert "(B_L + u_r)/T_r" in t.to_csv() and "<math" not in t.to_csv() + t.to_markdown() + t.to_json()


# ------------------------------------------------------------------ the page
def _doc():
    doc = Document("Title")
    s = doc.section("errata", "Errata")
    s.p("text with `code`")
    s.add(T.Table("errata", "A table", ("a",), [(1,)]))     # the same key as its section
    s.attach("data/trace_x.csv", "Run x, case 1")
    doc.section("claims", "Claims").attach("data/claims.json")
    return doc


def test_page_has_a_sticky_sidebar_unique_ids_and_links_attached_files():
    doc = _doc()
    h = doc.to_html()
    ids = re.findall(r' id="([^"]+)"', h)
    assert len(ids) == len(set(ids)) and "table-errata" in ids
    nav = h[h.index('<nav class="toc"'):h.index("</nav>")]
    assert nav.count('href="#') == 2 and 'href="#errata"' in nav and 'href="#claims"' in nav
    assert h.index("</nav>") < h.index('<main id="main">')
    assert '<a href="data/trace_x.csv" title="data/trace_x.csv">Run x, case 1 (CSV)</a>' in h
    assert '<a href="data/claims.json"' in h
    md = doc.to_markdown()
    assert "[`trace_x.csv`](data/trace_x.csv)" in md and "[`claims.json`](data/claims.json)" in md
    assert doc.linked_files() == {"data/errata.csv", "data/errata.json", "data/trace_x.csv", "data/claims.json"}
    assert not re.search(r"(?:href|src)=\"(?:https?:)?//", h) and "<script" not in h


def _media_block(css, query):
    start = css.index(query) + len(query)
    depth, i = 1, start
    while depth:
        depth += {"{": 1, "}": -1}.get(css[i], 0)
        i += 1
    return css[start:i - 1]


def test_css_sidebar_sticky_and_print_rules():
    assert re.search(r"nav\.toc\{position:sticky;top:0", CSS)
    pr = _media_block(CSS, "@media print{")
    assert re.search(r"nav\.toc[^{]*\{display:none\}", pr)
    assert re.search(r"figure[^{]*\{break-inside:avoid", pr)
    assert re.search(r"h2\{break-after:avoid", pr)
    narrow = _media_block(CSS, "@media (max-width:900px){")
    assert "nav.toc{position:static" in narrow


# ------------------------------------------------------------------ study figures
def _cct():
    from smib_analysis.studies.cct import CCTPoint, CCTResult

    pts = [CCTPoint("open_loop", 0.5, 1.0, rc, 0.7, False, "lost_synchronism", 3) for rc in (True, False)]
    pts += [CCTPoint("backstepping_like", 0.5, 1.0, rc, 0.0, False, "resonance", 3) for rc in (True, False)]
    pts += [CCTPoint("backstepping", 0.5, 1.0, True, 2.0, True, "stable at t_max", 3)]
    return CCTResult(pts, {"t_max_s": 2.0})


def test_cct_figure_shows_zero_bars_and_censored_values():
    fig = SP.fig_cct(_cct())
    ax = fig.axes[0]
    zero_marks = [ln for ln in ax.lines if list(ln.get_xdata()) == [0.0] and ln.get_marker() == "x"]
    assert len(zero_marks) == 2                                   # one per zero CCT, on the axis
    texts = [t.get_text() for t in ax.texts]
    assert texts.count("0 s (unstable even at t_c = 0.001 s)") == 2
    assert "≥ 2 s (stable at t_max)" in texts and "0.7 s" in texts
    assert [t.get_text() for t in ax.get_yticklabels()] == ["Open loop", "Backstepping-like (16)", "Backstepping (19)"]
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["R: with reclosing", "NR: without reclosing"]


def test_region_figure_has_a_legend_of_the_outcomes_present():
    from smib_analysis.studies.region import RegionResult

    conv = np.array([[True, False], [False, False]])
    status = np.array([["settled", "lost_synchronism"], ["resonance", "not settled"]])
    res = RegionResult(np.array([0.1, 1.0]), np.array([-1.0, 1.0]), {"open_loop": conv}, {"open_loop": status},
                       {"open_loop": np.array([0.5, 0.0, 1.0, 0.0])})
    fig = SP.fig_region(res)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == ["converged (enters the band)", "not converged: loss of synchronism",
                      "not converged: network resonance",
                      "not converged: other (no settling, failure, no equilibrium)", "closed-loop equilibrium"]
    mesh = fig.axes[0].collections[0]
    assert list(np.asarray(mesh.get_array()).ravel()) == [0, 1, 2, 4]


def test_snake_case_names_may_break_after_underscores_in_html_only():
    t = T.Table("k", "t", ("claim", "value"), [("conclusion_stable_equilibrium", 1.5), ("a b_c", 2)])
    h = t.to_html()
    assert "<td>conclusion_<wbr>stable_<wbr>equilibrium</td>" in h and "<td>a b_c</td>" in h
    assert "conclusion_stable_equilibrium" in t.to_csv() and "wbr" not in t.to_markdown() + t.to_json()
