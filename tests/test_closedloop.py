"""ClosedLoop: measurement models, parameter vectors, equilibrium, exact Jacobian, stop tests, pickling."""

import math
import pickle

import numpy as np
import pytest

from smib_analysis import network
from smib_analysis import symbols as S
from smib_analysis.closedloop import (DELTA_MARGIN, MEASUREMENTS, POWER_EPS, XEQ_RATIO, ClosedLoop,
                                      resolve_controller)
from smib_analysis.controllers import get_controller
from smib_analysis.errors import SmibInputError
from smib_analysis.parameters import PlantParameters

P = PlantParameters()
I_XL, I_V, I_PM = (S.PARAM_ORDER.index(s) for s in (S.X_L, S.V, S.P_m))


def _independent_rhs(loop, y, stage, pm):
    """Plant (1) under the law, composed by hand: network powers -> x -> numeric law -> u -> plant."""
    from smib_analysis import model
    from smib_analysis.codegen import compile_expressions
    plant = compile_expressions(model.physical_rhs(), [S.PHYS, (S.u_f, S.u_r), S.PARAM_ORDER])
    c, p = loop.design_params, loop.plant_params
    d, dw, E, BL = y
    x_net = p if loop.measurement.x_from == "plant" else c
    st = stage if loop.measurement.x_from == "plant" else network.prefault(c)
    x1c = x_net.X1
    s = E * st.V_th * math.sin(d)
    x3 = s / (x1c + st.X_th)
    x = (d - c.delta_e, dw + p.omega_s - c.omega_s, x3, s / (x1c + st.X_th - x1c * st.X_th * (BL - x_net.B_C)) - x3)
    if loop.measurement.law_sees_stage:
        pc = network.stage_parameter_vector(c, stage, P_m=pm)
    else:
        pc = network.stage_parameter_vector(c, network.prefault(c))
    v = loop.controller.law_function()(x, pc, loop.controller.gains.values())
    u = (c.T_d0 * v[0], c.T_r * v[1])
    return np.array(plant((d, dw + p.omega_s, E, BL), u, network.stage_parameter_vector(p, stage, P_m=pm)))


@pytest.mark.parametrize("measurement", sorted(MEASUREMENTS))
@pytest.mark.parametrize("name", ["backstepping_like", "immersion_invariance", "conventional"])
def test_kernel_equals_the_hand_composition_in_every_stage(name, measurement):
    plant = P.replace(X_L=0.24, H=4.0, delta_e=0.52, B_C=0.32, X_T=0.12)
    loop = ClosedLoop(name, measurement, P, plant)
    y = np.array([0.8, 1.5, 1.1, 0.33])
    for stage in (network.prefault(plant), network.fault(plant, 0.3), network.line_open(plant)):
        pm = 1.1 * plant.P_m
        got = loop.rhs(y, loop.plant_vector(stage, pm), loop.law_vector(stage, pm))
        np.testing.assert_allclose(got, _independent_rhs(loop, y, stage, pm), rtol=1e-11, atol=1e-11)


def test_law_vector_follows_the_stage_only_under_oracle():
    st = network.line_open(P)
    for m, sees in (("measured", False), ("nominal", False), ("oracle", True)):
        pc = ClosedLoop("lqr", m).law_vector(st, 1.2)
        assert (pc[I_XL], pc[I_V], pc[I_PM]) == ((st.X_th, st.V_th, 1.2) if sees else (P.X_L, P.V_inf, P.P_m))


@pytest.mark.parametrize("name", ["open_loop", "backstepping_like", "backstepping", "lqr"])
def test_equilibrium_is_the_analytic_one_at_the_design_point(name):
    loop = ClosedLoop(name)
    eq = P.equilibrium()
    np.testing.assert_allclose(loop.equilibrium(), [eq.delta, 0.0, eq.E, eq.B_L], atol=1e-12)
    root = loop.find_equilibrium(guess=[eq.delta + 0.05, 0.1, eq.E * 1.05, eq.B_L + 0.01])
    np.testing.assert_allclose(root, [eq.delta, 0.0, eq.E, eq.B_L], atol=1e-9)


def test_no_equilibrium_is_none_or_a_clear_error():
    loop = ClosedLoop(None, design_params=P, plant_params=P.replace(P_m=5.0))  # P_m beyond the transfer limit
    assert loop.find_equilibrium() is None
    with pytest.raises(SmibInputError, match="equilibrium"):
        loop.equilibrium()


@pytest.mark.parametrize("measurement", sorted(MEASUREMENTS))
def test_exact_jacobian_equals_central_differences_off_equilibrium(measurement):
    loop = ClosedLoop("immersion_invariance", measurement, P, P.replace(X_L=0.22))
    y = np.array([0.6, 0.4, 1.08, 0.31])
    J = loop.jacobian(y)
    num = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1e-6
        num[:, j] = (loop.rhs(y + e) - loop.rhs(y - e)) / 2e-6
    np.testing.assert_allclose(J, num, rtol=1e-5, atol=1e-6)


