"""The symbolic checks of a user's V (smib_analysis.checks.user): exact when SymPy decides, sampled otherwise.

Expected outcomes come from reasoning independent of the code: the template's V3 is |z|^2/2 with z
affine in x (det dz/dx = 1/M^2) and its rate is (17) = -c1 z1^2 - z2^2 - c2 z3^2 - c3 z4^2; the open
loop (v = v_e) under V = |x - x_e|^2 has dV/dt Hessian A^T + A whose leading 2x2 block is
[[0, 1], [1, 2 A22]] (dx1/dt = x2): determinant -1, so dV/dt is not negative definite.
"""

from __future__ import annotations

import pytest
import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.user import definiteness, rate_definiteness, user_checks
from smib_analysis.controllers import load_controller

from tests.user_helpers import EXAMPLES, template_class, write_controller

OPEN_LOOP_V = '''
def feedback(self, d):
    return [d.v_e[0], d.v_e[1]]

def lyapunov_candidate(self, d):
    x1, x2, x3, x4 = d.x
    return x1 ** 2 + x2 ** 2 + (x3 - d.p.P_m) ** 2 + x4 ** 2
'''


@pytest.fixture(scope="module")
def template(tmp_path_factory):
    return template_class(tmp_path_factory.mktemp("tpl"))()


def _by_check(records):
    return {r.details["check"]: r for r in records}


def test_template_records_all_hold_and_say_how(template):
    recs = _by_check(user_checks(template))
    assert set(recs) == {"equilibrium", "positive_definite", "rate_negative", "rate_claim"}
    assert all(r.holds for r in recs.values())
    assert recs["equilibrium"].details["method"] == "exact"
    assert recs["positive_definite"].details["method"].startswith("exact")
    assert recs["rate_negative"].details["method"] == "exact at the paper's parameters"
    assert recs["rate_claim"].details["method"] == "exact" and recs["rate_claim"].residual < 1e-12
    assert all(r.controller == template.name and r.equation == "declaration" for r in recs.values())


def test_sampled_path_agrees_with_the_exact_one(template):
    exact = rate_definiteness(template)
    sampled = rate_definiteness(template, exact=False)
    assert exact.holds is True and sampled.holds is True
    assert sampled.method == "sampled" and sampled.details["max"] < 0
    assert "400 points" in sampled.note


def test_numeric_definiteness_agrees_with_the_exact_one(template):
    V = template.lyapunov()
    gains = template.gains.substitution()
    assert definiteness(V, gains).holds is True
    num = definiteness(V, gains, exact=False)
    assert num.holds is True and num.method == "numeric at the paper's parameters"
    assert definiteness(V, gains, sign=-1).holds is False


def test_open_loop_rate_is_not_negative_definite(tmp_path):
    ctrl = load_controller(write_controller(tmp_path, OPEN_LOOP_V))()
    recs = _by_check(user_checks(ctrl))
    assert recs["positive_definite"].holds is True
    assert recs["rate_negative"].holds is False
    assert recs["rate_negative"].details["method"] == "sampled"  # exact test not decided negative: sampled
    assert "rate_claim" not in recs


def test_rate_check_can_fail_on_a_wrong_claim(tmp_path):
    body = OPEN_LOOP_V + '''
def rate_claim(self, d):
    return -d.x[0] ** 2
'''
    ctrl = load_controller(write_controller(tmp_path, body))()
    rec = _by_check(user_checks(ctrl))["rate_claim"]
    assert rec.holds is False and rec.residual > 1e-3


def test_no_candidate_gives_only_the_equilibrium_record():
    ctrl = load_controller(f"{EXAMPLES}/pss_avr.py:PssAvr")()
    recs = user_checks(ctrl)
    assert [r.details["check"] for r in recs] == ["equilibrium"] and recs[0].holds


def test_definiteness_rule_on_plain_quadratics():
    """Sylvester's criterion on hand-made forms: pd, indefinite, and semidefinite (Hessian singular)."""
    x1, x2, x3, x4 = S.X
    dx3 = x3 - S.P_m
    pd = 2 * x1 ** 2 + x1 * x2 + x2 ** 2 + dx3 ** 2 + x4 ** 2
    assert definiteness(pd, {}).holds is True
    assert definiteness(pd, {}).method == "exact for every parameter value"
    assert definiteness(x1 ** 2 + 3 * x1 * x2 + x2 ** 2 + dx3 ** 2 + x4 ** 2, {}).holds is False
    assert definiteness(x1 ** 2 + x2 ** 2 + dx3 ** 2 + x4 ** 4, {}).holds is False  # Hessian singular
    assert definiteness(S.M * x1 ** 2 + x2 ** 2 / S.M + dx3 ** 2 + sp.Rational(1, 2) * x4 ** 2, {}).holds is True
