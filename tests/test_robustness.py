"""Robustness sweep: seeded draws, batched lanes equal single runs, fast paths equal simulate.simulate."""

import numpy as np
import pytest

from smib_analysis import fastsim
from smib_analysis.parameters import PlantParameters
from smib_analysis.scenarios import get_case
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
    sc = get_case("1")
    u0 = None
    if controller == "open_loop":
        eq = PlantParameters().equilibrium()
        u0 = (eq.u_f, eq.u_r)
    batch = fastsim.simulate_batch([sc] * 3, controller, plant_params=plants, dt_out=0.05, u0=u0)
    for i, p in enumerate(plants):
        one = fastsim.simulate_batch([sc], controller, plant_params=[p], dt_out=0.05, u0=u0)
        assert one.status[0] == batch.status[i]
        np.testing.assert_allclose(one.samples[0], batch.samples[i], atol=1e-6, equal_nan=True)


@pytest.mark.parametrize("controller,case", [("open_loop", "1"), ("lqr", "2"), ("conventional", "1")])
def test_fast_paths_match_simulate(controller, case):
    ref = simulate(case, controller)
    assert ref.status == "ok"
    ys = ref.states.copy()
    ys[:, 1] -= ref.options["omega_s"]
    p = PlantParameters()
    b = fastsim.simulate_batch([get_case(case)], controller, dt_out=0.01, rtol=1e-10, atol=1e-12)
    s = fastsim.simulate_scalar(get_case(case), fastsim.resolve(controller), p, p, dt_out=0.01)
    v = fastsim.run_to_verdict(get_case(case), fastsim.resolve(controller), p, p, rtol=1e-10, atol=1e-12)
    inner = np.isin(np.round(ref.t, 9), np.round(b.grid, 9)) & (np.diff(ref.t, prepend=-1) > 0) \
        & (np.diff(ref.t, append=np.inf) > 0)
    idx = np.searchsorted(np.round(b.grid, 9), np.round(ref.t[inner], 9))
    np.testing.assert_allclose(b.samples[0, idx], ys[inner], atol=1e-6)
    np.testing.assert_allclose(s.samples[idx], ys[inner], atol=1e-6)
    np.testing.assert_allclose(v.y, ys[-1], atol=1e-6)


def test_study_reproducible_and_independent_of_workers():
    r1 = R.robustness_study(["open_loop"], n=4, seed=7, workers=1)
    r2 = R.robustness_study(["open_loop"], n=4, seed=7, workers=2)
    for k in R.CASES:
        assert np.array_equal(r1.stable[("open_loop", k)], r2.stable[("open_loop", k)])
        np.testing.assert_allclose(r1.metrics[("open_loop", k)]["delta_dev_max"],
                                   r2.metrics[("open_loop", k)]["delta_dev_max"], atol=1e-12, equal_nan=True)
    assert r1.to_csv() == r2.to_csv()
    assert set(r1.fraction_stable()["open_loop"]) == {"1", "2"}
