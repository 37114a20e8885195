"""Singular sets and solver failures end a simulation with a clear status, never a traceback or NaN.

Singular sets of the derived model (3)-(6): ``g31 = V sin(x1 + delta_e)/X'_dSigma`` vanishes at
``sin(delta) = 0``; ``g42 = X_L (X'_d + X_T) (x3 + x4)^2 / (x3 X'_dSigma)`` vanishes at
``x3 + x4 = 0`` (and is unbounded at ``x3 = 0``).  :mod:`smib_analysis.simulate` stops at
``delta`` within :data:`~smib_analysis.closedloop.DELTA_MARGIN` of 0 or pi (``lost_synchronism``)
and at ``|x3|`` or ``|x3 + x4|`` below :data:`~smib_analysis.closedloop.POWER_EPS` (``singular``).
"""

import dataclasses
import math

import numpy as np
import pytest
import sympy as sp

import smib_analysis.closedloop as CL
import smib_analysis.simulate as sim
from smib_analysis.closedloop import ClosedLoop
from smib_analysis import model
from smib_analysis import symbols as S
from smib_analysis.controllers import REGISTRY, get_controller
from smib_analysis.errors import SmibInputError
from smib_analysis.parameters import PlantParameters
from smib_analysis.scenarios import Event, Scenario, get_case

P = PlantParameters()
ARRAYS = ("t", "states", "x", "u_f", "u_f_cmd", "u_r", "P_E", "P_e", "P_svc", "V_t")


def assert_all_finite(r):
    bad = [k for k in ARRAYS if not np.all(np.isfinite(getattr(r, k)))]
    assert bad == [], f"non-finite values in {bad} ({r.status}: {r.message})"


def test_derived_g31_g42_vanish_on_the_documented_singular_set():
    _, g = model.derived_fg()
    x1, x2, x3, x4 = S.X
    g31, g42 = g[2, 0], g[3, 1]
    assert sp.simplify(g31.subs(x1, -S.delta_e)) == 0
    assert sp.simplify(g31.subs(x1, sp.pi - S.delta_e)) == 0
    assert sp.simplify(g42.subs(x4, -x3)) == 0
    # hand form of g42 (derived from P_svc = P_E - P_e and dB_L/dt = u_r/T_r + ...)
    hand = S.X_L * (S.X_dp + S.X_T) * (x3 + x4) ** 2 / (x3 * (S.X_dp + S.X_T + S.X_L))
    assert sp.simplify(S.expand_definitions(g42) - hand) == 0


def test_law16_input_grows_like_the_inverse_of_g42_near_x3_plus_x4_zero():
    u = get_controller("backstepping_like").numeric_law(P)
    x3 = 0.8
    vals = [abs(u((0.1, 0.0, x3, -x3 + eps))[1]) for eps in (1e-2, 1e-3, 1e-4)]
    # v2 = (...)/g42 with g42 ~ (x3 + x4)^2: a factor 10 closer multiplies |v2| by about 100
    assert 50 < vals[1] / vals[0] < 200 and 50 < vals[2] / vals[1] < 200


def test_law16_at_sin_delta_zero_is_not_finite():
    """At g31 = 0 the law is undefined; the simulator's catch list covers what the compiled law does."""
    u = get_controller("backstepping_like").numeric_law(P)
    try:
        v = u((-P.delta_e, 0.0, 0.0, 0.0))
    except (ZeroDivisionError, ValueError, OverflowError):
        return
    assert not all(math.isfinite(float(c)) for c in v)


BOLTED_AT_SVC_BUS = Scenario("bolted at the SVC bus", (Event(0.5, "fault", (("location", 0.0),)),), t_end=2.0)
CLOSE_IN = Scenario("close-in fault", (Event(0.5, "fault", (("location", 0.05),)),), t_end=3.0)


@pytest.mark.parametrize("name", sorted(REGISTRY))
def test_bolted_fault_at_the_svc_bus_stops_at_the_singular_set(name):
    """V_th = 0: the measured x3 = x3 + x4 = 0 exactly at the fault; the run stops there."""
    r = sim.simulate(BOLTED_AT_SVC_BUS, name, measurement="measured")
    assert r.status == "singular", r.message
    assert r.t_stop == pytest.approx(0.5)
    assert "singular set" in r.message and f"{CL.POWER_EPS:g}" in r.message and "'fault'" in r.message
    assert_all_finite(r)


def test_close_in_fault_drives_delta_to_pi_and_stops_with_lost_synchronism():
    r = sim.simulate(CLOSE_IN, "backstepping_like", measurement="measured")
    assert r.status == "lost_synchronism", r.message
    assert r.states[-1, 0] == pytest.approx(math.pi - CL.DELTA_MARGIN, abs=1e-6)
    assert "loss of synchronism" in r.message and "'fault'" in r.message
    assert 0.5 < r.t_stop < 3.0 and f"{r.t_stop:.6g}" in r.message
    assert_all_finite(r)


def test_open_loop_has_no_controller_singular_event():
    r = sim.simulate(BOLTED_AT_SVC_BUS, None)
    assert r.status == "lost_synchronism" and r.ok is False
    assert_all_finite(r)


