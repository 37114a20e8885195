"""Remark 1's proof on the two-area system (smib_analysis.systems.two_area_proof): the rate decomposition and the
composite rate, by central differences."""

import numpy as np
import pytest
import sympy as sp

from smib_analysis.controllers.backstepping_like import BacksteppingLike
from smib_analysis.systems import two_area_control as TC

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def law(system):
    return TC.DecentralisedLaw16(system)


def test_rate_decomposition_is_exact_and_is_17_without_coupling():
    from smib_analysis.systems.two_area_proof import rate_decomposition
    d = rate_decomposition()
    assert d["residual"] == 0
    D1, D3, D4, U = sp.symbols("D1 D3 D4 U", real=True)
    from smib_analysis.controllers.base import generic_model
    ctl = BacksteppingLike()
    f, g = generic_model()
    v2 = ctl.law_from(f, g)[1]
    rest = sum(e for k, e in d["terms"].items() if k != "(17)").subs({D1: 0, D3: 0, D4: 0}).subs(U, v2)
    assert sp.simplify(rest) == 0
    # and each named coupling term is really there: a nonzero D1 alone changes the rate
    assert sp.simplify(d["terms"]["reference motion"].subs(D1, 1)) != 0


def test_composite_rate_equals_the_derivative_of_v_along_the_flow(law, system):
    from smib_analysis.systems.two_area_proof import LyapunovStudy
    st = LyapunovStudy(law)
    x0 = np.asarray(system.equilibrium["x"], float)
    assert np.allclose(st.z(x0), 0, atol=1e-9)
    rng = np.random.default_rng(5)
    x = x0 + np.concatenate([rng.normal(0, 0.05, 4), rng.normal(0, 0.2, 4), rng.normal(0, 0.02, 4), [0.02]])
    _, rate, _ = st.rate(x)
    f = law.rhs(x)
    h = 1e-6
    V = lambda y: 0.5 * st.z(y) @ st.z(y)  # noqa: E731
    assert np.isclose(rate, (V(x + h * f) - V(x - h * f)) / (2 * h), rtol=1e-5)
