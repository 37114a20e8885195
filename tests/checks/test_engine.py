"""The verification engine (smib_analysis.checks.engine): the zero test, its tolerance policy, vectors, radicals."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.engine import TOLERANCE, compare, exact_test
from smib_analysis.checks.numeric import numeric_residual, sample_env

TH = S.x1 + S.delta_e


def test_tolerance_is_relative_to_the_sample_scale():
    # a relative perturbation 1e3 below the tolerance passes, 1e3 above fails, at any overall scale
    for scale in (1e-6, 1.0, 1e6):
        a = scale * (S.x3 + S.x2)
        assert compare(a, a * (1 + TOLERANCE * 1e-3), exact=False).numeric
        assert not compare(a, a * (1 + TOLERANCE * 1e3), exact=False).numeric


def test_tolerance_is_not_pointwise_near_a_common_zero():
    # at x2 = 0 both sides are round-off (0 vs 1e-16): pointwise that is a relative difference of 1,
    # against the sample-wide scale (max |x2| = 5 rad/s) it is 2e-17
    env = {S.x2: np.array([0.0, 1.0, -5.0]), S.x3: np.array([1e-16, 0.0, 0.0])}
    assert numeric_residual(S.x2, S.x2 + S.x3, env) == pytest.approx(2e-17)
    assert compare(S.x2, S.x2 + S.x3, env=env, exact=False).numeric
    # a real difference at the same points is caught
    env[S.x3] = np.array([0.0, 0.0, 1e-6])
    assert not compare(S.x2, S.x2 + S.x3, env=env, exact=False).numeric


def test_exact_test_decides_and_reports_the_difference():
    assert compare(sp.sin(2 * TH), 2 * sp.sin(TH) * sp.cos(TH)).symbolic is True
    c = compare(S.X_dSp, S.X_dp + S.X_T + S.X_L)          # aggregates replaced by their definitions
    assert c.equal and c.symbolic is True
    c = compare(S.x1 * S.M, S.x1 * S.M + S.x2 ** 2 / 7)
    assert c.symbolic is False and not c.equal and c.difference == (-S.x2 ** 2 / 7,)
    assert exact_test(sp.exp(S.x1) - sp.exp(S.x2))[0] is None      # functions left: undecided


def test_exact_opinion_overrides_a_numeric_coincidence():
    # a difference too small for the sample but not zero: the exact test says no
    c = compare(S.x3, S.x3 + S.x2 * 1e-13)
    assert c.numeric and c.symbolic is False and not c.equal and not c.agree


def test_vectors_are_compared_against_one_scale():
    assert compare([S.x3, sp.Integer(0)], [S.x3, sp.Float(1e-15)], exact=False).numeric
    assert not compare([S.x3, sp.Integer(0)], [S.x3, sp.Float(1e-3)], exact=False).numeric
    c = compare(sp.Matrix([S.x1, S.x2]), [S.x1, S.x2 + S.x3])
    assert c.symbolic is False and c.difference == (0, -S.x3)
    with pytest.raises(ValueError):
        compare([S.x1, S.x2], [S.x1])


def test_declared_radicals():
    r, q = sp.Symbol("r_test", positive=True), S.x3 ** 2 + S.x4 ** 2 + 1
    env = sample_env(50, 2, derived={r: sp.sqrt(q)})
    assert compare(r ** 3, q * r, env=env, algebraic={r: q}).equal
    assert compare(r ** 3, q * r, env=env).symbolic is False       # r alone is an independent symbol
    assert not compare(r ** 3, q * r + 1e-3, env=env, algebraic={r: q}).equal
