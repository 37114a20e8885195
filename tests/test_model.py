"""The derived model (smib_analysis.model) against independent second methods."""

import cmath
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from smib_analysis import PlantParameters
from smib_analysis import model
from smib_analysis import symbols as S
from smib_analysis.codegen import compile_expressions

P = PlantParameters()
PV = S.parameter_vector(P)


def _uf(t):
    return P.equilibrium().u_f + 0.3 * math.sin(2.0 * t)


def _ur(t):
    return 0.05 * math.cos(3.0 * t)


def test_fg_matches_finite_differences_of_integrated_physical_model():
    rhs = compile_expressions(model.physical_rhs(), [S.PHYS, (S.u_f, S.u_r), S.PARAM_ORDER])
    xmap = compile_expressions(model.state_map(), [S.PHYS, S.PARAM_ORDER])
    f, g = model.derived_fg()
    fg = compile_expressions(list(f) + list(g), [S.X, S.PARAM_ORDER])
    eq = P.equilibrium()
    y0 = [eq.delta + 0.15, eq.omega + 0.4, eq.E * 1.05, eq.B_L + 0.03]
    ts = np.linspace(0.0, 1.0, 11)[1:-1]
    sol = solve_ivp(lambda t, y: rhs(y, (_uf(t), _ur(t)), PV), (0, 1.1), y0, rtol=1e-12, atol=1e-12,
                    dense_output=True, method="DOP853")
    h = 1e-4
    for t in ts:
        x = np.array(xmap(sol.sol(t), PV))
        xdot_fd = (np.array(xmap(sol.sol(t + h), PV)) - np.array(xmap(sol.sol(t - h), PV))) / (2 * h)
        vals = fg(x, PV)
        fv, gv = np.array(vals[:4]), np.array(vals[4:]).reshape(4, 2)
        v = np.array([_uf(t) / P.T_d0, _ur(t) / P.T_r])
        pred = fv + gv @ v
        assert np.allclose(pred[2:], xdot_fd[2:], rtol=1e-6, atol=1e-6), (t, pred, xdot_fd)
        assert np.allclose(pred[:2], xdot_fd[:2], rtol=1e-6, atol=1e-6)


def test_equilibrium_is_equilibrium_of_both_forms():
    eq = P.equilibrium()
    rhs = compile_expressions(model.physical_rhs(), [S.PHYS, (S.u_f, S.u_r), S.PARAM_ORDER])
    assert max(abs(v) for v in rhs(eq.physical, (eq.u_f, eq.u_r), PV)) < 1e-12
    f, g = model.derived_fg()
    fg = compile_expressions(list(f) + list(g), [S.X, S.PARAM_ORDER])
    vals = fg(eq.x, PV)
    fv, gv = np.array(vals[:4]), np.array(vals[4:]).reshape(4, 2)
    r = fv + gv @ np.array([eq.u_f / P.T_d0, eq.u_r / P.T_r])
    assert np.max(np.abs(r)) < 1e-12


@pytest.mark.parametrize("B_L", [0.3, 0.2, 0.45])
def test_network_power_matches_hand_phasor(B_L):
    # independent complex phasor computation with numpy: Y-bus reduction at the SVC bus
    p = P
    delta, E = 0.7, 1.1
    B_sh = B_L - p.B_C
    e = E * cmath.exp(1j * delta)
    y1, y2 = 1 / (1j * p.X1), 1 / (1j * p.X2)
    ysh = 1j * B_sh
    vm = (e * y1 + p.V_inf * y2) / (y1 + y2 + ysh)
    i_gen = (e - vm) * y1
    p_hand = (e * np.conj(i_gen)).real
    fn = compile_expressions([model.network_solution()["P_E"], model.network_solution()["V_t2"]],
                             [S.PHYS, S.PARAM_ORDER])
    pe, vt2 = fn((delta, 0.0, E, B_L), PV)
    assert pe == pytest.approx(p_hand, rel=1e-12)
    assert vt2 == pytest.approx(abs(vm) ** 2, rel=1e-12)
