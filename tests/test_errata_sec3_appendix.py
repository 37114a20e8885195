"""Errata verdicts of Section 3 and the Appendix (computed by the engine, checked against hand analysis)."""

from __future__ import annotations

import dataclasses

import pytest
import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.engine import TOLERANCE
from smib_analysis.checks.errata import appendix_checks as A
from smib_analysis.checks.errata import section3_checks as S3
from smib_analysis.checks.errata import wording_checks as W
from smib_analysis.transcription import PRINTED, REFS
from smib_analysis.transcription.appendix import C, E, TIME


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


def test_appendix_24_and_claim_need_one_over_m():
    r = _by_item(A.check_steps_1_2() + A.check_eq26_and_claim())
    for label in ("(24) dV2/dt", "App. dV3/dt claim"):
        assert r[label].verdict == "misprint"
        assert "by 1/M" in r[label].details["correction_edit"]
    assert r["(26) dV3/dt"].verdict == "misprint"
    assert r["(26) dV3/dt"].details["residual_typos_only"] > 1e-3   # the two typos alone do not repair it
    assert r["(23) dV2/dt"].verdict == "consistent"


def _hand_rate_and_26():
    """dV3/dt along (6) and (26) with its three corrections, both typed from the paper for this test."""
    e1, e2, e3, e4 = E
    c1, c2, c3, c4 = C
    f3, f4, g31, g41, g42, xd2 = (REFS[k] for k in ("f3", "f4", "g31", "g41", "g42", "xdot2"))
    v1, v2 = S.u_f / S.T0, S.u_r / S.T_r
    # (26) as printed with f_42 -> g_42, T_0^0 -> T'_0 and -c2 e2^2 -> -(c2/M) e2^2 (the edit of (24))
    fixed = (-c1 * e1 ** 2 - c2 / S.M * e2 ** 2
             + e3 * (-e2 / S.M + f3 + g31 * v1 - (S.M + c1 * c2 / 2) * S.x2 - (c2 / 2 - S.D) * xd2)
             + e4 * (-e2 / S.M + f4 + g41 * v1 + g42 * v2 - (c2 / 2 + c1 * S.M) * xd2 - c1 * c2 * S.x2 / 2))
    # the error coordinates of the Appendix (x3 = P_e) and dx/dt of (6)
    ex = {e1: S.x1, e2: S.x2 + c1 * S.x1}
    ex[e3] = S.x3 - (S.M * ex[e1] + c2 * ex[e2] / 2 + S.P_m - S.D * S.x2)
    ex[e4] = S.x4 - (c1 * S.M * S.x2 + c2 * ex[e2] / 2)
    xdot = [S.x2, (S.P_m - S.D * S.x2 - S.x3 - S.x4) / S.M, f3 + g31 * v1, f4 + g41 * v1 + g42 * v2]
    v3 = sum(ex[e] ** 2 for e in E) / 2
    rate = sum(sp.diff(v3, xi) * xdot[i] for i, xi in enumerate(S.X))
    return rate, fixed, ex, {xd2: xdot[1]}


def test_eq26_correction_is_the_full_dv3dt_exactly():
    rec = {r.item: r for r in A.check_eq26_and_claim()}["(26) dV3/dt"]
    rate, fixed, ex, x2dot = _hand_rate_and_26()
    assert rec.verdict == "misprint"
    # the recorded correction is the hand-corrected (26) ...
    assert sp.expand(rec.correction - fixed) == 0
    # ... and its residual against the true dV3/dt is exactly zero (pure SymPy, no engine)
    assert sp.expand(rec.correction.xreplace(ex).xreplace(x2dot) - rate) == 0
    assert sp.expand(rec.derived - rate.xreplace(x2dot)) == 0
    assert rec.details["corrected_exact_zero"] is True and rec.details["corrected_residual"] < TOLERANCE
    # consistent with (24): the same -(c2/M) e2^2
    r24 = A.record_24()
    assert r24.verdict == "misprint"
    assert sp.simplify(rec.correction.coeff(E[1] ** 2) - r24.correction.coeff(E[1] ** 2)) == 0
    assert sp.simplify(rec.correction.coeff(E[1] ** 2) + C[1] / S.M) == 0
    # the two typos alone leave (24)'s error: not the true rate
    typos = PRINTED["(26) dV3/dt"].expr.xreplace(A.TYPOS_26)
    assert sp.expand(typos.xreplace(ex).xreplace(x2dot) - rate) != 0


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


def test_appendix_27_rows():
    r = _by_item(A.check_eq27())
    assert r["(27) de1/dt"].verdict == "consistent"
    assert all(r[f"(27) de{i}/dt"].verdict != "consistent" for i in (2, 3, 4))


def test_appendix_x3_definition_is_a_misprint():
    r = _by_item(A.check_state_definition())
    assert r["App. x3 definition"].verdict == "misprint"
    assert r["App. x4 definition"].verdict == "consistent"


@pytest.mark.parametrize("label", ["App. x3*", "App. x4*"])
def test_virtual_controls_ambiguous_between_two_readings(label):
    r = _by_item(A.check_virtual_controls())[label]
    assert r.verdict == "ambiguous"
    assert r.details["x24_holds_printed"] is False and r.details["x24_holds_scaled"] is True
