"""The report's tables (smib_analysis.report.tables): badges and legends in HTML, words in Markdown and CSV."""

from __future__ import annotations

import re

from smib_analysis import symbols as S
from smib_analysis.checks.record import CheckRecord
from smib_analysis.report import tables as T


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


def test_snake_case_names_may_break_after_underscores_in_html_only():
    t = T.Table("k", "t", ("claim", "value"), [("conclusion_stable_equilibrium", 1.5), ("a b_c", 2)])
    h = t.to_html()
    assert "<td>conclusion_<wbr>stable_<wbr>equilibrium</td>" in h and "<td>a b_c</td>" in h
    assert "conclusion_stable_equilibrium" in t.to_csv() and "wbr" not in t.to_markdown() + t.to_json()
