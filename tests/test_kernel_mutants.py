"""Tests written for the surviving mutants of ``smib_analysis.kernel`` (tools/mutation.py, issue 27).

mutmut leaves the kernel's cached symbolic pieces alone (decorated); what it mutates is the option checks,
the keys, the composition of the compiled functions and the chain-rule Jacobian.  The expectations: model (1)
written out by hand with the stage's numbers, central differences, and the documented words.
"""

import math

import numpy as np
import pytest

from smib_analysis import network
from smib_analysis.closedloop import ClosedLoop
from smib_analysis.errors import SmibInputError
from smib_analysis.kernel import Kernel, ModelOptions, controller_key, kernel_for
from smib_analysis.parameters import PlantParameters

P = PlantParameters()  # D 0.2, H 5, T'_0 4, T_r 0.02, V 1, X_d 1.1, X'_d 0.2, X_T 0.1, X_L 0.2, B_L0 0.3, B_C 0.3
Y = (0.7, 0.3, 1.08, 0.36)


def _hand_plant(y, u, x_th, v_th, pm):
    """Model (1), default options (corrected lag, printed convention, paper E dynamics), stage (V_th, X_th)."""
    d, dw, E, BL = y
    x1 = 0.2 + 0.1
    p_E = E * v_th * math.sin(d) / (x1 + x_th - x1 * x_th * (BL - 0.3))
    M = 2 * 5.0 / (2 * math.pi * 60)
    i_d = (E - v_th * math.cos(d)) / (0.2 + 0.1 + x_th)
    return [dw, (pm - p_E - 0.2 * dw) / M, (-E - (1.1 - 0.2) * i_d + u[0]) / 4.0, (-(BL - 0.3) + u[1]) / 0.02]


@pytest.mark.parametrize("name", [None, "lqr"])
def test_compiled_plant_and_closed_rhs_against_model_1_by_hand(name):
    loop = ClosedLoop(name)
    fn = loop.functions()
    st = network.fault(P, 0.25)                      # X_th = 0.4 * 0.25 / 1.25 = 0.08, V_th = 0.2
    pp, pc = loop.plant_vector(st, 0.9), loop.law_vector(st, 0.9)
    u = (1.6, -0.05)
    np.testing.assert_allclose(fn.plant(Y, u, pp), _hand_plant(Y, u, 0.08, 0.2, 0.9), rtol=1e-12, atol=1e-12)
    uc = fn.control(Y, pp, pc, loop.k)
    if name is None:
        assert tuple(uc) == loop.k                   # the open loop applies its constant inputs
    np.testing.assert_allclose(fn.rhs(Y, pp, pc, loop.k), _hand_plant(Y, uc, 0.08, 0.2, 0.9), rtol=1e-12,
                               atol=1e-12)
    both = fn.rhs_diag(Y, pp, pc, loop.k)
    np.testing.assert_allclose(both, list(fn.rhs(Y, pp, pc, loop.k)) + list(fn.diag(Y, pp, pc, loop.k)),
                               rtol=1e-14, atol=1e-14)
    out = dict(zip(("x1", "x2", "x3", "x4", "u_f_cmd", "u_r"), fn.outputs(Y, pp, pc, loop.k)))
    assert (out["u_f_cmd"], out["u_r"]) == pytest.approx(tuple(uc), rel=1e-14, abs=1e-14)


