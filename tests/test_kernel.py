"""The compiled kernel (smib_analysis.kernel): the measurement models and the transfer-reactance diagnostic at
every network stage, against values worked out by hand from the stage's reactances.

The references never read ``loop.measurement`` nor call the network module: each stage's Thevenin
equivalent is written out from the one-line diagram (two parallel lines of ``2 X_L``; a bolted fault at
the fraction ``lambda`` of one line from the SVC bus), and what each measurement model sees is typed in
from the documentation of :mod:`smib_analysis.closedloop`.
"""

import math

import numpy as np
import pytest

from smib_analysis import network
from smib_analysis.closedloop import ClosedLoop
from smib_analysis.parameters import PlantParameters

CTRL = PlantParameters()                                               # the controller's (design) parameters
PLANT = CTRL.replace(X_L=0.24, X_T=0.12, B_C=0.32, V_inf=1.02)         # the actual plant differs
Y = (0.8, 0.3, 1.1, 0.41)                                              # delta (rad), omega dev, E (pu), B_L (pu)
LAM = 0.3


def _hand_stages(p):
    """(name, V_th, X_th) by hand: both lines 2 X_L in parallel; line open; bolted fault at LAM of a line."""
    xl = 2 * p.X_L                                   # one line
    # fault: the SVC bus sees the healthy line (xl) to the infinite bus in parallel with LAM*xl to ground;
    # divider V_inf * LAM xl / (xl + LAM xl), parallel reactance xl * LAM xl / (xl + LAM xl)
    return [("prefault", p.V_inf, xl / 2),
            ("fault", p.V_inf * LAM / (1 + LAM), xl * LAM / (1 + LAM)),
            ("line_open", p.V_inf, xl),
            ("reclosed", p.V_inf, xl / 2)]


def _stage_objects(p):
    return {"prefault": network.prefault(p), "fault": network.fault(p, LAM), "line_open": network.line_open(p),
            "reclosed": network.reclosed(p)}


def _powers(E, delta, B_L, X1, V_th, X_th, B_C):
    """Hand formulas: (P_e, P_svc) = (E V sin d / (X1 + X), P_E - P_e), P_E over X1 + X - X1 X (B_L - B_C)."""
    s = E * V_th * math.sin(delta)
    p_e = s / (X1 + X_th)
    P_E = s / (X1 + X_th - X1 * X_th * (B_L - B_C))
    return p_e, P_E - p_e


def test_hand_stages_agree_with_the_network_module():
    got = _stage_objects(PLANT)
    for name, v, x in _hand_stages(PLANT):
        assert (got[name].V_th, got[name].X_th) == pytest.approx((v, x), rel=1e-12), name


# what each model measures, from the closedloop documentation (typed in, not read from the registry):
# "measured" and "oracle" see the actual stage of the actual plant, "nominal" rebuilds x from the
# controller's pre-fault network
SEES_STAGE = {"measured": True, "oracle": True, "nominal": False}


@pytest.mark.parametrize("measurement", sorted(SEES_STAGE))
def test_measurement_model_outputs_at_every_stage(measurement):
    loop = ClosedLoop("backstepping_like", measurement, CTRL, PLANT)
    delta, dw, E, B_L = Y
    stages = _stage_objects(PLANT)
    for name, v_th, x_th in _hand_stages(PLANT):
        out = loop.outputs(np.array(Y), loop.plant_vector(stages[name]), loop.law_vector(stages[name]))
        if SEES_STAGE[measurement]:
            x3, x4 = _powers(E, delta, B_L, PLANT.X_d_prime + PLANT.X_T, v_th, x_th, PLANT.B_C)
        else:
            x3, x4 = _powers(E, delta, B_L, CTRL.X_d_prime + CTRL.X_T, CTRL.V_inf, CTRL.X_L, CTRL.B_C)
        assert (out["x3"], out["x4"]) == pytest.approx((x3, x4), rel=1e-12, abs=1e-14), name
        # x1, x2 always use the controller's delta_e, omega_s
        assert out["x1"] == pytest.approx(delta - CTRL.delta_e, abs=1e-15)
        assert out["x2"] == pytest.approx(dw + PLANT.omega_s - CTRL.omega_s, abs=1e-12)
        # the plant's own powers are the stage's, whatever the controller measures
        p_e, p_svc = _powers(E, delta, B_L, PLANT.X_d_prime + PLANT.X_T, v_th, x_th, PLANT.B_C)
        assert (out["P_e"], out["P_svc"], out["P_E"]) == pytest.approx((p_e, p_svc, p_e + p_svc), rel=1e-12), name