# -------------------------------------------------------------- solver failures
def _patched_plant(monkeypatch, wrap):
    """Replace the open loop's compiled right-hand side ``rhs(y, pp, pc, k)`` by ``wrap(rhs)``."""
    kernel = ClosedLoop(None).kernel
    orig = kernel.compiled("math")
    patched = dataclasses.replace(orig, rhs=wrap(orig.rhs))
    real = type(kernel).compiled
    monkeypatch.setattr(type(kernel), "compiled",
                        lambda self, backend="math": patched if self is kernel and backend == "math"
                        else real(self, backend))


def _delta_crossing(level):
    """Time (s) at which delta first exceeds ``level`` in the unpatched open-loop Case 1."""
    r = sim.simulate(get_case("1", t_end=3.0), None)
    i = int(np.argmax(r.states[:, 0] > level))
    assert i > 0
    return float(np.interp(level, r.states[i - 1:i + 1, 0], r.t[i - 1:i + 1]))


@pytest.mark.parametrize("method", ["LSODA", "RK45"])
def test_nan_derivative_is_reported_with_stage_time_and_reason(monkeypatch, method):
    level = P.delta_e + 0.1
    t_cross = _delta_crossing(level)
    assert 0.5 < t_cross < 1.0  # during the fault

    def wrap(orig):
        def rhs(y, pp, pc, k):
            return [math.nan] * 4 if y[0] > level else orig(y, pp, pc, k)
        return rhs
    _patched_plant(monkeypatch, wrap)
    r = sim.simulate(get_case("1", t_end=3.0), None, method=method)
    assert r.status == "failed"
    assert "non-finite" in r.message and "'fault'" in r.message
    assert r.t_stop == pytest.approx(t_cross, abs=0.02), r.message
    assert f"{r.t_stop:.6g}" in r.message
    assert_all_finite(r)


@pytest.mark.parametrize("method", ["LSODA", "RK45", "Radau"])
def test_finite_time_blow_up_is_reported_near_the_blow_up_time(monkeypatch, method):
    """dE/dt = 100 E^2 blows up at t* = 1/(100 E0): the step size collapses or the state overflows."""
    t_star = 1.0 / (100.0 * P.equilibrium().E)

    def wrap(orig):
        def rhs(y, pp, pc, k):
            dy = list(orig(y, pp, pc, k))
            dy[2] = 100.0 * min(y[2], 1e150) ** 2
            return dy
        return rhs
    y0 = ClosedLoop(None).equilibrium()  # before the patch: the patched plant has no equilibrium
    _patched_plant(monkeypatch, wrap)
    r = sim.simulate(Scenario("quiet", (), 1.0), None, method=method, y0=y0)
    assert r.status == "failed"
    assert "'prefault'" in r.message
    assert "integrator failed" in r.message or "non-finite" in r.message
    assert r.t_stop == pytest.approx(t_star, rel=0.05), r.message
    assert_all_finite(r)


@pytest.mark.parametrize("method", ["LSODA", "RK45"])
def test_absurd_tolerance_runs_without_traceback(method):
    """atol far below machine precision with the tightest accepted rtol: the integrator copes or reports failure."""
    r = sim.simulate(Scenario("step", (Event(0.1, "set_pm", (("factor", 1.2),)),), 0.3), "backstepping_like",
                     rtol=sim.MIN_RTOL, atol=1e-20, method=method)
    assert r.status in ("ok", "failed"), r.message
    assert_all_finite(r)


def test_rtol_below_scipy_floor_is_refused_not_clipped():
    """SciPy would raise rtol = 1e-18 to 2.2e-14 without saying so: refuse it instead."""
    with pytest.raises(SmibInputError, match="rtol"):
        sim.simulate(Scenario("step", (Event(0.1, "set_pm", (("factor", 1.2),)),), 0.3), "backstepping_like",
                     rtol=1e-18)


# ------------------------------------------------------------------ declared divisors of a law
def test_ii_finite_escape_stops_as_singular_not_as_a_crawl():
    """Case 1, oracle: the I&I law's divisor dV_t/dx3|s tends to 0 while x3 runs off (u_f ~ 1e5 pu).

    Without the declared-divisor event the run ends 'failed' (evaluation budget) at ~1.0786 s."""
    r = sim.simulate("1", "immersion_invariance", measurement="oracle")
    assert r.status == "singular", r.message
    assert "dV_t/dx3" in r.message and "line_open" in r.message
    assert 1.0 < r.t_stop < 1.0786
    assert_all_finite(r)


def test_laws_without_extra_divisors_declare_none():
    assert get_controller("backstepping_like").denominator_function() is None
    ii = get_controller("immersion_invariance")
    (name, _), = ii.singular_denominators()
    p = PlantParameters()
    val = ii.denominator_function()(p.equilibrium().x, S.parameter_vector(p), ii.gains.values())[0]
    assert "dV_t/dx3" in name and val < 0  # negative on D (controllers/immersion_invariance.py)
