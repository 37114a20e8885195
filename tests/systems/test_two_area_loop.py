"""The two-area loop on the package's lanes (systems/two_area_loop.py, engines/compiled.py at n states), its
spec (spec.LoopSpec system="two-area"), the tie-fault CCT and clearing sweep (systems/tie_fault_cct.py), and
``cct`` / ``sweep --system two-area``."""

import json
import pickle

import numpy as np
import pytest

from tests.helpers import run_cli
from smib_analysis.errors import SmibInputError
from smib_analysis.spec import LoopSpec
from smib_analysis.systems import two_area_tds as TD
from smib_analysis.systems.two_area import TwoAreaSystem
from smib_analysis.systems.two_area_loop import SYNC_LIMIT, TwoAreaLoop

pytest.importorskip("numba")


@pytest.fixture(scope="module")
def system():
    return TwoAreaSystem()


@pytest.fixture(scope="module")
def loop(system):
    return TwoAreaLoop(system)


def test_compiled_lane_meets_its_tolerance_on_the_tie_fault(system, loop):
    sc = TD.tie_fault_scenario(system.case, t_end=4.0)
    ref = TD.simulate_open_loop(system, sc, rtol=1e-12, atol=1e-13, method="DOP853")
    run = TD.simulate_open_loop(system, sc, method="DOPRI5", tol=1e-8, loop=loop)
    assert run.status == "ok" and run.t.shape == ref.t.shape
    np.testing.assert_array_equal(run.t, ref.t)  # the same grid, each stage change twice
    assert np.max(np.abs(run.x[:, :4] - ref.x[:, :4])) < 1e-6
    np.testing.assert_allclose(run.v_bus, ref.v_bus, atol=1e-6)


def test_both_lanes_stop_at_the_same_loss_of_synchronism(system, loop):
    sc = TD.tie_fault_scenario(system.case, t_clear=1.8, t_end=6.0)
    a = TD.simulate_open_loop(system, sc, rtol=1e-10, atol=1e-12)
    b = TD.simulate_open_loop(system, sc, method="DOPRI5", tol=1e-9, loop=loop)
    assert a.status == b.status == "lost_synchronism"
    assert abs(a.t[-1] - b.t[-1]) < 1e-5
    coi = b.delta_coi(system.case.gen["M"])
    assert np.max(np.abs(coi[-1])) == pytest.approx(SYNC_LIMIT, abs=1e-6)
    assert "loss of synchronism: machine" in b.message and "post-fault" in b.message


def test_bus_voltages_of_many_samples_equal_one_at_a_time(system):
    x = np.tile(system.equilibrium["x"], (3, 1))
    x[:, -1] += [0.0, 0.05, -0.05]
    many = system.bus_voltages(x, ("Line_4",))
    for r in range(3):
        np.testing.assert_allclose(many[r], system.bus_voltages(x[r], ("Line_4",))[0], rtol=0, atol=1e-14)


def test_spec_builds_the_two_area_loops():
    s = LoopSpec(system="two-area", system_options={"svc_bus": 7})
    assert s == LoopSpec(system="two-area", system_options=(("svc_bus", 7),))
    assert pickle.loads(pickle.dumps(s)) == s and hash(s) == hash(pickle.loads(pickle.dumps(s)))
    loop = s.build()
    assert isinstance(loop, TwoAreaLoop) and loop.law is None and loop.system.svc_bus == 7
    assert loop.name == "open-loop"
    assert LoopSpec(system="two-area", tr_reading="first").build().system.T_r == 0.2


@pytest.mark.parametrize("bad", [dict(controller="lqr"), dict(measurement="nominal"), dict(limits=True),
                                 dict(system_options={"H": 3.0}), dict(gains=1.0)])
def test_spec_refuses_smib_choices_on_two_area(bad):
    with pytest.raises(SmibInputError):
        LoopSpec(**dict(dict(system="two-area"), **bad)).build()


def test_spec_refuses_system_options_on_the_smib():
    with pytest.raises(SmibInputError):
        LoopSpec(system_options={"svc_bus": 7})


def test_open_loop_tie_fault_cct_is_bracketed(loop):
    from smib_analysis.systems.tie_fault_cct import tie_fault_cct
    r = tie_fault_cct(loop, resolution=0.01)
    assert not r.censored and 0.3 < r.cct < 0.8 and "loss of synchronism" in r.reason
    # bracketing: stable just below, unstable just above
    sc = TD.tie_fault_scenario(loop.system.case, t_clear=1.0 + r.cct, t_end=10.0)
    assert TD.run_loop(loop, sc, method="DOPRI5", tol=1e-8, voltages=False).status == "ok"
    sc = TD.tie_fault_scenario(loop.system.case, t_clear=1.0 + r.cct + 0.011, t_end=10.0)
    assert TD.run_loop(loop, sc, method="DOPRI5", tol=1e-8, voltages=False).status == "lost_synchronism"