# lqr and conventional: a law whose dv/dP_m reads neither x (lqr) nor the gains; immersion_invariance: one whose
# dv/dP_m depends on the state and on the gains (the chain rule must pass both)
@pytest.mark.parametrize("name", [None, "lqr", "conventional", "immersion_invariance"])
def test_jacobian_and_pm_derivative_against_central_differences(name):
    loop = ClosedLoop(name, "oracle")
    st = network.line_open(P)
    pm, h = 0.95, 1e-6
    pp, pc = loop.plant_vector(st, pm), loop.law_vector(st, pm)
    y = np.array(Y)
    J = loop.kernel.jacobian(y, pp, pc, loop.k)
    num = np.empty((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = h
        num[:, j] = (loop.rhs(y + e, pp, pc) - loop.rhs(y - e, pp, pc)) / (2 * h)
    np.testing.assert_allclose(J, num, rtol=1e-5, atol=1e-5)
    b = loop.kernel.pm_derivative(y, pp, pc, loop.k, law_sees=True)
    fd = (loop.rhs(y, loop.plant_vector(st, pm + h), loop.law_vector(st, pm + h))
          - loop.rhs(y, loop.plant_vector(st, pm - h), loop.law_vector(st, pm - h))) / (2 * h)
    np.testing.assert_allclose(b, fd, rtol=1e-5, atol=1e-5)
    # without the law's term: the plant's alone, 1/M = omega_s / (2 H) in the speed row
    b0 = loop.kernel.pm_derivative(y, pp, pc, loop.k, law_sees=False)
    np.testing.assert_allclose(b0, [0.0, 2 * math.pi * 60 / 10.0, 0.0, 0.0], rtol=1e-12, atol=1e-12)


def test_model_options_are_checked_by_name():
    assert ModelOptions() == ModelOptions("corrected", "printed", "paper")
    for kw, field in (({"lag": "backwards"}, "lag"), ({"convention": "inductive"}, "convention"),
                      ({"e_dynamics": "full"}, "e_dynamics")):
        with pytest.raises(SmibInputError) as exc:
            ModelOptions(**kw)
        assert exc.value.field == field
    ModelOptions("printed", "tcr_magnitudes", "network")  # every documented choice is accepted


def test_keys_name_the_law_the_measurement_source_and_the_options():
    from smib_analysis.controllers import get_controller
    c = get_controller("lqr")
    assert controller_key(None) == ("open_loop",)
    assert controller_key(c) == (type(c).__module__, type(c).__qualname__, repr(c))
    k = Kernel(c, "controller", ModelOptions("printed", "printed", "network"))
    assert k.key() == {"controller": list(controller_key(c)), "x_from": "controller",
                       "options": ["printed", "printed", "network"]}
    assert k.ctrl is c and k.x_from == "controller"


def test_kernel_for_shares_one_kernel_per_key_and_checks_x_from():
    o = ModelOptions()
    a = kernel_for(None, "plant", o)
    assert kernel_for(None, "plant", ModelOptions()) is a
    assert kernel_for(None, "controller", o) is not a
    assert (a.ctrl, a.x_from, a.options) == (None, "plant", o)
    with pytest.raises(SmibInputError) as exc:
        kernel_for(None, "sensor", o)
    assert exc.value.field == "x_from"
    with pytest.raises(SmibInputError) as exc:
        kernel_for(None, "plant", o)._module("fortran")
    assert exc.value.field == "backend"


def test_numba_kernel_equals_the_compiled_rhs_and_diagnostics():
    """The compiled lane's ``rhs_diag_into(y, pp, pc, k, out)``: the same numbers as the generated Python."""
    pytest.importorskip("numba")
    loop = ClosedLoop("immersion_invariance")
    st = network.fault(P, 0.25)
    pp, pc = loop.plant_vector(st, 0.9), loop.law_vector(st, 0.9)
    want = np.array(loop.functions().rhs_diag(Y, pp, pc, loop.k), float)
    assert want.size == 4 + 3 + loop.kernel.n_law_divisors
    out = np.full(want.size, np.nan)
    f = loop.kernel.numba_function()
    f(np.array(Y, float), np.array(pp, float), np.array(pc, float), np.array(loop.k, float), out)
    np.testing.assert_allclose(out, want, rtol=1e-12, atol=1e-12)


def test_the_module_symbols_y_and_pc_are_made_on_first_use():
    """The documented module attributes: ``Y`` the integrated states (delta, omega - omega_s, E, B_L), ``PC`` the
    controller's copy of every parameter symbol (one per PARAM_ORDER entry); other names fail."""
    from smib_analysis import kernel
    from smib_analysis import symbols as S
    assert len(kernel.Y) == 4 and kernel.Y[0] is S.delta and kernel.Y[2] is S.E and kernel.Y[3] is S.B_L
    assert len(kernel.PC) == len(S.PARAM_ORDER) and not set(kernel.PC) & set(S.PARAM_ORDER)  # copies, not the plant's
    with pytest.raises(AttributeError, match="no attribute 'Z'"):
        kernel.Z  # noqa: B018


class _Declared:
    """A stand-in for a declared law: it names its generated code by ``law_identity()``."""

    def __init__(self, gain):
        self.gain = gain

    def law_identity(self):
        return "law=sha256:0123456789abcdef"

    def __repr__(self):
        return f"_Declared(gain={self.gain})"


class _NotCallable:
    """``law_identity`` present but not a method: the key falls back to the repr, as for a built-in law."""

    law_identity = "not a method"

    def __repr__(self):
        return "_NotCallable()"


def test_controller_key_uses_a_declared_law_identity_else_the_repr():
    """The docstring of ``controller_key``: module, class and, for a controller that defines ``law_identity()``,
    that identity; else the repr.  Expected tuples typed from it, with this file's module and class names."""
    here = __name__
    assert controller_key(_Declared(1.0)) == (here, "_Declared", "law=sha256:0123456789abcdef")
    assert controller_key(_NotCallable()) == (here, "_NotCallable", "_NotCallable()")
    # a gain changed by the user (another repr) keeps the key, so the generated code is reused
    assert controller_key(_Declared(2.0)) == controller_key(_Declared(1.0))


def test_kernel_for_keys_on_the_controller():
    """Each law has its own kernel, holding that law (shared by the process: an equal controller made by an
    earlier test may be the one it holds); the same law gets the same kernel."""
    from smib_analysis.controllers import get_controller
    o = ModelOptions()
    c = get_controller("lqr")
    k = kernel_for(c, "plant", o)
    assert type(k.ctrl) is type(c) and repr(k.ctrl) == repr(c) and k is not kernel_for(None, "plant", o)
    assert kernel_for(get_controller("lqr"), "plant", o) is k   # an equal repr is the same law
