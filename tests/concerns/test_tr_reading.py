"""What does and does not depend on the T_r reading (the facts stated in smib_analysis.parameters.DEFAULT_TR_READING)."""

import numpy as np
import pytest

from smib_analysis.closedloop import ClosedLoop
from smib_analysis.parameters import PlantParameters
from smib_analysis.simulate import simulate

P1, P2 = PlantParameters.paper("first"), PlantParameters.paper("second")


def _diff(case, ctrl, meas, t_end=4.0):
    a = simulate(case, ClosedLoop(ctrl, meas, P1), t_end=t_end)
    b = simulate(case, ClosedLoop(ctrl, meas, P2), t_end=t_end)
    n = min(len(a.t), len(b.t))
    return a, b, float(np.max(np.abs(a.states[:n] - b.states[:n])))


@pytest.mark.parametrize("meas", ["nominal", "oracle"])
def test_law16_states_do_not_depend_on_tr_under_nominal_and_oracle(meas):
    for case in ("1", "2"):
        a, b, d = _diff(case, "backstepping_like", meas)
        assert a.status == b.status == "ok" and d < 2e-7


def test_law16_states_depend_on_tr_under_measured_once_the_network_changes():
    a, b, d = _diff("1", "backstepping_like", "measured")
    assert a.status == "ok" and b.status == "resonance"          # completes at 0.2 s, not at 0.02 s
    assert b.t_stop == pytest.approx(1.305, abs=2e-3) and float(np.max(a.delta)) == pytest.approx(0.876, abs=2e-3)
    assert d > 1.0
    _, _, d2 = _diff("2", "backstepping_like", "measured")     # pre-fault network throughout: independent
    assert d2 < 1e-7
    a, b, d3 = _diff("1", "backstepping", "measured")            # law (19) completes at both, states differ
    assert a.status == b.status == "ok" and 0.1 < d3 < 1.0


def test_open_loop_trajectories_do_not_depend_on_tr():
    _, _, d = _diff("1", None, "measured")
    assert d == 0.0


def test_closed_loop_poles_do_not_depend_on_tr_but_the_open_loop_svc_pole_does():
    from smib_analysis.pipeline import linear_analysis
    m1, _ = linear_analysis(P1, ["backstepping_like"])
    m2, _ = linear_analysis(P2, ["backstepping_like"])
    assert np.allclose(np.sort_complex(m1["backstepping_like"].eigenvalues),
                       np.sort_complex(m2["backstepping_like"].eigenvalues), atol=1e-9)
    assert np.allclose(np.sort(m1["backstepping_like"].eigenvalues.real), [-10, -10, -9.6533119, -1.3466881],
                       atol=1e-6)
    for p, m in ((P1, m1), (P2, m2)):
        assert np.min(np.abs(m["open_loop"].eigenvalues + 1.0 / p.T_r)) < 1e-9
