"""The verdict badges of the HTML report (smib_analysis.report.badges): one per verdict, each with a legend entry."""

from __future__ import annotations

import re

import pytest

from smib_analysis.report import badges as BD
from smib_analysis.report.style import CSS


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
