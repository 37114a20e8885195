"""The claims' evidence read off real runs: settling with the absolute floor, V_t per network stage, early stops."""

import math

import numpy as np
import pytest

from smib_analysis.claims.evidence import similarity, window_metrics
from smib_analysis.closedloop import ClosedLoop
from smib_analysis.parameters import PlantParameters
from smib_analysis.simulate import simulate


@pytest.fixture(scope="module")
def runs():
    p = PlantParameters.paper("first")
    return {("1", "backstepping"): simulate("1", ClosedLoop("backstepping", "measured", p), t_end=5.0),
            ("2", "immersion_invariance"): simulate("2", ClosedLoop("immersion_invariance", "measured", p), t_end=5.0),
            ("2", "backstepping_like"): simulate("2", ClosedLoop("backstepping_like", "measured", p), t_end=5.0),
            ("1", "stopped"): simulate("1", ClosedLoop("backstepping_like", "measured", PlantParameters.paper()),
                                       t_end=5.0)}


def test_a_signal_regulated_exactly_is_settled_not_judged_on_round_off(runs):
    r = runs[("2", "immersion_invariance")]
    assert np.ptp(r.V_t) < 1e-6                     # V_t held by the I&I law
    m = window_metrics(r, 5.0)
    assert m["V_t_settle"] == 0.0 and abs(m["V_t_peak"]) < 1e-6


def test_vt_excursions_per_stage_read_off_the_samples(runs):
    r = runs[("1", "backstepping")]
    m = window_metrics(r, 5.0)
    t, vt, vt0 = r.t, r.V_t, r.equilibrium["V_t"]
    open_ = (t >= 1.0) & (t < 1.5)
    # the engine samples both sides of an event: the first sample at 1.5 s closes the open line, the second
    # opens the reclosed network
    i0 = np.nonzero(t >= 1.5)[0][1]
    other = (np.arange(t.size) >= i0) & (t <= 5.0)
    assert m["vt_dev_open"] == pytest.approx(np.max(np.abs(vt[open_] - vt0)), rel=1e-12)
    assert m["vt_dev_other"] == pytest.approx(np.max(np.abs(vt[other] - vt0)), rel=1e-12)
    assert m["vt_dev_open"] > 0.9                   # V_t above 1.9 pu while the line is open
    assert window_metrics(runs[("2", "backstepping_like")], 5.0)["vt_dev_open"] is None   # no open line in case 2


def test_a_run_that_stopped_has_not_settled(runs):
    r = runs[("1", "stopped")]
    assert r.status == "resonance"
    m = window_metrics(r, 5.0)
    assert not m["completed"] and not m["reached_horizon"]
    assert all(math.isinf(m[f"{s}_settle"]) for s in ("delta", "omega", "E", "B_L", "P_E", "V_t"))


def test_settling_within_the_horizon_only(runs):
    r = runs[("2", "backstepping_like")]
    assert math.isinf(window_metrics(r, 5.0)["delta_settle"])   # slow pole -1.35 1/s: not by 5 s
    long = simulate("2", ClosedLoop("backstepping_like", "measured", PlantParameters.paper("first")), t_end=10.0)
    ts = window_metrics(long, 10.0)["delta_settle"]
    assert 4.5 < ts < 5.5                                       # 2 % of the 0.72 rad excursion


def test_similarity_up_to_the_horizon(runs):
    a, b = runs[("2", "backstepping_like")], runs[("2", "immersion_invariance")]
    s = similarity(a, b, 5.0)
    assert s["signals"]["delta"] < 1e-6 and s["signals"]["V_t"] > 0.5   # same δ, different V_t
    assert similarity(runs[("1", "stopped")], a, 5.0)["max"] == math.inf
