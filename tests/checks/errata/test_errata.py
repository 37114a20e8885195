"""Errata verdicts (smib_analysis.checks.errata): each verdict kind, the known misprints of the model and their
corrections, the engine itself."""

import pytest
import sympy as sp

from smib_analysis import model, symbols as S
from smib_analysis.checks.engine import TOLERANCE, compare, symbolic_zero
from smib_analysis.checks.errata import run_errata
from smib_analysis.transcription import PRINTED, REFS


@pytest.fixture(scope="module")
def records():
    return {r.item: r for r in run_errata()}


def _th():
    return S.x1 + S.delta_e


def test_consistent_items(records):
    for item in ("(4) f1", "(4) f2", "(4) g31", "(4) g42", "(5) B_L", "(5) N~", "(2) P_svc", "Sec. 2 V_t"):
        assert records[item].verdict == "consistent", item
        assert records[item].residual < TOLERANCE


def test_f3_factor_two_misprint_and_correction(records):
    r = records["(4) f3"]
    assert r.verdict == "misprint"
    assert "by 1/2" in r.details["correction_edit"]
    # the corrected expression, by hand: b V sin(2 theta)/(2 X'dS)
    hand = (-S.a + S.x2 * sp.cot(_th())) * S.x3 + S.b * S.V * sp.sin(2 * _th()) / (2 * S.X_dSp)
    assert sp.simplify(r.correction - hand) == 0


def test_f4_missing_one_over_tr(records):
    r = records["(4) f4"]
    assert r.verdict == "misprint"
    Mt, Nt, f3 = REFS["Mt"], REFS["Nt"], REFS["f3"]
    assert sp.simplify(r.correction - (Mt * f3 + Nt * (S.B_L - S.B_L0) / S.T_r)) == 0


def test_lag_sign_decided_for_the_stable_pole(records):
    r = records["(1) dB_L/dt"]
    assert r.verdict == "misprint"
    assert r.details["chosen_lag"] == "corrected"
    assert sp.simplify(r.details["pole_printed"] - 1 / S.T_r) == 0
    assert sp.simplify(r.correction - (-(S.B_L - S.B_L0) + S.u_r) / S.T_r) == 0
    assert r.details["f4_fits"]["corrected"][0] < r.details["f4_fits"]["printed"][0]


def test_region_excludes_equilibrium(records):
    r = records["Sec. 2 D"]
    assert r.verdict == "misprint"
    assert r.details["contains_x_e"] is False
    corrected = r.correction
    assert bool(corrected.subs({S.x1: 0, S.delta_e: 0.4964}))
    assert not bool(PRINTED["Sec. 2 D"].expr.subs(S.x1, 0))


def test_p_e_ambiguous_between_conventions(records):
    r = records["(1) P_E"]
    assert r.verdict == "ambiguous"
    assert r.details["residual_printed"] < 1e-9
    assert r.details["residual_tcr_magnitudes"] > 1e-3
    assert "tcr_magnitudes" in r.correction


def test_e_equation_is_approximation(records):
    r = records["(1) dE/dt"]
    assert r.verdict == "ambiguous"
    assert r.details["exact_at_B_sh_0"] is True
    d = r.details["dEdt_difference_pu_per_s"]
    assert abs(d["+0.1"]) > 1e-3 and abs(d["-0.1"]) > 1e-3


def test_vt_and_delta_e_consistent_with_stated_values(records):
    assert records["Sec. 4 V_t"].verdict == "consistent"
    assert abs(records["Sec. 4 V_t"].details["difference"]) < 5e-5
    assert records["Sec. 4 delta_e"].verdict == "consistent"
    assert records["Sec. 4 T_r"].verdict == "ambiguous"
    assert records["Sec. 4 T_r"].details["closed_loop_relative_difference"] < 1e-9


def test_wrong_derived_expression_is_not_consistent():
    f, _g = model.derived_fg()
    wrong = f[2] + S.x2 * S.x3 * 1e-3          # a small extra term
    c = compare(PRINTED["(4) f3"].expr, wrong)
    assert not c.equal
    c = compare(f[2], wrong)
    assert not c.equal and c.symbolic is False
    # and a genuinely equal but differently written expression is
    assert compare(sp.sin(2 * _th()), 2 * sp.sin(_th()) * sp.cos(_th())).equal


def test_symbolic_zero_uses_pythagoras():
    th = _th()
    assert symbolic_zero(sp.sin(th) ** 2 + sp.cos(th) ** 2 - 1) is True
    assert symbolic_zero(sp.sin(th) ** 2 - sp.cos(th) ** 2) is False


def test_every_record_has_a_known_verdict(records):
    assert {r.verdict for r in records.values()} <= {"consistent", "misprint", "ambiguous", "inconsistent"}
    assert all(r.as_dict()["printed"] is not None for r in records.values())


def test_tolerance_separates_round_off_from_misprints(records):
    """Every zero-test residual of a consistent item is far below the tolerance, every misprint far above.

    (Section 4 items compare a computed number with a printed 4-digit one: judged against the print's
    rounding, not the tolerance.)
    """
    zero_tests = [r for r in records.values() if r.residual is not None and r.equation != "Sec. 4"]
    ok = [r.residual for r in zero_tests if r.verdict == "consistent"]
    bad = [r.residual for r in zero_tests if r.verdict in ("misprint", "inconsistent")]
    assert ok and bad
    assert max(ok) < 1e-3 * TOLERANCE
    assert min(bad) > 1e6 * TOLERANCE
