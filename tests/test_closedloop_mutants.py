"""Tests written for the surviving mutants of ``smib_analysis.closedloop`` (tools/mutation.py, issue 27).

Expectations come from a second method (central differences in ``P_m`` and in the state, NumPy's eigenvalues
of those differences), from the network stages written out by hand (as in tests/test_kernel.py), or are the
documented words and values typed in.  benchmarks/mutation_scores.md names the mutants.
"""

import math

import numpy as np
import pytest

from smib_analysis import network
from smib_analysis.closedloop import ClosedLoop, resolve_controller
from smib_analysis.errors import SmibInputError
from smib_analysis.parameters import PlantParameters
from smib_analysis.saturation import Limits
from smib_analysis.scenarios import Event, Scenario

P = PlantParameters()  # X_L = 0.2 pu, V_inf = 1, P_m = 1 pu
Y = np.array([0.7, 0.3, 1.08, 0.33])


@pytest.mark.parametrize("name, measurement", [("lqr", "measured"), ("backstepping_like", "oracle"),
                                               ("immersion_invariance", "oracle"), (None, "measured")])
def test_pm_derivative_equals_central_differences_in_p_m(name, measurement):
    loop = ClosedLoop(name, measurement, P, P.replace(X_L=0.22))
    st = network.fault(loop.plant_params, 0.4)
    pm, h = 0.9, 1e-6
    num = (loop.rhs(Y, loop.plant_vector(st, pm + h), loop.law_vector(st, pm + h))
           - loop.rhs(Y, loop.plant_vector(st, pm - h), loop.law_vector(st, pm - h))) / (2 * h)
    got = loop.pm_derivative(Y, loop.plant_vector(st, pm), loop.law_vector(st, pm))
    np.testing.assert_allclose(got, num, rtol=1e-6, atol=1e-6)
    # the plant's own term: d(d omega/dt)/dP_m = 1/M = omega_s / (2 H), H = 5 s
    if name is None or measurement != "oracle":
        np.testing.assert_allclose(got, [0.0, 2 * math.pi * 60 / 10.0, 0.0, 0.0], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", [None, "conventional"])
def test_max_real_eigenvalue_of_central_differences(name):
    loop = ClosedLoop(name)
    st = network.line_open(P)
    y = loop.equilibrium(st) if name else loop.find_equilibrium(st)
    pp, pc = loop.plant_vector(st), loop.law_vector(st)
    J = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = 1e-6
        J[:, j] = (loop.rhs(y + e, pp, pc) - loop.rhs(y - e, pp, pc)) / 2e-6
    ref = float(np.max(np.linalg.eigvals(J).real))
    assert loop.max_real_eigenvalue(y, st) == pytest.approx(ref, rel=1e-4, abs=1e-5)
    assert loop.max_real_eigenvalue(y) != pytest.approx(ref, rel=1e-3)  # the pre-fault network differs


def test_outputs_and_jacobian_default_to_the_prefault_vectors():
    loop = ClosedLoop("lqr", "measured", P, P.replace(X_L=0.25))
    pp, pc = loop.plant_vector(network.prefault(loop.plant_params)), loop.law_vector(network.prefault(P))
    assert loop.outputs(Y) == loop.outputs(Y, pp, pc)
    np.testing.assert_array_equal(loop.jacobian(Y), loop.jacobian(Y, pp, pc))
    np.testing.assert_array_equal(loop.pm_derivative(Y), loop.pm_derivative(Y, pp, pc))
    # pre-fault: X_th = X_L (two lines of 2 X_L), P_e = E V sin(delta) / (X'_d + X_T + X_L)
    assert loop.outputs(Y)["P_e"] == pytest.approx(1.08 * math.sin(0.7) / (0.2 + 0.1 + 0.25), rel=1e-12)


def test_segments_follow_the_scenario_with_hand_stages():
    plant = P.replace(X_L=0.3)
    loop = ClosedLoop("lqr", "oracle", P, plant)
    sc = Scenario("s", (Event(0.5, "fault", (("location", 0.25), ("reactance", 0.0))), Event(0.6, "open_line"),
                        Event(1.0, "set_pm", (("factor", 0.8),))), 3.0, "")
    segs = loop.segments(sc)
    assert [(s.t0, s.t1) for s, _, _ in segs] == [(0.0, 0.5), (0.5, 0.6), (0.6, 1.0), (1.0, 3.0)]
    # X_th by hand: 0.3; 0.6 * 0.25 / 1.25 = 0.12; 0.6 (one line); 0.6
    x_th = [0.3, 0.12, 0.6, 0.6]
    pms = [1.0, 1.0, 1.0, 0.8]
    for (seg, pp, pc), x, pm in zip(segs, x_th, pms):
        assert seg.stage.X_th == pytest.approx(x, rel=1e-12)
        assert tuple(pp) == network.stage_parameter_vector(plant, seg.stage, P_m=pm)
        assert tuple(pc) == network.stage_parameter_vector(P, seg.stage, P_m=pm)  # oracle: the actual stage


def test_identity_words_and_description():
    loop = ClosedLoop("lqr")
    assert (loop.name, loop.label, loop.closed) == ("lqr", "LQR", True)
    assert repr(loop).startswith("ClosedLoop('lqr', measurement='measured', limits=off, ")
    d = loop.describe()
    assert (d["controller"], d["label"], d["u0"], d["measurement"], d["limits"]) == ("lqr", "LQR", None,
                                                                                      "measured", None)
    assert (d["lag"], d["convention"], d["e_dynamics"]) == ("corrected", "printed", "paper")
    assert d["gains"]["x1_max"] == 0.2 and d["omega_s"] == pytest.approx(2 * math.pi * 60)
    assert d["params"]["H"] == 5.0 and d["plant_params"]["X_L"] == 0.2
    ol = ClosedLoop(None, limits=True)
    assert (ol.name, ol.label, ol.closed) == ("open_loop", "Open loop", False)
    assert repr(ol).startswith("ClosedLoop('open_loop', measurement='measured', limits=on, ")
    d = ol.describe()
    eq = P.equilibrium()
    assert d["gains"] == {} and d["u0"] == [eq.u_f, eq.u_r]
    assert d["limits"] == {"uf_min": 0.0, "uf_max": pytest.approx(5 * eq.u_f), "bl_min": 0.0,
                           "bl_max": pytest.approx(d["limits"]["bl_max"])}
    assert ClosedLoop(None, u0=(1.5, 0.1)).k == (1.5, 0.1)


def test_limits_are_checked_against_the_equilibrium():
    eq = P.equilibrium()  # u_f0 = 1.357 pu, B_L0 = 0.3 pu
    ok = Limits(0.0, 2.0, 0.0, 1.0)
    assert ClosedLoop("lqr", limits=ok).limits is ok
    assert ClosedLoop("lqr", limits=False).limits is None
    for bad in (Limits(0.0, 1.3, 0.0, 1.0), Limits(1.4, 2.0, 0.0, 1.0), Limits(0.0, 2.0, 0.31, 1.0),
                Limits(0.0, 2.0, 0.0, 0.29)):
        with pytest.raises(SmibInputError) as exc:
            ClosedLoop("lqr", limits=bad)
        assert exc.value.field == "limits" and repr(eq.u_f) in exc.value.allowed
    # the bounds themselves are inside
    assert ClosedLoop("lqr", limits=Limits(eq.u_f, 2.0, eq.B_L, 1.0)).limits is not None
    assert ClosedLoop("lqr", limits=Limits(0.0, eq.u_f, 0.0, eq.B_L)).limits is not None


def test_wrong_types_are_refused_by_name():
    for kw in ({"design_params": "paper"}, {"plant_params": {"H": 5.0}}):
        with pytest.raises(SmibInputError) as exc:
            ClosedLoop("lqr", **kw)
        assert exc.value.field == next(iter(kw))
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop("lqr").with_plant({"H": 6.0})
    assert exc.value.field == "plant_params"
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(42)
    assert exc.value.field == "controller"
    with pytest.raises(SmibInputError) as exc:
        resolve_controller("open_loop", gains=(1.0,))
    assert exc.value.field == "gains"
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop(None, u0=(1.0,))
    assert exc.value.field == "u0"
    assert resolve_controller(None) is None and resolve_controller("open_loop") is None


def test_guard_descriptions_name_the_state_and_the_thresholds():
    loop = ClosedLoop("immersion_invariance")
    lo, hi, res, sing, law = loop.guards()
    y = [0.5, 0.0, 1.0, 0.3]
    assert lo.describe(y) == "loss of synchronism: delta = 0.5 rad left (0.001, pi - 0.001)"
    assert hi.describe(y) == lo.describe(y)
    assert res.describe(y) == ("network resonance: X_1 + X_th - X_1 X_th (B_L - B_C) < 0.01 (X_1 + X_th) "
                               "at B_L = 0.3 pu")
    assert sing.describe(y) == "controller singular set reached: |x3| or |x3 + x4| < 1e-06 pu"
    assert law.describe(y).startswith("controller singular set reached: ")
    assert law.describe(y).endswith(" fell below 0.01 of its value at x_e")
    assert ClosedLoop(None).law_scales() == () and ClosedLoop("lqr").law_scales() == ()


def test_equilibrium_of_another_stage_by_root_finding():
    """Line open: the open loop's equilibrium has P_m = E V sin(delta) / (X_1 + 2 X_L) with E, B_L unchanged."""
    loop = ClosedLoop(None)
    y = loop.equilibrium(network.line_open(P))
    eq = P.equilibrium()
    assert y[1] == pytest.approx(0.0, abs=1e-12) and y[3] == pytest.approx(eq.B_L, abs=1e-12)
    # dE/dt = 0: E = u_f0 - (X_d - X'_d) (E - V cos delta) / X'_dSigma, with X'_dSigma = X'_d + X_T + X_th
    # (the stage's X_th replaces X_L in the plant's vector)
    E, d = y[2], y[0]
    assert E == pytest.approx(eq.u_f - (1.1 - 0.2) * (E - math.cos(d)) / (0.2 + 0.1 + 0.4), rel=1e-9)
    # B_L = B_C: no SVC term, P_E = E V sin(delta) / (X_1 + X_th) with X_th = 2 X_L = 0.4
    assert 1.0 == pytest.approx(E * math.sin(d) / (0.3 + 0.4), rel=1e-9)


def test_newton_finds_hand_known_roots_with_and_without_backtracking():
    from smib_analysis.closedloop import _newton
    # sqrt(2), sqrt(3): pure Newton from 1 converges quadratically
    y = _newton(lambda y: y ** 2 - np.array([2.0, 3.0]), lambda y: np.diag(2 * y), [1.0, 1.0])
    np.testing.assert_allclose(y, [math.sqrt(2), math.sqrt(3)], rtol=1e-12)
    # arctan from 2: the full Newton step overshoots to -3.5 (|arctan| grows), so it must be halved; root 0
    y = _newton(lambda y: np.arctan(y), lambda y: np.diag(1 / (1 + y ** 2)), [2.0])
    assert y is not None and abs(y[0]) < 1e-11
    # no root: None
    assert _newton(lambda y: y ** 2 + 1.0, lambda y: np.diag(2 * y), [0.5]) is None


def test_equilibrium_at_another_p_m_by_hand():
    """Open loop, pre-fault, P_m = 0.8: B_L = B_L0 = B_C, so P_m = E V sin(delta) / (X_1 + X_L) = E sin(delta) / 0.5."""
    loop = ClosedLoop(None)
    y = loop.find_equilibrium(P_m=0.8)
    eq = P.equilibrium()
    assert y[3] == pytest.approx(eq.B_L, abs=1e-12)
    E, d = y[2], y[0]
    assert E * math.sin(d) / 0.5 == pytest.approx(0.8, rel=1e-9)
    assert E == pytest.approx(eq.u_f - 0.9 * (E - math.cos(d)) / 0.5, rel=1e-9)
    assert d < eq.delta  # less power, a smaller angle


def test_error_fields_are_the_documented_names():
    from smib_analysis.controllers import get_controller
    c = get_controller("lqr")
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(c, gains=c.gains)
    assert exc.value.field == "gains"
    loop = ClosedLoop(None, design_params=P, plant_params=P.replace(P_m=5.0))  # beyond the transfer limit
    with pytest.raises(SmibInputError) as exc:
        loop.equilibrium()
    assert exc.value.field == "operating point" and exc.value.value == {"controller": "open_loop", "P_m": 5.0}


def test_a_controller_of_the_wrong_type_is_told_what_is_allowed():
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(42)
    # the allowed kinds by their Python names (the sentence around them is free): 'open_loop', None, Controller
    assert exc.value.field == "controller"
    assert all(w in exc.value.allowed for w in ("'open_loop'", "None", "Controller"))


def test_a_divisor_that_is_zero_at_the_equilibrium_has_no_guard():
    """Scale 0 (the divisor vanishes at x_e): the ratio to it is undefined, so its guard never stops (margin inf)."""
    loop = ClosedLoop("immersion_invariance")
    loop._scale = (0.0,)
    law = loop.guards()[4]
    assert law.margin([0.5, 0, 1, 0.3], [1, 1, 1, 0.0]) == math.inf
    assert law.margin([0.5, 0, 1, 0.3], [1, 1, 1, 0.2]) == math.inf


def test_the_deprecated_design_parameter_name_is_reported_for_closed_loop():
    """``ctrl_params`` (the old name) warns, naming the class; given with ``design_params`` it is refused by the
    field ``ClosedLoop: ctrl_params`` (errors.renamed's ``where`` prefix)."""
    with pytest.warns(DeprecationWarning, match=r"^ClosedLoop: ctrl_params is deprecated, use design_params"):
        loop = ClosedLoop(None, ctrl_params=P)
    assert loop.design_params is P
    with pytest.raises(SmibInputError) as e:
        ClosedLoop(None, design_params=P, ctrl_params=P)
    assert e.value.field == "ClosedLoop: ctrl_params"


def test_newton_with_the_stage_jacobian_needs_no_fallback(monkeypatch):
    """The documented method: Newton's method with the *exact* Jacobian of the stage asked for.  Under ``oracle`` the
    law follows the stage and ``P_m``, so the Jacobian must be the stage's (not the nominal law's); from the plant's
    own equilibrium, Newton then converges (quadratically) without calling ``scipy.optimize.root``.  The point found
    has a residual below EQ_TOL, and the Jacobian equals central differences of the right-hand side there."""
    import scipy.optimize

    from smib_analysis.closedloop import EQ_TOL

    def no_fallback(*args, **kwargs):
        raise AssertionError("scipy.optimize.root called: Newton did not converge")
    loop = ClosedLoop("immersion_invariance", "oracle")
    pp, pc = loop.plant_vector(None, 0.8), loop.law_vector(None, 0.8)
    monkeypatch.setattr(scipy.optimize, "root", no_fallback)
    y = loop.find_equilibrium(None, 0.8)
    assert y is not None and np.max(np.abs(loop.rhs(y, pp, pc))) < EQ_TOL
    h = 1e-6
    num = np.column_stack([(np.asarray(loop.rhs(y + h * e, pp, pc)) - np.asarray(loop.rhs(y - h * e, pp, pc))) / (2 * h)
                           for e in np.eye(4)])
    np.testing.assert_allclose(loop.jacobian(y, pp, pc), num, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("name, measurement, stage, pm", [("lqr", "nominal", "line_open", None),
                                                          ("backstepping", "oracle", None, 0.8),
                                                          ("immersion_invariance", "nominal", "line_open", 1.2)])
def test_the_root_fallback_alone_reaches_eq_tol(monkeypatch, name, measurement, stage, pm):
    """When Newton does not converge (replaced here by one that always gives up), ``scipy.optimize.root`` (hybrid
    method) must still reach a residual below EQ_TOL = 1e-9: the same equilibrium as Newton's (a second method),
    within 1e-9."""
    import smib_analysis.closedloop as cl
    loop = ClosedLoop(name, measurement)
    st = None if stage is None else getattr(network, stage)(loop.plant_params)
    by_newton = loop.find_equilibrium(st, pm)
    assert by_newton is not None
    monkeypatch.setattr(cl, "_newton", lambda f, jac, y0, steps=12: None)
    by_root = loop.find_equilibrium(st, pm)
    assert by_root is not None
    np.testing.assert_allclose(by_root, by_newton, atol=1e-9)
    pp, pc = loop.plant_vector(st, pm), loop.law_vector(st, pm)
    assert np.max(np.abs(loop.rhs(by_root, pp, pc))) < cl.EQ_TOL


def test_refusals_name_their_field_and_the_value_given():
    """Seed-4 survivors: each refusal names the argument given and carries the value given (the documented
    SmibInputError fields), and the deprecated ``design_parameters`` of resolve_controller is named as such."""
    from smib_analysis.controllers import get_controller
    c = get_controller("lqr")
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(c, gains=c.gains)
    assert exc.value.field == "gains" and exc.value.value is c.gains
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop("lqr", u0=(1.0, 0.0))
    assert exc.value.field == "u0" and exc.value.value == (1.0, 0.0)
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop(None).with_plant("not a plant")
    assert exc.value.field == "plant_params" and exc.value.value == "not a plant" and "PlantParameters" in exc.value.allowed
    with pytest.warns(DeprecationWarning, match=r"^resolve_controller: design_parameters is deprecated, use design_params"):
        assert resolve_controller(None, design_parameters=P) is None
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(None, design_params=P, design_parameters=P)
    assert exc.value.field == "resolve_controller: design_parameters"


# ---------------------------------------------------------------- round 7: the systematic pass (every mutant listed)

def _refused(exc, field, value):
    """A refusal names the field, carries the value given and says what is allowed (a non-empty text)."""
    assert exc.value.field == field
    assert exc.value.value == value
    assert isinstance(exc.value.allowed, str) and exc.value.allowed.strip()


def _cube(y):
    return y ** 3


def _cube_jac(y):
    return np.diag(3 * y ** 2)


def test_newton_stops_at_the_first_residual_below_a_hundredth_of_eq_tol():
    """f(y) = y^3 from 1: each Newton step is y -> 2y/3 (full steps, |f| falls), so y_n = (2/3)^n and
    |f(y_n)| = (8/27)^n.  The first n with (8/27)^n < 1e-2 EQ_TOL = 1e-11 is n = 21 ((8/27)^20 = 2.7e-11,
    (8/27)^21 = 8.1e-12): Newton must stop there (given enough steps), not earlier at (8/27)^18 = 3.1e-10."""
    from smib_analysis.closedloop import _newton
    y = _newton(_cube, _cube_jac, [1.0], steps=25)
    assert y[0] == pytest.approx((2 / 3) ** 21, rel=1e-12)


def test_newton_takes_twelve_steps_by_default():
    """The documented budget ``steps = 12``: from y0 = 1e-3 * 1.5^12.5, |f| after 12 steps is
    1e-9 * (27/8)^0.5 = 1.8e-9 >= EQ_TOL (None), after 13 steps 1e-9 * (8/27)^0.5 = 5.4e-10 < EQ_TOL
    (accepted at the end although above 1e-11)."""
    from smib_analysis.closedloop import _newton
    y0 = 1e-3 * 1.5 ** 12.5
    assert _newton(_cube, _cube_jac, [y0]) is None
    y = _newton(_cube, _cube_jac, [y0], steps=13)
    assert y is not None and y[0] == pytest.approx(y0 * (2 / 3) ** 13, rel=1e-12)


def test_newton_backtracking_accepts_only_a_decrease():
    """A plateau |f| = 1 for y < 5.5, then f = y - 6: every full step from 0 (dy = +1) leaves |f| = 1, no step
    lowers it, so the backtracking gives up (None); accepting equal residuals would walk to the root 6."""
    from smib_analysis.closedloop import _newton

    def f(y):
        return np.where(y < 5.5, 1.0, y - 6.0)

    def jac(y):
        return np.diag(np.where(y < 5.5, -1.0, 1.0))
    assert _newton(f, jac, [0.0]) is None


def test_a_law_declared_for_another_system_is_refused_by_name():
    """A user law of the two-area system is refused where an SMIB law is expected (declare.check_system's field
    ``controller NAME``, the declared system as the value, the SMIB's name 'smib' in ``allowed``)."""
    from smib_analysis.controllers.declare import UserController
    cls = type("NetCl", (UserController,), {"system": "two-area", "name": "net_closedloop_r7", "label": "n",
                                            "provenance": "n", "gains": {"K": 2.0}, "gain_units": {"K": "pu/pu"},
                                            "feedback": lambda self, d: None})
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(cls())
    assert exc.value.field == "controller net_closedloop_r7"
    assert exc.value.value == "declared for system 'two-area'" and "'smib'" in exc.value.allowed


def test_a_named_controller_gets_the_gains_and_design_parameters_given():
    """``gains`` reach a named controller; ``design_params`` reach a numerically designed one (LQR), through
    resolve_controller and through ClosedLoop (whose plant defaults to the design)."""
    from smib_analysis.controllers import get_controller
    g = type(get_controller("lqr").gains)(x1_max=0.3)
    assert resolve_controller("lqr", gains=g).gains == g
    p2 = P.replace(X_L=0.25, H=4.0)
    assert resolve_controller("lqr", None, p2).design_parameters is p2
    loop = ClosedLoop("lqr", design_params=p2, gains=g)
    assert loop.design_params is p2 and loop.plant_params is p2 and loop.controller.design_parameters is p2
    assert loop.k == tuple(g.values()) and loop.k[0] == 0.3


def test_resolve_controller_refusals_carry_the_value_given():
    with pytest.raises(SmibInputError) as exc:
        resolve_controller("open_loop", gains=(1.0,))
    _refused(exc, "gains", (1.0,))
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(42)
    _refused(exc, "controller", 42)
    with pytest.raises(SmibInputError) as exc:
        resolve_controller("pid")
    _refused(exc, "controller", "pid")
    assert "'lqr'" in exc.value.allowed  # the registry's names are the choices
    from smib_analysis.controllers import get_controller
    c = get_controller("lqr")
    with pytest.raises(SmibInputError) as exc:
        resolve_controller(c, gains=c.gains)
    _refused(exc, "gains", c.gains)


def test_closed_loop_refusals_carry_the_value_given():
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop("lqr", "psychic")
    _refused(exc, "measurement", "psychic")
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop("lqr", design_params="paper")
    _refused(exc, "design_params", "paper")
    assert "PlantParameters" in exc.value.allowed
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop(None, u0=(1.0,))
    _refused(exc, "u0", (1.0,))
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop("lqr", u0=(1.0, 0.0))
    _refused(exc, "u0", (1.0, 0.0))
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop("lqr", limits="on")
    _refused(exc, "limits", "on")
    bad = Limits(0.0, 1.3, 0.0, 1.0)
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop("lqr", limits=bad)
    _refused(exc, "limits", {"uf_min": 0.0, "uf_max": 1.3, "bl_min": 0.0, "bl_max": 1.0})
    with pytest.raises(SmibInputError) as exc:
        ClosedLoop(None, design_params=P, plant_params=P.replace(P_m=5.0)).equilibrium()
    _refused(exc, "operating point", {"controller": "open_loop", "P_m": 5.0})


def test_the_model_options_reach_the_kernel():
    from smib_analysis.kernel import ModelOptions, kernel_for
    loop = ClosedLoop(None, e_dynamics="network")
    assert loop.options == ModelOptions("corrected", "printed", "network")
    assert loop.kernel is kernel_for(None, "plant", ModelOptions("corrected", "printed", "network"))


def test_the_pickled_state_has_no_kernel_and_the_old_name_is_read():
    """``__getstate__`` drops the compiled code (``kernel`` None); a state pickled under the old name
    ``ctrl_params`` is read as ``design_params`` (and the old key is gone)."""
    p2 = P.replace(X_L=0.25)
    loop = ClosedLoop("backstepping_like", "oracle", p2, P)
    state = loop.__getstate__()
    assert "kernel" in state and state["kernel"] is None
    state["ctrl_params"] = state.pop("design_params")
    other = object.__new__(ClosedLoop)
    other.__setstate__(state)
    assert other.design_params is p2 and "ctrl_params" not in other.__dict__ and other.kernel is loop.kernel
    np.testing.assert_array_equal(other.rhs(Y), loop.rhs(Y))


def test_vectors_and_segments_on_another_plant():
    """``plant=`` replaces the loop's plant: its pre-fault X_th = X_L and its P_m (the hand values), in
    plant_vector, in the oracle's law_vector, and in segments (whose P_m is the segment's factor times it)."""
    i_xl, i_pm = _param_indices()
    i_d = _param_indices("D")[0]
    q = P.replace(X_L=0.3, P_m=0.9, D=0.5)
    loop = ClosedLoop("lqr", "oracle", P, P.replace(X_L=0.22, P_m=0.95))
    pp = loop.plant_vector(plant=q)
    assert (pp[i_xl], pp[i_pm], pp[i_d]) == (pytest.approx(0.3, rel=1e-12), 0.9, 0.5)
    pc = loop.law_vector(plant=q)
    assert (pc[i_xl], pc[i_pm]) == (pytest.approx(0.3, rel=1e-12), 0.9)
    pc = loop.law_vector()  # oracle, default: the loop's own plant, its P_m
    assert (pc[i_xl], pc[i_pm]) == (pytest.approx(0.22, rel=1e-12), 0.95)
    sc = Scenario("s", (Event(1.0, "set_pm", (("factor", 0.8),)),), 2.0, "")
    (s0, pp0, pc0), (s1, pp1, pc1) = loop.segments(sc, plant=q)
    assert (pp0[i_xl], pp0[i_pm], pc0[i_pm], pp0[i_d]) == (pytest.approx(0.3, rel=1e-12), 0.9, 0.9, 0.5)
    assert pp1[i_d] == 0.5  # the plant's own damping D (pu), not the loop's plant's, with a stage given
    assert (pp1[i_pm], pc1[i_pm]) == (pytest.approx(0.72, rel=1e-12), pytest.approx(0.72, rel=1e-12))


def _param_indices(*names):
    from smib_analysis import symbols as S
    return tuple(S.PARAM_ORDER.index(S.PARAMETER_SYMBOLS[n]) for n in (names or ("X_L", "P_m")))


def test_max_real_eigenvalue_at_a_stage_and_p_m_under_oracle():
    """Under ``oracle`` the law sees the stage and P_m: the eigenvalue at (line open, P_m = 0.9) is that of
    central differences of the right-hand side with those vectors."""
    loop = ClosedLoop("immersion_invariance", "oracle")
    st = network.line_open(P)
    pp, pc = loop.plant_vector(st, 0.9), loop.law_vector(st, 0.9)
    J = np.column_stack([(loop.rhs(Y + 1e-6 * e, pp, pc) - loop.rhs(Y - 1e-6 * e, pp, pc)) / 2e-6
                         for e in np.eye(4)])
    ref = float(np.max(np.linalg.eigvals(J).real))
    assert loop.max_real_eigenvalue(Y, st, 0.9) == pytest.approx(ref, rel=1e-4, abs=1e-5)
    for other in (loop.max_real_eigenvalue(Y, st), loop.max_real_eigenvalue(Y, None, 0.9)):
        assert other != pytest.approx(ref, rel=1e-3, abs=1e-4)


def test_find_equilibrium_uses_the_stage_vectors_and_the_plants_own_guess(monkeypatch):
    """Spies: every right-hand side and Jacobian evaluated is the stage's (plant and law vectors, oracle), the
    default guess is the plant's own equilibrium (delta, 0, E, B_L), and the root fallback is given the exact
    Jacobian as well."""
    import smib_analysis.closedloop as cl
    plant = P.replace(X_L=0.22)
    loop = ClosedLoop("immersion_invariance", "oracle", P, plant)
    st = network.line_open(plant)
    pp, pc = loop.plant_vector(st, 0.9), loop.law_vector(st, 0.9)
    seen = {"rhs": [], "jac": [], "y0": []}
    real_rhs, real_jac, real_newton = loop.rhs, loop.jacobian, cl._newton

    def rhs(y, a=None, b=None):
        seen["rhs"].append((tuple(a), tuple(b)))
        return real_rhs(y, a, b)

    def jac(y, a=None, b=None):
        seen["jac"].append((tuple(a), tuple(b)))
        return real_jac(y, a, b)

    def newton(f, j, y0, steps=12):
        seen["y0"].append(np.array(y0))
        return real_newton(f, j, y0, steps)
    loop.rhs, loop.jacobian = rhs, jac
    monkeypatch.setattr(cl, "_newton", newton)
    y = loop.find_equilibrium(st, 0.9)
    assert y is not None
    eq = plant.equilibrium()
    np.testing.assert_array_equal(seen["y0"][0], [eq.delta, 0.0, eq.E, eq.B_L])
    assert seen["rhs"] and seen["jac"]
    assert set(seen["rhs"]) == {(tuple(pp), tuple(pc))} and set(seen["jac"]) == {(tuple(pp), tuple(pc))}
    # the fallback alone (Newton gives up): root is given the same exact Jacobian
    seen["jac"].clear()
    monkeypatch.setattr(cl, "_newton", lambda f, j, y0, steps=12: None)
    by_root = loop.find_equilibrium(st, 0.9)
    assert by_root is not None and seen["jac"] and set(seen["jac"]) == {(tuple(pp), tuple(pc))}
    np.testing.assert_allclose(by_root, y, atol=1e-9)


def test_failed_evaluations_give_none_without_floating_point_warnings():
    """I&I at E = 0 (its law divides by E: NumPy floating-point warnings) and at delta = 0 (a Python
    ZeroDivisionError, replaced by the large penalty residual): no equilibrium near, ``None``, and the
    floating-point trouble stays inside (no RuntimeWarning, even with warnings as errors)."""
    import warnings
    loop = ClosedLoop("immersion_invariance")
    for guess in ([0.5, 0.0, 0.0, 0.3], [0.0, 0.0, 1.0, 0.3]):
        with warnings.catch_warnings(), np.errstate(all="warn"):
            warnings.simplefilter("error")
            assert loop.find_equilibrium(guess=guess) is None


def test_only_equilibria_with_delta_in_0_pi_and_positive_e_are_accepted():
    """delta_e - 2 pi is a root of the (2 pi periodic) open loop but outside (0, pi): None.  An open loop with
    u0 = (1.0, u_r0 - 0.35) pu has an equilibrium with E < 1 pu and B_L < 0 (both accepted: only E > 0 is asked);
    its power balance by hand: P_m = 1 = E sin(delta) / (X_1 + X_L - X_1 X_L (B_L - B_C)), X_1 = 0.3 pu."""
    eq = P.equilibrium()
    loop = ClosedLoop(None)
    assert loop.find_equilibrium(guess=[eq.delta - 2 * math.pi, 0.0, eq.E, eq.B_L]) is None
    low = ClosedLoop(None, u0=(1.0, eq.u_r - 0.35))  # B_L follows u_r: B_L0 - 0.35 = -0.05 pu
    y = low.find_equilibrium()
    assert y is not None and 0.0 < y[2] < 1.0 and y[3] < 0.0
    d, E, BL = y[0], y[2], y[3]
    assert E * math.sin(d) / (0.3 + 0.2 - 0.3 * 0.2 * (BL - P.B_C)) == pytest.approx(1.0, rel=1e-9)


def test_equilibrium_is_analytic_at_the_design_point_and_solved_elsewhere():
    """At the design point no root finding (a spy that refuses); at P_m = 0.8, and from a guess near
    pi - delta_e (another root than x_e), the root's by hand: P_m = E sin(delta) / 0.5 (B_L = B_C) and
    E = u_f0 - 0.9 (E - cos(delta)) / 0.5."""
    eq = P.equilibrium()
    loop = ClosedLoop("lqr")

    def refuse(*a, **k):
        raise AssertionError("root finding at the design point")
    loop.find_equilibrium = refuse
    np.testing.assert_array_equal(loop.equilibrium(), [eq.delta, 0.0, eq.E, eq.B_L])
    ol = ClosedLoop(None)
    for kw, pm in (({"P_m": 0.8}, 0.8), ({"guess": (math.pi - eq.delta, 0.0, eq.E, eq.B_L)}, 1.0)):
        y = ol.equilibrium(**kw)
        d, E = y[0], y[2]
        assert E * math.sin(d) / 0.5 == pytest.approx(pm, rel=1e-9)
        assert E == pytest.approx(eq.u_f - 0.9 * (E - math.cos(d)) / 0.5, rel=1e-9)
        # the guess picks another root than the analytic delta_e = 0.4964 rad; less power, a smaller angle
        assert (d > eq.delta + 0.5) if "guess" in kw else (d < eq.delta)


def test_law_scales_are_at_the_designs_equilibrium_and_its_guard_is_singular():
    """The declared divisor's scale is |d(x_e)| of the nominal (design) equilibrium: the same whatever the plant;
    its guard reports ``singular``."""
    ref = ClosedLoop("immersion_invariance").law_scales()
    other = ClosedLoop("immersion_invariance", "measured", P, P.replace(X_L=0.3, P_m=0.9))
    assert other.law_scales() == ref and len(ref) == 1
    assert other.guards()[4].status == "singular"


def test_outputs_use_the_law_vector_given():
    """Seed-11 survivor ``outputs__mutmut_7``: the law's outputs are those of the ``pc`` given.  Under ``oracle``
    at (line open, P_m = 0.9) the commanded inputs are u_f = T'_0 v1, u_r = T_r v2 of the law evaluated by hand
    (``law_function()``) at the measured x and that stage's law vector, not at the pre-fault one."""
    loop = ClosedLoop("immersion_invariance", "oracle")
    st = network.line_open(P)
    pp, pc = loop.plant_vector(st, 0.9), loop.law_vector(st, 0.9)
    out = loop.outputs(Y, pp, pc)
    x = [out[n] for n in ("x1", "x2", "x3", "x4")]
    c = loop.controller
    v = c.law_function()(x, pc, c.gains.values())
    assert out["u_f_cmd"] == pytest.approx(P.T_d0 * v[0], rel=1e-12)
    assert out["u_r"] == pytest.approx(P.T_r * v[1], rel=1e-12)
    v0 = c.law_function()(x, loop.law_vector(), c.gains.values())
    assert out["u_f_cmd"] != pytest.approx(P.T_d0 * v0[0], rel=1e-6)  # the pre-fault law vector differs