def test_measured_and_nominal_differ_where_the_stage_differs_from_the_design():
    """A sanity check of the reference: in the line-open stage the two models see different powers."""
    st = network.line_open(PLANT)
    out = {m: ClosedLoop("backstepping_like", m, CTRL, PLANT).outputs(np.array(Y), network.stage_parameter_vector(
        PLANT, st), network.stage_parameter_vector(CTRL, network.prefault(CTRL))) for m in ("measured", "nominal")}
    assert abs(out["measured"]["x3"] - out["nominal"]["x3"]) > 0.1


@pytest.mark.parametrize("controller", [None, "backstepping_like"])
def test_transfer_reactance_diagnostic_at_every_stage(controller):
    """diag[2] = (X1 + X_th - X1 X_th (B_L - B_C)) / (X1 + X_th), the resonance guard's quantity."""
    loop = ClosedLoop(controller, "measured", CTRL, PLANT)
    stages = _stage_objects(PLANT)
    x1 = PLANT.X_d_prime + PLANT.X_T
    for B_L in (0.41, 0.1, 2.5):                      # B_sh > 0, < 0, and large capacitive
        y = (Y[0], Y[1], Y[2], B_L)
        for name, _v, x_th in _hand_stages(PLANT):
            d = loop.functions().diag(y, loop.plant_vector(stages[name]), loop.law_vector(stages[name]), loop.k)
            ref = (x1 + x_th - x1 * x_th * (B_L - PLANT.B_C)) / (x1 + x_th)
            assert float(d[2]) == pytest.approx(ref, rel=1e-12), (name, B_L)


def test_transfer_reactance_expression_by_hand():
    from smib_analysis import model
    from smib_analysis import symbols as S
    vals = {S.X_dp: 0.2, S.X_T: 0.1, S.X_L: 0.2, S.B_L: 0.5, S.B_C: 0.3}
    # X1 = 0.3, X2 = 0.2: 0.5 - 0.3 * 0.2 * (+-0.2)
    assert float(model.transfer_reactance("printed").subs(vals)) == pytest.approx(0.5 - 0.012, rel=1e-14)
    assert float(model.transfer_reactance("tcr_magnitudes").subs(vals)) == pytest.approx(0.5 + 0.012, rel=1e-14)


def test_resonance_guard_stops_where_the_hand_transfer_reactance_is_one_percent():
    """B_L at which X1 + X - X1 X (B_L - B_C) = 0.01 (X1 + X) in the line-open stage, solved by hand."""
    loop = ClosedLoop(None, "measured", CTRL, PLANT)
    st = network.line_open(PLANT)
    x1, x = PLANT.X_d_prime + PLANT.X_T, 2 * PLANT.X_L
    b_res = PLANT.B_C + 0.99 * (x1 + x) / (x1 * x)
    guard = next(g for g in loop.guards() if g.status == "resonance")
    pp, pc = loop.plant_vector(st), loop.law_vector(st)
    for b, sign in ((b_res - 1e-6, 1), (b_res + 1e-6, -1)):
        y = (Y[0], Y[1], Y[2], b)
        m = guard.margin(y, loop.functions().diag(y, pp, pc, loop.k))
        assert np.sign(m) == sign, (b, m)
