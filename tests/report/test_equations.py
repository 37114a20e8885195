"""The equation blocks of the report (smib_analysis.report.equations): checked expressions as MathML in HTML and
plain text in Markdown."""

from __future__ import annotations

from smib_analysis import symbols as S
from smib_analysis.checks.record import CheckRecord
from smib_analysis.report import equations as EQ
from smib_analysis.report.document import Preformatted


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
