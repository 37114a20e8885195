"""Robustness sweep: seeded draws, batched lanes equal single runs, fast paths equal simulate.simulate."""

import numpy as np
import pytest

from smib_analysis.closedloop import ClosedLoop
from smib_analysis.engines import integrate
from smib_analysis.parameters import PlantParameters
from smib_analysis.simulate import simulate
from smib_analysis.studies import robustness as R


def test_draws_are_seeded_bounded_and_keep_xd_above_xdp():
    a, b = R.draw_plants(20, seed=3), R.draw_plants(20, seed=3)
    assert a == b
    assert a != R.draw_plants(20, seed=4)
    nom = PlantParameters()
    for p in a:
        assert p.X_d > p.X_d_prime
        for k in R.DRAWN:
            assert 0.7 - 1e-12 <= getattr(p, k) / getattr(nom, k) <= 1.3 + 1e-12


@pytest.mark.parametrize("controller", ["open_loop", "lqr"])
def test_batched_lanes_equal_single_runs(controller):
    plants = R.draw_plants(3, seed=1)
    loop = ClosedLoop(controller)
    y0 = [loop.with_plant(p).equilibrium() for p in plants]
    batch = integrate(loop, "1", engine="batch", plants=plants, y0=y0, dt_out=0.05, outputs=False)
    for i, p in enumerate(plants):
        one = integrate(loop, "1", engine="batch", plants=[p], y0=y0[i], dt_out=0.05, outputs=False)
        assert one.status == batch.lane(i).status
        np.testing.assert_allclose(one.states, batch.lane(i).states, atol=1e-6)


@pytest.mark.parametrize("controller,case", [("open_loop", "1"), ("lqr", "2"), ("conventional", "1")])
def test_batch_engine_matches_simulate(controller, case):
    ref = simulate(case, controller)
    assert ref.status == "ok"
    b = integrate(ClosedLoop(controller), case, engine="batch", dt_out=0.01, rtol=1e-10, atol=1e-12)
    inner = np.isin(np.round(ref.t, 9), np.round(b.t, 9)) & (np.diff(ref.t, prepend=-1) > 0) \
        & (np.diff(ref.t, append=np.inf) > 0)
    idx = np.searchsorted(np.round(b.t, 9), np.round(ref.t[inner], 9))
    np.testing.assert_allclose(b.states[idx], ref.states[inner], atol=1e-6)
    np.testing.assert_allclose(b.final[0], ref.final[0], atol=1e-6)


def test_study_reproducible_and_independent_of_workers():
    r1 = R.robustness_study(["open_loop"], n=4, seed=7, workers=1)
    r2 = R.robustness_study(["open_loop"], n=4, seed=7, workers=2)
    for k in R.CASES:
        assert np.array_equal(r1.stable[("open_loop", k)], r2.stable[("open_loop", k)])
        np.testing.assert_allclose(r1.metrics[("open_loop", k)]["delta_dev_max"],
                                   r2.metrics[("open_loop", k)]["delta_dev_max"], atol=1e-12, equal_nan=True)
    assert r1.to_csv() == r2.to_csv()
    assert set(r1.fraction_stable()["open_loop"]) == {"1", "2"}
