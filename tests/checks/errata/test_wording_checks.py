"""The wording checks (smib_analysis.checks.errata.wording_checks): is the law 'adaptive'? An estimate with an
update law decides, read from the transcription."""

from __future__ import annotations

import dataclasses

import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.errata import wording_checks as W
from smib_analysis.transcription import PRINTED
from smib_analysis.transcription.appendix import C, E, TIME


def test_adaptive_wording_records():
    for fn, law in ((W.check_adaptive_19, "(19)"), (W.check_adaptive_16, "(16)")):
        r = fn()
        assert r.item == f"App. 'adaptive' {law}" and r.verdict == "misprint"
        assert r.details["estimates"] == [] and r.details["extra_states"] == []
        assert r.details["adaptive"] is False and r.details["kind"] == "wording"
        assert all("adaptive" not in c for c in r.correction) and len(r.correction) == len(r.printed)
    r19 = W.check_adaptive_19()
    assert r19.details["closed_loop_states"] == ["e1", "e2", "e3", "e4"]
    assert r19.details["rows"] == r19.details["plant_order"] == 4
    assert r19.correction == ("nonlinear controller based on backstepping scheme", "backstepping control law",
                              "closed-loop system")
    assert W.check_adaptive_16().details["closed_loop_states"] == ["x1", "x2", "x3", "x4"]


def test_adaptation_structure_detects_an_estimate_with_an_update_law():
    theta, gamma = sp.symbols("theta_hat gamma", positive=True)
    e1, e2 = E[:2]
    law = (PRINTED["(19) u_f/T'_0"].expr + theta * S.x1,)
    rows = tuple(PRINTED[f"(27) de{i}/dt"].expr for i in range(1, 5)) + (gamma * e2 * e1,)
    v3 = sum(e ** 2 for e in E) / 2 + theta ** 2 / (2 * gamma)
    out = W.adaptation_structure(law, v3, E, C + (gamma,), rows)
    assert out["adaptive"] is True and out["estimates"] == ["theta_hat"] and out["extra_states"] == ["theta_hat"]
    # an unknown symbol in the law without an update law is no adaptation
    out = W.adaptation_structure(law, sum(e ** 2 for e in E) / 2, E, C, rows[:4])
    assert out["estimates"] == ["theta_hat"] and out["adaptive"] is False


def test_adaptive_verdict_follows_the_transcription(monkeypatch):
    """With an estimate in (19) and its update row in (27) the same check says 'consistent'."""
    theta = sp.Symbol("theta_hat", real=True)
    item = PRINTED["(19) u_f/T'_0"]
    monkeypatch.setitem(PRINTED, "(19) u_f/T'_0", dataclasses.replace(item, expr=item.expr + theta * S.x1))
    row = dataclasses.replace(PRINTED["(27) de1/dt"], label="(27) dtheta/dt", expr=E[1] * E[0],
                              lhs=sp.Derivative(theta, TIME))
    monkeypatch.setitem(PRINTED, "(27) dtheta/dt", row)
    r = W.check_adaptive_19()
    assert r.verdict == "consistent" and r.details["estimates"] == ["theta_hat"]
