"""Network stages: Thevenin equivalents against full nodal solutions with every bus."""

import math

import numpy as np
import pytest

from smib_analysis import PlantParameters, SmibInputError
from smib_analysis import network as N
from smib_analysis.closedloop import ClosedLoop

P = PlantParameters()
_LOOP = ClosedLoop(None)


def _out(st, d, E, BL):
    """The closed loop's outputs (P_E, P_e, P_svc, V_t from the model's expressions) in stage ``st``."""
    return _LOOP.outputs((d, 0.0, E, BL), N.stage_parameter_vector(P, st), _LOOP.law_vector())


def full_nodal(p, lam, xf, delta, E, B_L, faulted=True):
    """Solve the whole faulted network (buses m, F unknown; EMF and infinite bus as sources).

    Hand-written complex nodal equations, independent of network.thevenin.
    Returns (P_E, V_t).
    """
    X1, Xl, B_sh = p.X1, 2 * p.X_L, B_L - p.B_C
    e = E * np.exp(1j * delta)
    V = p.V_inf + 0j
    a, c = lam * Xl, (1 - lam) * Xl
    if xf == 0.0:  # F is at ground: V_F = 0 known, m sees a shunt a to ground
        Y = np.array([[1 / (1j * X1) + 1 / (1j * Xl) + 1 / (1j * a) + 1j * B_sh]])
        I = np.array([e / (1j * X1) + V / (1j * Xl)])
        vm = np.linalg.solve(Y, I)[0]
    else:
        ym = 1 / (1j * X1) + 1 / (1j * Xl) + 1 / (1j * a) + 1j * B_sh
        yF = 1 / (1j * a) + 1 / (1j * c) + 1 / (1j * xf)
        Y = np.array([[ym, -1 / (1j * a)], [-1 / (1j * a), yF]])
        I = np.array([e / (1j * X1) + V / (1j * Xl), V / (1j * c)])
        vm = np.linalg.solve(Y, I)[0]
    ig = (e - vm) / (1j * X1)
    return (e * np.conj(ig)).real, abs(vm)


@pytest.mark.parametrize("lam", [0.1, 0.25, 0.5, 0.8, 0.95])
@pytest.mark.parametrize("xf", [0.0, 0.05, 0.3])
def test_fault_thevenin_matches_full_nodal_solution(lam, xf):
    st = N.fault(P, lam, xf)
    rng = np.random.default_rng(int(lam * 100 + xf * 1000))
    for _ in range(5):
        d, E, BL = rng.uniform(0.1, 3.0), rng.uniform(0.5, 2.0), rng.uniform(0.0, 0.8)
        pe_ref, vt_ref = full_nodal(P, lam, xf, d, E, BL)
        o = _out(st, d, E, BL)
        assert o["P_E"] == pytest.approx(pe_ref, rel=1e-12, abs=1e-13)
        assert o["V_t"] == pytest.approx(vt_ref, rel=1e-12, abs=1e-13)


def test_midline_bolted_fault_hand_values():
    # hand reduction: SVC bus -> 0.2 to ground (half the faulted line) parallel 0.4 to V
    st = N.fault(P, 0.5, 0.0)
    assert st.V_th == pytest.approx(0.2 / 0.6, rel=1e-14)
    assert st.X_th == pytest.approx(0.2 * 0.4 / 0.6, rel=1e-14)


def test_fault_at_svc_bus_and_at_infinite_bus():
    st0 = N.fault(P, 0.0, 0.0)
    assert st0.V_th == 0.0 and st0.X_th == 0.0
    o = _out(st0, 0.5, 1.0, 0.3)
    assert o["P_E"] == 0.0 and o["V_t"] == 0.0
    st0f = N.fault(P, 0.0, 0.1)  # shunt 0.1 at the SVC bus, lines 0.2 to V
    assert st0f.V_th == pytest.approx(0.1 / 0.3) and st0f.X_th == pytest.approx(0.02 / 0.3)
    st1 = N.fault(P, 1.0, 0.0)
    assert (st1.V_th, st1.X_th) == pytest.approx((P.V_inf, P.X_L))


