"""Robustness sweep: per-draw seeded draws, batched lanes equal single runs, fast paths equal simulate.simulate."""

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


def test_draw_i_is_the_ith_child_of_the_seed_sequence():
    """Independent derivation: SeedSequence(seed).spawn(n), one generator per draw, rejection X_d <= X'_d."""
    nom = PlantParameters()
    kids = np.random.SeedSequence(11).spawn(6)
    want = []
    for k in kids:
        g = np.random.default_rng(k)
        while True:
            f = g.uniform(0.7, 1.3, size=7)
            if nom.X_d * f[3] > nom.X_d_prime * f[2]:
                break
        want.append(f)
    np.testing.assert_array_equal(R.draw_factors(0, 6, seed=11, spread=0.3), np.array(want))
    # a draw does not depend on the range it is drawn in (the chunks of a study)
    np.testing.assert_array_equal(R.draw_factors(4, 6, seed=11), np.array(want[4:]))
    plants = R.draw_plants(6, seed=11)
    assert plants[5].H == nom.H * want[5][0] and plants[5].V_inf == nom.V_inf * want[5][6]


def test_rejection_keeps_drawing_from_the_same_generator():
    nom = PlantParameters().replace(X_d=0.25)  # X_d / X'_d = 1.25: spread 0.5 rejects some draws
    f = R.draw_factors(0, 40, seed=2, spread=0.5, nominal=nom)
    rejected = 0
    for i in range(40):
        g = np.random.default_rng(np.random.SeedSequence(2).spawn(40)[i])
        tries = 0
        while True:
            w = g.uniform(0.5, 1.5, size=7)
            tries += 1
            if nom.X_d * w[3] > nom.X_d_prime * w[2]:
                break
        rejected += tries > 1
        np.testing.assert_array_equal(f[i], w)
    assert rejected >= 1, "the test needs a rejected draw"


@pytest.mark.parametrize("controller", ["open_loop", "lqr"])
def test_batched_lanes_equal_single_runs(controller):
    loop = ClosedLoop(controller)
    plants = [p for p in R.draw_plants(12, seed=1) if loop.with_plant(p).find_equilibrium() is not None][:3]
    assert len(plants) == 3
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


def test_study_reproducible_and_independent_of_workers_and_chunks():
    r1 = R.robustness_study(["open_loop"], n=5, seed=7, workers=1)
    r2 = R.robustness_study(["open_loop"], n=5, seed=7, workers=2)
    r3 = R.robustness_study(["open_loop"], n=5, seed=7, workers=2, chunk_size=2, executor="serial")
    for k in R.CASES:
        assert np.array_equal(r1.stable[("open_loop", k)], r2.stable[("open_loop", k)])
    assert r1.to_csv() == r2.to_csv() == r3.to_csv()
    assert r1.to_json() == r2.to_json()  # the meta holds no timing (that is in .timing)
    assert r3.meta["chunk_size"] == 2 and r1.meta["chunk_size"] == R.CHUNK
    assert r2.timing["tasks"] == 2 and r3.timing["tasks"] == 6 and r3.timing["executor"] == "serial"
    assert set(r1.fraction_stable()["open_loop"]) == {"1", "2"}
    np.testing.assert_array_equal(r1.factors, R.draw_factors(0, 5, seed=7))


def test_study_rows_follow_the_single_lane_verdict():
    """Each draw's verdict equals an independent one-lane run from the drawn plant's own equilibrium."""
    res = R.robustness_study(["lqr"], n=3, seed=5, cases=("2",), workers=1)
    loop = ClosedLoop("lqr")
    for i, p in enumerate(R.draw_plants(3, seed=5)):
        y0 = loop.with_plant(p).find_equilibrium()
        one = integrate(loop, "2", engine="batch", plants=[p], y0=y0, dt_out=0.01, outputs=False)
        ok = one.status == "ok" and np.all(np.abs(one.final[0] - (y0 + [0, p.omega_s, 0, 0])) <= 0.01)
        assert res.stable[("lqr", "2")][i] == ok
        if ok:
            assert res.metrics[("lqr", "2")]["delta_dev_max"][i] == pytest.approx(
                np.max(np.abs(one.states[:, 0] - y0[0])), rel=1e-12)
