"""Tests written for the surviving mutants of ``smib_analysis.model`` (tools/mutation.py, issue 27).

mutmut mutates only the undecorated functions of the module: ``transfer_reactance``, ``electrical_power`` and
``svc_bus_voltage``.  Each is checked under both SVC conventions against a phasor solution of the one-line
diagram written out here with complex numbers (EMF behind ``X_1``, shunt ``j B_sh`` at the SVC bus, ``X_2`` to
the infinite bus), and for the refusal of an unknown convention.
"""

import cmath

import pytest

from smib_analysis import model
from smib_analysis import symbols as S
from smib_analysis.errors import SmibInputError

# X_1 = X'_d + X_T = 0.25 + 0.1, X_2 = X_L = 0.4; delta = 0.9 rad, E = 1.15, V = 1.02, B_L = 0.5, B_C = 0.2
VALS = {S.X_dp: 0.25, S.X_T: 0.1, S.X_L: 0.4, S.delta: 0.9, S.E: 1.15, S.V: 1.02, S.B_L: 0.5, S.B_C: 0.2}
B_SH = {"printed": 0.5 - 0.2, "tcr_magnitudes": 0.2 - 0.5}


def _phasor(b_sh):
    x1, x2, v = 0.35, 0.4, 1.02
    e = 1.15 * cmath.exp(0.9j)
    vm = (e / (1j * x1) + v / (1j * x2)) / (1 / (1j * x1) + 1 / (1j * x2) + 1j * b_sh)   # KCL at the SVC bus
    i = (e - vm) / (1j * x1)
    return (e * i.conjugate()).real, abs(vm), x1 + x2 - x1 * x2 * b_sh


def _num(expr):
    assert expr.free_symbols <= set(VALS), expr.free_symbols
    return float(expr.subs(VALS))


@pytest.mark.parametrize("convention", ["printed", "tcr_magnitudes"])
def test_network_functions_against_a_phasor_solution(convention):
    p_e, v_t, x_eq = _phasor(B_SH[convention])
    assert _num(model.transfer_reactance(convention)) == pytest.approx(x_eq, rel=1e-13)
    assert _num(model.electrical_power(convention)) == pytest.approx(p_e, rel=1e-12)
    assert _num(model.svc_bus_voltage(convention)) == pytest.approx(v_t, rel=1e-12)
    # P_E = E V sin(delta) / X_eq: the transfer reactance is the one of the power
    assert p_e == pytest.approx(1.15 * 1.02 * cmath.sin(0.9).real / x_eq, rel=1e-12)


def test_the_default_convention_is_the_printed_one():
    p_e, v_t, x_eq = _phasor(0.5 - 0.2)
    assert _num(model.transfer_reactance()) == pytest.approx(x_eq, rel=1e-13)
    assert _num(model.electrical_power()) == pytest.approx(p_e, rel=1e-12)
    assert _num(model.svc_bus_voltage()) == pytest.approx(v_t, rel=1e-12)


@pytest.mark.parametrize("fn", [model.transfer_reactance, model.electrical_power, model.svc_bus_voltage])
def test_an_unknown_convention_is_refused_by_name(fn):
    with pytest.raises(SmibInputError) as exc:
        fn("inductive")
    assert exc.value.field == "convention" and exc.value.value == "inductive"
    assert "printed" in exc.value.allowed and "tcr_magnitudes" in exc.value.allowed
