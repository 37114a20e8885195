"""Remark 1 on the two-area system: the decentralised law (16) (smib_analysis.systems.two_area_control).

Expectations are independent of the code under test: the SMIB's own law (16) (a machine against an
infinite bus), central differences."""

import numpy as np
import pytest
import sympy as sp

from smib_analysis import model as smib_model
from smib_analysis import symbols as S
from smib_analysis.codegen import compile_expressions
from smib_analysis.controllers.backstepping_like import BacksteppingLike, BacksteppingLikeGains
from smib_analysis.errors import SmibInputError
from smib_analysis.systems import two_area_control as TC
from smib_analysis.systems import two_area_model as TM

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def law(system):
    return TC.DecentralisedLaw16(system)


SMIB_VALUES = {S.X_dp: 0.3, S.X_T: 0.1, S.X_L: 0.5, S.V: 1.05, S.M: 0.04, S.D: 0.01, S.T0: 6.0, S.X_d: 1.8,
               S.B_C: 0.3, S.B_L0: 0.3, S.T_r: 0.02, S.P_m: 0.9, S.delta_e: 0.8, S.omega_s: 376.99}


@pytest.mark.parametrize("signals,speed", [(m, "absolute") for m in TC.SIGNALS] + [(TC.NETWORK, "reference")])
def test_law_reduces_to_the_smib_law_16_against_an_infinite_bus(signals, speed):
    """Machine 1 against 'machine 2' = an infinite bus V/0 at omega_s (reference machine 2), SVC between
    X'_d + X_T and X_L: the decentralised law is the SMIB's law (16) (on the model with the network's I_d)."""
    v = SMIB_VALUES
    y, ls = TM.symbols_for(2), TC.law_symbols(2)
    law = TC.decentralised_law(2, 0, "machine", 1, speed=speed, signals=signals)
    x1, xl = v[S.X_dp] + v[S.X_T], v[S.X_L]
    B = {(0, 0): -1 / x1, (0, 2): 1 / x1, (2, 0): 1 / x1, (1, 1): -1 / xl, (1, 2): 1 / xl, (2, 1): 1 / xl,
         (2, 2): -1 / x1 - 1 / xl}
    params = {y.M[0]: v[S.M], y.D[0]: v[S.D], y.T0[0]: v[S.T0], y.X_d[0]: v[S.X_d], y.X_dp[0]: v[S.X_dp],
              y.M[1]: 1.0, y.D[1]: 0.0, y.T0[1]: 1.0, y.X_d[1]: 1.0, y.X_dp[1]: 0.5,
              S.omega_s: v[S.omega_s], S.B_C: v[S.B_C], S.B_L0: v[S.B_L0], S.T_r: v[S.T_r],
              y.P_m[0]: v[S.P_m], y.P_m[1]: 0.0, ls.theta_e[0]: v[S.delta_e], ls.theta_e[1]: 0.0,
              ls.E_e[0]: 1.1, ls.E_e[1]: v[S.V]}
    params.update({y.G[a][b]: 0.0 for a in range(3) for b in range(3)})
    params.update({y.B[a][b]: B.get((a, b), 0.0) for a in range(3) for b in range(3)})
    c = BacksteppingLikeGains(c1=7.0, c2=3.0, c3=5.0)
    params.update(dict(zip(ls.gains[:3], c.values())))
    params.update(dict(zip(ls.gains[3:], (1.0, 1.0, 1.0))))
    params.update({c: params[q] for q, c in zip(y.params, TC.controller_parameters(2)) if q in params})
    f, g = smib_model.derived_fg(e_dynamics="network")
    smib = BacksteppingLike(c).law_from(f, g)
    smib_u = sp.Matrix([S.T0 * smib[0], S.T_r * smib[1]]).xreplace(
        dict(zip(S.X, smib_model.state_map()))).xreplace(c.substitution())
    one = compile_expressions(smib_u.xreplace(v), [(S.delta, S.omega, S.E, S.B_L)], "math")
    two = compile_expressions(sp.ImmutableMatrix([law[0], law[2]]).xreplace(params), [y.states], "math")
    rng = np.random.default_rng(3)
    for _ in range(5):
        d, w, e, b = 0.8 + rng.normal(0, 0.2), v[S.omega_s] + rng.normal(0, 1), 1.1 + rng.normal(0, 0.1), \
            0.3 + rng.normal(0, 0.05)
        state = [d, 0.0, w, v[S.omega_s], e, v[S.V], b]
        got = two(state)
        want = one((d, w, e, b))
        assert np.allclose(got, want, rtol=1e-9, atol=1e-9), (got, want)


def test_closed_loop_equilibrium_is_the_open_loop_x_e(law, system):
    # at x_e: dx/dt = 0 and the law's inputs are the open loop's u_fe and u_r = 0
    assert law.equilibrium_residual() < 1e-9
    assert np.allclose(law.inputs(system.equilibrium["x"]), system.equilibrium["u"], rtol=0, atol=1e-9)


def test_closed_loop_jacobian_equals_central_differences(law, system):
    x0 = np.array(system.equilibrium["x"], float)
    rng = np.random.default_rng(0)
    x = x0 + np.concatenate([rng.normal(0, 0.02, 4), rng.normal(0, 0.1, 4), rng.normal(0, 0.01, 4), [0.01]])
    J = law.jacobian(x)
    h = 1e-6
    num = np.column_stack([(law.rhs(x + h * e) - law.rhs(x - h * e)) / (2 * h) for e in np.eye(len(x))])
    assert np.allclose(J, num, rtol=1e-5, atol=1e-4 * np.abs(num).max())


def test_bad_gains_and_machines_are_one_clear_error(system):
    with pytest.raises(SmibInputError, match="gains"):
        TC.DecentralisedLaw16(system, gains=(BacksteppingLikeGains(),) * 3)
    with pytest.raises(SmibInputError, match="svc_machine"):
        TC.DecentralisedLaw16(system, svc_machine=5)
    with pytest.raises(SmibInputError, match="reference"):
        TC.DecentralisedLaw16(system, reference="slack")
