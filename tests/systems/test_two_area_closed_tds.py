"""The decentralised law (16) on the two-area system in the time domain (smib_analysis.systems.two_area_closed_tds)."""

import numpy as np
import pytest

from smib_analysis.systems import two_area_control as TC

pytestmark = pytest.mark.slow


def test_closed_loop_line_trip_settles_at_a_post_trip_equilibrium(system):
    from smib_analysis.systems import two_area_closed_tds as CT
    from smib_analysis.systems import two_area_tds as TD
    law = TC.DecentralisedLaw16(system, reference="machine", ref_machine=1, measurement="oracle")  # told of the trip
    run = CT.simulate_closed_loop(law, TD.line_trip_scenario(system.case, t_trip=0.5, t_end=8.0))
    assert run.status == "ok"
    pre = run.x[run.t <= 0.5]
    assert np.allclose(pre, system.equilibrium["x"], rtol=0, atol=1e-8)  # x_e is kept before the trip
    pp = system.parameter_vector(("Line_8",))
    # the stable closed loop comes to a synchronous motion on the post-trip network: equal angle rates
    # (a common frequency offset: no governor, D = 0), every other rate zero
    f = law.rhs(run.x[-1], pp)
    n = system.n
    assert np.ptp(f[:n]) < 1e-4 and np.max(np.abs(f[n:])) < 1e-3
    c = CT.coi_angles(run, system)
    assert np.allclose(c @ system.case.gen["M"], 0, atol=1e-9)