def test_cli_cct_and_sweep_on_two_area(capsys):
    code, out, err = run_cli(["cct", "--system", "two-area", "--controller", "open-loop", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert set(d) == {"open-loop"} and 0.3 < d["open-loop"]["cct"] < 0.8
    code, out, err = run_cli(["sweep", "--system", "two-area", "--study", "clearing", "--n", "3", "--controller",
                              "open-loop", "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["last_stable"]["open-loop"]["runs"] == 3


@pytest.mark.parametrize("argv", [
    ["cct", "--system", "two-area", "--controller", "lqr"],
    ["cct", "--system", "two-area", "--lambda", "0.3"],
    ["cct", "--system", "two-area", "--measurement", "oracle"],
    ["cct", "--svc-bus", "7"],
    ["sweep", "--system", "two-area"],
    ["sweep", "--system", "two-area", "--study", "clearing", "--n", "1"],
    ["sweep", "--study", "clearing"],
])
def test_cli_two_area_bad_inputs_are_one_line(argv, capsys):
    code, out, err = run_cli(argv, capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err


def test_compiled_lane_ends_at_the_stop_state_with_grid_samples_in_the_step():
    """The stop sample is the located crossing, not the last output sample before it (a fine grid)."""
    from smib_analysis import closedloop as CL
    from smib_analysis.engines import integrate
    loop = LoopSpec(None).build()
    y0 = loop.equilibrium() + np.array([0.5, 20.0, 0.0, 0.0])
    r = integrate(loop, "1", y0=y0, method="DOPRI5", backend="compiled", dt_out=1e-3, outputs=False)
    assert r.status == "lost_synchronism"
    assert r.column("delta")[-1] == pytest.approx(np.pi - CL.DELTA_MARGIN, abs=1e-9)


def test_batch_engine_runs_two_area_lanes_at_once(system, loop):
    """NumPy lanes at n states: each lane as the compiled lane (the same method), stops at their step's end."""
    scs = [TD.tie_fault_scenario(system.case, t_clear=1.0 + tc, t_end=4.0) for tc in (0.1, 1.5)]
    runs = TD.run_batch(loop, scs, tol=1e-9, voltages=False)
    ok = TD.run_loop(loop, scs[0], method="DOPRI5", tol=1e-9, voltages=False)
    assert [r.status for r in runs] == ["ok", "lost_synchronism"]
    assert np.max(np.abs(runs[0].x[-1, :4] - ok.x[-1, :4])) < 1e-6
    lost = TD.run_loop(loop, scs[1], method="DOPRI5", tol=1e-9, voltages=False)
    assert abs(runs[1].t[-1] - lost.t[-1]) < 0.05


@pytest.mark.slow
def test_compiled_lane_runs_the_decentralised_law(system):
    """Law (16) composed into the generated kernel: the compiled lane agrees with the SciPy lane (law and plant
    evaluated separately), and the spec's loop is the same loop."""
    from smib_analysis.systems import two_area_closed_tds as CT
    from smib_analysis.systems.two_area_control import DecentralisedLaw16
    sc = TD.line_trip_scenario(system.case, t_trip=0.5, t_end=3.0)
    # measured: the law's local models nominal (intact network) after the trip; COI angles leave x_e unstable
    # and both lanes fail at the same instant (a second method agreeing on where the run breaks down)
    law = DecentralisedLaw16(system)
    a = CT.simulate_closed_loop(law, sc, rtol=1e-10, atol=1e-12, method="Radau")
    b = CT.simulate_closed_loop(law, sc, method="DOPRI5", tol=1e-9)
    assert a.status == b.status == "failed" and abs(a.t[-1] - b.t[-1]) < 0.01  # measured: both at 2.478 s
    loop = LoopSpec("decentralised-16", system="two-area").build()
    assert loop.law is not None and loop.name == "decentralised-16"
    c = TD.run_loop(loop, sc, method="DOPRI5", tol=1e-9)
    np.testing.assert_array_equal(c.x, b.x)
    # oracle: the law told of the trip (the behaviour before the measurement models): the run completes
    law = DecentralisedLaw16(system, measurement="oracle")
    a = CT.simulate_closed_loop(law, sc, rtol=1e-10, atol=1e-12, method="Radau")
    b = CT.simulate_closed_loop(law, sc, method="DOPRI5", tol=1e-9)
    assert a.status == b.status == "ok"
    assert np.max(np.abs(a.x[:, :4] - b.x[:, :4])) < 1e-8  # measured 7.8e-12 rad
