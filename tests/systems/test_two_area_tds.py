"""The two-area system in the time domain (smib_analysis.systems.two_area_tds): equilibrium kept, tolerance
convergence, faults, ANDES's TDS.

Tests marked ``andes`` compare with ANDES 2.0 (extra ``validate``) and are skipped without it."""

import numpy as np
import pytest

from smib_analysis.errors import SmibInputError
from smib_analysis.systems import two_area_tds as TD


def _andes_difference(system, scenario, shifted, h):
    from smib_analysis.systems import andes_reference as R
    ta, da, _ = R.andes_tds(scenario, h)
    ev = np.array(scenario.times[1:])
    keep = np.min(np.abs(ta[:, None] - ev[None, :]), axis=1) > 1e-3
    r = TD.simulate_open_loop(system, shifted, t_out=ta[keep])
    ours = np.array([r.x[np.argmin(np.abs(r.t - t)), :4] for t in ta[keep]])
    return float(np.max(np.abs(ours - da[keep])))


def test_open_loop_run_stays_at_the_equilibrium_before_the_event(system):
    r = TD.simulate_open_loop(system, TD.line_trip_scenario(system.case, t_end=3.0))
    assert r.status == "ok"
    pre = r.t < 2.0
    assert np.max(np.abs(r.x[pre] - system.equilibrium["x"])) < 1e-9
    assert np.max(np.abs(r.x[~pre][-1, :4] - system.equilibrium["x"][:4])) > 1e-2  # the trip moves it


def test_engine_tolerance_converges(system):
    sc = TD.tie_fault_scenario(system.case, t_end=2.0)
    ref = TD.simulate_open_loop(system, sc, rtol=1e-12, atol=1e-13, method="DOP853")
    loose = TD.simulate_open_loop(system, sc, rtol=1e-7, atol=1e-9)
    tight = TD.simulate_open_loop(system, sc)
    e_loose = np.max(np.abs(loose.x[-1, :4] - ref.x[-1, :4]))
    e_tight = np.max(np.abs(tight.x[-1, :4] - ref.x[-1, :4]))
    assert e_tight < 1e-7 and e_tight < e_loose


@pytest.mark.parametrize("kwargs,needle", [
    ({"bus": 1, "circuit": "Line_11"}, "islands"),
    ({"bus": 8, "circuit": "Line_2"}, "a line at the fault bus 8"),
    ({"bus": 12}, "fault bus"),
    ({"t_fault": 1.0, "t_clear": 0.5}, "t_clear"),
])
def test_bad_fault_is_one_input_error(system, kwargs, needle):
    with pytest.raises(SmibInputError, match=needle):
        TD.tie_fault_scenario(system.case, **kwargs)


@pytest.mark.andes
@pytest.mark.slow
@pytest.mark.parametrize("kind", ["line trip", "tie fault"])
def test_delta_converges_to_andes_tds_as_its_step_shrinks(system, kind):
    from smib_analysis.systems.andes_reference import ANDES_EVENT_DELAY as d
    c = system.case
    if kind == "line trip":
        sc, shifted = (TD.line_trip_scenario(c, t_end=3.0), TD.line_trip_scenario(c, t_trip=2.0 + d, t_end=3.0))
    else:
        sc = TD.tie_fault_scenario(c, t_end=2.0)
        shifted = TD.tie_fault_scenario(c, t_fault=1.0 + d, t_clear=1.1 + d, t_end=2.0)
    exact = [_andes_difference(system, sc, sc, h) for h in (1 / 60, 1 / 240)]
    assert exact[1] < exact[0] < 5e-4  # smaller with ANDES's step, down to its event floor (~1e-4 rad)
    e = [_andes_difference(system, sc, shifted, h) for h in (1 / 60, 1 / 120, 1 / 240)]
    assert 3.0 < e[0] / e[1] and 3.0 < e[1] / e[2] and e[2] < 3e-5  # the trapezoidal rule's second order


def test_bus_voltages_at_the_equilibrium_are_the_power_flow(system):
    assert np.max(np.abs(system.bus_voltages(system.equilibrium["x"])[0] - system.power_flow.phasors)) < 1e-12
    x = system.equilibrium["x"].copy()
    x[-1] += 0.5  # the SVC away from B_C: the full network and the symbolic reduced one agree at its bus
    assert abs(abs(system.bus_voltages(x)[0][system.case.bus_index(8)]) - system.svc_voltage(x)) < 1e-12