def test_prefault_line_open_reclosed():
    assert (N.prefault(P).V_th, N.prefault(P).X_th) == pytest.approx((1.0, 0.2))
    assert (N.reclosed(P).V_th, N.reclosed(P).X_th) == pytest.approx((1.0, 0.2))
    assert (N.line_open(P).V_th, N.line_open(P).X_th) == pytest.approx((1.0, 0.4))


def test_prefault_powers_match_model_and_equilibrium():
    from smib_analysis import model, symbols as S
    from smib_analysis.codegen import compile_expressions
    st, eq = N.prefault(P), P.equilibrium()
    o = _out(st, eq.delta, eq.E, eq.B_L)
    assert o["P_E"] == pytest.approx(P.P_m, rel=1e-12)
    assert o["V_t"] == pytest.approx(eq.V_t, rel=1e-12)
    xm = compile_expressions(model.state_map(), [S.PHYS, S.PARAM_ORDER], "math")
    for d, E, BL in [(0.3, 1.1, 0.1), (1.2, 0.9, 0.6)]:
        x = xm((d, 377.0, E, BL), S.parameter_vector(P))
        o = _out(st, d, E, BL)
        assert o["P_e"] == pytest.approx(x[2], rel=1e-12)
        assert o["P_svc"] == pytest.approx(x[3], rel=1e-12, abs=1e-14)


def test_stage_vector_gives_stage_power_in_generated_plant():
    from smib_analysis import model, symbols as S
    from smib_analysis.codegen import compile_expressions
    f = compile_expressions(model.physical_rhs(), [S.PHYS, (S.u_f, S.u_r), S.PARAM_ORDER], "math")
    for st in (N.fault(P, 0.5), N.fault(P, 0.3, 0.1), N.line_open(P), N.fault(P, 0.0)):
        d, w, E, BL = 0.7, P.omega_s, 1.2, 0.4
        dy = f((d, w, E, BL), (1.0, 0.0), N.stage_parameter_vector(P, st, P_m=1.1))
        pe = E * st.V_th * math.sin(d) / (P.X1 + st.X_th - P.X1 * st.X_th * (BL - P.B_C))  # by hand
        assert dy[1] == pytest.approx((1.1 - pe) / P.M, rel=1e-12)
        # dE/dt with the stage's I_d = (E - V_th cos d)/(X1 + X_th)
        i_d = (E - st.V_th * math.cos(d)) / (P.X1 + st.X_th)
        assert dy[2] == pytest.approx((-E - (P.X_d - P.X_d_prime) * i_d + 1.0) / P.T_d0, rel=1e-12)


@pytest.mark.parametrize("kw", [{"location": 1.5}, {"location": -0.1}, {"location": float("nan")},
                                {"location": "0.5"}, {"reactance": -0.1}, {"reactance": float("inf")}])
def test_bad_fault_options_raise_named_error(kw):
    with pytest.raises(SmibInputError) as err:
        N.fault(P, **kw)
    assert list(kw)[0] in str(err.value)


def test_unknown_stage_name():
    with pytest.raises(SmibInputError, match="stage"):
        N.stage("postfault", P)


def test_stage_by_name_passes_the_parameters_and_the_fault_options():
    p = P.replace(X_L=0.3, V_inf=1.05)
    # by hand: one line 0.6; a bolted fault at 0.25 of a line: V_inf 0.25/1.25, 0.6 * 0.25/1.25
    st = N.stage("fault", p, location=0.25)
    assert (st.name, st.location, st.reactance) == ("fault", 0.25, 0.0)
    assert (st.V_th, st.X_th) == pytest.approx((1.05 * 0.2, 0.6 * 0.2), rel=1e-12)
    # a fault through X_f = 0.1 at 0.5: F is 0.3 from m, 0.3 from inf, 0.1 to ground (star-delta by hand)
    st = N.stage("fault", p, location=0.5, reactance=0.1)
    # Thevenin at m: the healthy line 0.6 to inf in parallel with 0.3 + (0.3 || 0.1) to a source
    # V_inf 0.1/(0.3 + 0.1) = 0.25 V_inf
    z_f = 0.3 + 0.3 * 0.1 / 0.4
    v_f = 1.05 * 0.1 / 0.4
    x_th = 0.6 * z_f / (0.6 + z_f)
    v_th = (1.05 / 0.6 + v_f / z_f) * x_th
    assert (st.V_th, st.X_th, st.reactance) == pytest.approx((v_th, x_th, 0.1), rel=1e-12)
    for name, v, x in (("prefault", 1.05, 0.3), ("line_open", 1.05, 0.6), ("reclosed", 1.05, 0.3)):
        st = N.stage(name, p)
        assert (st.name, st.V_th, st.X_th) == (name, pytest.approx(v, rel=1e-12), pytest.approx(x, rel=1e-12))
    assert N.line_reactance(p) == 0.6


