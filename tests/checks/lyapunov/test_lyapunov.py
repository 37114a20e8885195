"""Lyapunov claims of (16), (19) and the I&I reconstruction (smib_analysis.checks.lyapunov)."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from smib_analysis import model
from smib_analysis import symbols as S
from smib_analysis.codegen import compile_expressions
from smib_analysis.controllers import backstepping as bs
from smib_analysis.controllers import get_controller
from smib_analysis.controllers import immersion_invariance as ii
from smib_analysis.checks.engine import exact_difference
from smib_analysis.checks.lyapunov import lyapunov_checks, lyapunov_evidence, printed_fg
from smib_analysis.checks.record import CheckRecord
from smib_analysis.controllers.base import GENERIC_SYMBOLS, closed_loop_rate, generic_model
from smib_analysis.parameters import PlantParameters

P = PlantParameters()
X_TEST = (0.2, 0.3, 1.1, 0.05)   # a point of D (rad, rad/s, pu, pu)


def _at(expr, name, x=X_TEST):
    """Numeric value of ``expr`` at ``x``, nominal parameters, the default gains of ``name``."""
    c = get_controller(name)
    fn = compile_expressions(expr, [S.X, S.PARAM_ORDER, c.gain_symbols], "math")
    return fn(x, S.parameter_vector(P), c.gains.values())[0]


def test_rate_of_16_is_17_on_the_corrected_model_exactly():
    c = get_controller("backstepping_like")
    f, g = model.derived_fg()
    r = closed_loop_rate(c.lyapunov(), f, g, c.law_from(f, g)) - c.lyapunov_rate_claim()
    assert exact_difference(r) == 0
    assert abs(_at(r, "backstepping_like")) < 1e-9


def test_rate_of_16_is_not_17_with_the_printed_model_inside_the_law():
    c = get_controller("backstepping_like")
    f, g = model.derived_fg()
    fp, gp = printed_fg()
    r = closed_loop_rate(c.lyapunov(), f, g, c.law_from(fp, gp)) - c.lyapunov_rate_claim()
    claim = _at(c.lyapunov_rate_claim(), "backstepping_like")
    assert abs(_at(r, "backstepping_like")) > 1e-3 * abs(claim)
    # the printed f3 is the derived one plus b V sin(x1+de) cos(x1+de)/X'dS (factor 2 on the last term)
    th = S.x1 + S.delta_e
    extra = S.expand_definitions(S.b * S.V * sp.sin(th) * sp.cos(th) / S.X_dSp)
    assert exact_difference(fp[2] - f[2] - extra) == 0


def test_printed_lag_breaks_17():
    c = get_controller("backstepping_like")
    f, g = model.derived_fg()
    fl, gl = model.derived_fg(lag="printed")
    r = closed_loop_rate(c.lyapunov(), fl, gl, c.law_from(f, g)) - c.lyapunov_rate_claim()
    assert abs(_at(r, "backstepping_like")) > 1e-3


def test_ii_invariance_residuals_are_zero():
    fg, gg = generic_model()
    k1, k2, l1, l2 = get_controller("immersion_invariance").gain_symbols
    parts = ii.law_parts(fg, gg)
    z1, z2 = ii.off_manifold(root=True)
    F3, F4, G31, G41, G42 = GENERIC_SYMBOLS
    x3dot = F3 + G31 * parts["v1"]
    x4dot = F4 + G41 * parts["v1"] + G42 * parts["v2"]
    pi = S.x3 + S.x4 - z1
    z1dot = x3dot + x4dot - (sp.diff(pi, S.x1) * fg[0] + sp.diff(pi, S.x2) * fg[1])
    assert exact_difference(z1dot + l1 * z1) == 0
    dv = parts["dvt"]
    z2dot = dv[0] * fg[0] + dv[1] * x3dot + dv[2] * parts["sdot"] - dv[2] * x3dot
    assert exact_difference(z2dot + l2 * z2) == 0
    assert exact_difference(fg[1] + k1 * S.x1 + k2 * S.x2 + z1 / S.M) == 0


def test_ii_full_law_on_derived_model_gives_dz_equal_minus_lambda_z_numerically():
    c = get_controller("immersion_invariance")
    f, g = model.derived_fg()
    u = c.law_from(f, g)
    z1, z2 = ii.off_manifold()
    l1, l2 = c.gain_symbols[2:]
    for z, lam in ((z1, l1), (z2, l2)):
        r = closed_loop_rate(z, f, g, u) + lam * z
        assert abs(_at(r, "immersion_invariance")) < 1e-9 * max(1.0, abs(_at(lam * z, "immersion_invariance")))


def test_backstepping_actual_rate_is_c2_over_m():
    # hand-derived: -c1 e1^2 - (c2/M) e2^2 - c3 e3^2 - c4 e4^2, on the concrete derived model
    c = get_controller("backstepping")
    c1, c2, c3, c4 = c.gain_symbols
    e1 = S.x1
    e2 = S.x2 + c1 * S.x1
    e3 = S.x3 - (S.M * e1 + c2 * e2 / 2 + S.P_m - S.D * S.x2)
    e4 = S.x4 - (c1 * S.M * S.x2 + c2 * e2 / 2)
    expected = -c1 * e1 ** 2 - c2 / S.M * e2 ** 2 - c3 * e3 ** 2 - c4 * e4 ** 2
    actual = c.lyapunov_rate()
    for x in (X_TEST, (-0.1, -0.5, 0.8, -0.1)):
        a, b = _at(actual, "backstepping", x), _at(expected, "backstepping", x)
        assert abs(a - b) < 1e-9 * abs(b)
        assert abs(a - _at(c.lyapunov_rate_claim(), "backstepping", x)) > 1e-3 * abs(b)


def test_printed_27_is_not_the_actual_error_dynamics():
    c = get_controller("backstepping")
    f, g = model.derived_fg()
    u = c.law(lag="corrected")
    e = bs.errors("printed")
    edot = [closed_loop_rate(ei, f, g, u) for ei in e]
    c1, c2, c3, c4 = c.gain_symbols
    printed = [e[1] - c1 * e[0], -c2 * e[1] - e[2] - e[3], -c3 * e[2], -c4 * e[3]]   # (27) typed from the paper
    diffs = [abs(_at(a - b, "backstepping")) for a, b in zip(edot, printed)]
    assert diffs[0] < 1e-9            # row 1 of (27) is right
    assert min(diffs[1:]) > 1e-3      # rows 2-4 are not
    # the hand-derived rows hold
    for a, b in zip(edot, bs.actual_error_dynamics("printed")):
        assert abs(_at(a - b, "backstepping")) < 1e-8 * max(1.0, abs(_at(b, "backstepping")))


def test_consistent_repair_makes_the_printed_rate_true():
    fg, gg = generic_model()
    c = get_controller("backstepping_consistent")
    r = closed_loop_rate(c.lyapunov(), fg, gg, c.law_from(fg, gg)) - c.lyapunov_rate_claim()
    assert exact_difference(r) == 0


def test_exact_zero_detects_nonzero():
    assert exact_difference(sp.sin(S.x1 + S.delta_e) ** 2 - sp.sin(S.x1 + S.delta_e)) != 0


@pytest.mark.slow
def test_lyapunov_checks_records():
    recs = lyapunov_checks()
    assert all(isinstance(r, CheckRecord) and r.controller for r in recs)
    assert all(r.verdict in ("consistent", "inconsistent") for r in recs)
    by = {(r.controller, r.item): r.holds for r in recs}
    assert by[("backstepping_like", "(17) holds on the derived, corrected model")] is True
    assert by[("backstepping", "claimed dV3/dt = -sum_i c_i e_i^2 (after (26))")] is False
    assert by[("backstepping_consistent", "claimed dV3/dt = -sum_i c_i e_i^2 (after (26))")] is True
    assert by[("backstepping", "(27) as printed is the closed-loop error dynamics")] is False
    ii_recs = [r for r in recs if r.controller == "immersion_invariance"]
    assert ii_recs and all(r.holds for r in ii_recs)
    d_recs = [r for r in recs if "printed region D" in r.item]
    assert d_recs and not d_recs[0].holds
    # a failing identity states its exact difference: claimed - actual = -(c2 - c2/M) e2^2 for (19)
    rate = next(r for r in recs if r.controller == "backstepping" and r.item.startswith("claimed dV3/dt"))
    assert rate.details["difference"] == "c2*(M - 1)*(c1*x1 + x2)**2/M"
    # the evidence the claims ledger reads
    ev = lyapunov_evidence(recs)
    assert ev["backstepping_like"] == {"rate_claim_holds": True, "positive_definite": True}
    assert ev["backstepping"]["rate_claim_holds"] is False
    assert ev["backstepping_consistent"]["rate_claim_holds"] is True
    assert ev["immersion_invariance"] == {"positive_definite": True}


def test_lyapunov_evidence_reads_the_evidence_key_only():
    def rec(ctrl, holds, key=None):
        return CheckRecord("(17)", f"claim {ctrl} {key}", None, None, "consistent" if holds else "inconsistent",
                           details={} if key is None else {"evidence": key}, controller=ctrl)
    recs = [rec("a", True, "rate_claim_holds"), rec("a", False, "positive_definite"),
            rec("a", True, "positive_definite"), rec("b", False), rec(None, True, "rate_claim_holds")]
    assert lyapunov_evidence(recs) == {"a": {"rate_claim_holds": True, "positive_definite": False}}
