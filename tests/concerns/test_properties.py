"""Property tests (hypothesis) over random valid plant parameters, gains and points of D.

(a) the linearised closed loop of law (16) has the characteristic polynomial of the z-matrix
    ``A = [[-c1,1,0,0],[-1,-1,1,1],[0,-1,-c2,0],[0,-1,0,-c3]]`` (depends on c1..c3 only);
(b) every registry controller's compiled law equals its symbolic law evaluated by SymPy;
(c) the Lyapunov identities: ``dV/dt = grad V . (f + g u)`` (evaluated numerically from the
    derived f, g and the compiled law) equals the claimed rate for law (16), the consistent
    backstepping and the I&I reconstruction; for the printed backstepping law (19) the printed
    claim ``-sum c_i e_i^2`` does NOT hold and the hand-derived actual rate does;
(d) the equilibrium of :class:`PlantParameters` is an equilibrium of the physical model (1).
"""

import math
from functools import lru_cache

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smib_analysis import model
from smib_analysis import symbols as S
from smib_analysis.codegen import compile_expressions
from smib_analysis.controllers import REGISTRY, get_controller
from smib_analysis.errors import SmibInputError
from smib_analysis.parameters import PlantParameters

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow], derandomize=True)


def _f(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


params_st = st.builds(
    PlantParameters,
    f=st.sampled_from([50.0, 60.0]), D=_f(0.0, 2.0), H=_f(1.0, 10.0), T_d0=_f(1.0, 10.0), T_r=_f(0.01, 0.5),
    V_inf=_f(0.9, 1.1), X_d=_f(0.8, 2.0), X_d_prime=_f(0.1, 0.4), X_T=_f(0.0, 0.2), X_L=_f(0.1, 0.8),
    delta_e=_f(0.1, 1.4), P_m=_f(0.2, 1.5), B_L0=_f(0.0, 0.5), B_C=_f(0.0, 0.5))
gain_st = _f(0.5, 30.0)


@st.composite
def points_of_d(draw, p):
    """``x`` with ``0.05 < x1 + delta_e < pi/2 - 0.05``, ``x3 > 0``, ``x3 + x4 > 0`` (where g31, g42 != 0)."""
    delta = draw(_f(0.05, math.pi / 2 - 0.05))
    x3 = draw(_f(0.1, 2.0))
    return (delta - p.delta_e, draw(_f(-5.0, 5.0)), x3, draw(_f(-0.5 * x3, 0.5 * x3)))


def _random_gains(ctrl_cls, draw):
    gt = ctrl_cls.gains_type
    try:
        import dataclasses
        names = [fl.name for fl in dataclasses.fields(gt)]
        return gt(**{n: draw(gain_st) for n in names})
    except (SmibInputError, TypeError):
        return None


# --------------------------------------------------------------------- (a)
@settings(max_examples=25, **SETTINGS)
@given(p=params_st, c=st.tuples(gain_st, gain_st, gain_st))
def test_law16_closed_loop_polynomial_depends_on_gains_only(p, c):
    from smib_analysis.controllers import BacksteppingLikeGains
    from smib_analysis.linear import closed_loop_statespace

    ctrl = get_controller("backstepping_like", BacksteppingLikeGains(*c))
    A = np.asarray(closed_loop_statespace(ctrl, p).A)
    c1, c2, c3 = c
    Az = np.array([[-c1, 1, 0, 0], [-1, -1, 1, 1], [0, -1, -c2, 0], [0, -1, 0, -c3]], dtype=float)
    got, want = np.poly(A), np.poly(Az)
    assert np.allclose(got, want, rtol=1e-7, atol=1e-9 * np.abs(want).max()), (got, want)


# --------------------------------------------------------------------- (b)
@lru_cache(maxsize=None)
def _symbolic_law(name):
    return get_controller(name).law()


@pytest.mark.parametrize("name", sorted(REGISTRY))
@settings(max_examples=8, **SETTINGS)
@given(data=st.data())
def test_numeric_law_equals_symbolic_law(name, data):
    p = data.draw(params_st)
    x = data.draw(points_of_d(p))
    cls = REGISTRY[name]
    gains = _random_gains(cls, data.draw) if name in ("backstepping_like", "backstepping",
                                                       "backstepping_consistent", "immersion_invariance") else None
    ctrl = get_controller(name, gains)
    num = ctrl.numeric_law(p)(x)
    law = _symbolic_law(name)
    sub = {**S.parameter_values(p), **ctrl.gains.substitution(), **dict(zip(S.X, x))}
    sym = [complex(sp.N(S.expand_definitions(e).xreplace(sub), 30)) for e in law]
    for a, b in zip(num, sym):
        assert abs(b.imag) <= 1e-9 * max(1.0, abs(b.real))
        assert a == pytest.approx(b.real, rel=1e-8, abs=1e-8)


# --------------------------------------------------------------------- (c)
@lru_cache(maxsize=None)
def _fg_function():
    f, g = model.derived_fg()
    exprs = sp.ImmutableMatrix([S.expand_definitions(e) for e in list(f) + list(g)])
    return compile_expressions(exprs, [S.X, S.PARAM_ORDER], "math")


@lru_cache(maxsize=None)
def _rate_functions(name, which):
    ctrl = get_controller(name)
    V = S.expand_definitions(ctrl.lyapunov())
    grad = sp.ImmutableMatrix([sp.diff(V, xi) for xi in S.X])
    if which == "claim":
        rate = ctrl.lyapunov_rate_claim()
    else:  # the hand-derived actual rate of the printed Appendix law (H2, controllers/backstepping.py)
        from smib_analysis.controllers.backstepping import actual_rate
        rate = actual_rate("printed")
    rate = sp.ImmutableMatrix([S.expand_definitions(rate)])
    args = [S.X, S.PARAM_ORDER, ctrl.gain_symbols]
    return compile_expressions(grad, args, "math"), compile_expressions(rate, args, "math")


def _vdot(name, p, x, gains):
    ctrl = get_controller(name, gains)
    pv, k = S.parameter_vector(p), gains.values()
    fg = _fg_function()(x, pv)
    f, g = fg[:4], np.reshape(fg[4:], (4, 2))
    u = ctrl.law_function()(x, pv, k)
    xdot = np.asarray(f) + g @ np.asarray(u)
    grad_fn, rate_fn = _rate_functions(name, "claim")
    return float(np.dot(grad_fn(x, pv, k), xdot)), xdot, grad_fn(x, pv, k)


CLAIM_HOLDS = ["backstepping_like", "backstepping_consistent", "immersion_invariance"]


@pytest.mark.parametrize("name", CLAIM_HOLDS)
@settings(max_examples=25, **SETTINGS)
@given(data=st.data())
def test_lyapunov_claim_holds(name, data):
    p = data.draw(params_st)
    x = data.draw(points_of_d(p))
    gains = _random_gains(REGISTRY[name], data.draw)
    vdot, xdot, grad = _vdot(name, p, x, gains)
    claim = _rate_functions(name, "claim")[1](x, S.parameter_vector(p), gains.values())[0]
    scale = float(np.abs(np.asarray(grad) * xdot).sum()) + abs(claim) + 1e-12
    assert claim < 0.0
    assert abs(vdot - claim) <= 1e-8 * scale, (vdot, claim)


@settings(max_examples=25, **SETTINGS)
@given(data=st.data())
def test_printed_backstepping_claim_fails_and_actual_rate_holds(data):
    p = data.draw(params_st)
    x = data.draw(points_of_d(p))
    gains = _random_gains(REGISTRY["backstepping"], data.draw)
    pv, k = S.parameter_vector(p), gains.values()
    vdot, xdot, grad = _vdot("backstepping", p, x, gains)
    scale = float(np.abs(np.asarray(grad) * xdot).sum()) + 1e-12
    actual = _rate_functions("backstepping", "actual")[1](x, pv, k)[0]
    claim = _rate_functions("backstepping", "claim")[1](x, pv, k)[0]
    assert abs(vdot - actual) <= 1e-8 * (scale + abs(actual))
    # claim - actual = -(c2 - c2/M) e2^2: differs unless e2 = 0 (M = 2H/omega_s << 1 here)
    from smib_analysis.controllers.backstepping import errors
    e2 = float(compile_expressions(sp.ImmutableMatrix([S.expand_definitions(errors("printed")[1])]),
                                   [S.X, S.PARAM_ORDER, get_controller("backstepping").gain_symbols],
                                   "math")(x, pv, k)[0])
    expected_gap = -(gains.c2 - gains.c2 / p.M) * e2 ** 2
    assert claim - actual == pytest.approx(expected_gap, rel=1e-7, abs=1e-9 * (scale + abs(actual)))
    if abs(e2) > 1e-3:
        assert abs(vdot - claim) > 1e-6 * (scale + abs(claim))


# --------------------------------------------------------------------- (d)
@lru_cache(maxsize=None)
def _physical_rhs():
    return compile_expressions(model.physical_rhs(), [S.PHYS, (S.u_f, S.u_r), S.PARAM_ORDER], "math")


@settings(max_examples=60, **SETTINGS)
@given(p=params_st)
def test_equilibrium_is_an_equilibrium_of_the_physical_model(p):
    eq = p.equilibrium()
    r = _physical_rhs()(eq.physical, (eq.u_f, eq.u_r), S.parameter_vector(p))
    assert max(abs(v) for v in r) < 1e-10, r
    assert 0.0 < eq.delta < math.pi / 2 and eq.E > 0.0
    # x_e = (0, 0, P_m, 0) through the state map (2)
    xe = [float(sp.N(S.expand_definitions(e).xreplace({**S.parameter_values(p),
                                                        **dict(zip(S.PHYS, eq.physical))})))
          for e in model.state_map()]
    assert np.allclose(xe, [0.0, 0.0, p.P_m, 0.0], atol=1e-12)
