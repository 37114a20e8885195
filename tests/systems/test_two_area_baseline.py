"""The AVR + PSS baseline of the two-area system (smib_analysis.systems.two_area_baseline).

Expectations are independent of the code under test: the power flow's voltages, the open loop's eigenvalues."""

import dataclasses

import numpy as np
import pytest

pytestmark = pytest.mark.slow


def test_terminal_voltage_at_the_equilibrium_is_the_power_flow_voltage(system):
    from smib_analysis.systems.two_area_baseline import terminal_voltage_jacobian
    vt, _ = terminal_voltage_jacobian(system)
    gi = [system.case.bus_index(b) for b in system.case.gen_bus]
    assert np.allclose(vt, system.power_flow.v[gi], rtol=0, atol=1e-10)


def test_avr_pss_with_zero_gains_adds_only_its_own_poles(system):
    from smib_analysis.systems.two_area_baseline import KUNDUR_AVR_PSS, avr_pss_closed_loop
    from smib_analysis.systems.two_area_linear import open_loop_statespace
    g = dataclasses.replace(KUNDUR_AVR_PSS, K_A=1e-12, K_STAB=1e-12)
    ev = np.sort_complex(np.linalg.eigvals(avr_pss_closed_loop(system, g).A))
    ol = np.linalg.eigvals(open_loop_statespace(system).A)
    own = [-1 / g.T_R, -1 / g.T_w, -1 / g.T2, -1 / g.T4] * system.n
    want = np.sort_complex(np.concatenate([ol, own]))
    assert np.allclose(ev, want, atol=1e-5)
