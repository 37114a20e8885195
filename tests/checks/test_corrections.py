"""The correction grammar (smib_analysis.checks.corrections): a symbol replacement is found, and none when hopeless."""

import sympy as sp

from smib_analysis import symbols as S
from smib_analysis.checks.corrections import search_correction
from smib_analysis.checks.numeric import sample_env


def test_search_finds_symbol_replacement_and_none_when_hopeless():
    c, c1 = sp.symbols("c c1", positive=True)
    env = sample_env(100, extra={c: (1.0, 20.0), c1: (1.0, 20.0)})
    corr = search_correction((c + 1) * S.x1 + S.x2, (c1 + 1) * S.x1 + S.x2, env=env)
    assert corr is not None and "replace c by c1" in corr.description
    assert search_correction(S.x1 + S.x2, sp.exp(S.x3), env=env) is None


def test_a_cross_reference_is_screened_by_its_value_and_the_correction_is_the_resolved_one():
    # printed: k * x1 with the reference k = x2 / 2 (a symbol standing for another printed quantity);
    # derived: x1 * x2, so the minimal correction is "multiply by 2" -- found through the reference
    k = sp.Symbol("k_ref")
    env = sample_env(100)
    corr = search_correction(k * S.x1, S.x1 * S.x2, resolve={k: S.x2 / 2}, env=env)
    assert corr is not None and corr.size == 1 and "2" in corr.description
    assert sp.expand(corr.expr.xreplace({k: S.x2 / 2}) - S.x1 * S.x2) == 0
    # a wrong reference value must not pass the screen: with k = x2 / 3 no factor of the grammar but 3 repairs it
    wrong = search_correction(k * S.x1, S.x1 * S.x2, resolve={k: S.x2 / 3}, env=env)
    assert wrong is not None and sp.expand(wrong.expr.xreplace({k: S.x2 / 3}) - S.x1 * S.x2) == 0
    assert "3" in wrong.description


def test_references_are_added_to_the_screen_only_when_they_are_new_symbols():
    from smib_analysis.checks.corrections import _with_references
    import numpy as np
    k = sp.Symbol("k_ref")
    env = sample_env(10)
    out, ok = _with_references(env, {k: S.x2 / 2}, {})
    assert ok and np.allclose(out[k], np.asarray(env[S.x2]) / 2) and k not in env
    assert _with_references(env, {S.x2: S.x3}, {}) == (env, False)       # a symbol of the environment itself
    assert _with_references(env, {S.x2 + S.x3: S.x1}, {})[1] is False     # not a symbol
    assert _with_references(env, None, {}) == (env, True)