def test_guards_name_the_documented_thresholds():
    loop = ClosedLoop("immersion_invariance")
    gs = loop.guards()
    assert [g.status for g in gs][:4] == ["lost_synchronism", "lost_synchronism", "resonance", "singular"]
    assert len(gs) == 5  # I&I declares one divisor of its own
    d = [1.0, 1.0, 1.0, 1.0]
    assert gs[0].margin([DELTA_MARGIN, 0, 1, 0.3], d) == 0.0
    assert gs[1].margin([math.pi - DELTA_MARGIN, 0, 1, 0.3], d) == 0.0
    assert gs[2].margin([0.5, 0, 1, 0.3], [1, 1, XEQ_RATIO]) == 0.0
    assert gs[3].margin([0.5, 0, 1, 0.3], [POWER_EPS, 1.0, 1.0]) == 0.0
    assert len(ClosedLoop(None).guards()) == 3  # no singular set without a law


def test_pickled_loop_rebuilds_its_kernel_and_gives_the_same_rhs():
    loop = ClosedLoop("backstepping_like", "oracle", P, P.replace(D=0.5))
    y = np.array([0.7, 0.2, 1.0, 0.3])
    other = pickle.loads(pickle.dumps(loop))
    np.testing.assert_array_equal(other.rhs(y), loop.rhs(y))
    assert other.kernel is loop.kernel  # the same process: the shared kernel


def test_with_plant_shares_the_compiled_code():
    loop = ClosedLoop("lqr")
    other = loop.with_plant(P.replace(H=6.0))
    assert other.kernel is loop.kernel and other.plant_params.H == 6.0 and loop.plant_params.H == P.H


def test_bad_inputs_are_named():
    with pytest.raises(SmibInputError, match="measurement"):
        ClosedLoop("lqr", "psychic")
    with pytest.raises(SmibInputError, match="u0"):
        ClosedLoop("lqr", u0=(1.0, 0.0))
    with pytest.raises(SmibInputError, match="u0"):
        ClosedLoop(None, u0=(1.0, math.nan))
    with pytest.raises(SmibInputError, match="controller"):
        ClosedLoop("pid")
    with pytest.raises(SmibInputError, match="gains"):
        resolve_controller(get_controller("lqr"), gains=get_controller("lqr").gains)
    with pytest.raises(SmibInputError, match="limits"):
        ClosedLoop("lqr", limits="on")


def test_guard_thresholds_are_the_documented_values():
    from smib_analysis import closedloop as CL
    assert CL.DELTA_MARGIN == 1e-3          # rad
    assert CL.POWER_EPS == 1e-6             # pu
    assert CL.XEQ_RATIO == 1e-2             # P_E 100 times its value without the SVC
    assert CL.LAW_SINGULAR_RATIO == 1e-2    # of the divisor's magnitude at x_e
    assert CL.EQ_TOL == 1e-9                # max |dy/dt| of an accepted equilibrium


def test_guards_change_sign_at_literal_thresholds():
    """Margins just inside and just outside the documented numbers (typed in, not the constants)."""
    loop = ClosedLoop("immersion_invariance")
    sync_lo, sync_hi, res, sing, law = loop.guards()
    d = [1.0, 1.0, 1.0, 1.0]
    assert sync_lo.margin([0.9e-3, 0, 1, 0.3], d) < 0 < sync_lo.margin([1.1e-3, 0, 1, 0.3], d)
    assert sync_hi.margin([math.pi - 0.9e-3, 0, 1, 0.3], d) < 0 < sync_hi.margin([math.pi - 1.1e-3, 0, 1, 0.3], d)
    y = [0.5, 0, 1, 0.3]
    assert res.margin(y, [1, 1, 0.009]) < 0 < res.margin(y, [1, 1, 0.011])
    assert sing.margin(y, [0.9e-6, 1.0, 1.0]) < 0 < sing.margin(y, [1.1e-6, 1.0, 1.0])
    assert sing.margin(y, [1.0, -0.9e-6, 1.0]) < 0 < sing.margin(y, [1.0, -1.1e-6, 1.0])
    (sc,) = loop.law_scales()
    assert sc > 0
    assert law.margin(y, [1, 1, 1, 0.009 * sc]) < 0 < law.margin(y, [1, 1, 1, -0.011 * sc])
    # the open loop's lower synchronism bound for the classical model: -pi + 1e-3
    lo = ClosedLoop(None).guards(delta_low=-math.pi + 1e-3)[0]
    assert lo.margin([-math.pi + 0.9e-3, 0, 1, 0.3], d) < 0 < lo.margin([-math.pi + 1.1e-3, 0, 1, 0.3], d)
