"""The two-area model (smib_analysis.systems.two_area_model): the equilibrium, the reduced network's SVC bus,
the Jacobian."""

import numpy as np
import pytest

from smib_analysis.errors import SmibInputError
from smib_analysis.systems.two_area import TwoAreaSystem


def test_equilibrium_from_the_power_flow_is_a_fixed_point_of_the_reduced_network(system):
    # the power flow (bus network, constant power) and the Kron-reduced network (loads as impedances,
    # machines behind x'_d) are two computations; they agree only if the reduction and the equilibrium are right
    assert np.max(np.abs(system.rhs(system.equilibrium["x"]))) < 1e-10


@pytest.mark.parametrize("bus", [7, 8])
def test_svc_bus_voltage_of_the_reduced_network_equals_the_power_flow(bus):
    s = TwoAreaSystem(svc_bus=bus)
    assert abs(s.svc_voltage() - s.power_flow.v[s.case.bus_index(bus)]) < 1e-12


def test_svc_node_voltage_solves_its_kcl_symbolically():
    import sympy as sp

    from smib_analysis.systems import two_area_model as TM
    kcl = TM.network_equations(2)["kcl"]
    assert [sp.simplify(sp.together(k)) for k in kcl] == [0, 0]


def test_jacobian_equals_central_differences(system):
    x0, u0 = system.equilibrium["x"], system.equilibrium["u"]
    A, B = system.jacobians()
    rng = np.random.default_rng(1)
    x = x0 + 1e-2 * rng.standard_normal(x0.size)  # away from the equilibrium: every term counts
    A, B = system.jacobians(x, u0)
    h = 1e-6
    fd = np.column_stack([(system.rhs(x + h * e, u0) - system.rhs(x - h * e, u0)) / (2 * h)
                          for e in np.eye(x.size)])
    assert np.max(np.abs(A - fd)) < 1e-5 * max(1.0, np.max(np.abs(A)))
    fdu = np.column_stack([(system.rhs(x, u0 + h * e) - system.rhs(x, u0 - h * e)) / (2 * h)
                           for e in np.eye(u0.size)])
    assert np.max(np.abs(B - fdu)) < 1e-6 * max(1.0, np.max(np.abs(B)))


@pytest.mark.parametrize("bus,what", [(1, "slack"), (11, "a bus of the case"), (7.0, "a bus of the case")])
def test_bad_svc_bus_is_one_input_error(bus, what):
    with pytest.raises(SmibInputError, match=what):
        TwoAreaSystem(svc_bus=bus)
