"""The report's verdict blocks (smib_analysis.report.verdicts): the bottom line says what holds, what fails and
the first finding."""

from smib_analysis.claims import Claim, evaluate_claims
from tests.claims.fakes import VARIANTS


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
