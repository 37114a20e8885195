"""The one record type of the checks (smib_analysis.checks.record)."""

from __future__ import annotations

import dataclasses

import pytest

from smib_analysis import symbols as S
from smib_analysis.checks.record import CheckRecord, VERDICTS


def test_record_type():
    rec = CheckRecord("(4)", "(4) f1", S.x2, S.x2, "consistent", residual=0.0, controller=None)
    assert rec.holds and not dataclasses.replace(rec, verdict="misprint").holds
    d = rec.as_dict()
    assert set(d) == {"equation", "item", "printed", "derived", "verdict", "correction", "note", "residual",
                      "details", "controller"}
    assert d["printed"] == "x2" and d["residual"] == 0.0
    assert VERDICTS == ("consistent", "misprint", "ambiguous", "inconsistent")
    with pytest.raises(ValueError, match="verdict"):
        CheckRecord("(4)", "x", 0, 0, "holds")
