"""The two engines agree on every registered closed loop, both paper cases and every measurement model.

The event-located engine (LSODA, stops located by root finding) and the batched engine (vectorised
Dormand-Prince lanes, stops detected at step ends) are independent integrators of the same compiled
closed loop: their statuses must be the same, their final states (runs that reach t_end) equal to the
integration error, their stop times (runs that stop early) equal to within the batch's last step, and
their largest delta equal to within the sampling.
"""

import numpy as np
import pytest

from smib_analysis.closedloop import ClosedLoop, MEASUREMENTS
from smib_analysis.controllers import available_controllers
from smib_analysis.engines import compiled, integrate
from smib_analysis.errors import SmibInputError
from smib_analysis.scenarios import Event, Scenario, get_case

LOOPS = ("open_loop", *available_controllers())

BACKENDS = ["python"] + (["compiled"] if compiled.available() else [])


@pytest.mark.slow
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("measurement", sorted(MEASUREMENTS))
@pytest.mark.parametrize("case", ["1", "2"])
@pytest.mark.parametrize("name", LOOPS)
def test_batch_and_event_engines_agree(name, case, measurement, backend):
    """LSODA (event-located) against the Dormand-Prince lanes, NumPy (python) or compiled."""
    loop = ClosedLoop(name, measurement)
    ev = integrate(loop, case, engine="events", dt_out=0.01, outputs=False)
    ba = integrate(loop, case, engine="batch", dt_out=0.01, outputs=False, backend=backend)
    assert ev.status == ba.status, (ev.message, ba.message)
    if ev.status == "ok":
        np.testing.assert_allclose(ba.final, ev.final, atol=2e-6)
        assert abs(ba.delta.max() - ev.delta.max()) < 1e-6
    else:
        assert abs(ba.t_stop - ev.t_stop) < 0.02, (ev.message, ba.message)
        assert abs(ba.delta.max() - ev.delta.max()) < 2e-2


def test_a_lane_does_not_depend_on_the_other_lanes():
    loop = ClosedLoop("backstepping_like")
    sc = [get_case("2"), Scenario("f", (Event(0.5, "fault"), Event(0.6, "open_line")), 5.0)]
    both = integrate(loop, sc, engine="batch", dt_out=0.05, outputs=False)
    for i in range(2):
        one = integrate(loop, sc[i], engine="batch", dt_out=0.05, outputs=False)
        assert one.status == both.lane(i).status
        np.testing.assert_array_equal(one.states, both.lane(i).states)


def test_settled_stops_the_lane_inside_the_band_after_the_last_event():
    loop = ClosedLoop("backstepping_like")
    band = (1e-3, 1e-3, 1e-3, 1e-3)
    y0 = loop.equilibrium()
    for engine in ("events", "batch"):
        r = integrate(loop, "2", engine=engine, band=band, target=y0, dt_out=None)
        assert r.status == "settled" and 2.5 < r.t_stop < 10.0
        assert np.all(np.abs(r.final[0] - (y0 + [0, loop.plant_params.omega_s, 0, 0])) <= np.array(band) + 1e-12)


def test_lane_count_mismatch_is_an_input_error():
    loop = ClosedLoop(None)
    with pytest.raises(SmibInputError, match="one per lane"):
        integrate(loop, ["1", "2"], y0=np.zeros((3, 4)) + loop.equilibrium())
    with pytest.raises(SmibInputError, match="y0"):
        integrate(loop, "1", y0=[0.5, 0.0, 1.0])


@pytest.mark.slow
@pytest.mark.parametrize("tol", [1e-4, 1e-6])
def test_tol_bounds_the_error_in_delta_for_every_paper_case(tol):
    """``tol`` (rad) is met on every case of every loop (reference: DOP853 at rtol 1e-12)."""
    for name in LOOPS:
        loop = ClosedLoop(name)
        for case in ("1", "2"):
            ref = integrate(loop, case, method="DOP853", rtol=1e-12, atol=1e-14, outputs=False)
            got = integrate(loop, case, method="DOPRI5", tol=tol, outputs=False)
            assert got.status == ref.status, (name, case)
            t_end = min(got.t_stop, ref.t_stop)
            grid = np.arange(0.0, t_end, 0.01)
            kr, kg = (np.diff(r.t, append=np.inf) > 0 for r in (ref, got))
            err = np.max(np.abs(np.interp(grid, got.t[kg], got.delta[kg]) - np.interp(grid, ref.t[kr], ref.delta[kr])))
            assert err <= tol, (name, case, err)


def test_tol_and_rtol_exclude_each_other():
    with pytest.raises(SmibInputError, match="tol"):
        integrate(ClosedLoop(None), "2", tol=1e-4, rtol=1e-6)


def test_an_engine_is_one_registry_line(monkeypatch):
    """A new engine (here: every lane of the events engine run backwards through the lane list) is one
    Engine record; integrate dispatches to it and assembles its Lane records like any other."""
    from smib_analysis import engines
    from smib_analysis.closedloop import ClosedLoop
    from smib_analysis.engines import ENGINES, Engine, Lane, events, integrate

    calls = []

    def run_lanes(loop, lanes, request):
        calls.append(len(lanes))
        out = events.run_lanes(loop, lanes[::-1], request)[::-1]
        assert all(isinstance(x, Lane) for x in out)
        return out

    monkeypatch.setitem(ENGINES, "reversed", Engine("reversed", run_lanes, "test engine", methods=True,
                                                    label=lambda m: f"{m} (reversed)"))
    loop = ClosedLoop("backstepping_like")
    y0 = loop.equilibrium() + np.array([[0.05, 0, 0, 0], [0.1, 0, 0, 0]])
    new = integrate(loop, "2", engine="reversed", y0=y0, t_end=3.0, dt_out=0.1, backend="python")
    ref = integrate(loop, "2", engine="events", y0=y0, t_end=3.0, dt_out=0.1, backend="python")
    assert calls == [2] and new.options["engine"] == "reversed" and new.options["method"] == "LSODA (reversed)"
    np.testing.assert_array_equal(new.delta, ref.delta)
    with pytest.raises(SmibInputError, match="'events' for a loop with actuator limits"):
        integrate(ClosedLoop("backstepping_like", limits=True), "2", engine="reversed")
    assert "reversed" not in engines._engines_with("limits")


def test_the_kernel_signature_is_defined_beside_the_kernel():
    import ast
    import pathlib

    import smib_analysis.kernel as K
    tree = ast.parse(pathlib.Path(K.__file__).read_text(encoding="utf-8"))
    assert not [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and "engines" in (n.module or "")]
    assert K.KERNEL_SIGNATURE.count("float64[::1]") == 5  # f(y, pp, pc, k, out)
