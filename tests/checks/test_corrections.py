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