def test_unknown_stage_message_names_the_value_and_the_choices():
    with pytest.raises(SmibInputError) as exc:
        N.stage("postfault", P)
    assert str(exc.value) == ("stage = 'postfault' is invalid: allowed one of 'prefault', 'fault', 'line_open', "
                              "'reclosed'")


# ---------------------------------------------------------------- thevenin on small hand-solved networks

def test_thevenin_refuses_a_shorted_infinite_bus():
    for branches in ([("inf", "gnd", 0.0), ("m", "inf", 0.3)], [("m", "inf", 0.3), ("gnd", "inf", 0.0)],
                     [("inf", "a", 0.0), ("m", "inf", 0.3), ("a", "gnd", 0.0)]):
        with pytest.raises(ValueError, match="^the infinite bus is short-circuited to ground$"):
            N.thevenin(branches, 1.0)


@pytest.mark.parametrize("short", [("a", "gnd", 0.0), ("gnd", "a", 0.0)])
def test_thevenin_with_a_bus_grounded_through_zero_reactance(short):
    # m -0.2- a, a grounded; m -0.4- inf: divider 0.2/0.6 and 0.4 || 0.2
    v, x = N.thevenin([("m", "a", 0.2), short, ("m", "inf", 0.4)], 1.2)
    assert (v, x) == pytest.approx((1.2 * 0.2 / 0.6, 0.4 * 0.2 / 0.6), rel=1e-12)


@pytest.mark.parametrize("short", [("b", "inf", 0.0), ("inf", "b", 0.0)])
def test_thevenin_with_a_bus_tied_to_the_infinite_bus(short):
    # m -0.3- b, b is the infinite bus; m -0.6- ground: divider 0.6/0.9 and 0.3 || 0.6
    v, x = N.thevenin([("m", "b", 0.3), short, ("m", "gnd", 0.6)], 0.9)
    assert (v, x) == pytest.approx((0.9 * 0.6 / 0.9, 0.3 * 0.6 / 0.9), rel=1e-12)


def test_thevenin_of_a_port_merged_into_the_infinite_bus_or_ground():
    assert N.thevenin([("m", "inf", 0.0), ("m", "gnd", 0.5)], 1.1) == (1.1, 0.0)
    assert N.thevenin([("inf", "m", 0.0), ("m", "gnd", 0.5)], 1.1) == (1.1, 0.0)
    assert N.thevenin([("m", "gnd", 0.0), ("m", "inf", 0.5)], 1.1) == (0.0, 0.0)


def test_thevenin_skips_a_branch_shorted_by_a_zero_reactance_and_keeps_the_rest():
    # the 0.7 branch joins m to a, which is m itself: it carries nothing; the rest is 0.4 to inf, 0.2 to ground
    v, x = N.thevenin([("m", "a", 0.0), ("m", "a", 0.7), ("m", "inf", 0.4), ("m", "gnd", 0.2)], 1.0)
    assert (v, x) == pytest.approx((0.2 / 0.6, 0.4 * 0.2 / 0.6), rel=1e-12)


def test_thevenin_of_another_port_and_a_ladder():
    # inf -0.1- p -0.2- q -0.3- gnd, port q: V = 0.3/0.6, X = 0.3 || 0.3
    v, x = N.thevenin([("inf", "p", 0.1), ("p", "q", 0.2), ("q", "gnd", 0.3)], 1.0, port="q")
    assert (v, x) == pytest.approx((0.5, 0.15), rel=1e-12)
