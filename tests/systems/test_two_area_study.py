"""Remark 1's verdict on the two-area system (smib_analysis.systems.two_area_study), on hand-made mode rows."""

import pytest

pytestmark = pytest.mark.slow


def _fake(stable):
    from smib_analysis.systems.two_area_study import ModeRow
    r = ModeRow(complex(-1.0 if stable else 1.0, 2.0), 0.1, 0.3, (0.5, 0.5), 0.9, (1, 3))
    return {"inter_area": r, "stable": stable, "rightmost": r, "modes": (r,)}


def test_verdict_follows_stability_of_every_reading():
    from smib_analysis.systems.two_area_study import remark1_verdict
    assert remark1_verdict({"decentralised-16": _fake(True), "decentralised-16-ref1": _fake(True)})["holds"]
    v = remark1_verdict({"decentralised-16": _fake(False), "decentralised-16-ref1": _fake(True)})
    assert not v["holds"] and v["status"] == "partly supported" and "unstable" in v["reasons"][0]
    v = remark1_verdict({"decentralised-16": _fake(False), "decentralised-16-ref1": _fake(False)})
    assert v["status"] == "not supported"
    from smib_analysis.checks.record import INCONSISTENT, CheckRecord
    failed = [CheckRecord("(17)", "dV/dt < 0", "a", "b", INCONSISTENT, note="coupling")]
    v = remark1_verdict({"decentralised-16": _fake(True), "decentralised-16-ref1": _fake(True)}, failed)
    assert v["status"] == "partly supported" and any("coupling" in r for r in v["reasons"])
