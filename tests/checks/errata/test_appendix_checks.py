"""Errata verdicts of the Appendix (smib_analysis.checks.errata.appendix_checks), computed by the engine and
checked against hand analysis."""

from __future__ import annotations

import pytest
import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.engine import TOLERANCE
from smib_analysis.checks.errata import appendix_checks as A
from smib_analysis.transcription import PRINTED, REFS
from smib_analysis.transcription.appendix import C, E


def _by_item(records):
    return {r.item: r for r in records}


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


def test_appendix_24_and_claim_need_one_over_m():
    r = _by_item(A.check_steps_1_2() + A.check_eq26_and_claim())
    for label in ("(24) dV2/dt", "App. dV3/dt claim"):
        assert r[label].verdict == "misprint"
        assert "by 1/M" in r[label].details["correction_edit"]
    assert r["(26) dV3/dt"].verdict == "misprint"
    assert r["(26) dV3/dt"].details["residual_typos_only"] > 1e-3   # the two typos alone do not repair it
    assert r["(23) dV2/dt"].verdict == "consistent"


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
